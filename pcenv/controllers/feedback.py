"""Feedback controllers on measured signals: PID on the contact-force estimate, skyhook damping."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pcenv.controllers.base import Controller


def _positive(name: str, value, allowed: str, zero_ok: bool = True) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r}: {allowed}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not zero_ok):
        raise ValueError(f"{name}={value!r}: {allowed}")
    return v


@dataclass(frozen=True)
class PIDParams:
    """Gains of :class:`PIDController` (force in, force out).

    ``kp`` (N/N), ``ki`` (1/s), ``kd`` (s) act on the error F_ref - F_est, the derivative on the
    measurement alone (no kick when the reference changes); ``cutoff_hz`` is the first-order
    low-pass on F_est = sum(F_t + M_t a) (its noise is about 10 N at the default sensor noise)."""

    kp: float = 0.3
    ki: float = 2.0
    kd: float = 0.0
    cutoff_hz: float = 20.0

    def __post_init__(self):
        for k in ("kp", "ki", "kd"):
            _positive(f"pid.{k}", getattr(self, k), "must be a finite gain >= 0")
        _positive("pid.cutoff_hz", self.cutoff_hz, "must be a cutoff > 0 Hz", zero_ok=False)


class PIDController(Controller):
    """PID on the estimated contact force F_est = sum over collectors of F_t + M_t a_strip, towards
    the target mean F_ref (the environment's ``target_force_N`` or EN 50367's F_m at the speed),
    with anti-windup by clamping: the integrator stops while the output saturates in the
    direction the error pushes."""

    name = "pid"
    Params = PIDParams

    def _allocate(self, batch: int) -> None:
        n = self.layout.n_pantographs
        self._f = np.zeros((batch, n))
        self._i = np.zeros((batch, n))

    def _act(self, obs: np.ndarray, fresh: np.ndarray) -> np.ndarray:
        p, lay = self.params, self.layout
        dt = lay.control_dt_s
        f_est = lay.contact_force_N(obs)
        if fresh.any():
            self._f[fresh] = f_est[fresh]
            self._i[fresh] = 0.0
        g = 1.0 - math.exp(-2.0 * math.pi * p.cutoff_hz * dt)
        f_prev = self._f.copy()
        self._f += g * (f_est - self._f)
        e = lay.target_N(lay.speed_kmh(obs)) - self._f
        d = -p.kd * (self._f - f_prev) / dt
        u = p.kp * e + self._i + d
        fmax = lay.max_force_N
        sat = np.abs(u) >= fmax
        grow = ~sat | (np.sign(e) != np.sign(u))
        self._i += np.where(grow, p.ki * e * dt, 0.0)
        return np.clip(u, -fmax, fmax)


@dataclass(frozen=True)
class SkyhookParams:
    """``c_Ns_m``: skyhook damping coefficient on the frame's absolute velocity (N s/m);
    ``k_N_m``: an optional spring on the frame displacement from its static state (N/m)."""

    c_Ns_m: float = 200.0
    k_N_m: float = 0.0

    def __post_init__(self):
        _positive("skyhook.c_Ns_m", self.c_Ns_m, "must be a finite damping >= 0 N s/m")
        _positive("skyhook.k_N_m", self.k_N_m, "must be a finite stiffness >= 0 N/m")


class SkyhookController(Controller):
    """Skyhook damper: force = -c v_frame - k z_frame (the frame's measured velocity and
    displacement; the car body is the inertial reference, so these are absolute)."""

    name = "skyhook"
    Params = SkyhookParams

    def _act(self, obs: np.ndarray, fresh: np.ndarray) -> np.ndarray:
        lay, p = self.layout, self.params
        return -p.c_Ns_m * lay.physical(obs, "frame_vel") - p.k_N_m * lay.physical(obs, "frame_disp")


class PassiveController(Controller):
    """The passive pantograph: no actuator force (action 0)."""

    name = "passive"

    def _act(self, obs: np.ndarray, fresh: np.ndarray) -> np.ndarray:
        return np.zeros((obs.shape[0], self.layout.n_pantographs))

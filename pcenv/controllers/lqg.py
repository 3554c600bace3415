"""LQG: an LQR on a linearised pantograph-plus-equivalent-stiffness model with a Kalman filter.

Design model (built from the environment's own pantograph, so it fits every model):
the pantograph's M, C, K with each collector held by a spring k_eq to the wire, k_eq the contact
stiffness in series with the wire's static stiffness (its mean over the middle span, shared by
the collectors); reduced to its ``modes`` lowest modes among those the actuator, the contacts or
the frame sensor see (modes orthogonal to all three cannot be controlled or observed). The wire's height w at the pantograph is
an unknown slowly varying disturbance (w_{k+1} = rho w_k + noise), the actuator a first-order lag
behind a delay of whole control steps (the actuator's delay rounded up). Discretised exactly
(zero-order hold) at the control step. The LQR weighs the contact-force deviation
F = sum k_eq (r_j q - w) against the command (``q_force`` / ``r_force``); the steady-state Kalman
filter estimates the state from the measured contact force (F_t + M_t a), the frame displacement
and the frame velocity with the environment's sensor-noise levels. Being feedback only, it can
add damping and stiffness but cannot anticipate the span-periodic excitation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from pcenv.controllers.base import Controller
from pcenv.controllers.feedback import _positive
from pcenv.numerics.threads import single_blas_thread


@dataclass(frozen=True)
class LQGParams:
    """Weights and model settings of :class:`LQGController` (SI units)."""

    q_force: float = 1.0  # weight per N^2 of contact-force deviation
    r_force: float = 1.0  # weight per N^2 of command
    wire_noise_m: float = 2e-4  # process noise of the wire height per control step (m)
    wire_memory_s: float = 1.0  # time constant of the wire-height disturbance model (rho = exp(-dt/T))
    modes: int = 4  # pantograph modes kept in the design model
    wire_stiffness_N_m: float = 0.0  # 0: from the catenary's static elasticity

    def __post_init__(self):
        _positive("lqg.q_force", self.q_force, "must be a weight > 0", zero_ok=False)
        _positive("lqg.r_force", self.r_force, "must be a weight > 0", zero_ok=False)
        _positive("lqg.wire_noise_m", self.wire_noise_m, "must be a noise level > 0 m", zero_ok=False)
        _positive("lqg.wire_memory_s", self.wire_memory_s, "must be a time > 0 s", zero_ok=False)
        _positive("lqg.wire_stiffness_N_m", self.wire_stiffness_N_m, "must be 0 (from the catenary) or > 0 N/m")
        if isinstance(self.modes, bool) or not isinstance(self.modes, (int, np.integer)) or self.modes < 1:
            raise ValueError(f"lqg.modes={self.modes!r}: must be an integer >= 1")


@dataclass(frozen=True)
class LQGDesign:
    """The discrete design: state matrices, gains and the rows the filter reads."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray  # measurements: contact force (N), frame displacement (m), frame velocity (m/s)
    H: np.ndarray  # contact-force deviation row
    K: np.ndarray  # LQR gain (command = -K x)
    L: np.ndarray  # Kalman filter gain (steady state): x(k|k) = x(k|k-1) + L (y - C x(k|k-1))
    wire_stiffness_N_m: float
    mode_hz: np.ndarray  # natural frequencies of the kept modes (with the contact springs)


_STIFFNESS: dict = {}


def wire_stiffness_N_m(env) -> float:
    """1 / mean static elasticity of the environment's catenary over its middle span (N/m);
    kept per catenary for the process."""
    from pcenv.catenary.analysis import elasticity
    from pcenv.envs.systems import catenary_model

    sc = env.unwrapped.scenario
    key = repr(sc.catenary)
    if key not in _STIFFNESS:
        e = elasticity(catenary_model(sc), points_per_span=11).elasticity_mm_per_N
        _STIFFNESS[key] = 1e3 / float(np.mean(e))
    return _STIFFNESS[key]


@single_blas_thread
def design(env, p: LQGParams) -> LQGDesign:
    u = env.unwrapped
    pg = u._pantograph
    act = u.actuator_params
    dt = u.control_dt_s
    n_c = pg.n_collectors
    kw = p.wire_stiffness_N_m or wire_stiffness_N_m(env)
    kc = pg.contact_stiffness_N_m
    k_eq = 1.0 / (1.0 / kc + n_c / kw)  # each collector: contact spring + its share of the wire
    R = np.asarray(pg.contact_rows, dtype=float)  # (n_c, n)
    M, Cd, K = (np.asarray(x, dtype=float) for x in (pg.mass, pg.damping, pg.stiffness))
    Kt = K + k_eq * R.T @ R
    b = np.asarray(pg.uplift_dofs, float) if act.location == "frame" else R.mean(axis=0)
    up = np.asarray(pg.uplift_dofs, float)
    frame = up / float(up @ up)
    w2, phi = sla.eigh(Kt, M)
    # keep the lowest modes that the actuator, the contact or the frame sensor see at all (the flexible
    # pan-head's roll and lateral pairs are invisible to all three: they would fill the budget). On the
    # bundled pantographs the visible modes score >= 0.5 of the largest and the invisible ones <= 1.2e-9,
    # round-off that moves with the BLAS thread count: the cut sits far from both
    seen = np.max(np.abs(np.vstack([b @ phi, R @ phi, frame @ phi])), axis=0)
    visible = np.flatnonzero(seen > 1e-6 * seen.max())
    keep = visible[:min(p.modes, visible.size)]
    w2, phi = w2[keep], phi[:, keep]
    m = keep.size
    Cm = phi.T @ Cd @ phi
    rw = k_eq * R.sum(axis=0)  # generalised force of a unit wire height
    # continuous: x = [eta, eta_dot], inputs [force, wire height]
    Ac = np.block([[np.zeros((m, m)), np.eye(m)], [-np.diag(w2), -Cm]])
    Bc = np.vstack([np.zeros((m, 2)), np.stack([phi.T @ b, phi.T @ rw], axis=1)])
    big = sla.expm(np.block([[Ac, Bc], [np.zeros((2, 2 * m + 2))]]) * dt)
    Ad, Bd = big[:2 * m, :2 * m], big[:2 * m, 2 * m:]
    d = max(0, math.ceil(act.delay_s / dt - 1e-9))
    a_lag = math.exp(-dt / act.lag_s) if act.lag_s > 0 else 0.0
    rho = math.exp(-dt / p.wire_memory_s)
    # augmented state: [pantograph (2m), wire height, actuator force, delayed commands c_{k-1}..c_{k-d}]
    n = 2 * m + 2 + d
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    A[:2 * m, :2 * m] = Ad
    A[:2 * m, 2 * m + 1] = Bd[:, 0]  # the actuator force acts on the pantograph
    A[:2 * m, 2 * m] = Bd[:, 1]  # the wire height acts through the contact springs
    A[2 * m, 2 * m] = rho
    A[2 * m + 1, 2 * m + 1] = a_lag
    if d:
        A[2 * m + 1, n - 1] = 1.0 - a_lag  # the oldest command reaches the lag
        B[2 * m + 2, 0] = 1.0
        for i in range(1, d):
            A[2 * m + 2 + i, 2 * m + 1 + i] = 1.0
    else:
        B[2 * m + 1, 0] = 1.0 - a_lag
    H = np.zeros((1, n))
    H[0, :m] = k_eq * (R @ phi).sum(axis=0)
    H[0, 2 * m] = -k_eq * n_c
    C = np.zeros((3, n))
    C[0] = H[0]
    C[1, :m] = frame @ phi
    C[2, m:2 * m] = frame @ phi
    Q = p.q_force * H.T @ H + 1e-9 * np.eye(n)
    P = sla.solve_discrete_are(A, B, Q, np.array([[p.r_force]]))
    Klqr = np.linalg.solve(B.T @ P @ B + p.r_force, B.T @ P @ A)
    noise = u.sensor_noise_std
    s = u.sensor_noise_scale
    mass = np.asarray(pg.collector_mass_kg, float)
    v_f = n_c * noise["force_N"] ** 2 + float(mass @ mass) * noise["accel_ms2"] ** 2
    V = np.diag([max(v_f * s * s, 1.0), max((noise["frame_disp_m"] * s) ** 2, 1e-10),
                 max((noise["frame_vel_ms"] * s) ** 2, 1e-8)])
    W = 1e-12 * np.eye(n)
    W[2 * m, 2 * m] = p.wire_noise_m ** 2
    S = sla.solve_discrete_are(A.T, C.T, W, V)
    L = S @ C.T @ np.linalg.inv(C @ S @ C.T + V)
    return LQGDesign(A, B, C, H, Klqr, L, kw, np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi))


class LQGController(Controller):
    """Linear-quadratic-Gaussian feedback (see the module docstring)."""

    name = "lqg"
    Params = LQGParams

    def __init__(self, layout, params=None, design: LQGDesign | None = None, **gains):
        super().__init__(layout, params, **gains)
        if design is None:
            raise ValueError("lqg: build it with make_controller('lqg', env) (it needs the environment's model)")
        self.design = design

    def _allocate(self, batch: int) -> None:
        self._x = np.zeros((batch, self.layout.n_pantographs, self.design.A.shape[0]))

    def _act(self, obs: np.ndarray, fresh: np.ndarray) -> np.ndarray:
        lay, d = self.layout, self.design
        if fresh.any():
            self._x[fresh] = 0.0
        y = np.stack([lay.contact_force_N(obs) - lay.target_N(lay.speed_kmh(obs)),
                      lay.physical(obs, "frame_disp"), lay.physical(obs, "frame_vel")], axis=-1)
        innov = y - self._x @ d.C.T
        x = self._x + innov @ d.L.T  # corrected by this step's measurement
        u = np.clip(-(x @ d.K.T)[..., 0], -lay.max_force_N, lay.max_force_N)
        self._x = x @ d.A.T + u[..., None] * d.B[:, 0]  # predicted for the next step, with the command sent
        return u

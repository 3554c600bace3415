"""The environments' sensors and observation: the one owner of what is sensed, how it is filtered
and noised, and how it is laid out, scaled and clipped into the observation vector.

Signals (per pantograph): the strip-to-frame force F_t = F_c - M_t a of each collector, the
collectors' vertical accelerations, the frame's displacement and velocity, the applied actuator
force (the sensor groups of :data:`pcenv.envs.observation.SENSOR_GROUPS`); each group low-passed at
its cutoff (at the solver rate) and noised with its std at every control step. The layout is
:func:`pcenv.envs.observation.observation_entries` alone: each entry names the signal it reads and
its index there, and the observation is gathered by that plan (so are the noise draws' slots); the
privileged mode adds the true contact force and the contact wire's uplift and velocity under each
collector.
"""

from __future__ import annotations

import math

import numpy as np

from pcenv.envs.batch_jit import readings
from pcenv.envs.observation import (SENSOR_GROUPS, gather_plan, lowpass_gain, observation_entries,
                                   scale_and_clip)


class Sensing:
    """Sensors and observation layout of one environment (fixed at construction)."""

    def __init__(self, n_pantographs: int, n_collectors: int, history_len: int, action_history_len: int,
                 max_force_N: float, privileged: bool, noise_std: dict, noise_scale: float,
                 cutoff_hz: dict, dt_s: float, start_m: float, offsets_m: tuple, span_m: float):
        self.n_pantographs, self.n_collectors = n_pantographs, n_collectors
        self.privileged = privileged
        self.start_m, self.offsets_m, self.span_m = start_m, tuple(offsets_m), span_m
        self.entries = observation_entries(n_pantographs, n_collectors, history_len, action_history_len,
                                           max_force_N, privileged)
        e = self.entries
        self.scale = np.array([x.scale for x in e])
        self.low = np.array([x.low for x in e])
        self.high = np.array([x.high for x in e])
        self.size = len(e)
        std = np.array([noise_std[x.group] if x.group else 0.0 for x in e])
        self.noisy = np.flatnonzero([x.group is not None for x in e])
        self.noise_std = std[self.noisy] * noise_scale
        # where each noisy entry's draw goes: (group, index in the group's signal), as the entry says
        self.noise_slots = [(e[i].group, e[i].index) for i in self.noisy]
        self.plan = gather_plan(e)
        # (an index array takes the signal as an array: the span phases and the speed are sequences)
        self._gather = [(source, dst, src, isinstance(src, np.ndarray)) for source, dst, src in self.plan]
        self.wire = any(source in ("wire_uplift_m", "wire_vel_ms") for source, _, _ in self.plan)
        self.gains = {g: lowpass_gain(cutoff_hz[g], dt_s) for g in SENSOR_GROUPS}
        self.filtering = any(k < 1.0 for k in self.gains.values())

    @property
    def names(self) -> list[str]:
        return [x.name for x in self.entries]

    # ---- the true signals
    @staticmethod
    def contact_force(entry) -> np.ndarray:
        """Vertical contact force of every collector now: the normal force times the normal's
        vertical component (1 for flat contacts), as pcenv's results record it."""
        st = entry.stepper
        lam = np.array(st.lam_c, dtype=float)
        if entry.flat:
            return lam
        return lam * st.contact_normal[:, 1]

    def sense(self, entry, actuator_N: np.ndarray, contact_N: np.ndarray | None = None) -> dict:
        """True sensor signals now (before bandwidth and noise), and the contact forces."""
        st = entry.stepper
        lam = self.contact_force(entry) if contact_N is None else np.array(contact_N, dtype=float)
        lay, o = entry.layout, entry.layout.base
        acc, disp, vel = np.empty((1, lay.n_acc)), np.empty((1, lay.n_p)), np.empty((1, lay.n_p))
        # (the pantographs' DOFs only: the modal solver's state reads its catenary DOFs from the modes)
        readings(np.asarray(st.u[o:], dtype=float)[None], np.asarray(st.v[o:], dtype=float)[None],
                 np.asarray(st.a[o:], dtype=float)[None], lay.lo, lay.n, lay.acc_rows, lay.acc_pan, lay.frame,
                 acc, disp, vel)
        acc = acc[0]
        return {"force_N": lam - entry.mass * acc, "accel_ms2": acc, "frame_disp_m": disp[0],
                "frame_vel_ms": vel[0], "actuator_N": np.asarray(actuator_N, dtype=float).copy(),
                "contact_N": lam.copy()}

    # ---- bandwidth and noise
    def filter_start(self, true: dict) -> dict:
        """The low-pass states at the start of an episode: the signals themselves."""
        return {g: true[g].copy() for g in SENSOR_GROUPS}

    def filter_step(self, filt: dict, true: dict) -> None:
        """One solver step of every group's first-order low-pass, in place."""
        for g in SENSOR_GROUPS:
            filt[g] += self.gains[g] * (true[g] - filt[g])

    def measure(self, filt: dict, rng) -> dict:
        """Filtered signals plus Gaussian noise (one draw per noisy entry, every call)."""
        z = rng.standard_normal(len(self.noisy))
        meas = {g: filt[g].copy() for g in SENSOR_GROUPS}
        for (g, i), n in zip(self.noise_slots, (self.noise_std * z).tolist()):
            meas[g][i] += n
        return meas

    # ---- the observation vector
    def signals(self, ep, meas: dict, true: dict) -> dict:
        """Every signal the entries read (``ObsEntry.source``), each a flat array (or a sequence)."""
        entry = ep.entry
        t = entry.stepper.t_s
        speed_m_s = entry.system.speed_m_s
        sin, cos = [], []
        for off in self.offsets_m:
            x = self.start_m - off + speed_m_s * t
            ph = 2.0 * math.pi * (x % self.span_m) / self.span_m
            sin.append(math.sin(ph))
            cos.append(math.cos(ph))
        out = {**meas, "speed_kmh": (ep.speed_kmh,), "span_sin": sin, "span_cos": cos,
               "ft_hist": ep.ft_hist.reshape(-1), "act_hist": ep.act_hist.reshape(-1), "contact_N": true["contact_N"]}
        if self.wire:
            up, vel = zip(*(self.wire_state(entry, p, t) for p in range(self.n_pantographs)))
            out["wire_uplift_m"], out["wire_vel_ms"] = np.concatenate(up), np.concatenate(vel)
        return out

    def observation(self, ep, meas: dict, true: dict) -> np.ndarray:
        """The scaled, clipped observation: each entry's value gathered from its signal by the plan."""
        sig = self.signals(ep, meas, true)
        raw = np.empty(self.size)
        for source, dst, src, fancy in self._gather:
            raw[dst] = np.asarray(sig[source], dtype=float)[src] if fancy else sig[source][src]
        return scale_and_clip(raw, self.scale, self.low, self.high)

    @staticmethod
    def wire_state(entry, p: int, t: float):
        """Contact-wire uplift and vertical velocity under each collector of pantograph ``p``."""
        sy, st = entry.system, entry.stepper
        up, vel = [], []
        for c in sy.collectors:
            if c.pantograph != p:
                continue
            wp = sy.catenary.wire_point(sy.collector_x(c, t))
            up.append(wp.weights_v @ st.u[wp.dofs_v])
            vel.append(wp.weights_v @ st.v[wp.dofs_v])
        return np.array(up), np.array(vel)


class SensorLayout:
    """The sensors of a system's pantographs packed for :func:`pcenv.envs.batch_jit.readings`:
    per pantograph its first DOF ``lo`` (counted from ``base``) and DOF count ``n``, its frame's
    uplift row (``frame``, padded to the longest pantograph); per accelerometer (one per
    collector, in order) its row (``acc_rows``, padded) and pantograph (``acc_pan``). ``base``
    (default: the first pantograph's first DOF) is where the state arrays passed to it start."""

    def __init__(self, pans, base: int | None = None):
        base = min(p.off for p in pans) if base is None else int(base)
        self.base = base
        m = max(p.n for p in pans)
        self.n_p = len(pans)
        self.lo = np.array([p.off - base for p in pans], dtype=np.int64)
        self.n = np.array([p.n for p in pans], dtype=np.int64)
        self.frame = np.zeros((self.n_p, m))
        rows, owner = [], []
        for i, p in enumerate(pans):
            self.frame[i, :p.n] = p.frame
            for r in np.atleast_2d(p.rows):
                row = np.zeros(m)
                row[:p.n] = r
                rows.append(row)
                owner.append(i)
        self.acc_rows = np.array(rows).reshape(len(rows), m)
        self.acc_pan = np.array(owner, dtype=np.int64)
        self.n_acc = len(rows)

"""The environments' per-step arithmetic over a batch of copies (numpy, leading axis: the copy).

The batched twins of :class:`pcenv.envs.actuator.Actuator`, :class:`pcenv.envs.sensing.Sensing`
(true signals, low-pass, noise, observation) and :func:`pcenv.envs.reward.reward_terms`, for
:class:`pcenv.envs.vector_env.PantographVectorEnv`. Each does the single environment's arithmetic
element by element in the same order (sums of a copy's samples are reduced row by row, as the
single environment reduces its own array), so a copy gives the single environment's numbers to the
bit; ``tests/envs/test_vector_env.py`` checks it over whole episodes.
"""

from __future__ import annotations

import math

import numpy as np

from pcenv.envs.batch_jit import SOURCE_CODES, actuate, readings
from pcenv.envs.observation import SENSOR_GROUPS, scale_and_clip
from pcenv.envs.reward import MARGIN_SHARE, REWARD_TERMS, SIGMA_SHARE
from pcenv.envs.sensing import SensorLayout


class BatchActuator:
    """:class:`~pcenv.envs.actuator.Actuator` of ``n`` pantographs in each of ``n_copies`` copies.
    The delay lines share one head: a copy's line is all zeros at its reset, so where the head
    stands then does not matter."""

    def __init__(self, actuator, n_copies: int):
        self.params, self.delay_steps, self.n = actuator.params, actuator.delay_steps, actuator.n
        self._k, self._max_step = actuator._k, actuator._max_step
        self.force_N = np.zeros((n_copies, self.n))
        self._line = np.zeros((self.delay_steps, n_copies, self.n))
        self._head = 0

    def reset_copy(self, b: int) -> None:
        self.force_N[b] = 0.0
        self._line[:, b] = 0.0

    def run(self, command_N: np.ndarray, n_sub: int, fx: np.ndarray, idx: np.ndarray, w: np.ndarray,
            n_idx: np.ndarray) -> np.ndarray:
        """``n_sub`` solver steps with the commands (n_copies, n) held; the applied force after
        each: (n_copies, n_sub, n). ``fx`` (n_copies, n_sub, pantograph DOFs) gets the forces on
        the DOFs ``idx[i, :n_idx[i]]`` of actuator i (directions ``w``), zeros first."""
        out = np.empty((command_N.shape[0], n_sub, self.n))
        limited, dmax = self.rate_limit()
        self._head = actuate(np.ascontiguousarray(command_N, dtype=float), self.force_N, self._line, self._head,
                             self._k, dmax, limited, float(self.params.max_force_N), n_sub, idx, w, n_idx, fx, out)
        return out

    def rate_limit(self) -> tuple[bool, float]:
        """(whether the force's change per solver step is limited, the limit or 0): the compiled
        actuator's arguments."""
        limited = self._max_step != math.inf
        return limited, float(self._max_step) if limited else 0.0


def rowsum(x: np.ndarray) -> np.ndarray:
    """Each copy's sum of its samples (x: (B, ...)), reduced as ``np.add.reduce(row, axis=None)``.

    Row by row on purpose: numpy's reduction along an axis of a 2D array is not bound to block its
    pairwise sums as the single environment's 1D reduction does, and a copy must equal its single
    environment to the bit."""
    rows = np.ascontiguousarray(x.reshape(x.shape[0], -1))
    return np.array([np.add.reduce(r, axis=None) for r in rows], dtype=float)


def reward_terms_batch(w: dict, F: np.ndarray, Fc: np.ndarray, act: np.ndarray, max_force_N: float,
                       action: np.ndarray, previous_action: np.ndarray, target_N: np.ndarray,
                       F_raw: np.ndarray | None = None) -> dict:
    """:func:`pcenv.envs.reward.reward_terms` of copies that completed their control step: F (B,
    n_sub, n_p) as the ``force`` term sees it, F_raw unfiltered (None: the same), Fc (B, n_sub,
    n_coll), act (B, n_sub, n_p), actions (B, n_p), target (B,)."""
    scale = SIGMA_SHARE * target_N[:, None, None]
    dev = (F - target_N[:, None, None]) / scale
    n = dev[0].size
    force = -w["force"] * rowsum(dev * dev) / n
    loss = -w["contact_loss"] * (Fc <= 0.0).reshape(Fc.shape[0], -1).sum(axis=1).astype(float) / Fc[0].size
    rel = act / max_force_N
    effort = -w["effort"] * rowsum(rel * rel) / rel[0].size
    da = action - previous_action
    rate = -w["rate"] * rowsum(da * da) / da[0].size
    zero = np.zeros(F.shape[0])
    hf = zero
    if w["force_hf"] and F_raw is not None:
        d = (F_raw - F) / scale
        hf = -w["force_hf"] * rowsum(d * d) / n
    margin = zero
    if w["contact_margin"]:
        n_c = Fc.shape[2] // F.shape[2]
        g = np.maximum(0.0, 1.0 - Fc / (MARGIN_SHARE * target_N[:, None, None] / n_c))
        per_step = np.add.reduce(g * g, axis=2)  # (B, n_sub), then over the steps: as reward_terms
        margin = -w["contact_margin"] * np.add.reduce(per_step, axis=1) / g[0].size
    return {"force": force + 0.0, "contact_loss": loss + 0.0, "effort": effort + 0.0, "rate": rate + 0.0,
            "failure": zero, "force_hf": hf + 0.0, "contact_margin": margin + 0.0}


def total_reward_batch(terms: dict) -> np.ndarray:
    """:func:`pcenv.envs.reward.total_reward` per copy (the terms summed in the order of REWARD_TERMS)."""
    total = np.zeros_like(terms[REWARD_TERMS[0]])
    for name in REWARD_TERMS:
        total = total + terms[name]
    return total


class NoiseStreams:
    """Each copy's sensor-noise draws, one row of ``n_noisy`` per control step, taken from the copy's
    generator in blocks of steps: ``Generator.standard_normal`` fills sequentially, so the numbers
    are those one draw per step gives. An episode draws nothing else between its reset and its end;
    one that ends early (:meth:`stop`) puts its generator back where draws per step would have left it."""

    def __init__(self, n_copies: int, n_noisy: int, block: int = 128):
        self.n_noisy, self.block = int(n_noisy), int(block)
        self._rng = [None] * n_copies
        self._start = [None] * n_copies  # the generator's state at the episode's first step draw
        self._buf = np.zeros((n_copies, self.block, self.n_noisy))
        self._len = np.zeros(n_copies, dtype=np.int64)  # rows of the buffer filled
        self._pos = np.zeros(n_copies, dtype=np.int64)  # rows of the buffer used
        self._used = np.zeros(n_copies, dtype=np.int64)  # steps drawn for in the episode
        self._left = np.zeros(n_copies, dtype=np.int64)  # steps the episode may still draw for
        self._all = np.arange(n_copies)

    def start(self, b: int, rng, n_steps: int) -> None:
        """Copy b's episode, of at most ``n_steps`` steps, begins (its reset's own draws are done)."""
        self._rng[b] = rng
        self._start[b] = rng.bit_generator.state if self.n_noisy else None
        self._len[b] = self._pos[b] = self._used[b] = 0
        self._left[b] = n_steps

    def take(self, rows) -> np.ndarray:
        """This step's draws of the copies ``rows`` (an index array or a slice): (copies, n_noisy)."""
        if not self.n_noisy:
            return np.empty((len(self._pos[rows]), 0))
        pos = self._pos[rows]
        empty = pos >= self._len[rows]
        idx = self._all[rows]
        if empty.any():
            for b in idx[empty].tolist():
                n = int(min(self.block, max(self._left[b], 1)))
                self._buf[b, :n] = self._rng[b].standard_normal((n, self.n_noisy))
                self._left[b] -= n
                self._len[b], self._pos[b] = n, 0
            pos = self._pos[rows]
        out = self._buf[idx, pos]
        self._pos[rows] = pos + 1
        self._used[rows] += 1
        return out

    def stop(self, b: int) -> None:
        """Copy b's episode ended (perhaps early): its generator as if it had drawn step by step."""
        rng = self._rng[b]
        if rng is None or not self.n_noisy:
            return
        if self._start[b] is not None and self._pos[b] < self._len[b]:
            rng.bit_generator.state = self._start[b]
            rng.standard_normal((int(self._used[b]), self.n_noisy))
        # (should the episode go on, e.g. after a refused reset, its draws continue from here)
        self._start[b] = rng.bit_generator.state
        self._len[b] = self._pos[b] = self._used[b] = 0


class BatchSensing:
    """The sensors and the observation of ``sensing`` (a :class:`~pcenv.envs.sensing.Sensing`)
    over copies whose pantograph states are given as arrays (B, pantograph DOFs)."""

    def __init__(self, sensing, pans, mass: np.ndarray, n_cat: int):
        self.s = sensing
        # the pantographs' DOFs counted from the first pantograph DOF (the batch's state arrays)
        self.layout = SensorLayout(pans, base=n_cat)
        self.mass = mass
        # the observation's gather plan, entry by entry, for the compiled end of a step (observe)
        e = sensing.entries
        self.code = np.array([SOURCE_CODES[x.source] for x in e], dtype=np.int64)
        self.index = np.array([x.index for x in e], dtype=np.int64)
        # (a noisy entry's group by its source code: observe keeps the sensed groups' signals by code)
        self.noise_grp = np.array([SOURCE_CODES[g] for g, _ in sensing.noise_slots], dtype=np.int64)
        self.noise_idx = np.array([i for _, i in sensing.noise_slots], dtype=np.int64)
        self.offsets = np.array(sensing.offsets_m, dtype=float)

    def sense(self, P: np.ndarray, PD: np.ndarray, PDD: np.ndarray, contact_N: np.ndarray,
              actuator_N: np.ndarray) -> dict:
        """:meth:`Sensing.sense` per copy: (B, ...) signals from the states (B, pantograph DOFs)."""
        lay, B = self.layout, len(P)
        acc, disp, vel = np.empty((B, lay.n_acc)), np.empty((B, lay.n_p)), np.empty((B, lay.n_p))
        readings(P, PD, PDD, lay.lo, lay.n, lay.acc_rows, lay.acc_pan, lay.frame, acc, disp, vel)
        lam = np.array(contact_N, dtype=float)
        return {"force_N": lam - self.mass * acc, "accel_ms2": acc, "frame_disp_m": disp, "frame_vel_ms": vel,
                "actuator_N": np.array(actuator_N, dtype=float), "contact_N": lam}

    def filter_step(self, filt: dict, true: dict, rows) -> None:
        """One solver step of every group's low-pass, in place, for the copies ``rows``."""
        for g in SENSOR_GROUPS:
            f = filt[g][rows]
            filt[g][rows] = f + self.s.gains[g] * (true[g] - f)

    def measure(self, filt: dict, rows, z: np.ndarray) -> dict:
        """Filtered signals plus noise: ``z`` (copies, noisy entries) standard normal draws."""
        s = self.s
        meas = {g: np.array(filt[g][rows]) for g in SENSOR_GROUPS}  # (a copy: rows may be a slice)
        if len(s.noisy):
            noise = s.noise_std * z
            for k, (g, i) in enumerate(s.noise_slots):
                meas[g][:, i] += noise[:, k]
        return meas

    def observation(self, signals: dict) -> np.ndarray:
        """The scaled, clipped observations (B, size) from the signals (each (B, ...))."""
        s = self.s
        n = len(next(iter(signals.values())))
        raw = np.empty((n, s.size))
        for source, dst, src, _fancy in s._gather:
            raw[:, dst] = np.asarray(signals[source], dtype=float).reshape(n, -1)[:, src]
        return scale_and_clip(raw, s.scale, s.low, s.high)

    def span_phase(self, position_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """sin and cos of each pantograph's span phase (B, n_p) at its position (B, n_p; from
        :func:`pcenv.envs.episode.positions_m`), as :meth:`Sensing.signals`: math.sin and math.cos
        element by element, as the single environment's."""
        s = self.s
        two_pi = 2.0 * math.pi
        n = len(position_m)
        ph = (two_pi * np.remainder(position_m, s.span_m) / s.span_m).ravel().tolist()
        sin = np.fromiter(map(math.sin, ph), float, len(ph)).reshape(n, -1)
        cos = np.fromiter(map(math.cos, ph), float, len(ph)).reshape(n, -1)
        return sin, cos

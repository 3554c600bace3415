"""A whole control step of a chunk of copies in one compiled call: actuator, physics, record,
reward low-pass, reward, sensors, noise, observation and mean force (the vector environments'
fast path).

:func:`step_rows` is what the batch's threads run, chunk by chunk (``GroupedBatch.run(rows,
call=STEP_ROWS, extra=(buffers,))``): the Python around a step then only fills the step's actions,
commands and noise draws into :class:`StepBuffers` and reads the results back, so that the end of
a step runs on the threads beside the physics instead of after it on one. Every part is
:mod:`pcenv.envs.batch_jit`'s per-copy function, the same arithmetic in the same order, so a copy
still equals its single environment to the bit (``tests/envs/test_vector_env.py``). A copy whose
solver failed in the call is left to the environment's numpy path (``ok[b]`` False), which does
the single environment's arithmetic on its short record.

Everything in :class:`StepBuffers` is indexed by the copy's slot b. The environment uses this path
where the compiled record and reward are exact (every sum of a step's samples under eight terms),
without sensor low-pass and without the privileged wire signals (those stay numpy).
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numba import njit

from pcenv.envs import batch_jit as _bj
from pcenv.envs.reward import REWARD_TERMS
from pcenv.envs.batch_jit import _actuate_one, _mean_one, _observe_one, _record_one, _reward_one, _sos_one
from pcenv.solver.fastcall import FastCall
from pcenv.solver.jit_cache import flush_if_changed
from pcenv.solver.modal import batch as _batch
from pcenv.solver.modal import kernel as _kernel
from pcenv.solver.modal.batch import run_batch


@lru_cache(maxsize=None)
def info_layout(n_p: int, nc: int) -> tuple:
    """The step's ``info`` values in :attr:`StepBuffers.info`'s columns, in the order of the info:
    (key, first column, end column, per-copy shape). ``pantograph_force_N`` is not among them (the
    environment adds it up from ``contact_force_N`` as numpy does)."""
    out, j = [], 0
    for key, shape in (("t_s", ()), ("position_m", (n_p,)), ("contact_force_N", (n_p, nc)),
                       ("actuator_force_N", (n_p,)), ("command_force_N", (n_p,)), ("mean_pantograph_force_N", (n_p,)),
                       ("target_force_N", ()), ("speed_kmh", ()), *((f"reward_{t}", ()) for t in REWARD_TERMS)):
        size = int(np.prod(shape, dtype=np.int64)) if shape else 1
        out.append((key, j, j + size, shape))
        j += size
    return tuple(out)


class StepBuffers(NamedTuple):
    """The arrays and constants of :func:`step_rows` (leading axis of the arrays: the copy's slot)."""

    # the step's inputs, filled before the call
    cmd: np.ndarray  # (B, n_p) force commands (N)
    a: np.ndarray  # (B, n_p) clipped actions
    z: np.ndarray  # (B, n_noisy) this step's noise draws
    head: np.ndarray  # (1,) int64: the actuators' delay-line head at the step's start
    # the actuator (BatchActuator's state and constants)
    force: np.ndarray  # (B, n_p) applied forces
    line: np.ndarray  # (delay, B, n_p) delay lines
    k_act: float
    dmax: float
    limited: bool
    fmax: float
    idx: np.ndarray  # (n_p, m) pantograph DOFs of each actuator, directions w_dir, counts n_idx
    w_dir: np.ndarray
    n_idx: np.ndarray
    f_act: np.ndarray  # (B, n_sub, n_p) applied force after each solver step (out)
    # the record
    n_rec: np.ndarray  # (B,) int64 rows of each copy's record filled
    flat: bool
    nc: int
    rec_t: np.ndarray
    rec_Fc: np.ndarray
    rec_F: np.ndarray
    rec_act: np.ndarray
    lam: np.ndarray  # (B, n_sub, n_coll) vertical contact forces of the step (out)
    F: np.ndarray  # (B, n_sub, n_p) pantograph totals (out)
    # the reward
    use_sos: bool
    sos: np.ndarray  # (sections, 6) the reward's low-pass; zi its state (sections, B, 2, n_p)
    zi: np.ndarray
    F_rew: np.ndarray  # (B, n_sub, n_p) the low-passed totals (out, with use_sos)
    target: np.ndarray  # (B,)
    weights: np.ndarray  # force, contact_loss, effort, rate, force_hf, contact_margin
    sigma_share: float
    margin_share: float
    prev: np.ndarray  # (B, n_p) previous actions (the reward reads, the observation writes)
    terms: np.ndarray  # (len(REWARD_TERMS), B) out
    total: np.ndarray  # (B,) out
    # sensors and observation (BatchSensing's plan)
    lo: np.ndarray
    n: np.ndarray
    acc_rows: np.ndarray
    acc_pan: np.ndarray
    frame: np.ndarray
    mass: np.ndarray
    filt_F: np.ndarray
    filt_a: np.ndarray
    filt_d: np.ndarray
    filt_v: np.ndarray
    filt_u: np.ndarray
    noise_std: np.ndarray
    noise_grp: np.ndarray
    noise_idx: np.ndarray
    speed_m_s: np.ndarray
    speed_kmh: np.ndarray
    t_now: np.ndarray  # (B,) time at the step's end (out)
    start_m: float
    offsets: np.ndarray
    span_m: float
    ft_hist: np.ndarray
    act_hist: np.ndarray
    wire_up: np.ndarray  # (B, 0): no privileged wire signals on this path
    wire_vel: np.ndarray
    code: np.ndarray
    index: np.ndarray
    scale: np.ndarray
    low: np.ndarray
    high: np.ndarray
    x: np.ndarray  # (B, n_p) positions (out)
    obs: np.ndarray  # (B, obs size) float32 (out)
    mean_F: np.ndarray  # (B, n_p) mean pantograph force over the step (out)
    ok: np.ndarray  # (B,) bool: the copy completed its solver steps and its end of step (out)
    info: np.ndarray  # (B, info_layout columns) the step's info values (out)
    # scratch of the observation, one per copy (the call allocates nothing; the threads' chunks
    # are disjoint copies, so they share no scratch)
    acc: np.ndarray  # (B, 1, accelerometers)
    disp: np.ndarray  # (B, 1, n_p)
    vel: np.ndarray  # (B, 1, n_p)
    meas: np.ndarray  # (B, 5, max(accelerometers, n_p))
    sin: np.ndarray  # (B, n_p)
    cos: np.ndarray  # (B, n_p)


@njit(cache=True, _nrt=False)
def _info_one(b, S, last):
    """Copy b's info values into its row of ``S.info``, in info_layout's order."""
    info = S.info
    n_p = S.x.shape[1]
    info[b, 0] = S.t_now[b]
    j = 1
    for i in range(n_p):
        info[b, j + i] = S.x[b, i]
    j += n_p
    for c in range(S.lam.shape[2]):
        info[b, j + c] = S.lam[b, last, c]
    j += S.lam.shape[2]
    for i in range(n_p):
        info[b, j + i] = S.f_act[b, last, i]
        info[b, j + n_p + i] = S.cmd[b, i]
        info[b, j + 2 * n_p + i] = S.mean_F[b, i]
    j += 3 * n_p
    info[b, j] = S.target[b]
    info[b, j + 1] = S.speed_kmh[b]
    j += 2
    for t in range(S.terms.shape[0]):
        info[b, j + t] = S.terms[t, b]


@njit(cache=True, nogil=True, _nrt=False)  # (no reference counting: every array is the caller's)
def step_rows(rows, n_sub, dt, hht, cfg, line, modes, pans, cols, states, works, copies, rec, f_extra, out, S):
    """One control step of the copies ``rows``: their actuators over the ``n_sub`` solver steps
    (forces into ``f_extra``), the modal kernel (:func:`pcenv.solver.modal.batch.run_batch`, its
    arguments as there), then, for each copy that completed its steps, the record, the reward
    (low-passed first with ``S.use_sos``), the observation and the mean force; ``S.ok`` says which."""
    head = S.head[0]
    for r in range(rows.shape[0]):
        _actuate_one(rows[r], S.cmd, S.force, S.line, head, S.k_act, S.dmax, S.limited, S.fmax, n_sub, S.idx,
                     S.w_dir, S.n_idx, f_extra, S.f_act)
    run_batch(rows, n_sub, dt, hht, cfg, line, modes, pans, cols, states, works, copies, rec, f_extra, out)
    n_p = S.lo.size
    last = n_sub - 1
    P, PD, PDD = out.p[:, last], out.pd[:, last], out.pdd[:, last]
    lam_last, act_last = S.lam[:, last], S.f_act[:, last]
    F_rew = S.F_rew if S.use_sos else S.F
    w = S.weights
    for r in range(rows.shape[0]):
        b = rows[r]
        if out.code[b] != 0 or out.done[b] != n_sub:
            S.ok[b] = False
            continue
        i0 = S.n_rec[b]
        _record_one(b, b, copies.step[b] - n_sub, i0, dt, out.lam_c, out.normal_y, S.flat, n_p, S.nc, S.f_act,
                    S.rec_t, S.rec_Fc, S.rec_F, S.rec_act, S.lam, S.F)
        S.n_rec[b] = i0 + n_sub
        if S.use_sos:
            _sos_one(b, S.sos, S.F, S.zi, S.F_rew)
        _reward_one(b, F_rew, S.F, S.lam, S.f_act, S.a, S.prev, S.target, w[0], w[1], w[2], w[3], w[4], w[5],
                    S.sigma_share, S.margin_share, S.fmax, S.terms, S.total)
        S.t_now[b] = copies.step[b] * dt
        _observe_one(b, b, P, PD, PDD, lam_last, act_last, S.a, S.lo, S.n, S.acc_rows, S.acc_pan, S.frame, S.mass,
                     S.filt_F, S.filt_a, S.filt_d, S.filt_v, S.filt_u, S.z, S.noise_std, S.noise_grp, S.noise_idx,
                     S.speed_m_s, S.speed_kmh, S.t_now, S.start_m, S.offsets, S.span_m, S.ft_hist, S.act_hist,
                     S.wire_up, S.wire_vel, S.code, S.index, S.scale, S.low, S.high, S.prev, S.x, S.obs,
                     S.acc[b], S.disp[b], S.vel[b], S.meas[b], S.sin[b], S.cos[b])
        _mean_one(b, S.F, S.mean_F)
        _info_one(b, S, last)
        S.ok[b] = True
    return 0


# (numba's cache of step_rows knows its own file only: flushed when a part compiled into it changes)
flush_if_changed("fused_step", [step_rows],
                 [__file__, _bj.__file__, _batch.__file__, _kernel.__file__, _kernel._ops.__file__,
                  _kernel._ops._lanes.__file__, _kernel._contact.__file__, _kernel._structs.__file__])

STEP_ROWS = FastCall(step_rows)

"""Where the vector environment's step spends its time besides the kernel, per step at N copies
(one thread): (1) Python outside the compiled call, method by method, timed inside 200 steps of
action 0 after 20; (2) the end of a step's per-copy compiled functions called in a compiled loop on
the environment's own buffers (observation, reward, record, actuator), nanoseconds per copy.

Usage: .venv/bin/python scripts/end_of_step_cost.py [ID] [N]   (default pcenv/PantographLite-v0 64)
"""
import collections
import sys
import time

import gymnasium as gym
import numpy as np
from numba import njit

import pcenv  # noqa: F401
from pcenv.envs.batch_jit import _actuate_one, _observe_one, _record_one, _reward_one

env_id = sys.argv[1] if len(sys.argv) > 1 else "pcenv/PantographLite-v0"
N = int(sys.argv[2]) if len(sys.argv) > 2 else 64
v = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", threads=1)
v.reset(seed=0)
a = np.zeros(v.action_space.shape, dtype=np.float32)
for _ in range(20):
    v.step(a)
u = v.unwrapped
T = collections.Counter()


def wrap(obj, name, label):
    f = getattr(obj, name)

    def timed(*args, **kw):
        t = time.perf_counter_ns()
        try:
            return f(*args, **kw)
        finally:
            T[label] += time.perf_counter_ns() - t
    setattr(obj, name, timed)


for obj, name, label in ((u, "_check_actions", "action check"), (u._noise, "take", "noise draws"),
                         (u._batch, "run", "compiled call"), (u, "_put_values", "info dict"),
                         (u, "_end_fused", "end of step (with the info dict)")):
    wrap(obj, name, label)
total = 0
for _ in range(200):
    t = time.perf_counter_ns()
    v.step(a)
    total += time.perf_counter_ns() - t
print(f"{env_id}, N={N}, one thread: {total / 200 / 1e3:.0f} us per step")
for k, x in T.items():
    print(f"  {k:34s} {x / 200 / 1e3:7.1f} us")
print(f"  {'Python outside the compiled call':34s} {(total - T['compiled call']) / 200 / 1e3:7.1f} us")

S, out = u._bufs, u._batch.out
last = u.env.n_substeps - 1
n_p = u.n_pantographs


@njit(_nrt=False)
def observe_loop(S, P, PD, PDD, lam, act, reps):
    for _ in range(reps):
        for b in range(S.obs.shape[0]):
            _observe_one(b, b, P, PD, PDD, lam, act, S.a, S.lo, S.n, S.acc_rows, S.acc_pan, S.frame, S.mass,
                         S.filt_F, S.filt_a, S.filt_d, S.filt_v, S.filt_u, S.z, S.noise_std, S.noise_grp, S.noise_idx,
                         S.speed_m_s, S.speed_kmh, S.t_now, S.start_m, S.offsets, S.span_m, S.ft_hist, S.act_hist,
                         S.wire_up, S.wire_vel, S.code, S.index, S.scale, S.low, S.high, S.prev, S.x, S.obs,
                         S.acc[b], S.disp[b], S.vel[b], S.meas[b], S.sin[b], S.cos[b])


@njit(_nrt=False)
def reward_loop(S, reps):
    w = S.weights
    for _ in range(reps):
        for b in range(S.obs.shape[0]):
            _reward_one(b, S.F, S.F, S.lam, S.f_act, S.a, S.prev, S.target, w[0], w[1], w[2], w[3], w[4], w[5],
                        S.sigma_share, S.margin_share, S.fmax, S.terms, S.total)


@njit(_nrt=False)
def record_loop(S, out, n_p, reps):
    for _ in range(reps):
        for b in range(S.obs.shape[0]):
            _record_one(b, b, 10, 5, 0.001, out.lam_c, out.normal_y, S.flat, n_p, S.nc, S.f_act, S.rec_t, S.rec_Fc,
                        S.rec_F, S.rec_act, S.lam, S.F)


@njit(_nrt=False)
def actuator_loop(S, fx, n_sub, reps):
    for _ in range(reps):
        for b in range(S.obs.shape[0]):
            _actuate_one(b, S.cmd, S.force, S.line, 0, S.k_act, S.dmax, S.limited, S.fmax, n_sub, S.idx, S.w_dir,
                         S.n_idx, fx, S.f_act)


# (the record is written at a fixed row and the actuator's line from head 0: timing only)
cases = (("observation", observe_loop, (S, out.p[:, last], out.pd[:, last], out.pdd[:, last], S.lam[:, last],
                                        S.f_act[:, last])),
         ("reward", reward_loop, (S,)), ("record", record_loop, (S, out, n_p)),
         ("actuator", actuator_loop, (S, u._batch.f_extra, last + 1)))
for name, f, args in cases:
    f(*args, 1)
    t = time.perf_counter_ns()
    f(*args, 200)
    print(f"  compiled {name:12s} {(time.perf_counter_ns() - t) / 200 / N:6.0f} ns per copy (in a loop, cache warm)")

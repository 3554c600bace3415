"""Compiled parts of the vector environments' step: the actuator chain and, for the copies that
complete their solver steps, the record, the pantograph totals, the reward and the mean force.

The arithmetic is :mod:`pcenv.envs.batch`'s (and so the single environment's), element by element
in the same order, compiled without fast-math (no reassociation, no fused multiply-adds). Sums of
a step's samples add them in order, which is what numpy does for fewer than eight terms (beyond
that numpy sums pairwise, in blocks that depend on the memory alignment); the environment calls
these only where every such sum has fewer than eight terms and keeps numpy for the rest.
``NUMBA_DISABLE_JIT=1`` runs the same code as Python.
"""

from __future__ import annotations

from numba import njit

SEQUENTIAL_MAX = 7  # terms of a sum that numpy adds in order


@njit(cache=True)
def actuate(cmd, force, line, head, k, dmax, limited, fmax, n_sub, idx, w, n_idx, fx, f_act):
    """:class:`pcenv.envs.batch.BatchActuator` over ``n_sub`` solver steps for every copy, and the
    forces on the pantograph DOFs (``fx``: zeros, then each actuator's force times its direction).
    ``line``: (delay, B, n) with one head for all copies; returns the new head."""
    n_b, n = cmd.shape
    delay = line.shape[0]
    for s in range(n_sub):
        for b in range(n_b):
            for i in range(n):
                c = min(max(cmd[b, i], -fmax), fmax)
                if delay:
                    c, line[head, b, i] = line[head, b, i], c
                change = k * (c - force[b, i])
                if limited:
                    change = min(max(change, -dmax), dmax)
                f = min(max(force[b, i] + change, -fmax), fmax)
                force[b, i] = f
                f_act[b, s, i] = f
                for j in range(n_idx[i]):
                    fx[b, s, idx[i, j]] = 0.0
                for j in range(n_idx[i]):
                    fx[b, s, idx[i, j]] = fx[b, s, idx[i, j]] + f * w[i, j]
        if delay:
            head = (head + 1) % delay
    return head


@njit(cache=True)
def record(rows, step0, dt, i0, lam_c, normal_y, flat, n_p, nc, f_act, rec_t, rec_Fc, rec_F, rec_act, lam, F):
    """The record of the copies ``rows`` (positions k in the step's arrays, copies rows[k]), which
    completed their solver steps: time, contact forces (vertical), pantograph totals, actuator
    forces at rows i0[k] .. i0[k] + n_sub - 1; ``lam`` (k, n_sub, n_p nc) and ``F`` (k, n_sub, n_p)
    get the step's contact forces and totals."""
    n_sub = lam_c.shape[1]
    for k in range(rows.shape[0]):
        b = rows[k]
        for s in range(n_sub):
            r = i0[k] + s
            rec_t[b, r] = (step0[k] + s + 1) * dt
            for j in range(n_p * nc):
                v = lam_c[b, s, j] if flat else lam_c[b, s, j] * normal_y[b, s, j]
                lam[k, s, j] = v
                rec_Fc[b, r, j] = v
            for p in range(n_p):
                tot = lam[k, s, p * nc]
                for j in range(1, nc):
                    tot = tot + lam[k, s, p * nc + j]
                F[k, s, p] = tot
                rec_F[b, r, p] = tot
                rec_act[b, r, p] = f_act[b, s, p]


@njit(cache=True)
def reward(F_rew, Fc, act, a, prev, target, w_force, w_loss, w_effort, w_rate, sigma_share, fmax, terms, total):
    """:func:`pcenv.envs.batch.reward_terms_batch` and :func:`~pcenv.envs.batch.total_reward_batch`
    per copy k (arrays indexed by k): terms (5, k) in the order of REWARD_TERMS, failure 0."""
    n_k, n_sub, n_p = F_rew.shape
    n_c = Fc.shape[2]
    for k in range(n_k):
        t = target[k]
        scale = sigma_share * t
        sf = 0.0
        se = 0.0
        first = True
        for s in range(n_sub):
            for p in range(n_p):
                d = (F_rew[k, s, p] - t) / scale
                r = act[k, s, p] / fmax
                if first:
                    sf, se, first = d * d, r * r, False
                else:
                    sf = sf + d * d
                    se = se + r * r
        cnt = 0
        for s in range(n_sub):
            for j in range(n_c):
                if Fc[k, s, j] <= 0.0:
                    cnt += 1
        sr = 0.0
        for p in range(n_p):
            da = a[k, p] - prev[k, p]
            sr = da * da if p == 0 else sr + da * da
        force = -w_force * sf / (n_sub * n_p) + 0.0
        loss = -w_loss * float(cnt) / (n_sub * n_c) + 0.0
        effort = -w_effort * se / (n_sub * n_p) + 0.0
        rate = -w_rate * sr / n_p + 0.0
        terms[0, k], terms[1, k], terms[2, k], terms[3, k], terms[4, k] = force, loss, effort, rate, 0.0
        total[k] = (((((0.0 + force) + loss) + effort) + rate) + 0.0)


@njit(cache=True)
def mean_over_steps(F, out):
    """Each copy's mean of its step's totals (k, n_sub, n_p) -> (k, n_p), the rows added in order."""
    n_k, n_sub, n_p = F.shape
    for k in range(n_k):
        for p in range(n_p):
            acc = F[k, 0, p]
            for s in range(1, n_sub):
                acc = acc + F[k, s, p]
            out[k, p] = acc / n_sub

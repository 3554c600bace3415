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

import numpy as np
from numba import njit

from pcenv.envs.observation import SENSOR_GROUPS

SEQUENTIAL_MAX = 7  # terms of a sum that numpy adds in order


@njit(cache=True, _nrt=False)  # (no reference counts: called per copy)
def _actuate_one(b, cmd, force, line, head, k, dmax, limited, fmax, n_sub, idx, w, n_idx, fx, f_act):
    """:func:`actuate` of copy b (its delay line read from ``head`` on)."""
    n = cmd.shape[1]
    delay = line.shape[0]
    for s in range(n_sub):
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


@njit(cache=True)
def actuate(cmd, force, line, head, k, dmax, limited, fmax, n_sub, idx, w, n_idx, fx, f_act):
    """:class:`pcenv.envs.batch.BatchActuator` over ``n_sub`` solver steps for every copy, and the
    forces on the pantograph DOFs (``fx``: zeros, then each actuator's force times its direction).
    ``line``: (delay, B, n) with one head for all copies; returns the new head."""
    for b in range(cmd.shape[0]):
        _actuate_one(b, cmd, force, line, head, k, dmax, limited, fmax, n_sub, idx, w, n_idx, fx, f_act)
    delay = line.shape[0]
    return (head + n_sub) % delay if delay else head


@njit(cache=True)
def clip_actions(raw, out):
    """``out`` = the actions ``raw`` (B, n) clipped to [-1, 1] as np.minimum(np.maximum(raw, -1), 1)
    in float64; False (``out`` unfinished) if any is not finite."""
    for b in range(raw.shape[0]):
        for i in range(raw.shape[1]):
            x = np.float64(raw[b, i])
            if not np.isfinite(x):
                return False
            x = x if x > -1.0 else -1.0  # (np.maximum and np.minimum take their second operand on ties)
            out[b, i] = x if x < 1.0 else 1.0
    return True


@njit(cache=True, _nrt=False)  # (no reference counts: called per copy)
def _record_one(k, b, step0, i0, dt, lam_c, normal_y, flat, n_p, nc, f_act, rec_t, rec_Fc, rec_F, rec_act, lam, F):
    """:func:`record` of one copy: slot b, place k in ``lam`` and ``F``, its first solver step
    ``step0`` and first record row ``i0``."""
    n_sub = lam_c.shape[1]
    for s in range(n_sub):
        r = i0 + s
        rec_t[b, r] = (step0 + s + 1) * dt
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
def record(rows, step0, dt, i0, lam_c, normal_y, flat, n_p, nc, f_act, rec_t, rec_Fc, rec_F, rec_act, lam, F):
    """The record of the copies ``rows`` (positions k in the step's arrays, copies rows[k]), which
    completed their solver steps: time, contact forces (vertical), pantograph totals, actuator
    forces at rows i0[k] .. i0[k] + n_sub - 1; ``lam`` (k, n_sub, n_p nc) and ``F`` (k, n_sub, n_p)
    get the step's contact forces and totals."""
    for k in range(rows.shape[0]):
        _record_one(k, rows[k], step0[k], i0[k], dt, lam_c, normal_y, flat, n_p, nc, f_act, rec_t, rec_Fc, rec_F,
                    rec_act, lam, F)


@njit(cache=True, _nrt=False)  # (no reference counts: called per copy)
def _sos_one(k, sos, F, zi, out):
    """scipy.signal.sosfilt of copy k's step along its solver steps, per pantograph: F (k, n_sub,
    n_p), state zi (sections, k, 2, n_p) updated, out (k, n_sub, n_p). scipy's own recursion
    (direct form II transposed, section by section), operation for operation."""
    n_sub, n_p = F.shape[1], F.shape[2]
    for p in range(n_p):
        for s in range(n_sub):
            x_cur = 1.0 * F[k, s, p]
            for q in range(sos.shape[0]):
                x_new = sos[q, 0] * x_cur + zi[q, k, 0, p]
                zi[q, k, 0, p] = sos[q, 1] * x_cur - sos[q, 4] * x_new + zi[q, k, 1, p]
                zi[q, k, 1, p] = sos[q, 2] * x_cur - sos[q, 5] * x_new
                x_cur = x_new
            out[k, s, p] = x_cur


@njit(cache=True)
def sos_filter(sos, F, zi, out):
    """:func:`_sos_one` of every copy (k) of F."""
    for k in range(F.shape[0]):
        _sos_one(k, sos, F, zi, out)


@njit(cache=True, _nrt=False)  # (no reference counts: called per copy)
def _reward_one(k, F_rew, F_raw, Fc, act, a, prev, target, w_force, w_loss, w_effort, w_rate, w_hf, w_margin,
                sigma_share, margin_share, fmax, terms, total):
    """:func:`reward` of copy k (every array indexed by k)."""
    n_sub, n_p = F_rew.shape[1], F_rew.shape[2]
    n_c = Fc.shape[2]
    t = target[k]
    scale = sigma_share * t
    sf = 0.0
    se = 0.0
    sh = 0.0
    first = True
    for s in range(n_sub):
        for p in range(n_p):
            d = (F_rew[k, s, p] - t) / scale
            r = act[k, s, p] / fmax
            h = (F_raw[k, s, p] - F_rew[k, s, p]) / scale
            if first:
                sf, se, sh, first = d * d, r * r, h * h, False
            else:
                sf = sf + d * d
                se = se + r * r
                sh = sh + h * h
    cnt = 0
    for s in range(n_sub):
        for j in range(n_c):
            if Fc[k, s, j] <= 0.0:
                cnt += 1
    sm = 0.0
    if w_margin != 0.0:
        floor = margin_share * t / (n_c // n_p)
        for s in range(n_sub):
            row = 0.0
            for j in range(n_c):
                g = max(0.0, 1.0 - Fc[k, s, j] / floor)
                row = row + g * g
            sm = sm + row
    sr = 0.0
    for p in range(n_p):
        da = a[k, p] - prev[k, p]
        sr = da * da if p == 0 else sr + da * da
    force = -w_force * sf / (n_sub * n_p) + 0.0
    loss = -w_loss * float(cnt) / (n_sub * n_c) + 0.0
    effort = -w_effort * se / (n_sub * n_p) + 0.0
    rate = -w_rate * sr / n_p + 0.0
    hf = -w_hf * sh / (n_sub * n_p) + 0.0 if w_hf != 0.0 else 0.0
    margin = -w_margin * sm / (n_sub * n_c) + 0.0 if w_margin != 0.0 else 0.0
    terms[0, k], terms[1, k], terms[2, k], terms[3, k], terms[4, k] = force, loss, effort, rate, 0.0
    terms[5, k], terms[6, k] = hf, margin
    total[k] = (((((((0.0 + force) + loss) + effort) + rate) + 0.0) + hf) + margin)


@njit(cache=True)
def reward(F_rew, F_raw, Fc, act, a, prev, target, w_force, w_loss, w_effort, w_rate, w_hf, w_margin, sigma_share,
           margin_share, fmax, terms, total):
    """:func:`pcenv.envs.batch.reward_terms_batch` and :func:`~pcenv.envs.batch.total_reward_batch`
    per copy k (arrays indexed by k): terms (7, k) in the order of REWARD_TERMS, failure 0; F_rew
    the force the ``force`` term sees, F_raw the unfiltered one (``force_hf`` where w_hf is not 0)."""
    for k in range(F_rew.shape[0]):
        _reward_one(k, F_rew, F_raw, Fc, act, a, prev, target, w_force, w_loss, w_effort, w_rate, w_hf, w_margin,
                    sigma_share, margin_share, fmax, terms, total)


@njit(cache=True, _nrt=False)  # (no reference counts: called per copy)
def _mean_one(k, F, out):
    """:func:`mean_over_steps` of copy k."""
    n_sub, n_p = F.shape[1], F.shape[2]
    for p in range(n_p):
        acc = F[k, 0, p]
        for s in range(1, n_sub):
            acc = acc + F[k, s, p]
        out[k, p] = acc / n_sub


@njit(cache=True)
def mean_over_steps(F, out):
    """Each copy's mean of its step's totals (k, n_sub, n_p) -> (k, n_p), the rows added in order."""
    for k in range(F.shape[0]):
        _mean_one(k, F, out)


@njit(cache=True, inline="always", _nrt=False)
def _readings(P, PD, PDD, b, lo, n, acc_rows, acc_pan, frame, acc, disp, vel, r_out):
    """State b's accelerometer readings ``acc[r_out, r]`` = acc_rows[r] . PDD[b, lo:lo+n] of its
    pantograph, and the frames' ``disp``/``vel[r_out, i]`` = frame[i] . P / PD; each sum adds the
    products in order from the pantograph's first DOF."""
    for r in range(acc_rows.shape[0]):
        i = acc_pan[r]
        o = lo[i]
        s = 0.0
        for m in range(n[i]):
            s = s + acc_rows[r, m] * PDD[b, o + m]
        acc[r_out, r] = s
    for i in range(lo.size):
        o = lo[i]
        s1 = 0.0
        s2 = 0.0
        for m in range(n[i]):
            s1 = s1 + frame[i, m] * P[b, o + m]
            s2 = s2 + frame[i, m] * PD[b, o + m]
        disp[r_out, i] = s1
        vel[r_out, i] = s2


@njit(cache=True)
def readings(P, PD, PDD, lo, n, acc_rows, acc_pan, frame, acc, disp, vel):
    """The sensors' dot products for B states (P, PD, PDD: (B, DOFs)), as :class:`SensorLayout`
    lays them out: acc (B, accelerometers), disp and vel (B, pantographs). The single and the
    vector environments both read their sensors through this, so their sums agree to the bit."""
    for b in range(P.shape[0]):
        _readings(P, PD, PDD, b, lo, n, acc_rows, acc_pan, frame, acc, disp, vel, b)


# the signals an observation entry may read (``ObsEntry.source``), by code: the sensed groups
# (observation.SENSOR_GROUPS, in its order) first, as observe keeps their signals in rows 0-4
SOURCE_CODES = {g: i for i, g in enumerate(SENSOR_GROUPS)}
SOURCE_CODES.update({"speed_kmh": 5, "span_sin": 6, "span_cos": 7, "ft_hist": 8, "act_hist": 9, "contact_N": 10,
                     "wire_uplift_m": 11, "wire_vel_ms": 12})


@njit(cache=True, _nrt=False)  # (no reference counts: called per copy)
def _observe_one(k, b, P, PD, PDD, lam, act, a, lo, n, acc_rows, acc_pan, frame, mass, filt_F, filt_a, filt_d,
                 filt_v, filt_u, z, noise_std, noise_grp, noise_idx, speed_m_s, speed_kmh, t_now, start_m, offsets,
                 span_m, ft_hist, act_hist, wire_up, wire_vel, code, index, scale, low, high, prev, x_out, obs,
                 acc, disp, vel, meas, sin, cos):
    """:func:`observe` of copy b at place k (acc ... cos: scratch arrays)."""
    n_acc, n_p = acc_rows.shape[0], lo.size
    L_ft, L_act = ft_hist.shape[1], act_hist.shape[1]
    two_pi = 2.0 * np.pi
    _readings(P, PD, PDD, k, lo, n, acc_rows, acc_pan, frame, acc, disp, vel, 0)
    for r in range(n_acc):
        f = lam[k, r] - mass[r] * acc[0, r]
        filt_F[b, r] = f
        filt_a[b, r] = acc[0, r]
        meas[0, r] = f
        meas[1, r] = acc[0, r]
    for i in range(n_p):
        filt_d[b, i] = disp[0, i]
        filt_v[b, i] = vel[0, i]
        filt_u[b, i] = act[k, i]
        meas[2, i] = disp[0, i]
        meas[3, i] = vel[0, i]
        meas[4, i] = act[k, i]
    for s in range(noise_std.size):
        g, i = noise_grp[s], noise_idx[s]
        meas[g, i] = meas[g, i] + noise_std[s] * z[k, s]
    for i in range(n_p):
        prev[b, i] = a[k, i]
    if L_act:
        for h in range(L_act - 1, 0, -1):
            for i in range(n_p):
                act_hist[b, h, i] = act_hist[b, h - 1, i]
        for i in range(n_p):
            act_hist[b, 0, i] = a[k, i]
    for i in range(n_p):
        x = start_m - offsets[i] + speed_m_s[b] * t_now[k]
        x_out[k, i] = x
        ph = two_pi * (x % span_m) / span_m
        sin[i] = np.sin(ph)
        cos[i] = np.cos(ph)
    for e in range(code.size):
        c, j = code[e], index[e]
        if c <= 4:
            v = meas[c, j]
        elif c == 5:
            v = speed_kmh[b]
        elif c == 6:
            v = sin[j]
        elif c == 7:
            v = cos[j]
        elif c == 8:
            v = ft_hist[b, j // ft_hist.shape[2], j % ft_hist.shape[2]]
        elif c == 9:
            v = act_hist[b, j // n_p, j % n_p]
        elif c == 10:
            v = lam[k, j]
        elif c == 11:
            v = wire_up[k, j]
        else:
            v = wire_vel[k, j]
        y = v / scale[e]
        if not np.isfinite(y):
            y = 0.0
        # np.maximum then np.minimum, which take their second operand on ties (+-0)
        y = y if y > low[e] else low[e]
        y = y if y < high[e] else high[e]
        obs[b, e] = np.float32(y)
    if L_ft:
        for h in range(L_ft - 1, 0, -1):
            for r in range(n_acc):
                ft_hist[b, h, r] = ft_hist[b, h - 1, r]
        for r in range(n_acc):
            ft_hist[b, 0, r] = meas[0, r]


@njit(cache=True)
def observe(rows, P, PD, PDD, lam, act, a, lo, n, acc_rows, acc_pan, frame, mass, filt_F, filt_a, filt_d,
            filt_v, filt_u, z, noise_std, noise_grp, noise_idx, speed_m_s, speed_kmh, t_now, start_m, offsets,
            span_m, ft_hist, act_hist, wire_up, wire_vel, code, index, scale, low, high, prev, x_out, obs):
    """The end of a control step of the copies ``rows`` without sensor low-pass (k: a copy's place
    in the step's arrays, b = rows[k] its slot): the true signals from the last substep's state (P,
    PD, PDD: (k, pantograph DOFs); lam, act: its contact and actuator forces), which are also the
    filter states (filt_*[b]); plus noise (z: the copy's draws, noise_std, group code and index of
    each noisy entry); the previous action and the action history; each pantograph's position
    (x_out[k]) and span phase; the scaled, clipped observation obs[b] (code, index: each entry's
    signal and place in it); then the force history. The single environment's arithmetic, element
    by element in its order."""
    n_acc, n_p = acc_rows.shape[0], lo.size
    acc = np.empty((1, n_acc))
    disp = np.empty((1, n_p))
    vel = np.empty((1, n_p))
    meas = np.empty((5, max(n_acc, n_p)))
    sin = np.empty(n_p)
    cos = np.empty(n_p)
    for k in range(rows.size):
        _observe_one(k, rows[k], P, PD, PDD, lam, act, a, lo, n, acc_rows, acc_pan, frame, mass, filt_F, filt_a,
                     filt_d, filt_v, filt_u, z, noise_std, noise_grp, noise_idx, speed_m_s, speed_kmh, t_now, start_m,
                     offsets, span_m, ft_hist, act_hist, wire_up, wire_vel, code, index, scale, low, high, prev,
                     x_out, obs, acc, disp, vel, meas, sin, cos)

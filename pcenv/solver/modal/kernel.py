"""Compiled step of the modal solver (numba; ``NUMBA_DISABLE_JIT=1`` runs the same code as Python).

One call advances the coupled system by ``n_steps`` steps: the catenary's modes (closed form or
HHT-alpha, :mod:`pcenv.solver.modal.propagator`), the pantographs' physical DOFs (HHT-alpha),
and the exact active-set solution of contact and slack droppers, as
:class:`pcenv.solver.reference.ReferenceStepper` does it on the full model (see
:mod:`pcenv.solver.modal` for the formulation; the passes over the modes are in
:mod:`pcenv.solver.modal.ops`, the contact geometry in :mod:`pcenv.solver.modal.contact`). Arrays are grouped in tuples
built by :mod:`pcenv.solver.modal`: ``cat`` (line geometry), ``mod`` (modal catenary),
``pan`` (pantograph matrices), ``col`` (collectors), ``st`` (state, updated in place),
``wk`` (work arrays) and ``rec`` (records).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pcenv.solver.modal import contact as _contact
from pcenv.solver.modal import ops as _ops
from pcenv.solver.jit_cache import flush_if_changed
from pcenv.solver.modal.contact import ERR_OFF_LINE, ERR_OFF_STRIP, geometry, residual_entry
from pcenv.solver.modal.ops import (FM, axpy, dot, dot3, dot4, newmark, predict, predict1, predict4, project, row_dots,
                                    row_axpy, row_dot, solve_in_place, update, update_direct, update_direct4)

# error codes returned by run_steps (0 = fine)
ERR_CYCLE, ERR_ITER, ERR_DIVERGED, ERR_NONFINITE, ERR_SINGULAR = 1, 2, 3, 6, 7
__all__ = ["run_steps", "geometry", "residual_entry", "solve_in_place", "ERR_CYCLE", "ERR_ITER", "ERR_DIVERGED",
           "ERR_OFF_STRIP", "ERR_OFF_LINE", "ERR_NONFINITE", "ERR_SINGULAR"]


@njit(cache=True, fastmath=FM, inline="always")
def contact_hr(d, j, n_ent, ent_node, ent_type, ent_w, HR):
    """Dropper d's elongation per unit contact force of collector j over a step (HR: the modal
    response over the step and the residual part)."""
    acc = 0.0
    for ei in range(n_ent[j]):
        acc += ent_w[j, ei] * HR[d, ent_node[j, ei], ent_type[j, ei]]
    return acc


@njit(cache=True, fastmath=FM, inline="always")
def check_schedule(margin, sd, rate_last, steps_since, k, dt, check_every, n_max):
    """A dropper's check outside the window: tension ``margin`` (N) and elongation rate ``sd``,
    with its rate at the last look ``rate_last`` (NaN: none) ``steps_since`` steps ago, and
    stiffness k. Returns (near slack: a candidate in this step; checks until the next one;
    found slack after skipping, i.e. it may have slackened unwatched)."""
    # what the tension can lose before the next check: its rate and (from the rate at the last
    # look) its curvature, twice over
    T = check_every * dt
    fresh = np.isnan(rate_last)
    curv = 0.0 if fresh else abs(sd - rate_last) / (steps_since * dt)
    reserve = 2.0 * k * (abs(sd) * T + 0.5 * curv * T * T)
    missed = margin < 0.0 and not fresh and steps_since > check_every
    n_int = 1
    if margin >= reserve and not fresh:
        # one far from slack skips checks while its margin holds four times what the rate and
        # curvature could take over the longer interval
        while n_int < n_max:
            Tn = (n_int + 1) * T
            if margin < 4.0 * k * (abs(sd) * Tn + 0.5 * curv * Tn * Tn):
                break
            n_int += 1
    return margin < reserve, n_int, missed


@njit(cache=True, fastmath=FM, inline="always")
def watched(d, act_d, drop_x, xmin, xmax, window, ahead):
    """Dropper d is watched in this step: slack, or within the window from ``window`` behind the
    last collector (at xmin) to ``ahead`` in front of the first (at xmax)."""
    return act_d[d] or (drop_x[d] >= xmin - window and drop_x[d] <= xmax + ahead)


@njit(cache=True, fastmath=FM, inline="always")
def update_row(src, phic, phid, k0, k1):
    """Modes k0:k1 of an interface's modal row: collector ``src``'s contact vector, or (from the
    number of collectors on) dropper ``src - nc``'s elongation."""
    nc = phic.shape[0]
    if src < nc:
        return phic[src, k0:k1]
    return phid[src - nc, k0:k1]


@njit(cache=True, fastmath=FM)
def run_steps(n_steps, step0, dt, speed, hht, cat, mod, pan, col, st, wk, rec, f_extra_p, drop_window,
              drop_ahead, check_every, max_skip, wake_m, wake_skip, max_iter, record_every, rec0):
    """Advance n_steps; returns (error code, step at which it occurred, records written)."""
    alpha, scale, c0, c1, c2, c3, c4, c5 = hht
    (type_m0, type_width, type_ptr, phi_rows, coef, scheme, reach, R_node, phid, phid_m0, phid_m1,
     Gdd, HR, R_dr, drop_x, drop_k, drop_off, blk, type_blk) = mod
    gain = coef[3]  # modal response to the end-of-step force (the interface flexibility's modal part)
    # pantographs: HHT-alpha (Apt: A_p^-1 transposed, its rows what a contact force excites) or, with
    # pexact, the closed-form step of x = [p, v]: x1 = Phi x + G0 F_n + G1 F_{n+1} (first-order hold)
    pexact, Ap_inv, Rup, Rvp, Rap, Apt, fconst_p, Phi, G0, G1, MinvK, MinvC, Minv, pblk = pan
    (col_x0, col_off, col_n, kc, y_ref, mu, tab_z0, tab_dz, tab_nz, tab_rows, tab_n0, tab_h, sensor) = col
    (q, qd, qdd, p, pd, pdd, fnl_m, fnl_p, fex_m_prev, fex_p_prev, lam_c, lam_d, act_d, last_d, counters,
     nrm_last, rate_d, next_d, live) = st
    (phic, prow_all, ent_node, ent_type, ent_w, n_ent, offs, rows, normal, q_pred, p_pred, rhs_m, rhs_p,
     fex_m, fex_p, cand, alist, s_pred, s_cur, G, kap, sig, o_all, act, act_new, seen, lam, lhs, bvec,
     x_all, v_pred, sm, gm, lat_c, ypan, yvel, pv_pred, f_n, f_k, look, look_s, look_sd, u_src, u_w) = wk
    (r_t, r_x, r_f, r_fxyz, r_disp, r_acc, r_sup, r_slack, r_iter, sup_nodes, sup_x, sup_every) = rec
    nc = col_x0.size
    nd = drop_x.size
    nm = gain.size
    npan = p.size
    xn = cat[0]
    has_u = cat[11]
    has_w = cat[10]
    n_rec = 0
    for it_step in range(n_steps):
        step = step0 + it_step + 1
        t1 = step * dt
        # --- geometry at the new positions, with the state at the start of the step
        for j in range(nc):
            x_all[j] = col_x0[j] + speed * t1
        fm0 = type_m0[4]
        fm1 = fm0 + type_width[4]  # friction acts on the axial DOFs: only those modes take it
        fex_m[fm0:fm1] = 0.0
        fex_p[:] = f_extra_p
        for j in range(nc):
            ne, off, e, xi, code = geometry(j, x_all[j], q, p, True, cat, mod, col, ent_node[j], ent_type[j],
                                             ent_w[j], prow_all[j], rows, normal, lat_c[j])
            if code != 0:
                return code, step, n_rec
            n_ent[j] = ne
            offs[j] = off
            for c in range(3):
                nrm_last[j, c] = normal[c]
            # friction: mu F_n forward on the wire (axial DOFs), backward on the collector
            if mu[j] > 0.0 and lam_c[j] > 0.0 and has_u:
                fr = mu[j] * lam_c[j]
                live[type_blk[4]] = True
                row_axpy(e, 4, fr * (1.0 - xi), fex_m, type_m0, type_width, type_ptr, phi_rows)
                row_axpy(e + 1, 4, fr * xi, fex_m, type_m0, type_width, type_ptr, phi_rows)
                for i in range(col_n[j]):
                    fex_p[col_off[j] + i] -= fr * rows[0, i]
            elif mu[j] > 0.0 and lam_c[j] > 0.0:
                for i in range(col_n[j]):
                    fex_p[col_off[j] + i] -= mu[j] * lam_c[j] * rows[0, i]
            # modal projection of the contact vector
            project(ne, ent_node[j], ent_type[j], ent_w[j], phic[j], type_m0, type_width, type_ptr, phi_rows)
        # --- predictor (no interface forces of this step; see pcenv.solver.modal.propagator)
        # modes of a block that has never been forced are at rest and stay there: skipped
        for j in range(nc):
            sm[j] = 0.0
            for jj in range(nc):
                gm[j, jj] = 0.0
            for i in range(n_ent[j]):
                live[type_blk[ent_type[j, i]]] = True
        for b in range(blk.shape[0]):
            if not live[b]:
                continue
            k0, k1 = blk[b, 0], blk[b, 1]
            if nc == 1:
                predict1(scheme, coef[0, k0:k1], coef[1, k0:k1], coef[2, k0:k1], coef[3, k0:k1], coef[4, k0:k1],
                         coef[5, k0:k1], coef[6, k0:k1], q[k0:k1], qd[k0:k1], qdd[k0:k1], fnl_m[k0:k1],
                         q_pred[k0:k1], v_pred[k0:k1], phic[0, k0:k1], sm, gm)
            elif nc == 2:
                predict(nc, scheme, coef[0, k0:k1], coef[1, k0:k1], coef[2, k0:k1], coef[3, k0:k1],
                        coef[4, k0:k1], coef[5, k0:k1], coef[6, k0:k1], q[k0:k1], qd[k0:k1], qdd[k0:k1],
                        fnl_m[k0:k1], q_pred[k0:k1], v_pred[k0:k1], phic[0, k0:k1], phic[nc - 1, k0:k1], sm, gm)
            elif nc <= 4:
                predict4(nc, scheme, coef[0, k0:k1], coef[1, k0:k1], coef[2, k0:k1], coef[3, k0:k1],
                         coef[4, k0:k1], coef[5, k0:k1], coef[6, k0:k1], q[k0:k1], qd[k0:k1], qdd[k0:k1],
                         fnl_m[k0:k1], q_pred[k0:k1], v_pred[k0:k1], phic[0, k0:k1], phic[1, k0:k1],
                         phic[2, k0:k1], phic[nc - 1, k0:k1], sm, gm)
            else:  # more collectors: the predictor alone (it adds nothing for nc > 2), then the sums
                predict(nc, scheme, coef[0, k0:k1], coef[1, k0:k1], coef[2, k0:k1], coef[3, k0:k1],
                        coef[4, k0:k1], coef[5, k0:k1], coef[6, k0:k1], q[k0:k1], qd[k0:k1], qdd[k0:k1],
                        fnl_m[k0:k1], q_pred[k0:k1], v_pred[k0:k1], phic[0, k0:k1], phic[0, k0:k1], sm, gm)
                for i in range(nc):
                    sm[i] += dot(phic[i, k0:k1], q_pred[k0:k1])
                    for jj in range(i, nc):
                        gm[i, jj] += dot3(phic[i, k0:k1], phic[jj, k0:k1], gain[k0:k1])
                        if jj != i:
                            gm[jj, i] = gm[i, jj]
        for k in range(fm0, fm1):  # friction's known force of this step, on the axial modes
            dq = gain[k] * fex_m[k] + coef[2, k] * fex_m_prev[k]
            q_pred[k] += dq
            for j in range(nc):
                sm[j] += phic[j, k] * dq
            if scheme != 0:
                v_pred[k] += coef[7, k] * fex_m[k] + coef[6, k] * fex_m_prev[k]
        if pexact:
            for i in range(npan):
                f_n[i] = fconst_p[i] + fex_p_prev[i] + fnl_p[i]  # every force at the start of the step
                f_k[i] = fconst_p[i] + fex_p[i]  # the known ones at its end
            for i in range(2 * npan):  # the pantographs do not touch: only i's own block (lo, hi)
                lo, hi = pblk[i % npan, 0], pblk[i % npan, 1]
                acc = dot4(Phi[i, lo:hi], p[lo:hi], Phi[i, npan + lo:npan + hi], pd[lo:hi], G0[i, lo:hi], f_n[lo:hi],
                           G1[i, lo:hi], f_k[lo:hi])
                if i < npan:
                    p_pred[i] = acc
                else:
                    pv_pred[i - npan] = acc
        else:
            for i in range(npan):
                lo, hi = pblk[i, 0], pblk[i, 1]
                rhs_p[i] = (fconst_p[i] - alpha * fnl_p[i] + (1 + alpha) * fex_p[i] - alpha * fex_p_prev[i]
                            + dot(Rup[i, lo:hi], p[lo:hi]) + dot(Rvp[i, lo:hi], pd[lo:hi])
                            + dot(Rap[i, lo:hi], pdd[lo:hi]))
            for i in range(npan):
                lo, hi = pblk[i, 0], pblk[i, 1]
                p_pred[i] = dot(Ap_inv[i, lo:hi], rhs_p[lo:hi])
        # --- candidate interfaces: all contacts; droppers slack, or within the window around the
        # collectors (one window from the last collector's to the first's: the droppers between two
        # pantographs are in the leading one's wake; watching each collector's own window alone
        # moved the rear pantograph's std by 0.6 % on the seed-double study), or found near slack
        # by their check in this step's predicted state
        xmin, xmax = x_all[0], x_all[0]
        for j in range(nc):
            xmin = min(xmin, x_all[j])
            xmax = max(xmax, x_all[j])
        vel = v_pred if scheme != 0 else qd  # HHT predicts no velocity: the start of the step's
        # the watched ones first (only their elongation is needed), then those due for a check (its
        # rate too): their elongations in the predicted state
        n_l = 0
        for d in range(nd):
            if watched(d, act_d, drop_x, xmin, xmax, drop_window, drop_ahead):
                look[n_l] = d
                n_l += 1
        n_w = n_l
        if check_every > 0:
            for d in range(nd):
                if next_d[d] <= step and not watched(d, act_d, drop_x, xmin, xmax, drop_window, drop_ahead):
                    look[n_l] = d
                    n_l += 1
        row_dots(phid, look, 0, n_w, phid_m0, phid_m1, q_pred, vel, False, look_s, look_sd)
        row_dots(phid, look, n_w, n_l, phid_m0, phid_m1, q_pred, vel, True, look_s, look_sd)
        n_i = nc
        for l in range(n_l):
            d = look[l]
            s = look_s[l]
            near = True  # a candidate in this step
            if l < n_w:
                next_d[d] = 0  # checked in the first step it is out of the window
                rate_d[d] = np.nan  # (no rate here: that first check is followed by another)
            else:
                sd = look_sd[l]
                # tension (N) if this step's contact forces are the last ones (what the solve adds)
                sr = s
                for j in range(nc):
                    sr -= lam_c[j] * contact_hr(d, j, n_ent, ent_node, ent_type, ent_w, HR)
                # fewer skipped checks in the wake behind the collectors, where waves in flight can
                # take a dropper's tension faster than its rate and curvature tell
                n_max = wake_skip if drop_x[d] >= xmin - wake_m and drop_x[d] < xmin else max_skip
                near, n_int, missed = check_schedule(drop_k[d] * (sr + drop_off[d]), sd, rate_d[d], step - last_d[d],
                                                     drop_k[d], dt, check_every, n_max)
                if missed:
                    counters[1] += 1
                next_d[d] = step + n_int * check_every
                rate_d[d] = sd
            last_d[d] = step
            if not near:
                continue
            s_pred[n_i] = s
            cand[n_i] = d
            kap[n_i] = -drop_k[d]
            sig[n_i] = -1.0
            o_all[n_i] = drop_off[d]
            act[n_i] = act_d[d]
            n_i += 1
        for j in range(nc):
            acc = sm[j]
            for i in range(col_n[j]):
                acc += prow_all[j, i] * p_pred[col_off[j] + i]
            s_pred[j] = acc
            kap[j] = kc[j]
            sig[j] = 1.0
            o_all[j] = offs[j]
            act[j] = lam_c[j] > 0.0
        for i in range(n_i):
            if not (np.isfinite(s_pred[i]) and np.isfinite(o_all[i])):
                return ERR_NONFINITE, step, n_rec
        # --- interface flexibility: modal step part, pantograph part, residual part
        # the pantographs' response to a unit force at each contact at the end of the step,
        # y_j = scale A_p^-1 b_j (HHT) or the G1 rows (closed form; yvel: its velocity); also what
        # the update below applies
        for j in range(nc):
            o, n = col_off[j], col_n[j]
            if pexact:
                for i in range(npan):
                    ypan[j, i] = 0.0
                    yvel[j, i] = 0.0
                for i in range(pblk[o, 0], pblk[o, 1]):  # the collector's own pantograph
                    a_p, a_v = 0.0, 0.0
                    for b1 in range(n):
                        a_p += G1[i, o + b1] * prow_all[j, b1]
                        a_v += G1[npan + i, o + b1] * prow_all[j, b1]
                    ypan[j, i] = a_p
                    yvel[j, i] = a_v
            else:
                for i in range(npan):
                    ypan[j, i] = 0.0
                for b1 in range(n):
                    r = prow_all[j, b1]
                    if r != 0.0:
                        for i in range(npan):
                            ypan[j, i] += scale * Apt[o + b1, i] * r
        for i in range(nc):
            for jj in range(i, nc):
                acc = gm[i, jj]
                for a1 in range(col_n[i]):
                    acc += prow_all[i, a1] * ypan[jj, col_off[i] + a1]
                for ei in range(n_ent[i]):
                    for ej in range(n_ent[jj]):
                        acc += ent_w[i, ei] * ent_w[jj, ej] * residual_entry(
                            ent_node[i, ei], ent_type[i, ei], ent_node[jj, ej], ent_type[jj, ej], R_node, reach)
                G[i, jj] = acc
                G[jj, i] = acc
        for ii in range(nc, n_i):
            d = cand[ii]
            for jj in range(nc, n_i):
                G[ii, jj] = Gdd[d, cand[jj]]
            for j in range(nc):
                acc = contact_hr(d, j, n_ent, ent_node, ent_type, ent_w, HR)
                G[ii, j] = acc
                G[j, ii] = acc
        # --- active set: guess, solve, update until the set repeats
        converged = False
        n_seen = 0
        iters = 0
        for it in range(max_iter):
            iters = it + 1
            na = 0
            for i in range(n_i):
                lam[i] = 0.0
                if act[i]:
                    alist[na] = i
                    na += 1
            if na:
                for r in range(na):
                    ir = alist[r]
                    for c in range(na):
                        ic = alist[c]
                        lhs[r, c] = kap[ir] * G[ir, ic] + (1.0 if r == c else 0.0)
                    bvec[r] = kap[ir] * (s_pred[ir] + o_all[ir])
                if not solve_in_place(lhs, bvec, na):
                    return ERR_SINGULAR, step, n_rec
                for r in range(na):
                    lam[alist[r]] = bvec[r]
            changed = False
            marginal_only = True
            for i in range(n_i):
                s = s_pred[i]
                for r in range(na):
                    ic = alist[r]
                    s -= G[i, ic] * lam[ic]
                s_cur[i] = s
                act_new[i] = sig[i] * (s + o_all[i]) > 0.0
                if act_new[i] != act[i]:
                    changed = True
                    if abs(s + o_all[i]) > 1e-9 * (1.0 + abs(o_all[i])):
                        marginal_only = False
            if not changed:
                converged = True
                break
            # cycle detection against the sets already tried
            repeat = False
            for sidx in range(n_seen):
                same = True
                for i in range(n_i):
                    if seen[sidx, i] != act_new[i]:
                        same = False
                        break
                if same:
                    repeat = True
                    break
            if repeat:
                if marginal_only:
                    converged = True
                    break
                return ERR_CYCLE, step, n_rec
            for i in range(n_i):
                seen[n_seen, i] = act_new[i]
            n_seen += 1
            for i in range(n_i):
                act[i] = act_new[i]
        if not converged:
            return ERR_ITER, step, n_rec
        # --- update the state with this step's interface forces
        for j in range(nc):
            lam_c[j] = lam[j]
        # the modal force of this step's interface forces, row by row: the contacts, then the slack
        # droppers; up to four rows are summed on the fly in the update, more through rhs_m first
        n_u = 0
        for j in range(nc):
            u_src[n_u] = j
            u_w[n_u] = lam[j]
            n_u += 1
        for d in range(nd):
            lam_d[d] = 0.0
            act_d[d] = False
        for ii in range(nc, n_i):
            d = cand[ii]
            lam_d[d] = lam[ii]
            act_d[d] = act[ii]
            if lam[ii] != 0.0:
                u_src[n_u] = nc + d
                u_w[n_u] = lam[ii]
                n_u += 1
                m0, m1 = phid_m0[d], phid_m1[d]
                for b in range(blk.shape[0]):
                    if blk[b, 0] < m1 and blk[b, 1] > m0:
                        live[b] = True
        direct = n_u <= 4
        if not direct:
            for k in range(nm):
                rhs_m[k] = 0.0
            for r in range(n_u):
                if u_w[r] != 0.0:
                    if u_src[r] < nc:
                        axpy(u_w[r], phic[u_src[r]], rhs_m)
                    else:
                        d = u_src[r] - nc
                        m0, m1 = phid_m0[d], phid_m1[d]
                        axpy(u_w[r], phid[d, m0:m1], rhs_m[m0:m1])
        for r in range(n_u, 4):  # rows past the last: the first again, with no weight
            u_src[r] = u_src[0]
            u_w[r] = 0.0
        for i in range(npan):
            rhs_p[i] = 0.0
        for j in range(nc):
            for i in range(col_n[j]):
                rhs_p[col_off[j] + i] += lam[j] * prow_all[j, i]
        for j in range(nc):
            # the state changes: the cached lateral rows are stale, unless the lateral modes are
            # still at rest (-2: no lateral displacement to read)
            lat_c[j, 0] = -1.0 if has_w and live[type_blk[2]] else -2.0
        # NaN or inf anywhere makes the sum non-finite: one test instead of one per mode
        tot = 0.0
        for b in range(blk.shape[0]):
            if not live[b]:
                continue
            k0, k1 = blk[b, 0], blk[b, 1]
            if direct and n_u <= 2:
                tot += update_direct(scheme, coef[3, k0:k1], coef[7, k0:k1], q_pred[k0:k1], v_pred[k0:k1],
                                     update_row(u_src[0], phic, phid, k0, k1), update_row(u_src[1], phic, phid, k0, k1),
                                     u_w[0], u_w[1], q[k0:k1], qd[k0:k1], qdd[k0:k1], fnl_m[k0:k1],
                                     c0, c1, c2, c3, c4, c5)
            elif direct:
                tot += update_direct4(scheme, coef[3, k0:k1], coef[7, k0:k1], q_pred[k0:k1], v_pred[k0:k1],
                                      update_row(u_src[0], phic, phid, k0, k1),
                                      update_row(u_src[1], phic, phid, k0, k1),
                                      update_row(u_src[2], phic, phid, k0, k1),
                                      update_row(u_src[3], phic, phid, k0, k1),
                                      u_w[0], u_w[1], u_w[2], u_w[3], q[k0:k1], qd[k0:k1],
                                      qdd[k0:k1], fnl_m[k0:k1], c0, c1, c2, c3, c4, c5)
            else:
                tot += update(scheme, coef[3, k0:k1], coef[7, k0:k1], q_pred[k0:k1], v_pred[k0:k1], rhs_m[k0:k1],
                               q[k0:k1], qd[k0:k1], qdd[k0:k1], fnl_m[k0:k1], c0, c1, c2, c3, c4, c5)
        for k in range(fm0, fm1):
            fex_m_prev[k] = fex_m[k]
        bad = not np.isfinite(tot)
        pmax = 0.0
        for i in range(npan):
            acc = 0.0
            for j in range(nc):
                acc += lam[j] * ypan[j, i]
            p1 = p_pred[i] - acc
            if pexact:
                acc = 0.0
                for j in range(nc):
                    acc += lam[j] * yvel[j, i]
                p[i] = p1
                pd[i] = pv_pred[i] - acc
            else:
                newmark(p1, p, pd, pdd, i, c0, c1, c2, c3, c4, c5)
            fnl_p[i] = -rhs_p[i]
            fex_p_prev[i] = fex_p[i]
            if not np.isfinite(p1):
                bad = True
            pmax = max(pmax, abs(p1))
        if pexact and ((record_every > 0 and step % record_every == 0) or it_step == n_steps - 1):
            # accelerations from the equations of motion (recorded; read through the state views)
            for i in range(npan):
                acc = 0.0
                for l in range(npan):
                    acc += Minv[i, l] * (f_k[l] + fnl_p[l]) - MinvC[i, l] * pd[l] - MinvK[i, l] * p[l]
                pdd[i] = acc
        smax = 0.0
        for i in range(n_i):
            smax = max(smax, abs(s_cur[i]))
        if bad:
            return ERR_NONFINITE, step, n_rec
        if pmax > 10.0 or smax > 10.0:
            return ERR_DIVERGED, step, n_rec
        counters[0] += iters
        counters[2] = iters
        # --- the surface normal at each contact in the new state: the force's direction as recorded
        # and as read after the call (the same as at the start of the step where neither the wire's
        # lateral motion nor the strip's shape can change it); nothing else in the step reads it
        recording = record_every > 0 and step % record_every == 0
        for j in range(nc):
            if (not has_w and tab_nz[j] == 1) or not (recording or it_step == n_steps - 1):
                continue
            ne, off, e, xi, code = geometry(j, x_all[j], q, p, True, cat, mod, col, ent_node[j], ent_type[j],
                                             ent_w[j], prow_all[j], rows, normal, lat_c[j])
            n_ent[j] = ne
            for c in range(3):
                nrm_last[j, c] = normal[c]
        # --- records
        if recording:
            r = rec0 + n_rec
            r_t[r] = t1
            for j in range(nc):
                r_x[r, j] = x_all[j]
                r_f[r, j] = lam_c[j] * nrm_last[j, 1]
                for c in range(3):
                    r_fxyz[r, j, c] = lam_c[j] * nrm_last[j, c]
                r_fxyz[r, j, 0] += mu[j] * max(lam_c[j], 0.0)
                for c in range(3):
                    acc = 0.0
                    for i in range(col_n[j]):
                        acc += sensor[j, c, i] * pdd[col_off[j] + i]
                    r_acc[r, j, c] = acc
                acc = 0.0
                for i in range(col_n[j]):
                    acc += sensor[j, 1, i] * p[col_off[j] + i]
                r_disp[r, j] = acc
            # supports within a span of a collector every record; the others every sup_every steps
            # and at the end of the call (NaN between: the caller interpolates)
            sup_all = step % sup_every[0] == 0 or it_step == n_steps - 1
            for si in range(sup_nodes.size):
                if not sup_all:
                    near = False
                    for j in range(nc):
                        if abs(sup_x[si] - x_all[j]) <= cat[3]:
                            near = True
                    if not near:
                        r_sup[r, si] = np.nan
                        continue
                nd_s = sup_nodes[si]
                u_s = row_dot(nd_s, 0, q, type_m0, type_width, type_ptr, phi_rows)
                for j in range(nc):
                    for ei in range(n_ent[j]):
                        u_s -= lam_c[j] * ent_w[j, ei] * residual_entry(nd_s, 0, ent_node[j, ei], ent_type[j, ei],
                                                                        R_node, reach)
                for d in range(nd):
                    if lam_d[d] != 0.0:
                        u_s -= lam_d[d] * R_dr[d, nd_s, 0]
                r_sup[r, si] = u_s
            ns = 0
            for d in range(nd):
                if act_d[d]:
                    ns += 1
            r_slack[r] = ns
            r_iter[r] = iters
            n_rec += 1
    return 0, step0 + n_steps, n_rec


# numba keys each cached function on its own file only: an edit to the passes or the geometry the
# step compiles in must not leave the old machine code in use (pcenv/solver/jit_cache.py)
flush_if_changed("modal_kernel", [run_steps] + [f for f in vars(_contact).values() if hasattr(f, "_cache")],
                 [__file__, _ops.__file__, _contact.__file__])

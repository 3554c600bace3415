"""Reference implicit integrator: HHT-alpha on the full physical model.

The linear part (wires, taut droppers, supports, pantograph springs) gives one
effective matrix, factorised once. Slack droppers and unilateral contact are
piecewise-linear interface forces solved exactly in every step by an active-set
iteration (see :mod:`pcenv.numerics.active_set`): the step is repeated with the new set
of slack droppers and contacts until that set no longer changes. ``alpha = 0`` is
Newmark's average-acceleration rule (energy conserving); ``alpha < 0`` damps the
highest, mesh-dependent frequencies.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from pcenv.errors import SimulationError
from pcenv.numerics.active_set import solve_active_set
from pcenv.numerics.linalg import SPDFactor
from pcenv.solver.result import RawHistory
from pcenv.solver.system import CoupledSystem, check_time_step
from pcenv.numerics.threads import single_blas_thread


class _ColumnCache:
    """Columns of A^-1 for single DOFs, kept for the wire nodes near the collectors."""

    def __init__(self, lu, n: int, size: int = 256):
        self.lu, self.n, self.size = lu, n, size
        self.cols: OrderedDict[int, np.ndarray] = OrderedDict()

    def get(self, dof: int) -> np.ndarray:
        col = self.cols.get(dof)
        if col is None:
            e = np.zeros(self.n)
            e[dof] = 1.0
            col = self.lu.solve(e)
            self.cols[dof] = col
            if len(self.cols) > self.size:
                self.cols.popitem(last=False)
        else:
            self.cols.move_to_end(dof)
        return col

    def combine(self, dofs: np.ndarray, weights: np.ndarray) -> np.ndarray:
        out = np.zeros(self.n)
        for d, w in zip(dofs, weights):
            out += w * self.get(int(d))
        return out


class ReferenceStepper:
    """HHT-alpha stepping of a coupled system; ``step()`` advances one time step.

    The factorisation and the dropper columns are computed once here; ``reset()``
    returns to the static initial state cheaply, so an environment can run many
    episodes on one stepper. ``step(extra_force)`` adds a force vector (e.g. an actuator
    command on pantograph DOFs) held constant over the step.
    """

    @single_blas_thread
    def __init__(self, system: CoupledSystem, dt_s: float, alpha: float = -0.05,
                 max_active_set_iterations: int = 50):
        check_time_step(system, dt_s)
        if not -1.0 / 3.0 <= alpha <= 0.0:
            raise ValueError(f"alpha={alpha}: HHT needs -1/3 <= alpha <= 0")
        self.system, self.dt_s, self.alpha = system, dt_s, alpha
        self.max_iter = max_active_set_iterations
        h = dt_s
        gamma = 0.5 - alpha
        beta = 0.25 * (1.0 - alpha) ** 2
        c0, c1, c2 = 1 / (beta * h * h), gamma / (beta * h), 1 / (beta * h)
        c3, c4, c5 = 1 / (2 * beta) - 1, 1 - gamma / beta, h * (1 - gamma / (2 * beta))
        self._c = (c0, c1, c2, c3, c4, c5)
        M, C, K = system.M, system.C, system.K
        self.lu = SPDFactor(c0 * M + (1 + alpha) * (c1 * C + K))
        # rhs = Ru u + Rv v + Ra a + f_const - alpha fnl (the known part of the HHT equation)
        self.Ru = (c0 * M + (1 + alpha) * c1 * C + alpha * K).tocsr()
        self.Rv = (c2 * M + (alpha - (1 + alpha) * c4) * C).tocsr()
        self.Ra = (c3 * M - (1 + alpha) * c5 * C).tocsr()
        n = system.n_dof
        self.n = n
        self.scale = 1.0 + alpha
        Bd = system.dropper_B
        self.Bd = Bd
        self.nd = Bd.shape[0]
        self.Zd = self.lu.solve(Bd.toarray().T) if self.nd else np.zeros((n, 0))
        self.Gdd = Bd @ self.Zd
        self.cache = _ColumnCache(self.lu, n)
        self.nc = len(system.collectors)
        self.kappa = np.concatenate([system.dropper_kappa, [c.k_c for c in system.collectors]])
        self.sigma = np.concatenate([-np.ones(self.nd), np.ones(self.nc)])
        self._mu = np.array([system.pantographs[c.pantograph].friction_coefficient for c in system.collectors])
        # the follower contact: columns of A^-1 for every pantograph DOF, for its low-rank update
        self._follow = [system.pantographs[c.pantograph].deformed_normal for c in system.collectors]
        n_cat = system.catenary.n_dof
        if any(self._follow):
            E = np.zeros((n, n - n_cat))
            E[np.arange(n_cat, n), np.arange(n - n_cat)] = 1.0
            self._pan_rows = np.ascontiguousarray(self.lu.solve(E).T)  # (n_pantograph_dofs, n): A symmetric
        self.sensor_rows = [system.pantographs[c.pantograph].sensor_rows(c.index) for c in system.collectors]
        self._u0 = system.initial_state()
        self._lam_d0 = system.initial_dropper_force.copy()
        self._active0 = system.initial_dropper_active.copy()
        self.reset()

    @single_blas_thread
    def reset(self, speed_kmh: float | None = None) -> None:
        """Back to the static initial state at t = 0 (at a new speed if given)."""
        sy, n = self.system, self.n
        if speed_kmh is not None and speed_kmh != sy.speed_kmh:
            sy.set_speed(speed_kmh)
            check_time_step(sy, self.dt_s)
            self._u0 = sy.initial_state()
            self._lam_d0 = sy.initial_dropper_force.copy()
            self._active0 = sy.initial_dropper_active.copy()
        self.step_index = 0
        self.u = self._u0.copy()
        self.v = np.zeros(n)
        self.a = np.zeros(n)
        self.lam_d = self._lam_d0.copy()
        self.lam_c = np.array([c.static_force_N for c in sy.collectors])
        self.active = np.concatenate([self._active0, np.ones(self.nc, dtype=bool)])
        self.iterations = 0
        bs = [sy.contact_vector(j, sy.collector_x(c, 0.0))[:2] for j, c in enumerate(sy.collectors)]
        self.fnl = _nonlinear_force(n, self.Bd, self.lam_d, bs, self.lam_c)
        self._f_extra = np.zeros(n)

    def set_surface_profile(self, profile) -> None:
        """Replace the system's running-surface profile (a callable x_m -> extra wire height in m,
        or None), keeping the factorisation; the initial state's contact reference is solved
        again for it (the statics themselves do not change) and the stepper goes back to t = 0,
        as :meth:`reset`."""
        if profile is not None and not callable(profile):
            raise ValueError(f"profile={profile!r}: must be None or a callable x_m -> height (m)")
        sy = self.system
        sy.profile = profile
        self._u0 = sy.initial_state()
        self._lam_d0 = sy.initial_dropper_force.copy()
        self._active0 = sy.initial_dropper_active.copy()
        self.reset()

    @property
    def t_s(self) -> float:
        return self.step_index * self.dt_s

    def step_pantographs(self, force_N: np.ndarray) -> None:
        """:meth:`step` with an extra force on the pantographs' DOFs only (``force_N``: one entry
        per pantograph DOF, in the system's order after the catenary's)."""
        n_cat = self.system.catenary.n_dof
        f_p = np.asarray(force_N, dtype=float)
        if f_p.shape != (self.n - n_cat,):
            raise ValueError(f"force_N must have shape ({self.n - n_cat},) (one entry per pantograph DOF), "
                             f"got {f_p.shape}")
        f = np.zeros(self.n)
        f[n_cat:] = f_p
        self.step(f)

    @single_blas_thread
    def step(self, extra_force: np.ndarray | None = None) -> None:
        sy, n, nd, nc = self.system, self.n, self.nd, self.nc
        c0, c1, c2, c3, c4, c5 = self._c
        alpha, scale = self.alpha, self.scale
        u, v, a = self.u, self.v, self.a
        step = self.step_index + 1
        t1 = step * self.dt_s
        f_extra = np.zeros(n) if extra_force is None else np.asarray(extra_force, dtype=float)
        rhs = self.Ru @ u + self.Rv @ v + self.Ra @ a + sy.f_const - alpha * self.fnl
        rhs += (1 + alpha) * f_extra - alpha * self._f_extra
        u_pred = self.lu.solve(rhs)
        # each contact's gap row b and the row of the force it exerts per unit normal force, b + mu g
        # (friction along the sliding direction of the step's start, with the step's normal force)
        bs, fs, offs, Zc = [], [], np.zeros(nc), np.zeros((n, nc))
        contacts = [sy.contact(j, sy.collector_x(c, t1), u) for j, c in enumerate(sy.collectors)]
        for j, k in enumerate(contacts):
            dofs, w = k.dofs, k.weights
            bs.append((dofs, w))
            offs[j] = k.offset
            Zc[:, j] = self.cache.combine(dofs, w)
            mu = self._mu[j]
            if mu > 0.0:
                gd, gw = sy.sliding_vector(j, None, u, v, contact=k)
                Zc[:, j] += mu * self.cache.combine(gd, gw)
                fs.append((np.concatenate([dofs, gd]), np.concatenate([w, mu * gw])))
            else:
                fs.append((dofs, w))
        fol = self._follower_update(u, contacts) if any(self._follow) else None
        if fol is not None:
            # A_eff = A + scale V^T S V (Woodbury): A_eff^-1 z = A^-1 z - Y C^-1 Y^T z, Y = A^-1 V^T;
            # the geometric force -K_g (u1 - u0) moves scale K_g u0 to the right-hand side
            Y, Cinv, SVu = fol.Y, fol.Cinv, fol.S @ fol.apply(u)
            t = u_pred + scale * (Y @ SVu)
            u_pred = t - Y @ (Cinv @ fol.apply(t))
        s_pred = np.concatenate([self.Bd @ u_pred, [w @ u_pred[d] for d, w in bs]])
        G = np.empty((nd + nc, nd + nc))
        G[:nd, :nd] = self.Gdd
        G[:nd, nd:] = self.Bd @ Zc if nd else 0.0
        for j, (d, w) in enumerate(bs):
            G[nd + j, :nd] = w @ self.Zd[d] if nd else 0.0
            G[nd + j, nd:] = w @ Zc[d]
        if fol is not None:
            # H = B Y: the interfaces' rows through the update; G_eff = G - H C^-1 H^T
            HB = self.Bd @ Y if nd else np.zeros((0, Y.shape[1]))
            H = np.vstack([HB, np.array([w @ Y[d] for d, w in bs])])
            HF = H if not self._mu.any() else np.vstack([HB, np.array([w @ Y[d] for d, w in fs])])  # force rows
            G -= H @ Cinv @ HF.T
        offset = np.concatenate([sy.dropper_offset, offs])
        try:
            lam, self.active, self.iterations = solve_active_set(
                s_pred, G, self.kappa, offset, self.sigma, scale, self.active, self.max_iter)
        except SimulationError as exc:
            raise SimulationError(str(exc).split(": ", 1)[-1], step=step, time_s=t1) from None
        lam_d, lam_c = lam[:nd], lam[nd:]
        ia = np.flatnonzero(lam_d)
        u1 = u_pred - scale * (self.Zd[:, ia] @ lam_d[ia] + Zc @ lam_c)
        if fol is not None:
            u1 += scale * (Y @ (Cinv @ (HF.T @ lam)))
        if not np.isfinite(u1).all() or np.max(np.abs(u1)) > 10.0:
            bad = "non-finite displacement" if not np.isfinite(u1).all() else \
                f"displacement {np.max(np.abs(u1)):.3g} m exceeds 10 m"
            raise SimulationError(f"diverged ({bad}); reduce solver.dt_s or check the parameters",
                                  step=step, time_s=t1)
        self.fnl = _nonlinear_force(n, self.Bd, lam_d, fs, lam_c)
        if fol is not None:
            np.subtract.at(self.fnl, fol.cols, fol.transpose(fol.S @ fol.apply(u1 - u)))
        self.a = c0 * (u1 - u) - c2 * v - c3 * a
        self.v = c1 * (u1 - u) + c4 * v + c5 * a
        self.u = u1
        self.lam_d, self.lam_c = lam_d, lam_c
        self._f_extra = f_extra
        self.step_index = step

    def _follower_update(self, u: np.ndarray, contacts) -> _Follower | None:
        """The follower contacts' low-rank term of the step's matrix, linearised in the starting
        state u (``contacts``: each collector's there) at each collector pressed at the step's
        start (none when no such contact)."""
        sy = self.system
        n_cat = sy.catenary.n_dof
        parts = []
        for j, k in enumerate(contacts):
            lam0 = self.lam_c[j]
            if not self._follow[j] or lam0 <= 0.0:
                continue
            cols, V, h = sy.follower_rows(j, None, u, contact=k)
            parts.append((cols, V, lam0 * np.array([[0.0, -1.0], [-1.0, h]])))
        if not parts:
            return None
        m = 2 * len(parts)
        YT = np.zeros((m, self.n))
        S = np.zeros((m, m))
        for i, (cols, V, Si) in enumerate(parts):
            n_w = int(np.count_nonzero(cols < n_cat))  # wire DOFs first, then the pantograph's range
            p0 = cols[n_w] - n_cat
            YT[2 * i:2 * i + 2] = V[:, n_w:] @ self._pan_rows[p0:p0 + cols.size - n_w]
            if n_w:
                YT[2 * i:2 * i + 2] += V[:, :n_w] @ np.stack([self.cache.get(int(d)) for d in cols[:n_w]])
            S[2 * i:2 * i + 2, 2 * i:2 * i + 2] = Si
        return _Follower(parts, YT.T, S, self.scale)

    @property
    def contact_normal(self) -> np.ndarray:
        """(n_collectors, 3): the unit surface normal at each contact in the current state, the
        direction of the contact force ``lam_c`` (as :func:`integrate` records it)."""
        sy, t = self.system, self.t_s
        return np.array([sy.contact_geometry(c, sy.collector_x(c, t), self.u).normal for c in sy.collectors])

    @property
    def slack_droppers(self) -> int:
        return int(self.active[: self.nd].sum())

    def integrate(self, duration_s: float, output_every: int = 1, progress=None) -> RawHistory:
        """Reset, then integrate for ``duration_s`` seconds recording every ``output_every``-th step
        (``progress(n)`` is called after each step)."""
        self.reset()
        system = self.system
        nc = self.nc
        n_steps = int(round(duration_s / self.dt_s))
        n_out = n_steps // output_every + 1
        sup = system.catenary.support_uplift_dofs
        hist = RawHistory(
            t_s=np.zeros(n_out), collector_x_m=np.zeros((n_out, nc)), contact_force_N=np.zeros((n_out, nc)),
            collector_disp_m=np.zeros((n_out, nc)), collector_accel_ms2=np.zeros((n_out, nc)),
            support_uplift_m=np.zeros((n_out, len(sup))), slack_droppers=np.zeros(n_out, dtype=int),
            active_set_iterations=np.zeros(n_out, dtype=int),
            contact_force_xyz_N=np.zeros((n_out, nc, 3)), collector_accel_xyz_ms2=np.zeros((n_out, nc, 3)),
        )
        _record(hist, 0, self, sup)
        for step in range(1, n_steps + 1):
            self.step()
            if step % output_every == 0:
                _record(hist, step // output_every, self, sup)
            if progress is not None:
                progress(1)
        return hist



def integrate(system: CoupledSystem, duration_s: float, dt_s: float, alpha: float = -0.05,
              output_every: int = 1, max_active_set_iterations: int = 50, progress=None) -> RawHistory:
    """Integrate from the static initial state for ``duration_s`` seconds."""
    return ReferenceStepper(system, dt_s, alpha, max_active_set_iterations).integrate(duration_s, output_every,
                                                                                      progress)


class _Follower:
    """The step's follower term V^T S V (V stacked from the collectors' rows on their DOFs)."""

    def __init__(self, parts, Y, S, scale: float):
        self.parts, self.Y, self.S = parts, Y, S
        self.cols = np.concatenate([cols for cols, _, _ in parts])
        # the Woodbury capacitance's inverse: C = S^-1 / scale + V A^-1 V^T (S^-1 per block:
        # [[-h, -1], [-1, 0]] / lam0)
        VY = np.vstack([V @ Y[cols] for cols, V, _ in parts])
        self.Cinv = np.linalg.inv(np.linalg.inv(S) / scale + VY)

    def apply(self, x: np.ndarray) -> np.ndarray:
        """V x."""
        return np.concatenate([V @ x[cols] for cols, V, _ in self.parts])

    def transpose(self, y: np.ndarray) -> np.ndarray:
        """V^T y, as values on ``cols``."""
        return np.concatenate([V.T @ y[2 * i:2 * i + 2] for i, (_, V, _) in enumerate(self.parts)])


def _nonlinear_force(n, Bd, lam_d, bs, lam_c) -> np.ndarray:
    f = -(Bd.T @ lam_d) if Bd.shape[0] else np.zeros(n)
    for (d, w), lc in zip(bs, lam_c):
        np.add.at(f, d, -lc * w)
    return f


def _record(hist: RawHistory, k: int, st: ReferenceStepper, sup):
    system, u, a, t = st.system, st.u, st.a, st.t_s
    hist.t_s[k] = t
    for j, c in enumerate(system.collectors):
        x = system.collector_x(c, t)
        geo = system.contact_geometry(c, x, u)
        q = slice(c.dof_offset, c.dof_offset + c.n_dof)
        lam = st.lam_c[j]
        mu = system.pantographs[c.pantograph].friction_coefficient
        hist.collector_x_m[k, j] = x
        hist.contact_force_N[k, j] = lam * geo.normal[1]  # vertical (Y) component
        force = lam * geo.normal
        if mu > 0.0:
            force += mu * lam * system.sliding_direction(j, x, u, st.v)
        hist.contact_force_xyz_N[k, j] = force
        sensor = st.sensor_rows[j]
        acc = sensor @ a[q]
        hist.collector_accel_xyz_ms2[k, j] = acc
        hist.collector_disp_m[k, j] = sensor[1] @ u[q]
        hist.collector_accel_ms2[k, j] = acc[1]
    hist.support_uplift_m[k] = u[sup]
    hist.slack_droppers[k] = st.slack_droppers
    hist.active_set_iterations[k] = st.iterations

"""The modal (fast) solver: the catenary's modes below a cut-off, stepped in closed form or by HHT-alpha.

Formulation. The catenary's free DOFs are ``u = Phi q + R f``: mass-normalised modes below
``cutoff_hz`` (Rayleigh damping is diagonal in them) plus the quasi-static response of the
omitted modes to this step's interface forces ``f`` (the residual flexibility R, kept where
the interfaces are). Each mode, and the pantographs in their physical DOFs, are advanced by
``scheme`` (:mod:`pcenv.solver.modal.propagator`): ``exact``, the closed-form step for a force
linear over the step, or ``hht``, the reference's HHT-alpha constants (a mode then evolves
exactly as in the reference integrator). In every step the contact forces and the
slack-dropper corrections are solved exactly by the same active-set iteration as in
:mod:`pcenv.solver.reference`, with the interface flexibility ``b_i^T (Phi diag(g) Phi^T + R)
b_j`` (g: each mode's response to the end-of-step force) built from the kept rows of the mode
shapes.

Droppers are watched where they can slacken: those within ``dropper_window_m`` behind and half
of that ahead of the collectors, plus any slack one. The others are checked in the step, in its
predicted state, and join its active set when their tension is below twice what its rate and
curvature remove in a step; those far from slack skip checks (up to ``MAX_SKIP``, ``WAKE_SKIP``
within ``WAKE_M`` behind the collectors). ``missed_slack`` counts droppers a check found slack
after skipping (a sign that the skipping is too bold).

What differs from the reference: modes above the cut-off respond quasi-statically, the
residual is kept only within ``residual_reach_m`` between contact points (all of it for
droppers), the strip surface is read from a 1 mm table (linear interpolation), positional
irregularities from a 5 mm table, and the records hold the uplift of supports farther than a
span from every collector every 5 ms, interpolated between. ``tests/solver/modal/test_stepper.py`` and
``docs/benchmarks.md`` compare both solvers.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from pcenv.errors import ConfigError, SimulationError
from pcenv.notice import notice
from pcenv.solver.fastcall import FastCall
from pcenv.solver.modal import kernel as kern
from pcenv.solver.cache import cached_arrays
from pcenv.solver.modal.model import CatenaryModalModel, build_modal_model, model_key
from pcenv.solver.modal.propagator import SCHEMES, coefficients, exact_state_step
from pcenv.solver.modal.structs import (Collectors, Hht, Line, Modes, Pantographs, Records, Settings, State,
                                       Work)
from pcenv.solver.modal.surface import surface_table
from pcenv.solver.result import RawHistory
from pcenv.solver.system import SLIP_REG_M_S, CoupledSystem, check_time_step
from pcenv.numerics.threads import single_blas_thread

PROFILE_STEP_M = 5.0e-3
CHECK_EVERY = 1  # steps between checks of a dropper outside the window
MAX_SKIP = 40  # most checks a dropper far from slack may skip
WAKE_M, WAKE_SKIP = 80.0, 4  # behind the collectors, droppers skip at most WAKE_SKIP checks
AHEAD_FRACTION = 0.5  # the window reaches this fraction of dropper_window_m ahead of the collectors
_ERRORS = {
    kern.ERR_CYCLE: "active set of droppers/contacts cycles; reduce the time step",
    kern.ERR_ITER: "active set of droppers/contacts did not settle",
    kern.ERR_DIVERGED: "diverged (displacement exceeds 10 m); reduce solver.dt_s or check the parameters",
    kern.ERR_OFF_STRIP: "the wire left the collector strip",
    kern.ERR_OFF_LINE: "a collector left the line",
    kern.ERR_NONFINITE: "diverged (non-finite state); reduce solver.dt_s or check the parameters",
    kern.ERR_SINGULAR: "interface forces could not be solved (singular system); reduce solver.dt_s",
}


@single_blas_thread
def modal_model_for(system: CoupledSystem, cutoff_hz: float, residual: bool = True,
                    residual_reach_m: float = 2.0, cache: bool = True,
                    lateral_cutoff_hz: float | None = None) -> tuple[CatenaryModalModel, bool, float]:
    """The (cached) modal catenary of a system: (model, cache hit, seconds spent)."""
    t0 = time.perf_counter()
    cat = system.catenary
    reach = residual_reach_m if residual else 0.0
    key = model_key(cat, cutoff_hz, reach, lateral_cutoff_hz) + ("r" if residual else "n")
    describe = (f"building the modal basis of the {cat.params.name} catenary ({cat.params.n_spans} spans, "
                f"{cat.n_dof} DOFs, modes to {cutoff_hz:g} Hz); this can take a minute or more")
    arrays, hit = cached_arrays(
        "modal", key, lambda: build_modal_model(cat, cutoff_hz, residual_reach_m, residual,
                                                lateral_cutoff_hz=lateral_cutoff_hz).to_arrays(), cache, describe)
    return CatenaryModalModel.from_arrays(arrays, key), hit, time.perf_counter() - t0


_KERNEL_CALLED = [False]
_RUN_STEPS = FastCall(kern.run_steps)  # (the dispatcher's type resolution costs as much as a few steps)


def _announce_compilation() -> None:
    """A notice where the kernel is about to be compiled (no usable disk cache); silent otherwise."""
    cache = getattr(kern.run_steps, "_cache", None)
    try:
        if cache is None or cache._cache_file._load_index():  # no disk cache, or one that holds the kernel
            return
        where = cache._cache_path
    except Exception:  # numba internals: a notice is not worth a failure
        return
    notice(f"compiling the modal solver's kernel; this can take a minute (once: numba caches it in {where})")


class ModalStepper:
    """Modal stepping of a coupled system (``scheme`` 'exact' or 'hht'), with the interface of
    :class:`pcenv.solver.reference.ReferenceStepper` (``reset``, ``step``, ``t_s``, ``u``, ``v``,
    ``a``, ``lam_c``). ``u``, ``v``, ``a`` are views: the pantographs' DOFs and the contact
    wire's DOFs can be read (from the modes); other catenary DOFs read as NaN."""

    @single_blas_thread
    def __init__(self, system: CoupledSystem, dt_s: float, alpha: float = -0.05, *, cutoff_hz: float = 250.0,
                 lateral_cutoff_hz: float | None = 100.0, residual: bool = True, residual_reach_m: float = 2.0,
                 dropper_window_m: float = 20.0, scheme: str = "exact",
                 cache: bool = True, max_active_set_iterations: int = 50):
        check_time_step(system, dt_s)
        if not -1.0 / 3.0 <= alpha <= 0.0:
            raise ValueError(f"alpha={alpha}: HHT needs -1/3 <= alpha <= 0")
        if scheme not in SCHEMES:
            raise ConfigError("solver.modal_scheme", scheme, f"one of {list(SCHEMES)}")
        self.system, self.dt_s, self.alpha, self.scheme = system, dt_s, alpha, scheme
        self.cutoff_hz, self.dropper_window_m = cutoff_hz, dropper_window_m
        self.max_iter = max_active_set_iterations
        self.model, self.cache_hit, self.setup_modes_s = modal_model_for(system, cutoff_hz, residual,
                                                                          residual_reach_m, cache, lateral_cutoff_hz)
        if self.model.n_modes == 0:
            raise ConfigError("solver.cutoff_hz", cutoff_hz, "keeps no mode of the catenary; raise it")
        self._build()
        self.reset()

    # ------------------------------------------------------------------ set-up
    def _build(self) -> None:
        sy, md, h, alpha = self.system, self.model, self.dt_s, self.alpha
        cat = sy.catenary
        self.n_cat = n_cat = cat.n_dof
        gamma, beta = 0.5 - alpha, 0.25 * (1.0 - alpha) ** 2
        c0, c1, c2 = 1 / (beta * h * h), gamma / (beta * h), 1 / (beta * h)
        c3, c4, c5 = 1 / (2 * beta) - 1, 1 - gamma / beta, h * (1 - gamma / (2 * beta))
        self.scale = scale = 1.0 + alpha
        self._hht = Hht(alpha, scale, c0, c1, c2, c3, c4, c5)
        dp = cat.params.damping
        w2 = md.omega2
        self._cm = cm = dp.alpha_1_s + dp.beta_s * w2
        coef = np.ascontiguousarray(coefficients(self.scheme, w2, cm, h, alpha))
        gain = coef[3]
        # pantographs: dense physical block
        sl = slice(n_cat, sy.n_dof)
        Mp, Cp, Kp = (np.asarray(X[sl, sl].toarray()) for X in (sy.M, sy.C, sy.K))
        Ap = c0 * Mp + (1 + alpha) * (c1 * Cp + Kp)
        Ap_inv = np.linalg.inv(Ap)
        self._f_const_p = np.zeros(sy.n_dof - n_cat)  # the pantographs' constant forces, set by reset()
        # with the exact scheme the pantographs are stepped in closed form too (HHT-alpha at 1 ms
        # puts a 111 Hz strip mode 7 % low); HHT-alpha if the mass matrix cannot be inverted
        exact_p = (np.zeros((0, 0)),) * 6
        self.pantograph_scheme = "hht"
        if self.scheme == "exact":
            try:
                exact_p = exact_state_step(Mp, Cp, Kp, h)
                self.pantograph_scheme = "exact"
            except np.linalg.LinAlgError:
                warnings.warn("the pantographs' mass matrix is singular: they are stepped by HHT-alpha "
                              f"(at dt_s={h:g} s its period error grows with frequency; see docs/solver.md)",
                              RuntimeWarning, stacklevel=3)
        self._pan = Pantographs(self.pantograph_scheme == "exact", Ap_inv, c0 * Mp + (1 + alpha) * c1 * Cp + alpha * Kp,
                                c2 * Mp + (alpha - (1 + alpha) * c4) * Cp, c3 * Mp - (1 + alpha) * c5 * Cp,
                                np.ascontiguousarray(Ap_inv.T), self._f_const_p, *exact_p, self._pan_blocks())
        # line geometry
        geo = cat.geo
        nodal = np.ascontiguousarray(cat._element_tables[3], dtype=float)
        self._profile_grid()
        has_w = bool((md.node_dof[:, 2] >= 0).any())
        has_u = bool((md.node_dof[:, 4] >= 0).any())
        p = cat.params
        self._cat = Line(np.ascontiguousarray(geo.x_m, dtype=float), md.node_dof, nodal, float(p.span_length_m),
                         float(p.n_spans), float(p.stagger_m), self._px0, PROFILE_STEP_M, self._pvals,
                         float(p.contact_wire.radius_m), has_w, has_u)
        # modal interface data that depend on the time step
        phid = md.phid
        Gdd = (phid * gain) @ phid.T + md.R_dd
        HR = md.R_dr.copy()
        for a in range(5):
            w = int(md.type_width[a])
            if w == 0:
                continue
            m0 = int(md.type_m0[a])
            P = md.phi_rows[md.type_ptr[a]:md.type_ptr[a] + md.phi_rows.size][: len(md.node_dof) * w]
            P = P.reshape(len(md.node_dof), w)
            HR[:, :, a] += (phid[:, m0:m0 + w] * gain[m0:m0 + w]) @ P.T
        dk = cat.dropper_k.astype(float)
        self._mod = Modes(md.type_m0, md.type_width, md.type_ptr, md.phi_rows, coef, SCHEMES.index(self.scheme),
                          int(md.reach_nodes), md.R_node, phid, md.phid_m0, md.phid_m1, Gdd, HR, md.R_dr,
                          self._dropper_x(), dk, np.asarray(sy.dropper_offset, dtype=float), *self._blocks())
        # collectors
        nc = len(sy.collectors)
        nl = max(c.n_dof for c in sy.collectors)
        tabs = [surface_table(sy.pantographs[c.pantograph], c.index) for c in sy.collectors]
        nz = max(t[2] for t in tabs)
        tab_rows = np.zeros((nc, nz, 3, nl))
        tab_n0 = np.zeros((nc, nz, 3))
        tab_h = np.zeros((nc, nz))
        follow = np.array([sy.pantographs[c.pantograph].deformed_normal for c in sy.collectors], dtype=np.bool_)
        tab_dN = np.zeros((nc, nz if follow.any() else 1, 3, nl))
        for j, t in enumerate(tabs):
            tab_rows[j, :t[2], :, :t[3].shape[2]] = t[3]
            tab_n0[j, :t[2]] = t[4]
            tab_h[j, :t[2]] = t[5]
            if follow[j]:
                tab_dN[j, :t[2], :, :t[6].shape[2]] = t[6]
        sensor = np.zeros((nc, 3, nl))
        for j, c in enumerate(sy.collectors):
            sensor[j, :, :c.n_dof] = sy.pantographs[c.pantograph].sensor_rows(c.index)
        self._y_ref = np.zeros(nc)
        self._col_x0 = np.array([sy.start_positions_m[c.pantograph] + c.offset_m for c in sy.collectors])
        self._col = Collectors(self._col_x0, np.array([c.dof_offset - n_cat for c in sy.collectors], dtype=np.int64),
                     np.array([c.n_dof for c in sy.collectors], dtype=np.int64),
                     np.array([c.k_c for c in sy.collectors], dtype=float), self._y_ref,
                     np.array([sy.pantographs[c.pantograph].friction_coefficient for c in sy.collectors], dtype=float),
                     np.array([t[0] for t in tabs]), np.array([t[1] for t in tabs]),
                     np.array([t[2] for t in tabs], dtype=np.int64), tab_rows, tab_n0, tab_h, sensor, follow,
                     tab_dN)
        nd = phid.shape[0]
        nm = md.n_modes
        npan = sy.n_dof - n_cat
        ni = 3 * nc + nd  # contacts, droppers and two follower rows per collector
        friction = bool(np.any(self._col.mu > 0.0))
        self._q_pred, self._v_pred, self._lat_cache = np.zeros(nm), np.zeros(nm), np.full((nc, 5), -1.0)
        self._wk = Work(np.zeros((nc, nm)), np.zeros((nc, nl)), np.zeros((nc, 10), dtype=np.int64),
                    np.zeros((nc, 10), dtype=np.int64), np.zeros((nc, 10)), np.zeros(nc, dtype=np.int64),
                    np.zeros(nc), np.zeros((3, nl)), np.zeros(3), self._q_pred, np.zeros(npan), np.zeros(nm),
                    np.zeros(npan), np.zeros(npan), np.zeros(ni, dtype=np.int64),
                    np.zeros(ni, dtype=np.int64), np.zeros(ni), np.zeros(ni), np.zeros((ni, ni)), np.zeros(ni),
                    np.zeros(ni), np.zeros(ni), np.zeros(ni, dtype=np.bool_), np.zeros(ni, dtype=np.bool_),
                    np.zeros((self.max_iter + 1, ni), dtype=np.bool_), np.zeros(ni), np.zeros((ni, ni)),
                    np.zeros(ni), np.zeros(nc), self._v_pred, np.zeros(nc), np.zeros((nc, nc)),
                    self._lat_cache, np.zeros((nc, npan)), np.zeros((nc, npan)), np.zeros(npan),
                    np.zeros(npan), np.zeros(npan), np.zeros(nd, dtype=np.int64),
                    np.zeros(nd), np.zeros(nd), np.zeros(max(ni, 4), dtype=np.int64), np.zeros(max(ni, 4)),
                    np.zeros((3, nl)), np.zeros(nc, dtype=np.bool_), np.zeros(nc), np.zeros((nc, 10), dtype=np.int64),
                    np.zeros((nc, 10), dtype=np.int64), np.zeros((nc, 10)), np.zeros(nc, dtype=np.int64),
                    np.zeros((nc, 2, nl)), np.zeros((nc if follow.any() else 0, nm)), np.zeros((nc, 2, npan)),
                    np.zeros((nc, 2, npan)), np.full(ni, -1, dtype=np.int64),
                    np.zeros((nc, 3)), np.zeros((nc, nl)), np.zeros((nc, nl)), np.zeros((nc, 10), dtype=np.int64),
                    np.zeros((nc, 10), dtype=np.int64), np.zeros((nc, 10)), np.zeros(nc, dtype=np.int64),
                    np.zeros((nc if friction else 0, nm)), np.zeros((nc if friction else 0, nm)),
                    np.zeros((nc, self._mod.blk.shape[0]), dtype=np.bool_))
        sup = cat.support_uplift_dofs
        node_of_v = {int(d): i for i, d in enumerate(md.node_dof[:, 0]) if d >= 0}
        self._sup_nodes = np.array([node_of_v[int(d)] for d in sup], dtype=np.int64)
        self._sup_x = np.ascontiguousarray(geo.x_m[self._sup_nodes], dtype=float)
        self._dof_map = {int(d): (i, a) for a in range(5) for i, d in enumerate(md.node_dof[:, a]) if d >= 0}
        self._no_records = _empty_records(self)  # what a run that records nothing passes
        self._settings = Settings(float(self.dropper_window_m), float(AHEAD_FRACTION * self.dropper_window_m),
                                  CHECK_EVERY, MAX_SKIP, float(WAKE_M), int(WAKE_SKIP), int(self.max_iter))
        self._no_extra = np.zeros(npan)

    def _pan_blocks(self) -> np.ndarray:
        """(n_pan_dof, 2): the first and one-past-last pantograph DOF of each DOF's pantograph (the
        pantographs' matrices are block-diagonal: the kernel multiplies only within a block)."""
        sy = self.system
        out = np.zeros((sy.n_dof - self.n_cat, 2), dtype=np.int64)
        for off, pg in zip(sy.pantograph_offsets, sy.pantographs):
            lo = off - self.n_cat
            out[lo:lo + pg.n_dof] = (lo, lo + pg.n_dof)
        return out

    def _blocks(self) -> tuple[np.ndarray, np.ndarray]:
        """Ranges of modes that are forced together ((n_b, 2) first, one past last) and the block
        of each contact-wire DOF type: the kernel skips a block until something forces it."""
        md = self.model
        nm = md.n_modes
        ranges = sorted({(int(md.type_m0[a]), int(md.type_m0[a] + md.type_width[a]))
                         for a in range(5) if md.type_width[a] > 0})
        out, k = [], 0
        for m0, m1 in ranges:
            if m0 > k:
                out.append((k, m0))  # modes no collector reaches (forced by droppers only)
            out.append((m0, m1))
            k = m1
        if k < nm:
            out.append((k, nm))
        blk = np.array(out, dtype=np.int64).reshape(-1, 2)
        type_blk = np.zeros(5, dtype=np.int64)
        for a in range(5):
            if md.type_width[a] > 0:
                type_blk[a] = int(np.flatnonzero(blk[:, 0] == md.type_m0[a])[0])
        return blk, type_blk

    def _dropper_x(self) -> np.ndarray:
        cat = self.system.catenary
        B = cat.dropper_B.tocsr()
        x_of = {}
        for i, x in enumerate(cat.geo.x_m):
            d = cat.free_index(("cw", i), "v")
            if d >= 0:
                x_of[d] = x
        out = np.zeros(B.shape[0])
        for r in range(B.shape[0]):
            cols = B.indices[B.indptr[r]:B.indptr[r + 1]]
            xs = [x_of[c] for c in cols if c in x_of]
            out[r] = xs[0] if xs else 0.0
        return out

    def _profile_grid(self) -> None:
        sy = self.system
        x = sy.catenary.geo.x_m
        self._px0 = float(x[0])
        if sy.profile is None:
            self._pvals = np.zeros(0)
            return
        grid = np.arange(x[0], x[-1] + PROFILE_STEP_M, PROFILE_STEP_M)
        try:
            vals = np.asarray(sy.profile(grid), dtype=float)
            if vals.shape != grid.shape:
                raise TypeError
        except (TypeError, ValueError):
            vals = np.array([sy.profile(float(g)) for g in grid])
        self._pvals = np.ascontiguousarray(vals)

    def set_surface_profile(self, profile) -> None:
        """Replace the running-surface profile (a callable x_m -> extra wire height in m, or None)
        of the system and the 5 mm table the kernel reads, keeping the modes, matrices and
        everything else; then back to the static initial state at t = 0, as :meth:`reset` (the
        contact reference depends on the profile under the collectors). The stepper then runs
        exactly as one built on a system with that profile."""
        if profile is not None and not callable(profile):
            raise ValueError(f"profile={profile!r}: must be None or a callable x_m -> height (m)")
        self.system.profile = profile
        self._profile_grid()
        self._cat = self._cat._replace(profile_m=self._pvals)
        self.reset()

    # ------------------------------------------------------------------ state
    @single_blas_thread
    def reset(self, speed_kmh: float | None = None) -> None:
        """Back to the static initial state at t = 0 (at a new speed if given)."""
        sy = self.system
        if speed_kmh is not None and speed_kmh != sy.speed_kmh:
            sy.set_speed(speed_kmh)
            check_time_step(sy, self.dt_s)
        u0 = sy.initial_state()
        md, n_cat = self.model, self.n_cat
        nm, npan, nc = md.n_modes, sy.n_dof - n_cat, len(sy.collectors)
        nd = md.phid.shape[0]
        self._f_const_p[:] = sy.f_const[n_cat:]
        p0 = u0[n_cat:].copy()
        lam_c = np.array([c.static_force_N for c in sy.collectors])
        lam_d = sy.initial_dropper_force.copy()
        act_d = sy.initial_dropper_active.copy()
        # static contact vectors at t = 0 (no state), their modal projections
        self._y_ref[:] = 0.0
        ents, phic, prows, offs = [], np.zeros((nc, nm)), [], []
        for j in range(nc):
            e_node, e_type, e_w = np.zeros(10, dtype=np.int64), np.zeros(10, dtype=np.int64), np.zeros(10)
            prow = np.zeros(self._wk.prow_all.shape[1])
            rows, normal = np.zeros_like(self._wk.rows), np.zeros(3)
            ne, off, _e, _xi, _h, code = kern.geometry(j, float(self._col_x0[j]), np.zeros(nm), p0, False, 0.0,
                                                        self._cat, self._mod, self._col, e_node, e_type, e_w, prow,
                                                        rows, normal, np.zeros_like(rows), np.full(5, -1.0))
            if code:
                raise SimulationError(_ERRORS[code], step=0, time_s=0.0)
            ents.append((e_node[:ne], e_type[:ne], e_w[:ne], normal[1]))
            for i in range(ne):
                w, m0 = md.row(int(e_node[i]), int(e_type[i]))
                phic[j, m0:m0 + w.size] += e_w[i] * w
            prows.append(prow)
            offs.append(off)
        f_m = -(lam_c @ phic + lam_d @ md.phid)
        q0 = np.where(md.omega2 > 0, f_m / np.where(md.omega2 > 0, md.omega2, 1.0), 0.0)
        # the penetration at t = 0 must carry the static force: choose each collector's reference
        for j, c in enumerate(sy.collectors):
            node, typ, w, ny = ents[j]
            s = phic[j] @ q0 + prows[j][:c.n_dof] @ p0[c.dof_offset - n_cat:c.dof_offset - n_cat + c.n_dof]
            for jj in range(nc):
                n2, t2, w2, _ = ents[jj]
                for a in range(node.size):
                    for b in range(n2.size):
                        r = kern.residual_entry(int(node[a]), int(typ[a]), int(n2[b]), int(t2[b]), md.R_node,
                                                int(md.reach_nodes))
                        s -= lam_c[jj] * w[a] * w2[b] * r
            for d in np.flatnonzero(lam_d):
                s -= lam_d[d] * float(w @ md.R_dr[d, node, typ])
            self._y_ref[j] = (c.static_force_N / c.k_c - (s + offs[j])) / ny
        fnl_p = np.zeros(npan)
        for j, c in enumerate(sy.collectors):
            o = c.dof_offset - n_cat
            fnl_p[o:o + c.n_dof] -= lam_c[j] * prows[j][:c.n_dof]
        self._lat_cache[:, 0] = -1.0  # no cached lateral rows of the old state
        self._q_pred[:] = 0.0  # blocks at rest are skipped by the kernel: no stale predictions there
        self._v_pred[:] = 0.0
        self._st = State(q0, np.zeros(nm), np.zeros(nm), p0, np.zeros(npan), np.zeros(npan), f_m.copy(), fnl_p,
                    np.zeros(npan), lam_c, lam_d, act_d.astype(np.bool_), np.zeros(nd, dtype=np.int64),
                    np.zeros(3, dtype=np.int64), np.zeros((nc, 3)), np.full(nd, np.nan),
                    np.zeros(nd, dtype=np.int64), self._live(q0, f_m))
        self.step_index = 0
        view = self.u
        for j, c in enumerate(sy.collectors):
            self._st.normal[j] = sy.contact_geometry(c, float(self._col_x0[j]), view).normal

    def _live(self, q0: np.ndarray, f_m: np.ndarray) -> np.ndarray:
        """Blocks of modes not at rest in the initial state."""
        blk = self._mod[-2]
        return np.array([bool(np.any(q0[a:b] != 0) or np.any(f_m[a:b] != 0)) for a, b in blk], dtype=np.bool_)

    @property
    def t_s(self) -> float:
        return self.step_index * self.dt_s

    @property
    def lam_c(self) -> np.ndarray:
        return self._st.lam_c

    @property
    def lam_d(self) -> np.ndarray:
        return self._st.lam_d

    @property
    def contact_normal(self) -> np.ndarray:
        """(n_collectors, 3): the unit surface normal at each contact in the current state, the
        direction of the contact force ``lam_c`` (its Y component gives the vertical force)."""
        return self._st.normal

    @property
    def iterations(self) -> int:
        """Active-set iterations of the last step (0 before the first)."""
        return int(self._st.counters[2])

    @property
    def slack_droppers(self) -> int:
        return int(self._st.act_d.sum())

    @property
    def missed_slack(self) -> int:
        """Droppers a check outside the watched window found slack after skipping checks (they may
        have slackened unwatched)."""
        return int(self._st.counters[1])

    @property
    def u(self):
        return _StateView(self, 0)

    @property
    def v(self):
        return _StateView(self, 1)

    @property
    def a(self):
        return _StateView(self, 2)

    # ------------------------------------------------------------------ stepping
    def _extra(self, extra_force) -> np.ndarray:
        if extra_force is None:
            return self._no_extra  # read only by the kernel
        f = np.asarray(extra_force, dtype=float)
        if f.shape != (self.system.n_dof,):
            raise ValueError(f"extra_force must have shape ({self.system.n_dof},), got {f.shape}")
        if f[: self.n_cat].any():
            raise ValueError("the modal solver takes extra forces on pantograph DOFs only")
        return np.ascontiguousarray(f[self.n_cat:])

    def integrate(self, duration_s: float, output_every: int = 1, progress=None) -> RawHistory:
        """Reset, then integrate for ``duration_s`` seconds recording every ``output_every``-th step
        (``progress(n)`` is called after each chunk of ``n`` steps)."""
        self.reset()
        system, dt_s = self.system, self.dt_s
        n_steps = int(round(duration_s / dt_s))
        n_out = n_steps // output_every + 1
        rec = _empty_records(self, n_out)
        # row 0: the initial state
        rec.t_s[0] = 0.0
        for j, c in enumerate(system.collectors):
            rec.collector_x_m[0, j] = self._col_x0[j]
            normal = self.contact_normal[j]
            lam = self.lam_c[j]
            rec.contact_force_N[0, j] = lam * normal[1]
            rec.contact_force_xyz_N[0, j] = lam * normal
            # friction along the sliding direction at rest: the train speed in the tangent plane
            rel = np.array([system.speed_m_s, 0.0, 0.0]) - system.speed_m_s * normal[0] * normal
            rec.contact_force_xyz_N[0, j] += (system.pantographs[c.pantograph].friction_coefficient * max(lam, 0.0)
                                              * rel / np.sqrt(rel @ rel + SLIP_REG_M_S**2))
            sensor = system.pantographs[c.pantograph].sensor_rows(c.index)
            q = self._st.p[c.dof_offset - self.n_cat:c.dof_offset - self.n_cat + c.n_dof]
            rec.collector_disp_m[0, j] = sensor[1] @ q
        rec.support_uplift_m[0] = self.catenary_value(system.catenary.support_uplift_dofs, 0)
        rec.slack_droppers[0] = self.slack_droppers
        chunk = max(output_every, (2000 // output_every) * output_every)
        done, k = 0, 1
        while done < n_steps:
            n = min(chunk, n_steps - done)
            k += self.run(n, None, rec, output_every, k) if n else 0
            # records are written at steps that are multiples of output_every (counted from t = 0)
            done += n
            if progress is not None:
                progress(n)
        _fill_supports(rec.t_s, rec.support_uplift_m)
        hist = RawHistory(t_s=rec.t_s, collector_x_m=rec.collector_x_m, contact_force_N=rec.contact_force_N,
                          collector_disp_m=rec.collector_disp_m,
                          collector_accel_ms2=rec.collector_accel_xyz_ms2[:, :, 1].copy(),
                          support_uplift_m=rec.support_uplift_m, slack_droppers=rec.slack_droppers,
                          active_set_iterations=rec.active_set_iterations,
                          contact_force_xyz_N=rec.contact_force_xyz_N,
                          collector_accel_xyz_ms2=rec.collector_accel_xyz_ms2)
        return hist

    def run(self, n_steps: int, extra_force=None, rec=None, record_every: int = 0, rec0: int = 0) -> int:
        """Advance ``n_steps`` (the same extra force on each); returns the records written."""
        if rec is None:
            rec = self._no_records  # nothing is written where nothing is recorded
            record_every = 0
        return self._run(n_steps, self._extra(extra_force), rec, record_every, rec0)

    def _run(self, n_steps: int, f_extra_p: np.ndarray, rec, record_every: int, rec0: int) -> int:
        if not _KERNEL_CALLED[0]:  # its first call in this process
            _KERNEL_CALLED[0] = True
            if getattr(kern.run_steps, "signatures", None) == []:  # (None: a plain function, no JIT)
                _announce_compilation()
        code, step, n_rec = _RUN_STEPS(
            int(n_steps), int(self.step_index), float(self.dt_s), float(self.system.speed_m_s), self._hht,
            self._settings, self._cat, self._mod, self._pan, self._col, self._st, self._wk, rec, f_extra_p,
            int(record_every), int(rec0))
        if code:
            self.step_index = step
            raise SimulationError(_ERRORS[code], step=step, time_s=step * self.dt_s)
        self.step_index += int(n_steps)
        return n_rec

    def step(self, extra_force=None) -> None:
        self.run(1, extra_force)

    def step_pantographs(self, force_N: np.ndarray) -> None:
        """:meth:`step` with an extra force on the pantographs' DOFs only (``force_N``: one entry
        per pantograph DOF, in the system's order after the catenary's): what the environments
        call, without a full-length vector to build and check."""
        f = np.ascontiguousarray(force_N, dtype=float)
        if f.shape != self._no_extra.shape:
            raise ValueError(f"force_N must have shape {self._no_extra.shape} (one entry per pantograph DOF), "
                             f"got {f.shape}")
        self._run(1, f, self._no_records, 0, 0)

    # ------------------------------------------------------------------ reading the state
    def _modal_acceleration(self) -> np.ndarray:
        """Modal accelerations from the equations of motion (the exact scheme does not carry them)."""
        st = self._st
        return st.fnl_m - self._cm * st.qd - self.model.omega2 * st.q

    def catenary_value(self, dofs, which: int) -> np.ndarray:
        """Displacement (0), velocity (1) or acceleration (2) of catenary DOFs from the modes
        (NaN for DOFs that are not the contact wire's)."""
        vec = self._modal_acceleration() if which == 2 and self.scheme == "exact" else (self._st.q, self._st.qd, self._st.qdd)[which]
        md = self.model
        out = np.full(len(dofs), np.nan)
        for i, d in enumerate(np.asarray(dofs, dtype=int)):
            na = self._dof_map.get(int(d))
            if na is not None:
                w, m0 = md.row(*na)
                out[i] = w @ vec[m0:m0 + w.size]
        return out


class _StateView:
    """Reads like the reference's full state vector for the pantograph and contact-wire DOFs."""

    def __init__(self, st: ModalStepper, which: int):
        self.st, self.which = st, which

    def __len__(self):
        return self.st.system.n_dof

    @property
    def shape(self):
        return (self.st.system.n_dof,)

    def __getitem__(self, key):
        st = self.st
        n_cat = st.n_cat
        pan = (st._st.p, st._st.pd, st._st.pdd)[self.which]
        if isinstance(key, slice):
            start, stop, step = key.indices(st.system.n_dof)
            if start >= n_cat and step == 1:
                return pan[start - n_cat:stop - n_cat]
            idx = np.arange(start, stop, step)
        else:
            idx = np.asarray(key)
        scalar = idx.ndim == 0
        idx = np.atleast_1d(idx).astype(int)
        out = np.empty(idx.size)
        is_pan = idx >= n_cat
        out[is_pan] = pan[idx[is_pan] - n_cat]
        if (~is_pan).any():
            out[~is_pan] = st.catenary_value(idx[~is_pan], self.which)
        return float(out[0]) if scalar else out

    def __array__(self, dtype=None, copy=None):
        full = self[np.arange(self.st.system.n_dof)]
        return full.astype(dtype) if dtype is not None else full


SUPPORT_EVERY_S = 5.0e-3


def _empty_records(st: "ModalStepper", n: int = 1):
    """Record arrays for n rows; supports farther than a span from every collector are
    evaluated every SUPPORT_EVERY_S only (see :func:`_fill_supports`)."""
    nc, n_sup = len(st.system.collectors), len(st._sup_nodes)
    every = np.array([max(1, int(round(SUPPORT_EVERY_S / st.dt_s)))], dtype=np.int64)
    return Records(np.zeros(n), np.zeros((n, nc)), np.zeros((n, nc)), np.zeros((n, nc, 3)), np.zeros((n, nc)),
                   np.zeros((n, nc, 3)), np.zeros((n, n_sup)), np.zeros(n, dtype=np.int64),
                   np.zeros(n, dtype=np.int64), st._sup_nodes, st._sup_x, every)


def _fill_supports(t_s: np.ndarray, uplift: np.ndarray) -> None:
    """Linear interpolation in time of the support uplifts the kernel skipped (NaN): a support
    away from the collectors moves slowly (its uplift there is a few mm at a few Hz)."""
    for k in range(uplift.shape[1]):
        col = uplift[:, k]
        bad = np.isnan(col)
        if bad.any():
            col[bad] = np.interp(t_s[bad], t_s[~bad], col[~bad])


def integrate_modal(system: CoupledSystem, duration_s: float, dt_s: float, alpha: float = -0.05,
                    output_every: int = 1, progress=None, **options) -> tuple[RawHistory, ModalStepper]:
    """Integrate from the static initial state for ``duration_s`` (see :class:`ModalStepper`)."""
    st = ModalStepper(system, dt_s, alpha, **options)
    return st.integrate(duration_s, output_every, progress), st

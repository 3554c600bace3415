"""Many copies of one modal system stepped in one compiled call (the batched environments).

Every copy is the same catenary and pantographs (one :class:`ModalStepper`'s ``Line``, ``Modes``,
``Pantographs``, ``Collectors``); what differs per copy is its :class:`~pcenv.solver.modal.structs.State`
and :class:`~pcenv.solver.modal.structs.Work` (stacked: every field has a leading copy axis), its
speed, step index, running-surface profile, constant pantograph forces (they follow the speed and
the uplift scale) and contact references (:class:`Copies`). :func:`run_batch` builds, for each copy,
the single-copy tuples of views into those stacks and calls the modal kernel's
:func:`~pcenv.solver.modal.kernel.run_steps` one solver step at a time: the physics is written
once, and a copy steps exactly as a :class:`ModalStepper` set up as that copy does.

A copy is set up by :meth:`ModalBatch.load` from a stepper just reset as that copy (reset is rare
and stays in Python). ``threads > 1`` splits the copies into contiguous chunks stepped by a pool of
threads (the kernel releases the GIL; the calling thread takes chunks too); the chunks touch disjoint
rows, so the result is the same.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numpy as np
from numba import njit

from pcenv.errors import SimulationError
from pcenv.solver.jit_cache import flush_if_changed
from pcenv.solver.modal import kernel as _kernel
from pcenv.solver.fastcall import FastCall
from pcenv.solver.modal.kernel import run_steps
from pcenv.solver.modal.ops import FM
from pcenv.solver.modal.structs import Collectors, Line, Pantographs, State, Work


class Copies(NamedTuple):
    """What differs between copies besides their State and Work (leading axis: the copy)."""

    speed_m_s: np.ndarray  # (B,)
    step: np.ndarray  # (B,) solver steps done (int64)
    profile_m: np.ndarray  # (B, n_grid) running-surface tables ...
    profile_n: np.ndarray  # (B,) ... and the points of each in use (0: no profile)
    f_const: np.ndarray  # (B, np_) constant pantograph forces
    y_ref: np.ndarray  # (B, nc) contact references


class Outputs(NamedTuple):
    """What a batched call returns per copy and solver step of the call."""

    code: np.ndarray  # (B,) error code of the call (0: fine)
    err_step: np.ndarray  # (B,) the step at which it occurred
    done: np.ndarray  # (B,) solver steps completed in the call
    lam_c: np.ndarray  # (B, n_sub, nc) contact forces (normal)
    normal_y: np.ndarray  # (B, n_sub, nc) the normals' vertical components
    p: np.ndarray  # (B, n_sub, np_) pantograph displacements, velocities, accelerations
    pd: np.ndarray
    pdd: np.ndarray


@njit(cache=True, fastmath=FM, _nrt=False, inline="always")
def _state(s, b):
    return State(s.q[b], s.qd[b], s.qdd[b], s.p[b], s.pd[b], s.pdd[b], s.fnl_m[b], s.fnl_p[b],
                 s.fex_p_prev[b], s.lam_c[b], s.lam_d[b], s.act_d[b], s.last_d[b], s.counters[b], s.normal[b],
                 s.rate_d[b], s.next_d[b], s.live[b])


@njit(cache=True, fastmath=FM, _nrt=False, inline="always")
def _work(w, b):
    return Work(w.phic[b], w.prow_all[b], w.ent_node[b], w.ent_type[b], w.ent_w[b], w.n_ent[b], w.offs[b],
                w.rows[b], w.normal[b], w.q_pred[b], w.p_pred[b], w.rhs_m[b], w.rhs_p[b], w.fex_p[b],
                w.cand[b], w.alist[b], w.s_pred[b], w.s_cur[b], w.G[b], w.kap[b], w.sig[b], w.o_all[b], w.act[b],
                w.act_new[b], w.seen[b], w.lam[b], w.lhs[b], w.bvec[b], w.x_all[b], w.v_pred[b], w.sm[b], w.gm[b],
                w.lat_c[b], w.ypan[b], w.yvel[b], w.pv_pred[b], w.f_n[b], w.f_k[b], w.look[b], w.look_s[b],
                w.look_sd[b], w.u_src[b], w.u_w[b], w.dn[b], w.f_on[b], w.f_h[b], w.fv_node[b], w.fv_type[b],
                w.fv_w[b], w.fv_n[b], w.vrow[b], w.phiv[b], w.yv[b], w.yvv[b], w.fidx[b],
                w.slide[b], w.grow[b], w.frow[b], w.g_node[b], w.g_type[b], w.g_w[b], w.g_n[b], w.phig[b],
                w.phif[b], w.g_blk[b])


@njit(cache=True, fastmath=FM, _nrt=False, nogil=True)
def run_batch(rows, n_sub, dt, hht, cfg, line, modes, pans, cols, states, works, copies, rec, f_extra, out):
    """Advance the copies ``rows`` by ``n_sub`` solver steps, the extra pantograph force of copy b
    in step s being ``f_extra[b, s]``; writes their rows of ``out`` (:class:`Outputs`) and advances
    ``copies.step``. A copy that fails stops there (its code and step in ``out``)."""
    for r in range(rows.shape[0]):
        b = rows[r]
        out.code[b] = 0
        out.done[b] = 0
        ln = Line(line.x_m, line.node_dof, line.nodal, line.span_m, line.n_spans, line.stagger_m, line.profile_x0_m,
                  line.profile_dx_m, copies.profile_m[b, :copies.profile_n[b]], line.wire_radius_m,
                  line.has_lateral, line.has_axial)
        pn = Pantographs(pans.exact, pans.Ap_inv, pans.Rup, pans.Rvp, pans.Rap, pans.Apt, copies.f_const[b],
                         pans.Phi, pans.G0, pans.G1, pans.MinvK, pans.MinvC, pans.Minv, pans.blk)
        cl = Collectors(cols.x0_m, cols.dof_off, cols.n_dof, cols.k_c, copies.y_ref[b], cols.mu, cols.tab_z0,
                        cols.tab_dz, cols.tab_nz, cols.tab_rows, cols.tab_n0, cols.tab_h, cols.sensor, cols.follow,
                        cols.tab_dN)
        st = _state(states, b)
        wk = _work(works, b)
        speed = copies.speed_m_s[b]
        for s in range(n_sub):
            code, step, _n = run_steps(1, copies.step[b], dt, speed, hht, cfg, ln, modes, pn, cl, st, wk, rec,
                                       f_extra[b, s], 0, 0)
            if code != 0:
                out.code[b] = code
                out.err_step[b] = step
                break
            copies.step[b] += 1
            out.done[b] += 1
            for j in range(st.lam_c.shape[0]):
                out.lam_c[b, s, j] = st.lam_c[j]
                out.normal_y[b, s, j] = st.normal[j, 1]
            for i in range(st.p.shape[0]):
                out.p[b, s, i] = st.p[i]
                out.pd[b, s, i] = st.pd[i]
                out.pdd[b, s, i] = st.pdd[i]
    return 0


flush_if_changed("modal_batch", [run_batch],
                 [__file__, _kernel.__file__, _kernel._ops.__file__, _kernel._ops._lanes.__file__,
                  _kernel._contact.__file__, _kernel._structs.__file__])


_RUN_BATCH = FastCall(run_batch)  # (the dispatcher's type resolution costs more than a small batch's step)

MIN_CHUNK = 4  # copies per hand-out where there are enough (a hand-out costs some 5-30 us)


def _share(pool, threads: int, tasks, call: FastCall = _RUN_BATCH) -> None:
    """Step the copies of ``tasks`` ((rows, kernel arguments) per batch) on ``threads`` threads
    (this one and ``threads - 1`` of ``pool``), each taking the next chunk of copies until none is
    left; the kernel releases the GIL while it runs. ``call``: :func:`run_batch` or a compiled
    function called as it is, with arguments after the kernel's (a whole control step)."""
    n_rows = sum(rows.size for rows, _ in tasks)
    chunks = []
    for rows, args in tasks:
        # guided: each hand-out a half of what is left per thread (at least MIN_CHUNK copies), so the
        # last hand-outs are small and the threads finish together (equal chunks left a thread idle
        # for most of a chunk at the end: 1.12-1.40 times one core's rate, against 1.49-1.61, N = 64)
        share = rows.size * threads / n_rows  # this batch's part of the threads (several batches: less)
        n_div = max(1, round(2 * share))  # hand-outs per what is left
        i = 0
        while i < rows.size:
            left = rows.size - i
            k = max(min(MIN_CHUNK, left), -(-left // n_div))
            chunks.append((rows[i:i + k], args))
            i += k
    # each batch's entry point resolved once per step, not per chunk: FastCall's fingerprint holds the
    # GIL (3-4 us a call, scripts/chunk_dispatch_cost.py) while the other thread may wait for it
    entries = {}
    for rows, args in tasks:
        if id(args) not in entries:
            entry = call.bound(args)
            if entry is None:  # (not called with these arguments yet: the first call resolves them)
                call(rows[:0], *args)
                entry = call.bound(args)
            entries[id(args)] = entry if entry is not None else call
    parts = iter([(r, a, entries[id(a)]) for r, a in chunks])
    lock = threading.Lock()

    def work():
        while True:
            with lock:
                item = next(parts, None)
            if item is None:
                return
            item[2](item[0], *item[1])

    helpers = [pool.submit(work) for _ in range(threads - 1)]
    work()
    for f in helpers:
        f.result()


def _stack(tup, n: int):
    """A named tuple of arrays with a leading axis of n copies of each field (zeros, same dtypes)."""
    return type(tup)(*(np.zeros((n,) + np.shape(x), dtype=np.asarray(x).dtype) for x in tup))


def _outputs(n: int, n_sub: int, nc: int, npan: int) -> Outputs:
    shape = (n, n_sub)
    return Outputs(np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64),
                   np.zeros(shape + (nc,)), np.zeros(shape + (nc,)), np.zeros(shape + (npan,)),
                   np.zeros(shape + (npan,)), np.zeros(shape + (npan,)))


class ModalBatch:
    """``n_copies`` slots for copies of ``stepper``'s system, each set up by :meth:`load` from a
    stepper reset as that copy (any stepper of the same system: its own state is not kept),
    stepped together by :meth:`run`. ``threads``: the copies of a call are split into that many
    chunks stepped in parallel (``pool``: a thread pool to use, shared between batches).
    ``out`` and ``f_extra`` may be given (shared by batches whose copies are disjoint)."""

    def __init__(self, stepper, n_copies: int, n_sub: int, threads: int = 1, pool=None, out=None, f_extra=None):
        if int(n_copies) < 1:
            raise ValueError(f"n_copies={n_copies!r}: must be an integer >= 1")
        if int(threads) < 1:
            raise ValueError(f"threads={threads!r}: must be an integer >= 1")
        self.n, self.n_sub, self.threads = int(n_copies), int(n_sub), min(int(threads), int(n_copies))
        self.proto = st = stepper
        self.dt_s = float(st.dt_s)
        self.states = _stack(st._st, self.n)
        self.works = _stack(st._wk, self.n)
        npan, nc = st._no_extra.size, st._st.lam_c.size
        # room for the prototype's running-surface table; :meth:`load` widens it to the stepper's
        # grid over the whole line (any episode's table) the first time a longer one comes
        x = st.system.catenary.geo.x_m
        dx = st._cat.profile_dx_m
        self._full_grid = max(st._cat.profile_m.size, np.arange(x[0], x[-1] + dx, dx).size)
        self.copies = Copies(np.zeros(self.n), np.zeros(self.n, dtype=np.int64),
                             np.zeros((self.n, st._cat.profile_m.size)),
                             np.zeros(self.n, dtype=np.int64), np.zeros((self.n, npan)), np.zeros((self.n, nc)))
        self.out = _outputs(self.n, self.n_sub, nc, npan) if out is None else out
        self.f_extra = np.zeros((self.n, self.n_sub, npan)) if f_extra is None else f_extra
        self._own_pool = pool is None and self.threads > 1
        self._pool = ThreadPoolExecutor(self.threads - 1) if self._own_pool else pool

    @property
    def nbytes(self) -> int:
        """Bytes held (states, work, per-copy data, outputs, forces)."""
        arrays = [*self.states, *self.works, *self.copies, *self.out, self.f_extra]
        return int(sum(a.nbytes for a in arrays))

    def load(self, b: int, stepper) -> None:
        """Copy ``stepper``'s state (just reset as copy ``b``: its speed, uplift, surface) into slot b."""
        st = stepper
        if st is not self.proto and st.model.key != self.proto.model.key:
            raise ValueError("ModalBatch.load: the stepper's catenary is not the batch's")
        for dst, src in zip(self.states, st._st):
            dst[b] = src
        for dst, src in zip(self.works, st._wk):
            dst[b] = src
        c = self.copies
        c.speed_m_s[b] = st.system.speed_m_s
        c.step[b] = st.step_index
        prof = st._cat.profile_m
        if prof.size > c.profile_m.shape[1]:
            if prof.size > self._full_grid:
                raise ValueError(f"ModalBatch.load: a profile of {prof.size} points; the line's grid has "
                                 f"{self._full_grid}")
            wider = np.zeros((self.n, self._full_grid))
            wider[:, :c.profile_m.shape[1]] = c.profile_m
            self.copies = c = c._replace(profile_m=wider)
        c.profile_m[b, :prof.size] = prof
        c.profile_n[b] = prof.size
        c.f_const[b] = st._pan.f_const
        c.y_ref[b] = st._col.y_ref

    def run(self, rows, call: FastCall = _RUN_BATCH, extra: tuple = ()) -> Outputs:
        """One call: the copies ``rows`` (slot indices) advance ``n_sub`` solver steps under
        ``self.f_extra`` (slots, n_sub, pantograph DOFs: fill it before). Failures are reported
        in the outputs (``code``, ``err_step``), not raised: the other copies go on. ``call`` and
        ``extra``: another compiled function that calls :func:`run_batch` with the same first
        arguments, and its arguments after them (``pcenv.envs.fused_step``)."""
        rows = np.ascontiguousarray(rows, dtype=np.int64)
        args = self._args() + tuple(extra)
        if self._pool is None or self.threads == 1 or rows.size < 2:
            call(rows, *args)
        else:
            _share(self._pool, self.threads, [(rows, args)], call)
        self._finish(rows)
        return self.out

    def _args(self) -> tuple:
        """The kernel's arguments after the rows."""
        st = self.proto
        return (self.n_sub, self.dt_s, st._hht, st._settings, st._cat, st._mod, st._pan, st._col, self.states,
                self.works, self.copies, st._no_records, self.f_extra, self.out)

    def _finish(self, rows: np.ndarray) -> None:
        failed = rows[self.out.code[rows] != 0]
        if failed.size:  # (as a stepper's step index after a failed step: the step that failed)
            self.copies.step[failed] = self.out.err_step[failed]

    def error(self, b: int) -> SimulationError:
        """The error of copy b's failed call, as its stepper raises it."""
        from pcenv.solver.modal.stepper import _ERRORS

        step = int(self.out.err_step[b])
        return SimulationError(_ERRORS[int(self.out.code[b])], step=step, time_s=step * self.dt_s)

    def close(self) -> None:
        if self._own_pool and self._pool is not None:
            self._pool.shutdown(wait=True)
        self._pool = None


class GroupedBatch:
    """Copies of several systems of one layout (the same pantographs; e.g. one catenary per
    tension): a :class:`ModalBatch` per system key, each copy in the one it was last loaded
    into; one :meth:`run` steps them all. The batches share the outputs, the forces and the
    thread pool."""

    def __init__(self, n_copies: int, n_sub: int, threads: int = 1, max_groups: int = 4):
        self.n, self.n_sub, self.threads, self.max_groups = int(n_copies), int(n_sub), int(threads), int(max_groups)
        self.batches: dict = {}
        self.group = [None] * self.n  # each copy's key
        self._gid = np.full(self.n, -1, dtype=np.int64)  # ... and its batch's place in ``batches``
        self.step = np.zeros(self.n, dtype=np.int64)
        self.out = self.f_extra = None
        self._pool = ThreadPoolExecutor(self.threads - 1) if self.threads > 1 else None

    def load(self, b: int, key, stepper) -> None:
        batch = self.batches.get(key)
        if batch is None:
            if len(self.batches) >= self.max_groups:
                raise ValueError(f"more than {self.max_groups} systems (groups of copies) in one batch: {key!r} "
                                 f"would be the {len(self.batches) + 1}th")
            if self.out is None:
                npan, nc = stepper._no_extra.size, stepper._st.lam_c.size
                self.out = _outputs(self.n, self.n_sub, nc, npan)
                self.f_extra = np.zeros((self.n, self.n_sub, npan))
            batch = ModalBatch(stepper, self.n, self.n_sub, self.threads, self._pool, self.out, self.f_extra)
            self.batches[key] = batch
        batch.load(b, stepper)
        self.group[b] = key
        self._gid[b] = list(self.batches).index(key)
        self.step[b] = batch.copies.step[b]
        self.dt_s = batch.dt_s

    def batch_of(self, b: int) -> ModalBatch:
        return self.batches[self.group[b]]

    def run(self, rows: np.ndarray, call: FastCall = _RUN_BATCH, extra: tuple = ()) -> Outputs:
        """Step the copies ``rows`` (each in its group's batch); ``call``, ``extra``: as ModalBatch.run."""
        rows = np.ascontiguousarray(rows, dtype=np.int64)
        extra = tuple(extra)
        if len(self.batches) == 1:
            batch = next(iter(self.batches.values()))
            batch.run(rows, call, extra)
            self.step[rows] = batch.copies.step[rows]
            return self.out
        tasks = []
        for g, batch in enumerate(self.batches.values()):
            mine = rows[self._gid[rows] == g]
            if mine.size:
                tasks.append((batch, mine))
        if self._pool is None or sum(m.size for _, m in tasks) < 2:
            for batch, mine in tasks:
                call(mine, *batch._args(), *extra)
        else:  # every group's copies in one hand-out: one meeting of the threads per step
            _share(self._pool, self.threads, [(mine, batch._args() + extra) for batch, mine in tasks], call)
        for batch, mine in tasks:
            batch._finish(mine)
            self.step[mine] = batch.copies.step[mine]
        return self.out

    def state(self, name: str, rows: np.ndarray) -> np.ndarray:
        """Field ``name`` of the copies' states (pantograph or collector fields, alike in all groups)."""
        if len(self.batches) == 1:
            return getattr(next(iter(self.batches.values())).states, name)[rows]
        return np.stack([getattr(self.batch_of(b).states, name)[b] for b in rows.tolist()])

    def error(self, b: int) -> SimulationError:
        return self.batch_of(b).error(b)

    @property
    def nbytes(self) -> int:
        """Bytes held: every group's states, work and per-copy data, the shared outputs and forces."""
        own = sum(a.nbytes for batch in self.batches.values() for a in (*batch.states, *batch.works, *batch.copies))
        shared = sum(a.nbytes for a in (*self.out, self.f_extra)) if self.out is not None else 0
        return int(own + shared)

    def close(self) -> None:
        for batch in self.batches.values():
            batch.close()
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

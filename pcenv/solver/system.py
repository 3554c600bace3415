"""The coupled catenary-pantograph system: block matrices, interfaces, initial state.

Global DOFs: the catenary's free DOFs first, then each pantograph's. Interfaces are
the droppers (fixed vectors) and the collectors' contacts (vectors that move with
the train). Everything here is solver-independent.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from pcenv.catenary.model import CatenaryModel
from pcenv.errors import ConfigError
from pcenv.numerics.active_set import solve_active_set
from pcenv.numerics.linalg import SPDFactor
from pcenv.pantograph.base import Pantograph


@dataclass
class Collector:
    pantograph: int
    index: int  # within its pantograph
    dof_offset: int  # first global DOF of its pantograph
    n_dof: int  # DOFs of its pantograph
    offset_m: float  # ahead of the pantograph's reference position
    k_c: float
    static_force_N: float
    share: float  # of the pantograph's uplift carried at rest
    number: int = 0  # its index in CoupledSystem.collectors


class CoupledSystem:
    """Matrices and interface data of catenary + pantographs moving at one speed."""

    def __init__(self, catenary: CatenaryModel, pantographs: list[Pantograph], speed_kmh: float,
                 start_positions_m: list[float], profile=None):
        self.catenary = catenary
        self.pantographs = pantographs
        self.speed_kmh = speed_kmh
        self.speed_m_s = speed_kmh / 3.6
        self.start_positions_m = np.asarray(start_positions_m, dtype=float)
        self.profile = profile  # callable x_m -> extra wire height (m), or None
        nc = catenary.n_dof
        blocks_M, blocks_C, blocks_K = [catenary.M], [catenary.C], [catenary.K]
        self.pantograph_offsets: list[int] = []
        off = nc
        self.collectors: list[Collector] = []
        f_const = [np.zeros(nc)]
        for i, pg in enumerate(pantographs):
            self.pantograph_offsets.append(off)
            blocks_M.append(sp.csr_matrix(pg.mass))
            blocks_C.append(sp.csr_matrix(pg.damping))
            blocks_K.append(sp.csr_matrix(pg.stiffness))
            shares = pg.static_shares()
            for j in range(pg.n_collectors):
                self.collectors.append(Collector(i, j, off, pg.n_dof, float(pg.collector_offsets_m[j]),
                                                 pg.collector_stiffness_N_m(j), 0.0, float(shares[j]),
                                                 len(self.collectors)))
            off += pg.n_dof
        self.n_dof = off
        self.M = sp.block_diag(blocks_M, format="csr")
        self.C = sp.block_diag(blocks_C, format="csr")
        self.K = sp.block_diag(blocks_K, format="csr")
        self.set_speed(speed_kmh)
        B = catenary.dropper_B
        self.dropper_B = sp.hstack([B, sp.csr_matrix((B.shape[0], off - nc))], format="csr")
        self.dropper_kappa = -catenary.dropper_k
        self.dropper_offset = catenary.dropper_preload_N / catenary.dropper_k
        self._y_ref = np.zeros(len(self.collectors))
        self._static_factor = None

    def set_speed(self, speed_kmh: float) -> None:
        """Change the train speed: the uplift (static + aerodynamic) and the static forces follow.

        Call ``initial_state()`` afterwards: the starting equilibrium depends on the uplift.
        """
        self.speed_kmh = float(speed_kmh)
        self.speed_m_s = self.speed_kmh / 3.6
        f = np.zeros(self.n_dof)
        for c in self.collectors:
            pg = self.pantographs[c.pantograph]
            uplift = pg.uplift_N(self.speed_kmh)
            if uplift <= 0:
                raise ConfigError("pantograph.static_uplift_N", uplift,
                                  f"static plus aerodynamic uplift at {speed_kmh} km/h must be positive")
            c.static_force_N = uplift * c.share
            geo = self.contact_geometry(c, self.collector_x(c, 0.0))
            f[c.dof_offset:c.dof_offset + c.n_dof] += c.static_force_N * (geo.normal @ geo.rows)
        self.f_const = f

    def collector_x(self, c: Collector, t_s: float) -> float:
        return self.start_positions_m[c.pantograph] + self.speed_m_s * t_s + c.offset_m

    def wire_height_m(self, x_m: float) -> float:
        h = self.catenary.wire_point(x_m).height_m
        return h + (self.profile(x_m) if self.profile is not None else 0.0)

    def contact_vector(self, j: int, x_m: float, u: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float]:
        """Collector j at wire position x: sparse b (dofs, weights) with b @ u = the approach of the
        collector's surface to the wire along the contact normal, and the gap offset (penetration =
        b @ u + offset, exact in state u and linear about it). The contact force acts along the
        normal: -lam * b on the system."""
        k = self.contact(j, x_m, u)
        return k.dofs, k.weights, k.offset

    def contact(self, j: int, x_m: float, u: np.ndarray | None = None) -> Contact:
        """Collector j's contact at wire position x in state u, evaluated once for every use in a
        step (:meth:`contact_vector`, :meth:`follower_rows`, :meth:`sliding_vector`)."""
        wp = self.catenary.wire_point(x_m)
        # in state u the surface point follows the relative lateral motion of wire and strip
        # (explicitly: u is the state at the start of the step)
        geo, lateral, dz = self._contact_point(j, x_m, u, wp)
        dofs, w, off = self._approach(j, geo, x_m, wp, u, dz)
        return Contact(wp, geo, lateral, dz, dofs, w, off)

    def _approach(self, j: int, geo, x_m: float, wp, u: np.ndarray | None, dz: float = 0.0):
        c = self.collectors[j]
        n = geo.normal
        dofs, w = self._row(c, n, geo, wp, always_vertical=True, axes=(1, 2, 0))
        # the wire is a cylinder of radius r touching the surface: the penetration is
        # r - n . (wire centre - surface point). Vertically the two differ by the reference heights
        # and the displacements; laterally the point lies under the wire (the relative lateral
        # displacement, in b @ u, is taken back out) or dz beside it at the closest point
        r = self.catenary.params.contact_wire.radius_m
        offset = n[1] * (self._y_ref[j] + geo.height_m - self.wire_height_m(x_m)) + r
        if n[2] != 0.0 and u is not None:
            q = u[c.dof_offset:c.dof_offset + c.n_dof]
            rel = geo.rows[2] @ q - (wp.weights_w @ u[wp.dofs_w] if wp.dofs_w.size else 0.0)
            offset += n[2] * (dz - rel)
        return dofs, w, offset

    @staticmethod
    def _row(c: Collector, e: np.ndarray, geo, wp, always_vertical: bool = False, axes=(0, 1, 2)):
        """Sparse row (dofs, weights) of e . (dP - dW): the strip's surface point minus the wire's
        point along the direction e (the wire's DOFs of an axis only where e has a part on it),
        the wire's axes in the order ``axes``."""
        row = e @ geo.rows
        nz = np.flatnonzero(row)
        dofs, w = [nz + c.dof_offset], [row[nz]]
        for axis in axes:
            d, wt = _wire_axis(wp, axis)
            if d.size and (e[axis] != 0.0 or (axis == 1 and always_vertical)):
                dofs.append(d)
                w.append(-e[axis] * wt)
        return np.concatenate(dofs), np.concatenate(w)

    def _lateral(self, c: Collector, x_m: float, u: np.ndarray, wp) -> float:
        """Where the wire lies across collector c's strip in state u: its stagger moved by the
        relative lateral motion of wire and strip."""
        pg = self.pantographs[c.pantograph]
        q = u[c.dof_offset:c.dof_offset + c.n_dof]
        lateral = float(self.catenary.geo.stagger_m(x_m))
        if wp.dofs_w.size:
            lateral += float(wp.weights_w @ u[wp.dofs_w])
        return lateral - float(pg.contact_geometry(c.index, lateral).rows[2] @ q)

    def _contact_point(self, j: int, x_m: float, u: np.ndarray | None, wp):
        """(geometry, dz) of collector j's contact point in state u; dz its lateral distance from
        the point under the wire.

        With the undeformed normal the point lies under the wire. With the deformed normal the
        wire (a cylinder along X) touches the deformed strip where the surface's normal in the
        Y-Z plane points at the wire's centre: from the point under the wire it moves by
        -h n_z (h = r - penetration, the distance to the centre). The force acts along that
        in-plane normal: a cylinder's contact force is perpendicular to its axis, so the strip's
        pitch (the normal's X part) moves the contact across the strip's width but does not turn
        the force. At that point the force is the gradient of the penalty potential (the gap is
        stationary in the point's position), which keeps the step conservative."""
        c = self.collectors[j]
        pg = self.pantographs[c.pantograph]
        if u is None:
            lateral = float(self.catenary.geo.stagger_m(x_m))
            return pg.contact_geometry(c.index, lateral), lateral, 0.0
        lateral = self._lateral(c, x_m, u, wp)
        if not pg.deformed_normal:
            return pg.contact_geometry(c.index, lateral), lateral, 0.0
        q = u[c.dof_offset:c.dof_offset + c.n_dof]
        geo = _in_plane(pg.contact_geometry(c.index, lateral, q))
        d, w, off = self._approach(j, geo, x_m, wp, u)
        h = self.catenary.params.contact_wire.radius_m - (w @ u[d] + off)
        dz = -h * geo.normal[2]
        return _in_plane(pg.contact_geometry(c.index, lateral + dz, q)), lateral, dz

    def contact_geometry(self, c: Collector, x_m: float, u: np.ndarray | None = None, wp=None):
        """Collector c's surface where it meets the wire at x: at the wire's stagger, moved by the
        relative lateral motion of wire and strip in state ``u`` (none when u is None).

        The normal is the undeformed surface's at that point unless the pantograph asks for the
        deformed one (pantograph.contact_normal). The deformed normal fed back one step late is
        unstable (on en50318 at 300 km/h, hybrid: 127 N std and 45 % loss against 37 N and none);
        a solver that uses it carries its tangent in the step (:meth:`follower_rows`)."""
        wp = wp if wp is not None else self.catenary.wire_point(x_m)
        return self._contact_point(c.number, x_m, u, wp)[0]

    @property
    def has_follower(self) -> bool:
        """Whether any pantograph's contact follows the deformed surface normal."""
        return any(pg.deformed_normal for pg in self.pantographs)

    def follower_rows(self, j: int, x_m: float | None, u: np.ndarray,
                      contact: Contact | None = None) -> tuple[np.ndarray, np.ndarray, float]:
        """The follower contact's geometric stiffness for collector j in state u, factored for the
        step: ``(cols, V, h)`` with ``K_g = lam V^T S V`` on the DOFs ``cols``, ``V`` (2, len(cols)),
        ``S = [[0, -1], [-1, h]]`` and h the distance from the contact point to the wire's centre
        (the wire's radius less the penetration).

        The penalty force along the in-plane normal n(q) derives from k_c (r - h)^2 / 2 with
        h = n(q) . (W - P) (W the wire's centre, P the contact point; docs/pantographs.md). Its
        Hessian, with t = e_x x n the surface's tangent in the Y-Z plane, is
        -a^T d - d^T a + h d^T d with a = t . d(W - P)/du (the relative motion along the surface)
        and d = t . dN (the normal's turn with the strip's deformation, dN of
        :meth:`Pantograph.surface_point`). ``contact``: :meth:`contact` in this state, if at hand (x_m is then not used)."""
        c = self.collectors[j]
        pg = self.pantographs[c.pantograph]
        k = contact if contact is not None else self.contact(j, x_m, u)
        wp, geo = k.wp, k.geo
        h = self.catenary.params.contact_wire.radius_m - (k.weights @ u[k.dofs] + k.offset)
        _, _, dN, _ = pg.surface_point(c.index, k.lateral_m + k.dz_m)
        n = geo.normal
        t = np.array([0.0, -n[2], n[1]])  # e_x x n
        cols = [wp.dofs_v, wp.dofs_w, np.arange(c.dof_offset, c.dof_offset + c.n_dof)]
        V = np.zeros((2, sum(a.size for a in cols)))
        nv, nw = wp.dofs_v.size, wp.dofs_w.size
        V[0, :nv] = t[1] * wp.weights_v
        V[0, nv:nv + nw] = t[2] * wp.weights_w
        V[0, nv + nw:] = -t @ geo.rows
        V[1, nv + nw:] = t @ dN
        return np.concatenate(cols), V, h

    def sliding_vector(self, j: int, x_m: float | None, u: np.ndarray, v: np.ndarray,
                       contact: Contact | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Collector j's friction direction as a sparse row g (dofs, weights): the friction force on
        the system is -mu lam g, backward on the strip and forward on the wire along their relative
        sliding velocity in state (u, v). ``contact``: :meth:`contact` in state u, if at hand (x_m is then not used).

        The strip's material point at the contact moves at the train speed along X plus its own
        vibration (its rows times the velocity); the wire's point at its vibration. Their relative
        velocity, in the contact's tangent plane, gives the direction e (regularised Coulomb: over
        sqrt(|v_t|^2 + SLIP_REG_M_S^2)), so lateral vibration tilts it; the contact point's sweep
        across the strip with the stagger is not sliding of material and adds nothing."""
        c = self.collectors[j]
        k = contact if contact is not None else self.contact(j, x_m, u)
        return self._row(c, self._sliding_direction(c, k.geo, k.wp, v), k.geo, k.wp)

    def sliding_direction(self, j: int, x_m: float, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(3,) the regularised direction e of :meth:`sliding_vector`: friction pulls the wire along
        +mu lam e and the strip along -mu lam e."""
        c = self.collectors[j]
        wp = self.catenary.wire_point(x_m)
        return self._sliding_direction(c, self.contact_geometry(c, x_m, u, wp), wp, v)

    def _sliding_direction(self, c: Collector, geo, wp, v: np.ndarray) -> np.ndarray:
        n = geo.normal
        q_dot = v[c.dof_offset:c.dof_offset + c.n_dof]
        rel = geo.rows @ q_dot
        rel[0] += self.speed_m_s
        for axis in range(3):
            d, w = _wire_axis(wp, axis)
            if d.size:
                rel[axis] -= w @ v[d]
        rel -= (n @ rel) * n
        return rel / np.sqrt(rel @ rel + SLIP_REG_M_S**2)

    # ----------------------------------------------------------------- statics
    def initial_state(self) -> np.ndarray:
        """Catenary pressed by the static uplift of every collector (slack droppers solved)."""
        nc = self.catenary.n_dof
        f = np.zeros(self.n_dof)
        points = []
        for j, c in enumerate(self.collectors):
            x = self.collector_x(c, 0.0)
            wp = self.catenary.wire_point(x)
            dofs, w, _ = self.contact_vector(j, x)
            wire = dofs < self.catenary.n_dof
            np.add.at(f, dofs[wire], -c.static_force_N * w[wire])  # the force -lam b on the wire
            points.append(wp)
        if self._static_factor is None:
            lu = SPDFactor(self.catenary.K)
            Z = lu.solve(self.catenary.dropper_B.toarray().T)  # (nc, nd)
            self._static_factor = (lu, Z, self.catenary.dropper_B @ Z)
        lu, Z, G = self._static_factor
        u_lin = lu.solve(f[:nc])
        s_pred = self.catenary.dropper_B @ u_lin
        active = np.zeros(len(s_pred), dtype=bool)
        lam, active, _ = solve_active_set(s_pred, G, self.dropper_kappa, self.dropper_offset,
                                          -np.ones_like(s_pred), 1.0, active)
        u = np.zeros(self.n_dof)
        u[:nc] = u_lin - Z @ lam
        for i, (c, wp) in enumerate(zip(self.collectors, points)):
            x = self.collector_x(c, 0.0)
            geo = self.contact_geometry(c, x)
            self._y_ref[i] = 0.0
            dofs, w, off = self.contact_vector(i, x)
            # choose the reference so that the penetration at t = 0 carries the static force
            self._y_ref[i] = (c.static_force_N / c.k_c - (w @ u[dofs] + off)) / geo.normal[1]
        self.initial_dropper_force = lam
        self.initial_dropper_active = active
        return u


SLIP_REG_M_S = 1.0e-3  # regularisation of the sliding direction near zero slip (m/s)


class Contact(NamedTuple):
    """One collector's contact in one state (:meth:`CoupledSystem.contact`)."""

    wp: object  # the wire point (pcenv.catenary.model)
    geo: object  # the surface's ContactGeometry there
    lateral_m: float  # where the wire lies across the strip
    dz_m: float  # the closest point's lateral distance from there
    dofs: np.ndarray  # b: the approach row's DOFs ...
    weights: np.ndarray  # ... and weights
    offset: float  # penetration = b @ u + offset


def _wire_axis(wp, axis: int):
    """(dofs, weights) of the wire point's displacement along X (0), Y (1) or Z (2)."""
    return ((wp.dofs_u, wp.weights_u), (wp.dofs_v, wp.weights_v), (wp.dofs_w, wp.weights_w))[axis]


def _in_plane(geo):
    """The geometry with its normal's X part removed (renormalised): the force of a wire along X."""
    n = geo.normal.copy()
    n[0] = 0.0
    return dataclasses.replace(geo, normal=n / np.linalg.norm(n))


def check_time_step(system: CoupledSystem, dt_s: float) -> None:
    """The contact point may cross at most one element per step."""
    h_min = float(np.min(np.diff(system.catenary.geo.x_m)))
    if system.speed_m_s * dt_s > h_min:
        raise ConfigError(
            "solver.dt_s", dt_s,
            f"too large: at {system.speed_kmh:g} km/h the contact point would cross more than one "
            f"element ({h_min:.3g} m) per step; use dt_s <= {h_min / system.speed_m_s:.3g} s",
        )

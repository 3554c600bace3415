"""The coupled catenary-pantograph system: block matrices, interfaces, initial state.

Global DOFs: the catenary's free DOFs first, then each pantograph's. Interfaces are
the droppers (fixed vectors) and the collectors' contacts (vectors that move with
the train). Everything here is solver-independent.
"""

from __future__ import annotations

from dataclasses import dataclass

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
                                                 pg.contact_stiffness_N_m, 0.0, float(shares[j])))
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
        collector's surface to the wire along the surface normal, and the gap offset (penetration =
        b @ u + offset). The contact force acts along the normal: -lam * b on the system."""
        c = self.collectors[j]
        wp = self.catenary.wire_point(x_m)
        # in state u the surface point follows the relative lateral motion of wire and strip
        # (explicitly: u is the state at the start of the step)
        geo = self.contact_geometry(c, x_m, u, wp)
        n = geo.normal
        row = n @ geo.rows
        nz = np.flatnonzero(row)
        dofs = [nz + c.dof_offset, wp.dofs_v]
        w = [row[nz], -n[1] * wp.weights_v]
        if abs(n[2]) > 0 and wp.dofs_w.size:
            dofs.append(wp.dofs_w)
            w.append(-n[2] * wp.weights_w)
        if abs(n[0]) > 0 and wp.dofs_u.size:
            dofs.append(wp.dofs_u)
            w.append(-n[0] * wp.weights_u)
        # the wire is a cylinder of radius r touching the surface plane: the penetration is
        # r - n . (wire centre - surface point); the centre and the point share the lateral position
        r = self.catenary.params.contact_wire.radius_m
        offset = n[1] * (self._y_ref[j] + geo.height_m - self.wire_height_m(x_m)) + r
        return np.concatenate(dofs), np.concatenate(w), offset

    def contact_geometry(self, c: Collector, x_m: float, u: np.ndarray | None = None, wp=None):
        """Collector c's surface where the wire at x meets it: at the wire's stagger, moved by the
        relative lateral motion of wire and strip in state ``u`` (none when u is None)."""
        pg = self.pantographs[c.pantograph]
        lateral = float(self.catenary.geo.stagger_m(x_m))
        if u is None:
            return pg.contact_geometry(c.index, lateral)
        q = u[c.dof_offset:c.dof_offset + c.n_dof]
        wp = wp if wp is not None else self.catenary.wire_point(x_m)
        if wp.dofs_w.size:
            lateral += float(wp.weights_w @ u[wp.dofs_w])
        lateral -= float(pg.contact_geometry(c.index, lateral).rows[2] @ q)
        # The normal is the undeformed surface's at that point. Feeding the strip's deformed
        # normal back (a follower force, explicit by one step) is unstable: on en50318 at
        # 300 km/h with the hybrid strips it gave a force std of 123 N and 45 % contact loss
        # against 37 N and none without it (docs/pantographs.md).
        return pg.contact_geometry(c.index, lateral)

    def friction_force(self, j: int, x_m: float, normal_force_N: float, u: np.ndarray | None = None) -> np.ndarray:
        """Sliding friction mu * F_n along X: forward on the wire, backward on the collector."""
        c = self.collectors[j]
        mu = self.pantographs[c.pantograph].friction_coefficient
        f = np.zeros(self.n_dof)
        if mu == 0.0 or normal_force_N <= 0.0:
            return f
        wp = self.catenary.wire_point(x_m)
        f[wp.dofs_u] += mu * normal_force_N * wp.weights_u
        geo = self.contact_geometry(c, x_m, u, wp)
        f[c.dof_offset:c.dof_offset + c.n_dof] -= mu * normal_force_N * geo.rows[0]
        return f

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


def check_time_step(system: CoupledSystem, dt_s: float) -> None:
    """The contact point may cross at most one element per step."""
    h_min = float(np.min(np.diff(system.catenary.geo.x_m)))
    if system.speed_m_s * dt_s > h_min:
        raise ConfigError(
            "solver.dt_s", dt_s,
            f"too large: at {system.speed_kmh:g} km/h the contact point would cross more than one "
            f"element ({h_min:.3g} m) per step; use dt_s <= {h_min / system.speed_m_s:.3g} s",
        )

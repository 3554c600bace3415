"""The rigid pantograph: two rigid collector strips on suspensions over a frame chain.

DOFs: for each strip (front first) its bounce y, roll theta (about X, + raises the +Z
end), longitudinal x and lateral z, then the frame masses (upper frame first). Each strip
sits on two springs at +/- ``suspension_half_track_m`` over the upper frame, so its bounce
stiffness is the suspension stiffness and its roll stiffness the suspension stiffness times
the half track squared; along X and Z it is held by its guidance (``longitudinal_stiffness_N_m``,
``lateral_stiffness_N_m``, to the pan-head, which is guided: to ground), as the flexible
strips are by their mounts, so friction and lateral forces move it and X and Z accelerations
mean the same in both models. The wire touches a strip at the wire's lateral position z,
where the strip's surface moves by y + z theta (point, line-to-line contact); the strip's
lateral translation moves that point across the strip.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from pcenv.pantograph.base import ContactGeometry, Pantograph

if TYPE_CHECKING:
    from pcenv.config.schema import RigidPantographParams
from pcenv.pantograph.lumped import LumpedPantograph


class RigidPantograph(Pantograph):
    N_STRIPS = 2
    DOF_PER_STRIP = 4  # y, theta, x, z

    def __init__(self, params: RigidPantographParams):
        self.params = p = params
        self.name = p.name
        self.contact_stiffness_N_m = p.contact_stiffness_N_m
        self.friction_coefficient = p.friction_coefficient
        self.deformed_normal = p.contact_normal == "deformed"
        nf = len(p.frame_masses_kg)
        ns, m = self.N_STRIPS, self.DOF_PER_STRIP
        n = m * ns + nf
        M = np.zeros((n, n))
        K = np.zeros((n, n))
        C = np.zeros((n, n))
        upper = m * ns
        d2 = p.suspension_half_track_m**2
        for j in range(ns):
            y, th, x, z = m * j, m * j + 1, m * j + 2, m * j + 3
            M[y, y] = M[x, x] = M[z, z] = p.strip_mass_kg
            M[th, th] = p.strip_roll_inertia_kg_m2
            for mat, k in ((K, p.suspension_stiffness_N_m), (C, p.suspension_damping_Ns_m)):
                mat[y, y] += k
                mat[upper, upper] += k
                mat[y, upper] -= k
                mat[upper, y] -= k
                mat[th, th] += k * d2
            K[x, x] += p.longitudinal_stiffness_N_m
            K[z, z] += p.lateral_stiffness_N_m
        frame = slice(upper, n)
        M[frame, frame] += np.diag(p.frame_masses_kg)
        K[frame, frame] += LumpedPantograph._chain(np.asarray(p.frame_stiffness_N_m), nf)
        C[frame, frame] += LumpedPantograph._chain(np.asarray(p.frame_damping_Ns_m), nf)
        self._M, self._K, self._C = M, K, C
        self._up = np.zeros(n)
        self._up[upper + (p.uplift_on % nf)] = 1.0
        self._width_points(p.contact_width_points, p.contact_width_m)  # contacts across each strip's width
        half = p.strip_spacing_m / 2
        self._offsets = self._strip_offsets([half, -half])

    @property
    def contact_rows(self) -> np.ndarray:
        """Rows at the strip centres (z = 0)."""
        return np.stack([self.contact_row(j, 0.0) for j in range(self.N_STRIPS * self._nw)])

    def contact_row(self, j: int, lateral_m: float) -> np.ndarray:
        """Collector j's vertical motion: its strip's bounce and roll (a rigid strip does not pitch, so
        a point across its width moves as the centre line)."""
        row = np.zeros(self.n_dof)
        i = self.DOF_PER_STRIP * self.strip_of(j)
        row[i] = 1.0
        row[i + 1] = lateral_m
        return row

    def contact_geometry(self, j: int, lateral_m: float, q: np.ndarray | None = None) -> ContactGeometry:
        """The flat strip's surface at ``lateral_m``: it moves by y + z theta vertically and with the
        strip's translations along X and Z. Its normal is vertical, or, in state q, the rolled
        strip's (0, 1, -theta) normalised (the surface y + z theta slopes by theta)."""
        rows = np.zeros((3, self.n_dof))
        i = self.DOF_PER_STRIP * self.strip_of(j)
        rows[0, i + 2] = 1.0
        rows[1] = self.contact_row(j, lateral_m)
        rows[2, i + 3] = 1.0
        normal = np.array([0.0, 1.0, 0.0])
        if q is not None:
            normal[2] = -q[i + 1]
            normal /= np.linalg.norm(normal)
        return ContactGeometry(rows=rows, normal=normal)

    def surface_point(self, j: int, lateral_m: float):
        g = self.contact_geometry(j, lateral_m)
        dN = np.zeros((3, self.n_dof))
        dN[2, self.DOF_PER_STRIP * self.strip_of(j) + 1] = -1.0  # the roll turns the normal in the Y-Z plane
        return g.rows, g.normal, dN, g.height_m

    @property
    def collector_mass_kg(self):
        return np.tile(self._w_share, self.N_STRIPS) * self.params.strip_mass_kg


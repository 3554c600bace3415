"""What every pantograph model provides to the coupled solver.

A pantograph is a linear mechanical system about its initial static state (its
springs preloaded so that it is in equilibrium with its static contact force), with
one or more collectors. Collector ``j`` touches the wire at a point whose vertical
displacement is ``contact_rows[j] @ q`` and whose longitudinal offset from the
pantograph's reference position is ``collector_offsets_m[j]`` (+ is ahead).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactGeometry:
    """Where and how a collector's surface meets the wire at one lateral position.

    ``rows[k] @ q`` is the surface point's displacement along X, Y, Z (k = 0, 1, 2);
    ``normal`` the unit surface normal (pointing up, towards the wire) in the static state;
    ``height_m`` the static surface height there relative to the collector's reference point
    (0 on a flat strip, negative on a horn that drops away).
    """

    rows: np.ndarray  # (3, n_dof)
    normal: np.ndarray  # (3,)
    height_m: float = 0.0


class Pantograph(ABC):
    name: str
    contact_stiffness_N_m: float

    # Models build these in __init__: _M, _C, _K (matrices), _up (uplift direction), _offsets.
    _M: np.ndarray
    _C: np.ndarray
    _K: np.ndarray
    _up: np.ndarray
    _offsets: np.ndarray

    @property
    def mass(self) -> np.ndarray:
        return self._M

    @property
    def damping(self) -> np.ndarray:
        return self._C

    @property
    def stiffness(self) -> np.ndarray:
        return self._K

    @property
    @abstractmethod
    def contact_rows(self) -> np.ndarray:
        """(n_collectors, n_dof): each collector's vertical displacement in terms of q."""

    def contact_row(self, j: int, lateral_m: float) -> np.ndarray:
        """Collector j's vertical displacement at lateral position ``lateral_m`` (+Z) in terms of q.

        Lumped collectors move as one point; a rigid strip that rolls moves more at its ends.
        """
        return self.contact_rows[j]

    def contact_geometry(self, j: int, lateral_m: float, q: np.ndarray | None = None) -> ContactGeometry:
        """Surface rows, normal and height of collector j at ``lateral_m`` (in deformation state q,
        if given): a flat vertical contact unless a model says otherwise (the flexible strips do)."""
        rows = np.zeros((3, self.n_dof))
        rows[1] = self.contact_row(j, lateral_m)
        return ContactGeometry(rows=rows, normal=np.array([0.0, 1.0, 0.0]))

    def surface_point(self, j: int, lateral_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Collector j's surface at ``lateral_m`` as linear data, for compiled solvers:
        (rows (3, n_dof), normal0 (3,), dnormal (3, n_dof), height_m) with the deformed normal
        ``normalise(normal0 + dnormal @ q)``. Rigid surfaces have ``dnormal = 0``."""
        g = self.contact_geometry(j, lateral_m)
        return g.rows, g.normal, np.zeros((3, self.n_dof)), g.height_m

    def table_point(self, j: int, lateral_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """What a sampled surface table stores for ``lateral_m`` (:meth:`surface_point`, unless a model
        samples its surface on a grid of its own)."""
        return self.surface_point(j, lateral_m)

    @property
    def lateral_range_m(self) -> float:
        """Half width of the surface the wire may run on (m)."""
        return 1.0

    friction_coefficient: float = 0.0
    # the contact force along the deformed surface's normal (a follower force, linearised in the step)
    deformed_normal: bool = False

    def sensor_rows(self, j: int) -> np.ndarray:
        """(3, n_dof) rows of collector j's accelerometer position (the strip centre): its X, Y, Z
        motion. The seed paper's field test measured each collector's acceleration there."""
        return self.contact_geometry(j, 0.0).rows

    @property
    def collector_offsets_m(self) -> np.ndarray:
        return self._offsets

    @property
    def uplift_dofs(self) -> np.ndarray:
        """Generalised force direction on which the uplift acts (n_dof vector)."""
        return self._up

    def uplift_N(self, speed_kmh: float) -> float:
        """Static plus aerodynamic uplift at this speed (N)."""
        return self.params.static_uplift_N + self.params.aero.force_N(speed_kmh)

    @property
    @abstractmethod
    def collector_mass_kg(self) -> np.ndarray:
        """Mass of each collector (for F_c = F_t + M_t a)."""

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    @property
    def n_collectors(self) -> int:
        return self.contact_rows.shape[0]

    # contacts per strip (pantograph.contact_width_points): Gauss points across its width, each with
    # its offset along X and its share of the strip's penalty; one on the centre line unless set
    _nw: int = 1
    _x_off = np.zeros(1)
    _w_share = np.ones(1)

    def _width_points(self, n: int, width_m: float) -> None:
        """n Gauss-Legendre points across a strip's width (one: the centre line), each strip's ordered
        from behind to ahead (ascending X); each carries its weight over 2 of the strip's penalty and of
        its share of the uplift."""
        xi, wts = np.polynomial.legendre.leggauss(n)
        self._nw, self._x_off, self._w_share = n, xi * (width_m / 2), wts / 2

    def _strip_offsets(self, strip_x_m: np.ndarray) -> np.ndarray:
        """The collectors' offsets along X: each strip's, plus its points' across the width."""
        return (np.asarray(strip_x_m, dtype=float)[:, None] + self._x_off[None, :]).ravel()

    def strip_of(self, j: int) -> int:
        """The strip (or lumped collector) that collector j belongs to: itself, unless the model puts
        several contacts across each strip's width."""
        return j // self._nw

    def collector_stiffness_N_m(self, j: int) -> float:
        """Collector j's penalty stiffness (N/m): the pantograph's, or its point's share of it."""
        return self.contact_stiffness_N_m * float(self._w_share[j % self._nw])

    def static_shares(self) -> np.ndarray:
        """Share of the uplift each collector carries at rest (sums to 1): equal per strip, split over
        its points by their weights."""
        n_strips = self.n_collectors // self._nw
        return np.tile(self._w_share, n_strips) / n_strips

    def free_frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies with no wire (the car body as ground)."""
        import scipy.linalg as sla

        w2 = sla.eigh(self.stiffness, self.mass, eigvals_only=True)
        return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)

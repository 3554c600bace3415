"""The rigid-flexible ("hybrid") pantograph of the seed paper: flexible strips, rigid frame.

DOFs: for each strip (front first) its Craig-Bampton coordinates (mount translations and
twists, then fixed-interface modes; see :class:`pcenv.pantograph.strip.ReducedStrip`), then
the frame masses (upper frame first) down to the car body. Each strip's vertical mount
springs join it to the upper frame; its longitudinal, lateral and rotational mount springs
hold it to the pan-head, which is rigid and guided in X and Z (so they act to ground).

Contact is line-to-surface: the wire meets a strip's top surface where the wire lies
laterally (its stagger plus the relative lateral motion of wire and strip), the surface
there follows the strip's profile (flat, then the horns dropping away) and its deformation,
and the penalty force acts along the surface normal, so it has X, Y and Z components.
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from pcenv.errors import SimulationError
from pcenv.pantograph.base import ContactGeometry, Pantograph
from pcenv.pantograph.lumped import LumpedPantograph
from pcenv.pantograph.strip import ReducedStrip, SurfaceRows

GRID_PER_M = 1e5  # the surface rows' grid: 10 um
_ROW_FIELDS = tuple(f.name for f in dataclasses.fields(SurfaceRows) if f.name != "z_m")  # interpolated

if TYPE_CHECKING:
    from pcenv.config.schema import HybridPantographParams


class HybridPantograph(Pantograph):
    N_STRIPS = 2

    def __init__(self, params: HybridPantographParams):
        self.params = p = params
        self.name = p.name
        self.contact_stiffness_N_m = p.contact_stiffness_N_m
        self.friction_coefficient = p.friction_coefficient
        self.deformed_normal = p.contact_normal == "deformed"
        self.strip = ReducedStrip(p.strip, p.strip_modes)
        ns, m = self.N_STRIPS, self.strip.n_dof
        nf = len(p.frame_masses_kg)
        n = ns * m + nf
        upper = ns * m
        M, K, C = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        nb = self.strip.n_interface
        zeta = p.strip_damping_ratio
        w_fixed = 2 * np.pi * self.strip.fixed_interface_hz
        for j in range(ns):
            q = slice(j * m, (j + 1) * m)
            M[q, q] += self.strip.mass
            K[q, q] += self.strip.stiffness
            # modal damping of the strip's own (fixed-interface) modes
            eta = np.arange(j * m + nb, (j + 1) * m)
            C[eta, eta] += 2 * zeta * w_fixed
            for spring in self.strip.mount_springs:
                row = np.zeros(n)
                row[q] = spring.row
                if spring.component == "y":  # vertical: to the upper frame, with its damper
                    row[upper] -= 1.0
                    C += (p.suspension_damping_Ns_m / 2) * np.outer(row, row)
                K += spring.stiffness * np.outer(row, row)
        fr = slice(upper, n)
        M[fr, fr] += np.diag(p.frame_masses_kg)
        K[fr, fr] += LumpedPantograph._chain(np.asarray(p.frame_stiffness_N_m), nf)
        C[fr, fr] += LumpedPantograph._chain(np.asarray(p.frame_damping_Ns_m), nf)
        self._M, self._K, self._C = 0.5 * (M + M.T), 0.5 * (K + K.T), 0.5 * (C + C.T)
        self._up = np.zeros(n)
        self._up[upper + (p.uplift_on % nf)] = 1.0
        self._width_points(p.contact_width_points, p.contact_width_m)  # contacts across each strip's width
        half = p.strip_spacing_m / 2
        self._offsets = self._strip_offsets([half, -half])
        self._m = m
        self._half_width = p.strip.geometry.total_length_m / 2
        self._y0 = float(p.strip.geometry.y_top(0.0))
        self._surface = lru_cache(maxsize=4096)(self._surface_uncached)

    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("_surface")  # an lru_cache wrapper does not pickle; it is rebuilt on load
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._surface = lru_cache(maxsize=4096)(self._surface_uncached)

    # -------------------------------------------------------------- interface

    def _embed(self, j: int, rows: np.ndarray) -> np.ndarray:
        out = np.zeros(rows.shape[:-1] + (self.n_dof,))
        out[..., j * self._m:(j + 1) * self._m] = rows
        return out

    def _surface_uncached(self, z_key: float, x_off: float = 0.0):
        return self.strip.surface(z_key, x_off)

    def _surface_at(self, lateral_m: float, on_grid: bool = False, j: int = 0):
        """Collector j's surface rows at ``lateral_m`` (its strip's, at its point across the width)."""
        if abs(lateral_m) >= self._half_width:
            raise SimulationError(f"the wire left the collector strip (lateral position {lateral_m:.3f} m, "
                                  f"strip half width {self._half_width:.3f} m)")
        z = float(lateral_m)
        key = round(z, 5)  # rows on a 10 um grid, reused along a pass
        x_off = float(self._x_off[j % self._nw])
        if on_grid or abs(z - key) <= 1e-12:
            return self._surface(key, x_off)
        # between two grid points: linear in z, so the surface (and the gap over it) is continuous
        # and its force the gradient of the penalty potential, to the grid's second order (snapped to
        # the grid, the gap jumped by the surface's slope times up to 5 um: energy not conserved)
        lo = math.floor(z * GRID_PER_M) / GRID_PER_M
        a, b = self._surface(round(lo, 5), x_off), self._surface(round(lo + 1.0 / GRID_PER_M, 5), x_off)
        return _between(a, b, (z - lo) * GRID_PER_M, z)

    def contact_row(self, j: int, lateral_m: float) -> np.ndarray:
        return self._embed(self.strip_of(j), self._surface_at(lateral_m, j=j).y)

    @property
    def contact_rows(self) -> np.ndarray:
        return np.stack([self.contact_row(j, 0.0) for j in range(self.N_STRIPS * self._nw)])

    def contact_geometry(self, j: int, lateral_m: float, q: np.ndarray | None = None) -> ContactGeometry:
        """The strip's surface at ``lateral_m``: profile height, and the normal of the surface as
        deformed in state q (strip bending and twist tilt it, giving X and Z force components)."""
        s = self._surface_at(lateral_m, j=j)
        i = self.strip_of(j)
        rows = self._embed(i, np.stack([s.x, s.y, s.z]))
        normal = np.asarray(s.normal0, dtype=float)
        if q is not None:
            normal = normal + s.normal @ q[i * self._m:(i + 1) * self._m]
            normal = normal / np.linalg.norm(normal)
        return ContactGeometry(rows=rows, normal=normal, height_m=float(s.y_top_m) - self._y0)

    def table_point(self, j: int, lateral_m: float):
        """:meth:`surface_point` at the 10 um grid point nearest ``lateral_m``: what the modal kernel's
        surface tables sample every 1 mm (a shift of at most 5 um, far inside those tables' own
        linear interpolation between 1 mm points; kept so that the tables stay what they were)."""
        return self._point(j, self._surface_at(lateral_m, on_grid=True, j=j))

    def surface_point(self, j: int, lateral_m: float):
        return self._point(j, self._surface_at(lateral_m, j=j))

    def _point(self, j: int, s):
        i = self.strip_of(j)
        rows = self._embed(i, np.stack([s.x, s.y, s.z]))
        return (rows, np.asarray(s.normal0, dtype=float), self._embed(i, np.asarray(s.normal, dtype=float)),
                float(s.y_top_m) - self._y0)

    def sensor_rows(self, j: int) -> np.ndarray:
        """The accelerometer at collector j's strip's centre (on the centre line, whatever j's point)."""
        s = self._surface(0.0, 0.0)
        return self._embed(self.strip_of(j), np.stack([s.x, s.y, s.z]))

    @property
    def lateral_range_m(self) -> float:
        return self._half_width

    @property
    def collector_mass_kg(self):
        return np.tile(self._w_share, self.N_STRIPS) * self.strip.mass_kg

    def strip_frequencies_hz(self, n: int = 5) -> np.ndarray:
        """The strip's flexible frequencies on its suspension (pan-head held), lowest first."""
        return self.strip.flexible_frequencies_hz(n)


def _between(a: SurfaceRows, b: SurfaceRows, s: float, z: float) -> SurfaceRows:
    """The rows at z, a fraction s of the way from grid point a to grid point b (a + s (b - a), so a
    field equal at both ends is taken unchanged); the normal renormalised."""
    out = {k: getattr(a, k) + s * (getattr(b, k) - getattr(a, k)) for k in _ROW_FIELDS}
    n0 = out["normal0"]
    out["normal0"] = n0 / np.linalg.norm(n0)
    return SurfaceRows(z_m=z, **out)

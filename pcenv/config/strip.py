"""Parameters of one pantograph collector strip (carbon strip, carrier and horns): geometry,
sections, suspension mounts, mesh and reduced-model size. The finite-element model built from them
lives in :mod:`pcenv.pantograph.strip`; the parameters sit here, in the configuration layer, so the
scenario schema can hold a strip without importing the model. Units are SI, named in each field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from pcenv.errors import ConfigError
from pcenv.numerics.beam import SectionProps


def _pos(unit: str, **extra) -> dict:
    """Field metadata: a value > 0 in ``unit`` (the loader checks it; also used by the schema)."""
    return {"gt": 0.0, "unit": unit, **extra}


def _nonneg(unit: str, **extra) -> dict:
    """Field metadata: a value >= 0 in ``unit``."""
    return {"ge": 0.0, "unit": unit, **extra}


# --------------------------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StripMaterial:
    """Equivalent homogeneous material of a section (for a composite section: the values that,
    with the section's area and second moments, give its EA, EI, GJ and mass per length)."""

    E_Pa: float = field(metadata=_pos("Pa"))
    G_Pa: float = field(metadata=_pos("Pa"))
    density_kg_m3: float = field(metadata=_pos("kg/m^3"))


@dataclass(frozen=True)
class StripSection:
    """Beam section: area, second moments about X (vertical bending) and Y (longitudinal bending),
    Saint-Venant torsion constant; the polar moment (for the torsional inertia) defaults to
    I_vertical + I_longitudinal."""

    material: StripMaterial
    area_m2: float = field(metadata=_pos("m^2"))
    I_vertical_m4: float = field(metadata=_pos("m^4"))
    I_longitudinal_m4: float = field(metadata=_pos("m^4"))
    torsion_constant_m4: float = field(metadata=_pos("m^4"))
    polar_moment_m4: float | None = field(default=None, metadata=_pos("m^4"))

    @property
    def mass_per_length_kg_m(self) -> float:
        return self.material.density_kg_m3 * self.area_m2

    def props(self) -> SectionProps:
        m = self.material
        ip = self.polar_moment_m4 if self.polar_moment_m4 is not None else self.I_vertical_m4 + self.I_longitudinal_m4
        return SectionProps(
            EA_N=m.E_Pa * self.area_m2,
            EIv_Nm2=m.E_Pa * self.I_vertical_m4,
            EIl_Nm2=m.E_Pa * self.I_longitudinal_m4,
            GJ_Nm2=m.G_Pa * self.torsion_constant_m4,
            m_kg_m=m.density_kg_m3 * self.area_m2,
            rIv_kgm=m.density_kg_m3 * self.I_vertical_m4,
            rIl_kgm=m.density_kg_m3 * self.I_longitudinal_m4,
            rIp_kgm=m.density_kg_m3 * ip,
        )

    def check(self, path: str) -> None:
        p = f"{path}." if path else ""
        if self.polar_moment_m4 is not None and self.polar_moment_m4 < self.torsion_constant_m4 * (1 - 1e-9):
            raise ConfigError(p + "polar_moment_m4", self.polar_moment_m4,
                              f"must be at least torsion_constant_m4 ({self.torsion_constant_m4:g} m^4)")


@dataclass(frozen=True)
class StripGeometry:
    """Where the strip is and the shape of its top surface.

    The strip spans ``z`` in ``[-total_length_m/2, total_length_m/2]``; its top surface is flat,
    ``top_height_m`` above the axis, for ``|z| <= flat_length_m/2`` and drops over each horn by
    ``horn_drop_m`` at the tip, along a circular arc tangent to the flat part (``circular``) or a
    parabola (``parabolic``). Elements with ``|z| > flat_length_m/2`` take the horn section.
    """

    total_length_m: float = field(default=1.95, metadata=_pos("m"))
    flat_length_m: float = field(default=1.45, metadata=_pos("m"))
    top_height_m: float = field(default=0.04, metadata=_pos("m"))
    horn_drop_m: float = field(default=0.12, metadata=_nonneg("m"))
    horn_profile: Literal["circular", "parabolic"] = "circular"

    @property
    def horn_run_m(self) -> float:
        return 0.5 * (self.total_length_m - self.flat_length_m)

    @property
    def horn_radius_m(self) -> float:
        """Radius of the circular horn arc (inf for no drop)."""
        a, h = self.horn_run_m, self.horn_drop_m
        return math.inf if h == 0 else (a * a + h * h) / (2 * h)

    def check(self, path: str) -> None:
        p = f"{path}." if path else ""
        if self.flat_length_m >= self.total_length_m:
            raise ConfigError(p + "flat_length_m", self.flat_length_m,
                              f"must be shorter than total_length_m ({self.total_length_m} m): the horns need room")
        if self.horn_profile == "circular" and self.horn_drop_m > self.horn_run_m:
            raise ConfigError(p + "horn_drop_m", self.horn_drop_m,
                              f"a circular horn can drop at most its run ({self.horn_run_m:g} m, a quarter circle)")

    def _horn(self, z):
        z = np.asarray(z, dtype=float)
        s = np.abs(z) - 0.5 * self.flat_length_m  # distance into the horn
        return z, np.clip(s, 0.0, None)

    def y_top(self, z) -> np.ndarray | float:
        """Height of the top surface above the beam axis (m)."""
        z, s = self._horn(z)
        if self.horn_drop_m == 0:
            drop = np.zeros_like(s)
        elif self.horn_profile == "parabolic":
            drop = self.horn_drop_m * (s / self.horn_run_m) ** 2
        else:
            r = self.horn_radius_m
            drop = r - np.sqrt(np.clip(r * r - s * s, 0.0, None))
        out = self.top_height_m - drop
        return float(out) if out.ndim == 0 else out

    def dy_top_dz(self, z) -> np.ndarray | float:
        """Slope of the top surface, d y_top / d z (negative on the +Z horn)."""
        z, s = self._horn(z)
        if self.horn_drop_m == 0:
            d = np.zeros_like(s)
        elif self.horn_profile == "parabolic":
            d = 2 * self.horn_drop_m * s / self.horn_run_m**2
        else:
            r = self.horn_radius_m
            d = s / np.sqrt(np.clip(r * r - s * s, 1e-300, None))
        out = -np.sign(z) * d
        return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class StripMount:
    """The strip's suspension: two mounts at z = -d (A) and +d (B) to the pan-head frame.

    Stiffnesses are for both mounts together (each mount takes half), as in the rigid model's
    ``suspension_stiffness_N_m``; rotational ones act on the mount node's rotations.
    """

    half_spacing_m: float = field(default=0.3, metadata=_pos("m"))
    vertical_stiffness_N_m: float = field(default=4715.0, metadata=_pos("N/m"))
    longitudinal_stiffness_N_m: float = field(default=20000.0, metadata=_pos("N/m"))
    lateral_stiffness_N_m: float = field(default=20000.0, metadata=_pos("N/m"))
    rot_x_stiffness_Nm_rad: float = field(default=0.0, metadata=_nonneg("N m/rad"))
    rot_y_stiffness_Nm_rad: float = field(default=0.0, metadata=_nonneg("N m/rad"))
    rot_z_stiffness_Nm_rad: float = field(default=20.0, metadata=_nonneg("N m/rad"))

    def per_mount(self) -> dict[str, float]:
        """Spring stiffness of one mount by node component (x, y, z, rx, ry, rz)."""
        return {
            "x": 0.5 * self.longitudinal_stiffness_N_m,
            "y": 0.5 * self.vertical_stiffness_N_m,
            "z": 0.5 * self.lateral_stiffness_N_m,
            "rx": 0.5 * self.rot_x_stiffness_Nm_rad,
            "ry": 0.5 * self.rot_y_stiffness_Nm_rad,
            "rz": 0.5 * self.rot_z_stiffness_Nm_rad,
        }


@dataclass(frozen=True)
class StripMesh:
    """Mesh: about ``n_elements`` beam elements; the strip ends, the flat/horn junctions, the mounts
    and the centre are always nodes, and the mesh is mirror-symmetric about z = 0."""

    n_elements: int = field(default=60, metadata={"ge": 6, "le": 2000})


@dataclass(frozen=True)
class StripParams:
    """One collector strip: geometry, sections, suspension, mesh and reduced-model size."""

    name: str
    geometry: StripGeometry
    central: StripSection
    horn: StripSection
    mount: StripMount = StripMount()
    mesh: StripMesh = StripMesh()
    n_modes: int = field(default=12, metadata={"ge": 0, "le": 200})
    source: str = ""

    def check(self, path: str) -> None:
        p = f"{path}." if path else ""
        half_flat = 0.5 * self.geometry.flat_length_m
        if self.mount.half_spacing_m >= half_flat:
            raise ConfigError(p + "mount.half_spacing_m", self.mount.half_spacing_m,
                              f"the mounts must lie under the flat part (|z| < {half_flat:g} m)")

    @property
    def mass_kg(self) -> float:
        g = self.geometry
        return (self.central.mass_per_length_kg_m * g.flat_length_m
                + self.horn.mass_per_length_kg_m * (g.total_length_m - g.flat_length_m))

"""3D Euler-Bernoulli beam element along Z for the collector strip (12 DOF, 6 per node).

Node DOF order: ``(u_x, u_y, u_z, rot_x, rot_y, rot_z)`` in the global frame (X along
the track, Y up, Z lateral = the beam axis). Small rotations follow the right-hand rule,
so for a beam along Z

* vertical bending (Y-Z plane): ``du_y/dz = -rot_x`` (Hermite DOFs ``u_y, -rot_x``),
  stiffness ``E I_v`` with ``I_v = int y^2 dA`` (about the X axis);
* longitudinal bending (X-Z plane): ``du_x/dz = +rot_y`` (Hermite DOFs ``u_x, rot_y``),
  stiffness ``E I_l`` with ``I_l = int x^2 dA`` (about the Y axis);
* torsion about Z (``rot_z``, linear shape, ``G J``) and axial stretch (``u_z``, ``E A``).

The consistent mass holds the translational Hermite mass, the rotary inertia of the
sections in both bending planes (``rho I_v``, ``rho I_l``), the axial bar mass and the
torsional inertia ``rho I_p``. The four actions are uncoupled in the element: the beam
axis is the shear-centre line and the centroid is taken to lie on it (a doubly symmetric
section); the offset of the contact surface is kinematics, handled by the caller.
"""

from __future__ import annotations

import numpy as np

from pcenv.numerics import beam as el
from pcenv.numerics.beam import SectionProps  # noqa: F401 (the element routines take it)

DOF_PER_NODE = 6
UX, UY, UZ, RX, RY, RZ = range(6)

# (local index, sign) of the Hermite DOFs (w1, w1', w2, w2') of each bending plane
_VERTICAL = (np.array([UY, RX, 6 + UY, 6 + RX]), np.array([1.0, -1.0, 1.0, -1.0]))
_LONGITUDINAL = (np.array([UX, RY, 6 + UX, 6 + RY]), np.array([1.0, 1.0, 1.0, 1.0]))
_AXIAL = np.array([UZ, 6 + UZ])
_TORSION = np.array([RZ, 6 + RZ])


# The strip's beam uses the same Hermite and bar element matrices as the catenary's wires.
hermite_stiffness = el.bending_stiffness
hermite_mass = el.consistent_mass
bar_stiffness = el.bar_stiffness
bar_mass = el.bar_mass


def rotary_mass(rI: float, L: float) -> np.ndarray:
    """Consistent rotary inertia of a Hermite element: int rI w'(z)^2 dz, the same integral as the
    string stiffness of a wire under tension rI."""
    return el.geometric_stiffness(rI, L)


def _place(out: np.ndarray, block: np.ndarray, idx: np.ndarray, sign: np.ndarray | None = None) -> None:
    if sign is not None:
        block = block * np.outer(sign, sign)
    out[np.ix_(idx, idx)] += block


def element_stiffness(p: SectionProps, L: float) -> np.ndarray:
    """12 x 12 stiffness of a straight beam element along Z of length L."""
    k = np.zeros((12, 12))
    _place(k, hermite_stiffness(p.EIv_Nm2, L), *_VERTICAL)
    _place(k, hermite_stiffness(p.EIl_Nm2, L), *_LONGITUDINAL)
    _place(k, bar_stiffness(p.EA_N, L), _AXIAL)
    _place(k, bar_stiffness(p.GJ_Nm2, L), _TORSION)
    return k


def element_mass(p: SectionProps, L: float) -> np.ndarray:
    """12 x 12 consistent mass (translation, rotary and torsional inertia)."""
    m = np.zeros((12, 12))
    _place(m, hermite_mass(p.m_kg_m, L) + rotary_mass(p.rIv_kgm, L), *_VERTICAL)
    _place(m, hermite_mass(p.m_kg_m, L) + rotary_mass(p.rIl_kgm, L), *_LONGITUDINAL)
    _place(m, bar_mass(p.m_kg_m, L), _AXIAL)
    _place(m, bar_mass(p.rIp_kgm, L), _TORSION)
    return m


def element_strain_parts(p: SectionProps, L: float) -> dict[str, np.ndarray]:
    """The element stiffness split by action (for modal strain-energy shares)."""
    parts = {}
    for name, blk, where in (
        ("vertical", hermite_stiffness(p.EIv_Nm2, L), _VERTICAL),
        ("longitudinal", hermite_stiffness(p.EIl_Nm2, L), _LONGITUDINAL),
        ("axial", bar_stiffness(p.EA_N, L), (_AXIAL, None)),
        ("torsion", bar_stiffness(p.GJ_Nm2, L), (_TORSION, None)),
    ):
        k = np.zeros((12, 12))
        _place(k, blk, *where)
        parts[name] = k
    return parts


# the wires' Hermite shape functions and their slope (d/dz along the strip), at xi in [0, 1]
hermite = el.hermite
hermite_d1 = el.hermite_slope


def hermite_d2(xi: float, L: float) -> np.ndarray:
    """d2/dz2 of the Hermite shape functions."""
    return np.array([(-6 + 12 * xi) / L**2, (-4 + 6 * xi) / L, (6 - 12 * xi) / L**2, (6 * xi - 2) / L])


def interpolation(xi: float, L: float) -> dict[str, np.ndarray]:
    """Rows (length 12, element DOFs) giving the axis displacements, rotations and their z-derivatives
    at xi: keys ux, uy, uz, rx, ry, rz and dux, duy, duz, drx, dry, drz (d/dz)."""
    out = {k: np.zeros(12) for k in ("ux", "uy", "uz", "rx", "ry", "rz", "dux", "duy", "duz", "drx", "dry", "drz")}
    n0, n1, n2 = hermite(xi, L), hermite_d1(xi, L), hermite_d2(xi, L)
    iv, sv = _VERTICAL
    il, sl = _LONGITUDINAL
    out["uy"][iv] = sv * n0
    out["duy"][iv] = sv * n1
    out["rx"][iv] = -sv * n1  # rot_x = -du_y/dz
    out["drx"][iv] = -sv * n2
    out["ux"][il] = sl * n0
    out["dux"][il] = sl * n1
    out["ry"][il] = sl * n1  # rot_y = +du_x/dz
    out["dry"][il] = sl * n2
    lin, dlin = np.array([1 - xi, xi]), np.array([-1.0 / L, 1.0 / L])
    out["uz"][_AXIAL] = lin
    out["duz"][_AXIAL] = dlin
    out["rz"][_TORSION] = lin
    out["drz"][_TORSION] = dlin
    return out

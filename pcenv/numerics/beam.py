"""Element matrices of a tensioned Euler-Bernoulli beam (cubic Hermite) and of a bar.

Local DOFs of a bending element: (w1, theta1, w2, theta2). The same matrices serve
vertical and lateral bending; the string (geometric) stiffness from the tension T is
what makes a catenary wire carry load.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SectionProps:
    """Beam properties of one element (SI): the products the element matrices need."""

    EA_N: float
    EIv_Nm2: float  # vertical bending (about X)
    EIl_Nm2: float  # longitudinal bending (about Y)
    GJ_Nm2: float  # torsion about Z
    m_kg_m: float  # mass per length rho A
    rIv_kgm: float  # rotary inertia per length rho I_v (kg m)
    rIl_kgm: float  # rotary inertia per length rho I_l
    rIp_kgm: float  # torsional inertia per length rho I_p


def bending_stiffness(EI: float, L: float) -> np.ndarray:
    """Euler-Bernoulli bending stiffness (N/m and N m/rad blocks)."""
    c = EI / L**3
    return c * np.array(
        [
            [12.0, 6 * L, -12.0, 6 * L],
            [6 * L, 4 * L * L, -6 * L, 2 * L * L],
            [-12.0, -6 * L, 12.0, -6 * L],
            [6 * L, 2 * L * L, -6 * L, 4 * L * L],
        ]
    )


def geometric_stiffness(T: float, L: float) -> np.ndarray:
    """Consistent string stiffness of a beam under axial tension T (N)."""
    c = T / (30.0 * L)
    return c * np.array(
        [
            [36.0, 3 * L, -36.0, 3 * L],
            [3 * L, 4 * L * L, -3 * L, -L * L],
            [-36.0, -3 * L, 36.0, -3 * L],
            [3 * L, -L * L, -3 * L, 4 * L * L],
        ]
    )


def consistent_mass(rho: float, L: float) -> np.ndarray:
    """Consistent translational mass of a Hermite beam element (rho in kg/m)."""
    c = rho * L / 420.0
    return c * np.array(
        [
            [156.0, 22 * L, 54.0, -13 * L],
            [22 * L, 4 * L * L, 13 * L, -3 * L * L],
            [54.0, 13 * L, 156.0, -22 * L],
            [-13 * L, -3 * L * L, -22 * L, 4 * L * L],
        ]
    )


def consistent_load(q: float, L: float) -> np.ndarray:
    """Nodal forces of a uniform line load q (N/m) on a Hermite element."""
    return q * np.array([L / 2, L * L / 12, L / 2, -L * L / 12])


def bar_stiffness(EA: float, L: float) -> np.ndarray:
    return EA / L * np.array([[1.0, -1.0], [-1.0, 1.0]])


def bar_mass(rho: float, L: float) -> np.ndarray:
    return rho * L / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])


def hermite(xi: float, L: float) -> np.ndarray:
    """Cubic Hermite shape functions at xi in [0, 1] for (w1, theta1, w2, theta2)."""
    x2, x3 = xi * xi, xi * xi * xi
    return np.array([1 - 3 * x2 + 2 * x3, L * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, L * (x3 - x2)])


def hermite_slope(xi: float, L: float) -> np.ndarray:
    """d/dx of the Hermite shape functions (1/m for displacements)."""
    x2 = xi * xi
    return np.array([(-6 * xi + 6 * x2) / L, 1 - 4 * xi + 3 * x2, (6 * xi - 6 * x2) / L, 3 * x2 - 2 * xi])

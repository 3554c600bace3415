"""Static elasticity and modal analysis of a catenary.

Elasticity is the contact wire's static uplift per newton of an upward force at the
loaded point (mm/N), with droppers slackening where they would go into compression.
Modes are those of the linear catenary with all droppers taut.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from pcenv.catenary.model import CatenaryModel
from pcenv.numerics.active_set import solve_active_set
from pcenv.numerics.linalg import SPDFactor


@dataclass(frozen=True)
class ElasticityResult:
    x_m: np.ndarray
    elasticity_mm_per_N: np.ndarray
    force_N: float

    @property
    def uniformity_pct(self) -> float:
        """(e_max - e_min) / (e_max + e_min) in percent, the usual uniformity measure."""
        e = self.elasticity_mm_per_N
        return float(100 * (e.max() - e.min()) / (e.max() + e.min()))

    def at(self, x: float) -> float:
        return float(np.interp(x, self.x_m, self.elasticity_mm_per_N))


class StaticSolver:
    """K factorised once; point loads on the contact wire with slack droppers handled exactly."""

    def __init__(self, model: CatenaryModel):
        self.model = model
        self.lu = SPDFactor(model.K)
        B = model.dropper_B
        self.Z = self.lu.solve(B.toarray().T) if B.shape[0] else np.zeros((model.n_dof, 0))
        self.G = B @ self.Z

    def solve(self, f: np.ndarray) -> np.ndarray:
        m = self.model
        u_lin = self.lu.solve(f)
        s_pred = m.dropper_B @ u_lin
        lam, _, _ = solve_active_set(
            s_pred, self.G, -m.dropper_k, m.dropper_preload_N / m.dropper_k,
            -np.ones_like(s_pred), 1.0, np.zeros(len(s_pred), dtype=bool),
        )
        return u_lin - self.Z @ lam

    def uplift_at(self, x_m: float, force_N: float) -> float:
        wp = self.model.wire_point(x_m)
        f = np.zeros(self.model.n_dof)
        f[wp.dofs_v] += force_N * wp.weights_v
        u = self.solve(f)
        return float(wp.weights_v @ u[wp.dofs_v])


def elasticity(model: CatenaryModel, x_m: np.ndarray | None = None, force_N: float = 100.0,
               span: int | None = None, points_per_span: int = 41) -> ElasticityResult:
    """Elasticity along one span (default: the middle span) or at given positions."""
    p = model.params
    if x_m is None:
        s = p.n_spans // 2 if span is None else span
        x_m = s * p.span_length_m + np.linspace(0, p.span_length_m, points_per_span)
    x_m = np.asarray(x_m, dtype=float)
    solver = StaticSolver(model)
    e = np.array([solver.uplift_at(float(x), force_N) for x in x_m]) / force_N * 1e3
    return ElasticityResult(x_m=x_m, elasticity_mm_per_N=e, force_N=force_N)


@dataclass(frozen=True)
class ModalResult:
    frequencies_hz: np.ndarray
    shapes: np.ndarray  # (n_dof, n_modes), mass-normalised


def modes(model: CatenaryModel, n_modes: int = 20) -> ModalResult:
    """Lowest ``n_modes`` undamped modes (shift-invert Lanczos about 0)."""
    if n_modes < 1 or n_modes >= model.n_dof - 1:
        raise ValueError(f"n_modes={n_modes}: must be between 1 and {model.n_dof - 2}")
    v0 = np.random.default_rng(20111212).standard_normal(model.K.shape[0])  # same modes every call
    w2, phi = spla.eigsh(model.K.tocsc(), k=n_modes, M=model.M.tocsc(), sigma=0.0, which="LM", v0=v0)
    order = np.argsort(w2)
    w2, phi = w2[order], phi[:, order]
    return ModalResult(frequencies_hz=np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi), shapes=phi)

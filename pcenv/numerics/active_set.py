"""Exact solution of piecewise-linear interface forces (slack droppers, unilateral contact).

Within one implicit step the displacement is ``u = u_pred - scale * Z @ lam`` where
column ``j`` of ``Z`` is ``A^-1 b_j``; the interface variable ``s_j = b_j @ u`` and
the force ``lam_j = kappa_j (s_j + o_j)`` where ``sigma_j (s_j + o_j) > 0`` and 0
elsewhere. For droppers (kappa = -k, sigma = -1, o = P / k) ``lam`` is the correction
that removes a slack dropper's spring and preload; for contact (kappa = k_c,
sigma = +1, o = static gap) it is the contact force. Guessing the active set,
solving the small linear system and updating the guess is repeated until the set no
longer changes: the step is then exact for these laws (no linearisation error).
"""

from __future__ import annotations

import numpy as np

from pcenv.errors import SimulationError


def solve_active_set(
    s_pred: np.ndarray,
    G: np.ndarray,
    kappa: np.ndarray,
    offset: np.ndarray,
    sigma: np.ndarray,
    scale: float,
    active: np.ndarray,
    max_iter: int = 50,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Return (lam, active, iterations) consistent with the laws above.

    ``G[i, j] = b_i @ A^-1 b_j``. Raises SimulationError when the active set cycles.
    """
    n = len(s_pred)
    if not (np.isfinite(s_pred).all() and np.isfinite(offset).all()):
        bad = "contact gap or dropper elongation" if np.isfinite(G).all() else "interface matrix"
        raise SimulationError(f"non-finite {bad} (NaN or inf in the state or the wire geometry)")
    active = active.copy()
    lam = np.zeros(n)
    seen = set()
    for it in range(1, max_iter + 1):
        lam[:] = 0.0
        idx = np.flatnonzero(active)
        if idx.size:
            Gaa = G[np.ix_(idx, idx)]
            lhs = np.eye(idx.size) + scale * kappa[idx, None] * Gaa
            rhs = kappa[idx] * (s_pred[idx] + offset[idx])
            lam[idx] = np.linalg.solve(lhs, rhs)
        s = s_pred - scale * (G[:, idx] @ lam[idx])
        new_active = sigma * (s + offset) > 0.0
        if np.array_equal(new_active, active):
            return lam, active, it
        key = new_active.tobytes()
        if key in seen:
            # A cycle: keep the state with the current guess but make it consistent by
            # freezing entries whose sign is marginal (within round-off of the switch).
            marginal = np.abs(s + offset) <= 1e-9 * (1.0 + np.abs(offset))
            if np.all(marginal | (new_active == active)):
                return lam, active, it
            raise SimulationError(
                f"active set of droppers/contacts cycles after {it} iterations; "
                "reduce the time step"
            )
        seen.add(key)
        active = new_active
    raise SimulationError(f"active set of droppers/contacts did not settle in {max_iter} iterations")

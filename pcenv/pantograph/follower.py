"""The follower (deformed-normal) contact force linearised: its geometric stiffness and what it does
to the pantograph's stability, as physics and under one HHT-alpha step.

The penalty force along the current surface normal derives from the potential k_c (r - h)^2 / 2 with
the gap h = n(q) . (W - P(q)) (W the wire's centre, at r + gap along n; P the surface point, rows R;
n = normalise(n0 + dN q)). Linearised about a static state pressed by F0, its tangent carries a
geometric stiffness: the force-direction half F0 R^T P_n dN (P_n = I - n0 n0^T), or the potential's
whole, symmetric Hessian F0 (R^T P_n dN + dN^T P_n R + h dN^T P_n dN). Here the wire is held fixed
(an equivalent-stiffness model of the line at the contact), so only the pantograph's blocks appear;
docs/pantographs.md ("Why, in numbers") gives the results and what is left out.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

SEED_WIRE_RADIUS_M = 0.00691  # configs/catenaries/seed.yaml


def matrices(pg, lateral_m: float, force_N: float, k_c: float, consistent: bool = False,
             wire_radius_m: float = SEED_WIRE_RADIUS_M, in_plane: bool = True):
    """(M, C, K with the contact springs, the follower stiffness K_g).

    K_g is the force-direction half F0 R^T P dN (``consistent=False``) or the penalty potential's
    whole, symmetric tangent F0 (R^T P dN + dN^T P R + h dN^T P dN) (``consistent=True``): with the
    gap h = n(q) . (W - P(q)) and the wire's centre W at h = r - F0 / k_c along n from the closest
    point, the Hessian of h adds the transpose and the lever term (W fixed here). ``in_plane``
    (the model, pcenv.solver.system): the force of a wire along X is normal to its axis, so only the
    normal's turn in the Y-Z plane counts, P = t t^T with t = e_x x n0; otherwise the whole 3D
    turn, P = I - n0 n0^T (the strip's pitch turning the force too, as was first tried)."""
    M, C, K = pg.mass.copy(), pg.damping.copy(), pg.stiffness.copy()
    Kg = np.zeros_like(K)
    h = wire_radius_m - force_N / k_c
    for j in range(pg.n_collectors):
        rows, n0, dN, _ = pg.surface_point(j, lateral_m)
        if in_plane:
            n0 = np.array([0.0, n0[1], n0[2]]) / np.hypot(n0[1], n0[2])
            t = np.array([0.0, -n0[2], n0[1]])
            P = np.outer(t, t)
        else:
            P = np.eye(3) - np.outer(n0, n0)
        r = n0 @ rows
        K += k_c * np.outer(r, r)
        half = rows.T @ (P @ dN)
        Kg += force_N * (half + half.T + h * dN.T @ P @ dN if consistent else half)
    return M, C, K, Kg


def spectrum(pg, lateral_m: float, force_N: float, k_c: float, follower: bool, consistent: bool = False,
             in_plane: bool = True):
    """Eigenvalues (1/s) of the linearised first-order system, with or without the follower term."""
    M, C, K, Kg = matrices(pg, lateral_m, force_N, k_c, consistent, in_plane=in_plane)
    if follower:
        K = K + Kg
    n = M.shape[0]
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    Minv = np.linalg.inv(M)
    A[n:, :n] = -Minv @ K
    A[n:, n:] = -Minv @ C
    ev = sla.eigvals(A)
    return ev


def step_radius(M, C, K, Kg, dt: float, alpha: float, implicit: bool) -> float:
    """Spectral radius of one HHT-alpha step (the reference solver's) of M a + C v + K u = -K_g u, with
    K_g in the step's matrix (implicit) or applied from the start of the step (explicit, one step late,
    as the deformed normal was tried: the contact vector of a step is built in its starting state)."""
    n = M.shape[0]
    gamma, beta = 0.5 - alpha, 0.25 * (1.0 - alpha) ** 2
    c0, c1, c2 = 1 / (beta * dt * dt), gamma / (beta * dt), 1 / (beta * dt)
    c3, c4, c5 = 1 / (2 * beta) - 1, 1 - gamma / beta, dt * (1 - gamma / (2 * beta))
    Ki = K + Kg if implicit else K
    A = c0 * M + (1 + alpha) * (c1 * C + Ki)
    Ru, Rv, Ra = c0 * M + (1 + alpha) * c1 * C + alpha * Ki, c2 * M + (alpha - (1 + alpha) * c4) * C, \
        c3 * M - (1 + alpha) * c5 * C
    lu = sla.lu_factor(A)
    # state (u, v, a, u_prev): the explicit force at the step's end is -K_g u (start), at its start -K_g u_prev
    T = np.zeros((4 * n, 4 * n))
    for col in range(4 * n):
        x = np.zeros(4 * n)
        x[col] = 1.0
        u, v, a, up = x[:n], x[n:2 * n], x[2 * n:3 * n], x[3 * n:]
        rhs = Ru @ u + Rv @ v + Ra @ a
        if not implicit:
            rhs += -(1 + alpha) * (Kg @ u) + alpha * (Kg @ up)
        u1 = sla.lu_solve(lu, rhs)
        a1 = c0 * (u1 - u) - c2 * v - c3 * a
        v1 = c1 * (u1 - u) + c4 * v + c5 * a
        T[:, col] = np.concatenate([u1, v1, a1, u])
    return float(np.abs(np.linalg.eigvals(T)).max())

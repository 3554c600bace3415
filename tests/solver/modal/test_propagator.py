"""The per-mode step rules of the modal solver against closed forms and an independent HHT."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from pcenv.solver.modal.propagator import coefficients, exact_coefficients, hht_coefficients

F_HZ = np.array([0.3, 1.0, 10.0, 100.0, 250.0, 1000.0])


def _modes(f_hz=F_HZ, a1=0.0125, b=1e-4):
    w = 2 * np.pi * f_hz
    return w * w, a1 + b * w * w


def _step_exact(C, q, v, f0, f1):
    return C[0] * q + C[1] * v + C[2] * f0 + C[3] * f1, C[4] * q + C[5] * v + C[6] * f0 + C[7] * f1


@pytest.mark.parametrize("h", [5e-4, 2e-3])
def test_exact_coefficients_equal_the_matrix_exponential(h):
    """[q, v, F_n, slope] evolves by exp(A h) for a force linear in the step."""
    w2, c = _modes()
    C = exact_coefficients(w2, c, h)
    for k in range(w2.size):
        A = np.zeros((4, 4))
        A[0, 1], A[1, 0], A[1, 1], A[1, 2], A[2, 3] = 1.0, -w2[k], -c[k], 1.0, 1.0
        E = sla.expm(A * h)
        ref = [E[0, 0], E[0, 1], E[0, 2] - E[0, 3] / h, E[0, 3] / h,
               E[1, 0], E[1, 1], E[1, 2] - E[1, 3] / h, E[1, 3] / h]
        assert np.allclose(C[:, k], ref, rtol=1e-10, atol=1e-16), F_HZ[k]


def test_free_vibration_is_exact_at_any_step():
    """A damped mode of 250 Hz stepped at 2 ms (half a period per step) follows
    e^{-sigma t} (cos wd t + sigma/wd sin wd t) to round-off after 100 steps; HHT does not."""
    w2, c = _modes(np.array([250.0]), a1=0.5, b=1e-6)
    h, n = 2e-3, 100
    sigma = 0.5 * c[0]
    wd = np.sqrt(w2[0] - sigma ** 2)
    C = exact_coefficients(w2, c, h)[:, 0]
    q, v = 1.0, 0.0
    for _ in range(n):
        q, v = _step_exact(C, q, v, 0.0, 0.0)
    t = n * h
    ref = np.exp(-sigma * t) * (np.cos(wd * t) + sigma / wd * np.sin(wd * t))
    assert q == pytest.approx(ref, abs=1e-12)
    # the same mode by HHT-alpha drifts in phase: far from the exact value
    qh, vh, ah = 1.0, 0.0, -w2[0]
    H = hht_coefficients(w2, c, h, -0.05)[:, 0]
    alpha = -0.05
    gamma, beta = 0.5 - alpha, 0.25 * (1 - alpha) ** 2
    for _ in range(n):
        q1 = H[0] * qh + H[1] * vh + H[4] * ah
        a1 = (q1 - qh) / (beta * h * h) - vh / (beta * h) - (1 / (2 * beta) - 1) * ah
        vh = vh + h * ((1 - gamma) * ah + gamma * a1)
        qh, ah = q1, a1
    assert abs(qh - ref) > 0.1 * abs(ref)


def test_a_force_linear_in_time_is_integrated_exactly():
    """From rest under F(t) = r t (undamped): q = r (t - sin(w t) / w) / w^2 at every step."""
    w2 = np.array([(2 * np.pi * 40.0) ** 2])
    w = np.sqrt(w2[0])
    h, r = 1e-3, 3.0
    C = exact_coefficients(w2, np.zeros(1), h)[:, 0]
    q = v = 0.0
    for n in range(1, 301):
        q, v = _step_exact(C, q, v, r * (n - 1) * h, r * n * h)
        t = n * h
        assert q == pytest.approx(r * (t - np.sin(w * t) / w) / w2[0], rel=1e-9, abs=1e-15)
        assert v == pytest.approx(r * (1 - np.cos(w * t)) / w2[0], rel=1e-9, abs=1e-15)


def test_a_constant_force_gives_the_static_deflection_in_the_limit():
    w2, c = _modes(np.array([5.0]), a1=2.0)  # well damped
    C = exact_coefficients(w2, c, 1e-3)[:, 0]
    q = v = 0.0
    for _ in range(20000):
        q, v = _step_exact(C, q, v, 1.0, 1.0)
    assert q == pytest.approx(1.0 / w2[0], rel=1e-9)


def test_hht_coefficients_reproduce_an_independent_hht_step():
    """The rows for 'hht' are the reference's HHT-alpha equation solved for one mode."""
    w2, c = _modes()
    h, alpha = 1e-3, -0.05
    gamma, beta = 0.5 - alpha, 0.25 * (1 - alpha) ** 2
    H = hht_coefficients(w2, c, h, alpha)
    rng = np.random.default_rng(3)
    q, v, a, f0, f1 = rng.normal(size=(5, w2.size))
    # M a1 + (1+alpha)(C v1 + K q1) - alpha (C v + K q) = (1+alpha) f1 - alpha f0, Newmark v1, a1 from q1
    q1 = H[0] * q + H[1] * v + H[4] * a + H[2] * f0 + H[3] * f1
    a1 = (q1 - q) / (beta * h * h) - v / (beta * h) - (1 / (2 * beta) - 1) * a
    v1 = v + h * ((1 - gamma) * a + gamma * a1)
    res = a1 + (1 + alpha) * (c * v1 + w2 * q1) - alpha * (c * v + w2 * q) - (1 + alpha) * f1 + alpha * f0
    assert np.allclose(res, 0.0, atol=1e-9 * np.max(np.abs(w2 * q1)))


def test_unknown_scheme_and_non_positive_stiffness_are_refused():
    with pytest.raises(ValueError, match="hht"):
        coefficients("rk4", np.ones(1), np.zeros(1), 1e-3, -0.05)
    with pytest.raises(ValueError, match="positive"):
        exact_coefficients(np.array([0.0]), np.zeros(1), 1e-3)


def test_coupled_system_step_follows_an_accurate_ode_solution():
    """The pantographs' closed-form step (non-proportional damping, 3 DOFs) against DOP853 at
    tight tolerance, from rest under a force linear in time; and a diagonal system equals the
    per-mode coefficients."""
    from scipy.integrate import solve_ivp

    from pcenv.solver.modal.propagator import exact_state_step

    M = np.array([[2.0, 0.1, 0.0], [0.1, 1.0, 0.0], [0.0, 0.0, 0.5]])
    K = np.array([[3e4, -1e4, 0.0], [-1e4, 2e4, -5e3], [0.0, -5e3, 8e4]])
    C = np.array([[30.0, -5.0, 0.0], [-5.0, 2.0, 0.0], [0.0, 0.0, 9.0]])  # not proportional
    h, n_steps = 1e-3, 60
    F0, F1 = np.array([1.0, -2.0, 0.5]), np.array([40.0, 10.0, -30.0])  # F(t) = F0 + F1 t
    Phi, G0, G1, MK, MC, Minv = exact_state_step(M, C, K, h)
    y = np.zeros(6)
    for n in range(n_steps):
        y = Phi @ y + G0 @ (F0 + F1 * n * h) + G1 @ (F0 + F1 * (n + 1) * h)

    def rhs(t, z):
        x, v = z[:3], z[3:]
        return np.concatenate([v, np.linalg.solve(M, F0 + F1 * t - C @ v - K @ x)])

    ref = solve_ivp(rhs, (0.0, n_steps * h), np.zeros(6), method="DOP853", rtol=1e-12, atol=1e-15).y[:, -1]
    assert np.allclose(y, ref, rtol=1e-8, atol=1e-12 * np.abs(ref).max())
    assert np.allclose(MK, Minv @ K) and np.allclose(MC, Minv @ C)
    w2, c = _modes(np.array([3.0, 111.0]))
    P, H0, H1, *_ = exact_state_step(np.eye(2), np.diag(c), np.diag(w2), h)
    E = exact_coefficients(w2, c, h)
    assert np.allclose(np.diag(P[:2, :2]), E[0]) and np.allclose(np.diag(H1[2:]), E[7])
    with pytest.raises(np.linalg.LinAlgError):
        exact_state_step(np.zeros((2, 2)), np.eye(2), np.eye(2), h)

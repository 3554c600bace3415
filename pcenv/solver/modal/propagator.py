"""One time step of a damped modal oscillator, as the modal solver's per-mode coefficients.

Each catenary mode obeys ``q'' + c q' + w2 q = F(t)`` (mass-normalised, Rayleigh damping
``c = alpha_1 + beta w2``). Two rules advance it by a step ``h``; both are linear in the
state and in the interface force at the end of the step, which is what lets the contact and
dropper forces be solved exactly inside the step:

* ``hht``: the HHT-alpha rule of the reference integrator, applied mode by mode (a mode then
  evolves exactly as it does in :mod:`pcenv.solver.reference`);
* ``exact``: the closed-form solution of the oscillator for a force varying linearly over
  the step (first-order hold, the Nigam-Jennings scheme). No period error or numerical damping
  at any frequency, so a mode of 250 Hz is as exact at 2 ms as at 0.1 ms; what the step still
  limits is how finely the moving contact force is sampled.

Coefficient rows, ``(8, n_modes)``: 0, 1, 2 give ``q_pred = C0 q + C1 v + C2 F_n`` (plus
``C4 a`` for ``hht``), 3 is the gain on the end-of-step force (``q_{n+1} = q_pred + C3 F_{n+1}``);
for ``exact`` rows 4-7 give ``v_{n+1} = C4 q + C5 v + C6 F_n + C7 F_{n+1}``.
"""

from __future__ import annotations

import numpy as np

SCHEMES = ("hht", "exact")


def hht_coefficients(w2: np.ndarray, c: np.ndarray, dt_s: float, alpha: float) -> np.ndarray:
    """HHT-alpha (Newmark constants of the reference) for each mode."""
    gamma, beta = 0.5 - alpha, 0.25 * (1.0 - alpha) ** 2
    h = dt_s
    c0, c1, c2 = 1 / (beta * h * h), gamma / (beta * h), 1 / (beta * h)
    c3, c4, c5 = 1 / (2 * beta) - 1, 1 - gamma / beta, h * (1 - gamma / (2 * beta))
    inv_a = 1.0 / (c0 + (1 + alpha) * (c1 * c + w2))
    out = np.zeros((8, w2.size))
    out[0] = (c0 + (1 + alpha) * c1 * c + alpha * w2) * inv_a
    out[1] = (c2 + (alpha - (1 + alpha) * c4) * c) * inv_a
    out[2] = -alpha * inv_a
    out[3] = (1 + alpha) * inv_a
    out[4] = (c3 - (1 + alpha) * c5 * c) * inv_a
    return out


def exact_coefficients(w2: np.ndarray, c: np.ndarray, dt_s: float) -> np.ndarray:
    """Closed-form propagation over one step with a force linear in time, for each mode.

    With the roots p1, p2 of p^2 + c p + w2 (complex when under-damped) the impulse response is
    g(t) = (e^{p1 t} - e^{p2 t}) / (p1 - p2); the force terms are its integrals
    I0 = int_0^h g and I1 = int_0^h s g(s) ds: b1 = I0 - I1/h, b0 = I1/h, d1 = I0/h,
    d0 = g(h) - I0/h. Critically damped modes (p1 = p2) are nudged apart by 1e-7 relative,
    which changes the coefficients by about that much."""
    h = float(dt_s)
    w2 = np.asarray(w2, dtype=float)
    c = np.broadcast_to(np.asarray(c, dtype=float), w2.shape)
    if np.any(w2 <= 0):
        raise ValueError("exact modal propagation needs positive modal stiffness (w2 > 0)")
    disc = np.sqrt((0.25 * c * c - w2).astype(complex))
    disc = np.where(np.abs(disc) < 1e-7 * np.sqrt(w2), 1e-7 * np.sqrt(w2) + 0j, disc)
    p1, p2 = -0.5 * c + disc, -0.5 * c - disc
    dp = p1 - p2
    e1, e2 = np.exp(p1 * h), np.exp(p2 * h)

    def i0(p):  # int_0^h e^{p s} ds
        return np.expm1(p * h) / p

    def i1(p):  # int_0^h s e^{p s} ds = h^2 (e^x (x - 1) + 1) / x^2, x = ph; its series where |x| is small
        x = p * h
        small = np.abs(x) < 0.1
        xs = np.where(small, 1.0, x)
        closed = (np.exp(xs) * (xs - 1.0) + 1.0) / xs ** 2
        series = np.zeros_like(x)
        term_fact = 2.0  # (n + 2)!
        for n in range(10):  # sum of x^n (n + 1) / (n + 2)!
            series = series + x ** n * (n + 1) / term_fact
            term_fact *= n + 3
        return h * h * np.where(small, series, closed)

    g = ((e1 - e2) / dp).real
    gd = ((p1 * e1 - p2 * e2) / dp).real
    e00 = ((p1 * e2 - p2 * e1) / dp).real
    I0 = ((i0(p1) - i0(p2)) / dp).real
    I1 = ((i1(p1) - i1(p2)) / dp).real
    out = np.zeros((8, w2.size))
    out[0], out[1] = e00, g
    out[2], out[3] = I1 / h, I0 - I1 / h
    out[4], out[5] = -w2 * g, gd
    out[6], out[7] = g - I0 / h, I0 / h
    return out


def coefficients(scheme: str, w2: np.ndarray, c: np.ndarray, dt_s: float, alpha: float) -> np.ndarray:
    """The coefficient rows of ``scheme`` ('hht' or 'exact')."""
    if scheme == "hht":
        return hht_coefficients(w2, c, dt_s, alpha)
    if scheme == "exact":
        return exact_coefficients(w2, c, dt_s)
    raise ValueError(f"modal scheme {scheme!r}: use one of {SCHEMES}")


def exact_state_step(M: np.ndarray, C: np.ndarray, K: np.ndarray, dt_s: float):
    """Closed-form step of a small coupled system ``M x'' + C x' + K x = F(t)`` (the pantographs,
    whose damping is not proportional) for a force linear over the step: with ``y = [x, v]``,
    ``y1 = Phi y0 + G0 F_n + G1 F_{n+1}``. From the exponential of the augmented matrix
    ``[[A, B, 0], [0, 0, I], [0, 0, 0]]`` (A the state matrix, B = [0, M^-1]), i.e. the same
    first-order hold as :func:`exact_coefficients`. Returns (Phi, G0, G1, M^-1 K, M^-1 C, M^-1);
    raises numpy.linalg.LinAlgError if M is singular."""
    import scipy.linalg as sla

    n = M.shape[0]
    Minv = np.linalg.inv(M)
    if not np.all(np.isfinite(Minv)):
        raise np.linalg.LinAlgError("the mass matrix is singular")
    h = float(dt_s)
    Z = np.zeros((4 * n, 4 * n))
    Z[:n, n:2 * n] = np.eye(n)
    Z[n:2 * n, :n] = -Minv @ K
    Z[n:2 * n, n:2 * n] = -Minv @ C
    Z[n:2 * n, 2 * n:3 * n] = Minv
    Z[2 * n:3 * n, 3 * n:] = np.eye(n)
    E = sla.expm(Z * h)
    Phi = E[:2 * n, :2 * n]
    Ef, Es = E[:2 * n, 2 * n:3 * n], E[:2 * n, 3 * n:] / h  # response to F_n and to the slope
    return (np.ascontiguousarray(Phi), np.ascontiguousarray(Ef - Es), np.ascontiguousarray(Es),
            Minv @ K, Minv @ C, Minv)

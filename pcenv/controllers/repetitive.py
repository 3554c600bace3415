"""Span-periodic feedforward that adapts online: adaptive feedforward cancellation (AFC).

The main disturbance of a pantograph on a catenary repeats with the span (the stiffness varies
from the supports to mid-span, and the droppers repeat): at speed v and span length L it sits at
the span-passing frequency v / L and its harmonics. The controller holds one complex amplitude
A_h per harmonic h = 0..H and commands u = Re(sum_h A_h exp(i h phi)), phi the measured span
phase. After every control step each amplitude moves against the measured error
e = F_est - F_ref through the inverse of the identified response G(h v / L) from command to
contact force (:mod:`pcenv.controllers.identify`):

    A_h <- (1 - leak) A_h - mu e exp(-i h phi) conj(G) / (|G|^2 + eps)

which, averaged over a span, shrinks the error's h-th harmonic by a factor (1 - mu / 2) per step
as long as the phase of G is right to within 90 degrees (the classical AFC / repetitive-control
stability condition). Harmonics above ``max_hz`` or where |G| is below ``min_gain`` are left
alone (the frame-mounted actuator barely reaches the head above about 14 Hz), and so are those
beyond the highest identified frequency. The amplitudes
start at zero every episode and learn within it: nothing carries over between episodes. With
``adapt_s`` they learn only during the first ``adapt_s`` seconds of an episode and are held after
(a fixed command for a learned policy to sit on).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pcenv.controllers.base import Controller
from pcenv.controllers.feedback import _positive


def _floats(name: str, value) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r}: must be a list of numbers (or one list per pantograph)") from None


@dataclass(frozen=True)
class RepetitiveParams:
    """Gains of :class:`RepetitiveController`; ``response_*`` is the identified G(f) (per
    pantograph: a list of lists, or one list used for every pantograph)."""

    harmonics: int = 10
    mu: float = 0.005
    leak: float = 0.0
    max_hz: float = 20.0
    min_gain: float = 0.05
    kp: float = 0.0  # optional proportional feedback on the low-passed error (N/N)
    cutoff_hz: float = 20.0
    adapt_s: float | None = None  # adapt only in the episode's first adapt_s seconds (None: always)
    response_hz: tuple = ()
    response_re: tuple = ()
    response_im: tuple = ()

    def __post_init__(self):
        if isinstance(self.harmonics, bool) or not isinstance(self.harmonics, (int, np.integer)) \
                or not 0 <= self.harmonics <= 50:
            raise ValueError(f"repetitive.harmonics={self.harmonics!r}: must be an integer in [0, 50]")
        _positive("repetitive.mu", self.mu, "must be a finite adaptation gain >= 0")
        if _positive("repetitive.leak", self.leak, "must be in [0, 1)") >= 1:
            raise ValueError(f"repetitive.leak={self.leak!r}: must be in [0, 1)")
        _positive("repetitive.max_hz", self.max_hz, "must be a frequency > 0 Hz", zero_ok=False)
        _positive("repetitive.min_gain", self.min_gain, "must be a gain >= 0")
        _positive("repetitive.kp", self.kp, "must be a finite gain >= 0")
        _positive("repetitive.cutoff_hz", self.cutoff_hz, "must be a cutoff > 0 Hz", zero_ok=False)
        if self.adapt_s is not None:
            _positive("repetitive.adapt_s", self.adapt_s, "must be None (adapt always) or a time >= 0 s")
        f, re, im = (_floats(f"repetitive.{k}", getattr(self, k)) for k in ("response_hz", "response_re", "response_im"))
        if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0):
            raise ValueError(f"repetitive.response_hz={list(self.response_hz)!r}: must be at least two increasing "
                             "frequencies (Hz); identify them with `pcenv tune --controller repetitive`")
        for name, v in (("response_re", re), ("response_im", im)):
            if v.shape[-1:] != f.shape or v.ndim not in (1, 2) or not np.isfinite(v).all():
                raise ValueError(f"repetitive.{name}: must hold {f.size} finite values per pantograph "
                                 f"(one per response_hz), got shape {v.shape}")
        if re.shape != im.shape:
            raise ValueError(f"repetitive.response_re and response_im differ in shape ({re.shape} vs {im.shape})")


class RepetitiveController(Controller):
    """Span-periodic adaptive feedforward (see the module docstring), plus optional P feedback."""

    name = "repetitive"
    Params = RepetitiveParams

    def __init__(self, layout, params=None, **gains):
        super().__init__(layout, params, **gains)
        p = self.params
        f = np.asarray(p.response_hz, dtype=float)
        G = np.asarray(p.response_re, dtype=float) + 1j * np.asarray(p.response_im, dtype=float)
        if G.ndim == 1:
            G = np.broadcast_to(G, (layout.n_pantographs, f.size))
        if G.shape[0] != layout.n_pantographs:
            raise ValueError(f"repetitive.response_re: {G.shape[0]} pantographs' responses for an environment with "
                             f"{layout.n_pantographs}")
        self._f, self._G = f, np.array(G)
        self._h = np.arange(p.harmonics + 1)

    def _allocate(self, batch: int) -> None:
        n = self.layout.n_pantographs
        self._A = np.zeros((batch, n, self._h.size), dtype=complex)
        self._flt = np.zeros((batch, n))
        self._steps = np.zeros(batch, dtype=np.int64)  # control steps of each row's episode

    def _gain_inverse(self, f_hz: np.ndarray, p: int) -> np.ndarray:
        """conj(G)/(|G|^2 + eps) at the frequencies (..., H+1), zero where a harmonic is skipped."""
        G = np.interp(f_hz, self._f, self._G[p].real) + 1j * np.interp(f_hz, self._f, self._G[p].imag)
        g0 = self._G[p, 0]
        G = np.where(f_hz == 0.0, g0, G)  # DC: the lowest identified frequency's gain
        mag2 = np.abs(G) ** 2
        # beyond the identified band G is unknown (interp would hold its last value): left alone
        keep = (f_hz <= min(self.params.max_hz, self._f[-1])) & (np.sqrt(mag2) >= self.params.min_gain)
        eps = (0.1 * self.params.min_gain) ** 2
        return np.where(keep, np.conj(G) / (mag2 + eps), 0.0)

    def _act(self, obs: np.ndarray, fresh: np.ndarray) -> np.ndarray:
        lay, p = self.layout, self.params
        f_est = lay.contact_force_N(obs)
        if fresh.any():
            self._A[fresh] = 0.0
            self._flt[fresh] = f_est[fresh]
            self._steps[fresh] = 0
        v = lay.speed_kmh(obs) / 3.6
        phi = lay.span_phase(obs)
        e = f_est - lay.target_N(lay.speed_kmh(obs))
        basis = np.exp(1j * phi[..., None] * self._h)  # (B, n_p, H+1)
        f_h = (v / lay.span_length_m)[..., None] * self._h
        learning = None if p.adapt_s is None else self._steps * lay.control_dt_s < p.adapt_s
        self._steps += 1
        for q in range(lay.n_pantographs):
            ginv = self._gain_inverse(f_h[:, q], q)
            new = (1.0 - p.leak) * self._A[:, q] - p.mu * e[:, q, None] * np.conj(basis[:, q]) * ginv
            self._A[:, q] = new if learning is None else np.where(learning[:, None], new, self._A[:, q])
        u = (self._A * basis).real.sum(axis=2)
        if p.kp:
            g = 1.0 - np.exp(-2.0 * np.pi * p.cutoff_hz * lay.control_dt_s)
            self._flt += g * (f_est - self._flt)
            u = u - p.kp * (self._flt - lay.target_N(lay.speed_kmh(obs)))
        return np.clip(u, -lay.max_force_N, lay.max_force_N)

"""Power spectra of contact force or displacement signals.

Used to find dominant excitation frequencies (span passing, dropper
spacing) and the RMS content of a frequency band.
"""

from __future__ import annotations

import numpy as np
from scipy import signal as _sig
from scipy.integrate import trapezoid

from .filters import _band_edges, _finite_1d, _positive

__all__ = ["welch_spectrum", "dominant_frequency", "band_rms", "third_octave_difference_db"]

_DETRENDS = ("constant", "linear")


def welch_spectrum(signal, fs_hz, resolution_hz=1.0, detrend="constant"):
    """One-sided Welch PSD (units^2/Hz): Hann window, 50 % overlap.

    nperseg is the power of two whose resolution fs/nperseg is closest to
    resolution_hz, reduced until it fits in len(signal).
    Returns (freq_hz, psd).
    """
    fs = _positive("fs_hz", fs_hz)
    res = _positive("resolution_hz", resolution_hz)
    if not (detrend is False or (isinstance(detrend, str) and detrend in _DETRENDS)):
        raise ValueError(f"detrend={detrend!r}: must be one of 'constant', 'linear', False")
    x = _finite_1d("signal", signal, min_len=2)
    nperseg = 2 ** max(1, int(round(np.log2(fs / res))))
    while nperseg > x.size:
        nperseg //= 2
    return _sig.welch(
        x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
        detrend=detrend, return_onesided=True, scaling="density",
    )


def _spectrum(freq_hz, psd) -> tuple[np.ndarray, np.ndarray]:
    """Validate a (freq_hz, psd) pair: equal-length finite 1-D arrays, freq increasing."""
    f = _finite_1d("freq_hz", freq_hz)
    p = _finite_1d("psd", psd)
    if f.size != p.size:
        raise ValueError(f"freq_hz, psd: must have equal lengths, got {f.size} and {p.size}")
    if np.any(np.diff(f) <= 0):
        raise ValueError("freq_hz: must be strictly increasing")
    return f, p


def dominant_frequency(freq_hz, psd, band_hz) -> float:
    """Frequency of the largest PSD value with band_hz[0] <= f <= band_hz[1]."""
    f, p = _spectrum(freq_hz, psd)
    lo, hi = _band_edges(band_hz)
    inside = (f >= lo) if hi is None else (f >= lo) & (f <= hi)
    if not np.any(inside):
        raise ValueError(
            f"band_hz={band_hz!r}: holds no frequency bin; freq_hz covers {f[0]:g} to {f[-1]:g} Hz"
        )
    return float(f[inside][np.argmax(p[inside])])


def band_rms(freq_hz, psd, band_hz) -> float:
    """RMS in band_hz: sqrt of the trapezoid integral of psd over the bins inside."""
    f, p = _spectrum(freq_hz, psd)
    lo, hi = _band_edges(band_hz)
    inside = (f >= lo) if hi is None else (f >= lo) & (f <= hi)
    if np.count_nonzero(inside) < 2:
        raise ValueError(
            f"band_hz={band_hz!r}: holds {int(np.count_nonzero(inside))} frequency bin(s), "
            f"needs at least 2; freq_hz covers {f[0]:g} to {f[-1]:g} Hz"
        )
    return float(np.sqrt(trapezoid(p[inside], f[inside])))


def third_octave_difference_db(ref_freq_hz, ref_psd, freq_hz, psd, f_max_hz=200.0, floor=1e-6) -> np.ndarray:
    """Band-averaged PSD of a signal over a reference's, in dB, per third-octave band from 1 Hz up to
    ``f_max_hz``, in the bands where the reference holds more than ``floor`` of its peak (the solvers'
    agreement criterion: every band within 1 dB). Each spectrum may have its own frequency grid."""
    fr, pr = _spectrum(ref_freq_hz, ref_psd)
    fm, pm = _spectrum(freq_hz, psd)
    out = []
    edges = 2.0 ** np.arange(0, 9.01, 1 / 3)
    for lo, hi in zip(edges[:-1], edges[1:]):
        if lo >= f_max_hz:
            break
        sr, sm = (fr >= lo) & (fr < min(hi, f_max_hz)), (fm >= lo) & (fm < min(hi, f_max_hz))
        if sr.any() and pr[sr].mean() > floor * pr.max():
            out.append(10 * np.log10(pm[sm].mean() / pr[sr].mean()))
    return np.array(out)

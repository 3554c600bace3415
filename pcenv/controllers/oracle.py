"""What the actuator could do with perfect knowledge: the best open-loop command for one episode.

No causal controller does better than the command optimised for the very episode it runs on, with
the whole line, the irregularity and the plant known in advance. This module approaches that
command by iterative learning control (ILC) over identical repeated passes of the episode (the
simulator is deterministic for a seed, so pass k + 1 meets exactly the disturbance of pass k):

    u_{k+1} = clip(u_k - step * IFFT[ conj(G) / (|G|^2 + eps) * FFT(e_k) ], +-max_force_N)

``e_k`` the 0-20 Hz contact-force error against the passive episode's mean over the evaluation
section (so the mean force is kept), ``G(f)`` the identified response from command to contact
force (:func:`pcenv.controllers.identify.identify_response`: it includes the hold and the
actuator's delay and lag). The update is zero-phase, i.e. non-causal: it uses the error's future.
What it reaches is achieved by a command within the actuator's limits, so a std target at or
above it is within the actuator's authority; it is not proven optimal (G is a line-averaged
model of the plant), so the best command may do better still.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class OracleResult:
    """Each pass's EN 50367 statistics (``history``: one dict of (n_pantographs,) arrays per
    pass, pass 0 passive) and the best pass's command (N, (n_steps, n_pantographs))."""

    history: list
    best_pass: int
    command_N: np.ndarray

    @property
    def best(self) -> dict:
        return self.history[self.best_pass]


def _run(env, seed: int, speed_kmh: float, actions: np.ndarray):
    """One episode with action row k at control step k (the last row held): (episode_metrics,
    solver-rate record); RuntimeError if the simulation fails."""
    env.reset(seed=seed, options={"speed_kmh": float(speed_kmh)})
    k = 0
    while True:
        _, _, term, trunc, info = env.step(actions[min(k, len(actions) - 1)].astype(np.float32))
        k += 1
        if term:
            raise RuntimeError(f"oracle pass at {speed_kmh:g} km/h, seed {seed} failed: {info.get('error')}")
        if trunc:
            return info["episode_metrics"], env.unwrapped.episode_record()


def _interp_response(G: np.ndarray, freqs_hz: np.ndarray, f: np.ndarray) -> np.ndarray:
    """G (n_p, n_f) at the identified frequencies, linearly interpolated in real and imaginary
    part onto f (held constant below the lowest and above the highest)."""
    return np.stack([np.interp(f, freqs_hz, g.real) + 1j * np.interp(f, freqs_hz, g.imag) for g in G])


def _inverse(G, freqs_hz, f, regularisation, band_hz) -> np.ndarray:
    """The learning filter conj(G) / (|G|^2 + eps) on the FFT grid f, zero outside the band."""
    Gf = _interp_response(G, freqs_hz, f)
    inv = np.conj(Gf) / (np.abs(Gf) ** 2 + regularisation * float(np.max(np.abs(G) ** 2)))
    inv[:, (f < band_hz[0]) | (f > band_hz[1])] = 0.0
    return inv


def oracle_feedforward(env, seed: int, speed_kmh: float, passes: int = 30, gain: float = 0.5,
                       regularisation: float = 0.02, band_hz: tuple = (0.0, 20.0), response=None,
                       span_harmonics: int | None = None, reidentify: int = 0, progress=None) -> OracleResult:
    """Iterative learning of the open-loop command of episode ``reset(seed, speed_kmh)`` (see the
    module doc). ``response``: (frequencies_hz, G) to use instead of identifying it on ``env`` at
    this speed; ``regularisation``: eps as a share of the largest |G|^2 (keeps the inverse bounded
    where the actuator barely reaches the contact). The pass with the lowest mean std over the
    pantographs is kept; a pass worse than the best so far sends the next update back to the best
    command with half the step (backtracking: the line-averaged G is only a model of the plant, and
    at the higher speeds a full step overshoots after a few passes). ``span_harmonics``: H to keep
    the command span-periodic (after each update it is projected onto harmonics 0..H of the span
    phase, fitted over the section), the bound of every span-periodic feedforward; None: any
    command. ``reidentify``: how many times, at such a pass, the response is identified afresh about
    the best command (the plant's operating point moves once the command lifts the contact: at
    400 km/h passive loses contact 1.9 % of the time) before halving the step. Every pass is a full
    episode, each identification seven."""
    from pcenv.controllers.identify import DEFAULT_FREQUENCIES_HZ, identify_response
    from pcenv.metrics.filters import zero_phase_filter

    if isinstance(passes, bool) or not isinstance(passes, int) or passes < 1:
        raise ValueError(f"passes={passes!r}: must be an integer >= 1")
    if not 0.0 < gain <= 1.0:
        raise ValueError(f"gain={gain!r}: must be in (0, 1]")
    if span_harmonics is not None and (isinstance(span_harmonics, bool) or not isinstance(span_harmonics, int)
                                       or span_harmonics < 0):
        raise ValueError(f"span_harmonics={span_harmonics!r}: must be None or an integer >= 0")
    if isinstance(reidentify, bool) or not isinstance(reidentify, int) or reidentify < 0:
        raise ValueError(f"reidentify={reidentify!r}: must be an integer >= 0")
    if not regularisation > 0.0:
        raise ValueError(f"regularisation={regularisation!r}: must be > 0")
    u = env.unwrapped
    n_p = u.n_pantographs
    dtc = u.control_dt_s
    max_N = u.actuator_params.max_force_N
    if response is None:
        freqs = np.asarray(DEFAULT_FREQUENCIES_HZ)
        G = identify_response(env, speed_kmh, freqs, seed=seed)
    else:
        freqs, G = np.asarray(response[0], dtype=float), np.asarray(response[1], dtype=complex)
    m, rec = _run(env, seed, speed_kmh, np.zeros((1, n_p)))
    n_steps = int(round(rec["t_s"][-1] / dtc))
    cmd = np.zeros((n_steps, n_p))
    history = [m]
    F_ref = np.asarray(m["mean_N"], dtype=float)  # the passive mean: the error keeps it
    n_fft = 2 * n_steps
    f = np.fft.rfftfreq(n_fft, dtc)
    inv = _inverse(G, freqs, f, regularisation, band_hz)
    refits = 0
    x0, x1 = u.section_m
    # the middle of each held step (the response was fitted to commands sampled at the step's start,
    # so the update leads by half a step: 7 degrees at 20 Hz with 2 ms steps, which slows the
    # learning a little and does not move where it converges)
    t_cmd = (np.arange(n_steps) + 0.5) * dtc
    best, best_std, best_rec, step = 0, float(np.mean(m["std_N"])), rec, gain
    basis = None
    if span_harmonics is not None:  # per pantograph: (n_steps, 2H + 1) harmonics of its span phase
        span = u.scenario.catenary.span_length_m
        basis = []
        for p in range(n_p):
            x = np.interp(t_cmd, rec["t_s"], rec["position_m"][:, p])
            ph = 2 * np.pi * x / span
            cols = [np.ones_like(ph)] + [trig(h * ph) for h in range(1, span_harmonics + 1) for trig in (np.cos, np.sin)]
            basis.append((np.stack(cols, axis=1), (x >= x0) & (x <= x1)))
    for k in range(1, passes + 1):
        t = rec["t_s"]
        fs = 1.0 / float(np.median(np.diff(t)))
        for p in range(n_p):
            F = zero_phase_filter(rec["pantograph_force_N"][:, p], fs, band_hz=band_hz)
            x = rec["position_m"][:, p]
            e = np.where((x >= x0) & (x <= x1), F - F_ref[p], 0.0)
            e_c = np.interp(t_cmd, t, e)
            du = np.fft.irfft(inv[p] * np.fft.rfft(e_c, n_fft), n_fft)[:n_steps]
            c = cmd[:, p] - step * du
            if basis is not None:
                B, inside = basis[p]
                c = B @ np.linalg.lstsq(B[inside], c[inside], rcond=None)[0]
            cmd[:, p] = np.clip(c, -max_N, max_N)
        m, rec = _run(env, seed, speed_kmh, cmd / max_N)
        history.append(m)
        s = float(np.mean(m["std_N"]))
        if s < best_std:
            best, best_std, best_cmd, best_rec = k, s, cmd.copy(), rec
        else:  # the update overshot where the model is off: back to the best command, and
            cmd, rec = best_cmd.copy() if best > 0 else np.zeros_like(cmd), best_rec
            if refits < reidentify and best > 0:  # the response identified about it, full step
                refits += 1
                G = identify_response(env, speed_kmh, freqs, seed=seed, base_actions=best_cmd / max_N)
                inv = _inverse(G, freqs, f, regularisation, band_hz)
                step = gain
            else:  # or half the step
                step = 0.5 * step
        if progress is not None:
            progress(k, m)
    return OracleResult(history, best, best_cmd if best > 0 else np.zeros((n_steps, n_p)))

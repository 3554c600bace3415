"""Frequency response of an environment from actuator command to contact force, identified by
simulation: the model a span-periodic feedforward needs to adapt stably.

The simulator is deterministic for a seed, so an episode driven by a sum of sines minus the
passive episode with the same seed is exactly the response to the command (no noise to average
out). Each frequency's complex gain G(f) is the least-squares fit of that difference to a sine
and a cosine over the evaluation section: a command A sin(2 pi f t) gives a force change
A |G| sin(2 pi f t + arg G). The command is sampled at the control steps and held, so G
includes the hold, the actuator's delay and lag, the pantograph and the catenary.
"""

from __future__ import annotations

import numpy as np

TUNE_SPEEDS_KMH = (270.0, 330.0, 390.0)
TUNE_SPEEDS_BY_ENV = {"pcenv/PantographLite-v0": (210.0, 260.0, 310.0)}  # its training range: 200-320 km/h


def tune_speeds(env_id: str) -> tuple[float, ...]:
    """Tuning (and identification) speeds of an environment id (km/h): inside its training range,
    none a test speed."""
    return TUNE_SPEEDS_BY_ENV.get(env_id, TUNE_SPEEDS_KMH)


DEFAULT_FREQUENCIES_HZ = (0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0,
                          16.0, 18.0, 20.0, 22.0, 25.0)


def _episode(env, seed: int, speed_kmh: float, command):
    """Run one episode; command(t_s) -> (n_p,) action or None (passive). Returns the record."""
    u = env.unwrapped
    env.reset(seed=seed, options={"speed_kmh": speed_kmh})
    n_p = u.n_pantographs
    done, t = False, 0.0
    while not done:
        a = np.zeros(n_p) if command is None else command(t)
        _, _, term, trunc, info = env.step(a)
        if term:
            raise RuntimeError(f"identification episode failed at {info['t_s']:.3f} s: {info.get('error')}")
        done = trunc
        t = info["t_s"]
    return u.episode_record()


def identify_response(env, speed_kmh: float, frequencies_hz=DEFAULT_FREQUENCIES_HZ, amplitude_N: float = 20.0,
                      seed: int = 0, per_run: int = 4, base_actions=None) -> np.ndarray:
    """Complex gain (N of contact force per N of command) of each pantograph's own actuator at each
    frequency: an array (n_pantographs, n_frequencies). ``per_run`` frequencies share one episode
    (phases spread so their sum stays below ``per_run * amplitude_N``); every pantograph's actuator
    gets the same sines, each pantograph's force is fitted alone (cross-coupling between pantographs
    is not separated). ``base_actions``: (n_steps, n_pantographs) actions the sines ride on (the
    response about that operating point; the last row held), None: about the passive episode."""
    u = env.unwrapped
    freqs = np.asarray(frequencies_hz, dtype=float)
    if freqs.ndim != 1 or freqs.size == 0 or not np.all(freqs > 0):
        raise ValueError(f"frequencies_hz={frequencies_hz!r}: must be a non-empty list of frequencies > 0 Hz")
    n_p = u.n_pantographs
    base_command = None
    if base_actions is not None:
        rows = np.asarray(base_actions, dtype=float)

        def base_command(t):  # the row of the control step that starts at t
            return rows[min(int(round(t / u.control_dt_s)), len(rows) - 1)]
    base = _episode(env, seed, speed_kmh, base_command)
    x0, x1 = u.section_m
    G = np.zeros((n_p, freqs.size), dtype=complex)
    scale = amplitude_N / u.actuator_params.max_force_N
    for g0 in range(0, freqs.size, per_run):
        group = freqs[g0:g0 + per_run]
        phases = np.pi * np.arange(group.size) ** 2 / max(group.size, 1)  # Schroeder-like: low crest factor

        def command(t, group=group, phases=phases):
            sines = np.full(n_p, scale * np.sin(2 * np.pi * group * t + phases).sum())
            return sines if base_command is None else base_command(t) + sines

        rec = _episode(env, seed, speed_kmh, command)
        t = rec["t_s"]
        dF = rec["pantograph_force_N"] - base["pantograph_force_N"]
        for p in range(n_p):
            x = rec["position_m"][:, p]
            inside = (x >= x0) & (x <= x1)
            tt = t[inside]
            # the command is held over each control step: its sample times are the step starts
            cols = [np.ones_like(tt)]
            for f, ph in zip(group, phases):
                cols += [np.sin(2 * np.pi * f * tt + ph), np.cos(2 * np.pi * f * tt + ph)]
            coef, *_ = np.linalg.lstsq(np.stack(cols, axis=1), dF[inside, p], rcond=None)
            for i in range(group.size):
                G[p, g0 + i] = (coef[1 + 2 * i] + 1j * coef[2 + 2 * i]) / amplitude_N
    return G

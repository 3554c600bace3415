"""Observation layout, scaling and sensor models of the pantograph environments.

An observation is one block per pantograph, concatenated. Every entry is the physical value
divided by its scale, then clipped to its bounds (float32). ``observation_table`` lists them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pcenv.config.loader import ArgumentError, lenient_float
from pcenv.errors import ConfigError

SENSOR_GROUPS = ("force_N", "accel_ms2", "frame_disp_m", "frame_vel_ms", "actuator_N")
DEFAULT_SENSOR_NOISE_STD = {"force_N": 2.0, "accel_ms2": 2.0, "frame_disp_m": 5e-4, "frame_vel_ms": 5e-3,
                            "actuator_N": 1.0}
DEFAULT_SENSOR_CUTOFF_HZ = {g: None for g in SENSOR_GROUPS}

FORCE_SCALE_N = 100.0
ACCEL_SCALE_MS2 = 50.0
DISP_SCALE_M = 0.05
VEL_SCALE_MS = 0.5
SPEED_SCALE_KMH = 300.0
OBSERVATION_MODES = ("measured", "privileged")


# The signals an entry reads (``ObsEntry.source``), each a flat array per environment: the sensor
# groups (measured: filtered and noised), then the exact ones. Indices run pantograph by pantograph,
# collector by collector; the histories row by row (row k - 1 for k steps ago, then as the rest).
EXACT_SIGNALS = ("speed_kmh", "span_sin", "span_cos", "ft_hist", "act_hist")
PRIVILEGED_SIGNALS = ("contact_N", "wire_uplift_m", "wire_vel_ms")
SIGNALS = SENSOR_GROUPS + EXACT_SIGNALS + PRIVILEGED_SIGNALS


@dataclass(frozen=True)
class ObsEntry:
    name: str
    unit: str
    scale: float
    low: float
    high: float
    group: str | None  # sensor group (noise and bandwidth), None: exact
    meaning: str
    source: str  # the signal it reads (one of SIGNALS)
    index: int  # its place in that signal's flat array


def _block(p: int, n_p: int, n_coll: int, history_len: int, action_history_len: int, max_force_N: float,
           privileged: bool) -> list[ObsEntry]:
    """Pantograph p's entries, in observation order (the one place that says the order)."""
    e: list[ObsEntry] = []
    pre = f"p{p}."

    def add(name, unit, scale, low, high, source, index, meaning, sensed=False):
        e.append(ObsEntry(pre + name, unit, scale, low, high, source if sensed else None, meaning, source, index))

    for j in range(n_coll):
        add(f"F_t[{j}]", "N", FORCE_SCALE_N, -10.0, 10.0, "force_N", p * n_coll + j,
            "measured strip-to-frame force F_t = F_c - M_t a_strip of collector j", sensed=True)
    for j in range(n_coll):
        add(f"a_strip[{j}]", "m/s^2", ACCEL_SCALE_MS2, -10.0, 10.0, "accel_ms2", p * n_coll + j,
            "vertical acceleration of collector j at its strip centre", sensed=True)
    add("frame_disp", "m", DISP_SCALE_M, -10.0, 10.0, "frame_disp_m", p,
        "frame displacement (uplift DOFs) from the static state, + up", sensed=True)
    add("frame_vel", "m/s", VEL_SCALE_MS, -10.0, 10.0, "frame_vel_ms", p, "frame velocity, + up", sensed=True)
    add("actuator_force", "N", max_force_N, -2.0, 2.0, "actuator_N", p, "applied actuator force, + up", sensed=True)
    add("speed", "km/h", SPEED_SCALE_KMH, 0.0, 2.0, "speed_kmh", 0, "train speed")
    add("span_sin", "1", 1.0, -1.0, 1.0, "span_sin", p, "sin(2 pi x / span length), x the pantograph position")
    add("span_cos", "1", 1.0, -1.0, 1.0, "span_cos", p, "cos(2 pi x / span length)")
    for k in range(1, history_len + 1):
        for j in range(n_coll):
            add(f"F_t_hist[{k}][{j}]", "N", FORCE_SCALE_N, -10.0, 10.0, "ft_hist",
                (k - 1) * n_p * n_coll + p * n_coll + j,
                "measured F_t of collector j, k control steps ago (k = 1: the previous step)")
    for k in range(1, action_history_len + 1):
        add(f"action_hist[{k}]", "1", 1.0, -1.0, 1.0, "act_hist", (k - 1) * n_p + p,
            "clipped action k control steps ago (k = 1: the action that led here)")
    if privileged:
        for j in range(n_coll):
            add(f"F_c[{j}]", "N", FORCE_SCALE_N, 0.0, 10.0, "contact_N", p * n_coll + j,
                "true (vertical) contact force of collector j")
        for j in range(n_coll):
            add(f"wire_uplift[{j}]", "m", DISP_SCALE_M, -10.0, 10.0, "wire_uplift_m", p * n_coll + j,
                "contact-wire uplift at collector j (from the unloaded static state)")
        for j in range(n_coll):
            add(f"wire_vel[{j}]", "m/s", VEL_SCALE_MS, -10.0, 10.0, "wire_vel_ms", p * n_coll + j,
                "contact-wire vertical velocity at collector j")
    return e


def observation_entries(n_pantographs: int, n_collectors: int, history_len: int, action_history_len: int,
                        max_force_N: float, privileged: bool) -> list[ObsEntry]:
    """Every observation entry in order."""
    out: list[ObsEntry] = []
    for p in range(n_pantographs):
        out += _block(p, n_pantographs, n_collectors, history_len, action_history_len, max_force_N, privileged)
    return out


def _run(indices: list[int]) -> int | slice | np.ndarray:
    """An index for one, a slice for consecutive indices (both cheaper to copy by), else an array."""
    if len(indices) == 1:
        return indices[0]
    if indices == list(range(indices[0], indices[0] + len(indices))):
        return slice(indices[0], indices[0] + len(indices))
    return np.array(indices)


def gather_plan(entries: list[ObsEntry]) -> list[tuple[str, int | slice | np.ndarray, int | slice | np.ndarray]]:
    """(source, positions in the observation, indices in the source) per signal the entries read,
    in order of first use: ``raw[positions] = signal[indices]`` fills the raw observation."""
    where: dict[str, tuple[list[int], list[int]]] = {}
    for i, e in enumerate(entries):
        dst, src = where.setdefault(e.source, ([], []))
        dst.append(i)
        src.append(e.index)
    return [(source, _run(dst), _run(src)) for source, (dst, src) in where.items()]


def observation_table(entries: list[ObsEntry], compact: bool = True) -> str:
    """Markdown table of the entries; ``compact`` folds collector and history indices into j and k."""
    rows = ["| index | name | unit | scale | bounds (scaled) | meaning |", "|---|---|---|---|---|---|"]
    groups: list[list] = []
    for i, e in enumerate(entries):
        name = e.name
        if compact:
            head, _, rest = name.partition("[")
            if rest:
                n_idx = name.count("[")
                name = head + ("[k][j]" if n_idx == 2 else "[k]" if "_hist" in head else "[j]")
        if groups and groups[-1][1] == name:
            groups[-1][2] = i
        else:
            groups.append([i, name, i, e])
    for first, name, last, e in groups:
        idx = f"{first}" if first == last else f"{first}-{last}"
        rows.append(f"| {idx} | `{name}` | {e.unit} | {e.scale:g} | [{e.low:g}, {e.high:g}] | {e.meaning} |")
    return "\n".join(rows)


def _sensor_dict(arg: str, given, defaults: dict, what: str) -> dict:
    """``defaults`` updated by ``given`` (None or a dict over SENSOR_GROUPS), each value checked."""
    out = dict(defaults)
    if given is None:
        return out
    if not isinstance(given, dict):
        raise ArgumentError(arg, given, f"must be None or a dict with keys among {list(SENSOR_GROUPS)}")
    for key, value in given.items():
        if key not in SENSOR_GROUPS:
            raise ArgumentError(f"{arg}[{key!r}]", value, "unknown sensor group",
                                f"{arg}[{key!r}]: unknown sensor group; allowed are {list(SENSOR_GROUPS)}")
        if what == "cutoff" and value is None:
            out[key] = None
            continue
        try:
            v = lenient_float(value)
        except ConfigError:
            v = math.nan
        if not (v >= 0 if what == "std" else v > 0):  # (False for NaN)
            need = "a finite std >= 0 (in the group's unit)" if what == "std" else "None or a cutoff > 0 Hz"
            raise ArgumentError(f"{arg}[{key!r}]", value, f"must be {need}")
        out[key] = v
    return out


def sensor_noise_std(given) -> dict[str, float]:
    """Noise std per group: the defaults updated by ``given`` (the argument ``sensor_noise_std``)."""
    return _sensor_dict("sensor_noise_std", given, DEFAULT_SENSOR_NOISE_STD, "std")


def sensor_cutoff_hz(given) -> dict[str, float | None]:
    """Low-pass cutoff per group (Hz or None): the defaults updated by ``given`` (``sensor_cutoff_hz``)."""
    return _sensor_dict("sensor_cutoff_hz", given, DEFAULT_SENSOR_CUTOFF_HZ, "cutoff")


def lowpass_gain(cutoff_hz: float | None, dt_s: float) -> float:
    """Per-step gain k of the first-order low-pass y += k (x - y); 1 (no filter) for None."""
    if cutoff_hz is None:
        return 1.0
    return 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * dt_s)


def scale_and_clip(raw: np.ndarray, scale: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Scaled, clipped float32 observation; non-finite entries are set to 0 (never NaN out)."""
    x = raw / scale
    x = np.where(np.isfinite(x), x, 0.0)
    return np.minimum(np.maximum(x, low), high).astype(np.float32)  # (np.clip: the same, 3x the overhead)

"""Observation layout, scaling and sensor models of the pantograph environments.

An observation is one block per pantograph, concatenated. Every entry is the physical value
divided by its scale, then clipped to its bounds (float32). ``observation_table`` lists them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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


@dataclass(frozen=True)
class ObsEntry:
    name: str
    unit: str
    scale: float
    low: float
    high: float
    group: str | None  # sensor group (noise and bandwidth), None: exact
    meaning: str


def _block(p: int, n_coll: int, history_len: int, action_history_len: int, max_force_N: float,
           privileged: bool) -> list[ObsEntry]:
    e: list[ObsEntry] = []
    pre = f"p{p}."
    for j in range(n_coll):
        e.append(ObsEntry(f"{pre}F_t[{j}]", "N", FORCE_SCALE_N, -10.0, 10.0, "force_N",
                          "measured strip-to-frame force F_t = F_c - M_t a_strip of collector j"))
    for j in range(n_coll):
        e.append(ObsEntry(f"{pre}a_strip[{j}]", "m/s^2", ACCEL_SCALE_MS2, -10.0, 10.0, "accel_ms2",
                          "vertical acceleration of collector j at its strip centre"))
    e.append(ObsEntry(f"{pre}frame_disp", "m", DISP_SCALE_M, -10.0, 10.0, "frame_disp_m",
                      "frame displacement (uplift DOFs) from the static state, + up"))
    e.append(ObsEntry(f"{pre}frame_vel", "m/s", VEL_SCALE_MS, -10.0, 10.0, "frame_vel_ms", "frame velocity, + up"))
    e.append(ObsEntry(f"{pre}actuator_force", "N", max_force_N, -2.0, 2.0, "actuator_N",
                      "applied actuator force, + up"))
    e.append(ObsEntry(f"{pre}speed", "km/h", SPEED_SCALE_KMH, 0.0, 2.0, None, "train speed"))
    e.append(ObsEntry(f"{pre}span_sin", "1", 1.0, -1.0, 1.0, None,
                      "sin(2 pi x / span length), x the pantograph position"))
    e.append(ObsEntry(f"{pre}span_cos", "1", 1.0, -1.0, 1.0, None, "cos(2 pi x / span length)"))
    for k in range(1, history_len + 1):
        for j in range(n_coll):
            e.append(ObsEntry(f"{pre}F_t_hist[{k}][{j}]", "N", FORCE_SCALE_N, -10.0, 10.0, None,
                              "measured F_t of collector j, k control steps ago (k = 1: the previous step)"))
    for k in range(1, action_history_len + 1):
        e.append(ObsEntry(f"{pre}action_hist[{k}]", "1", 1.0, -1.0, 1.0, None,
                          "clipped action k control steps ago (k = 1: the action that led here)"))
    if privileged:
        for j in range(n_coll):
            e.append(ObsEntry(f"{pre}F_c[{j}]", "N", FORCE_SCALE_N, 0.0, 10.0, None,
                              "true (vertical) contact force of collector j"))
        for j in range(n_coll):
            e.append(ObsEntry(f"{pre}wire_uplift[{j}]", "m", DISP_SCALE_M, -10.0, 10.0, None,
                              "contact-wire uplift at collector j (from the unloaded static state)"))
        for j in range(n_coll):
            e.append(ObsEntry(f"{pre}wire_vel[{j}]", "m/s", VEL_SCALE_MS, -10.0, 10.0, None,
                              "contact-wire vertical velocity at collector j"))
    return e


def observation_entries(n_pantographs: int, n_collectors: int, history_len: int, action_history_len: int,
                        max_force_N: float, privileged: bool) -> list[ObsEntry]:
    """Every observation entry in order."""
    out: list[ObsEntry] = []
    for p in range(n_pantographs):
        out += _block(p, n_collectors, history_len, action_history_len, max_force_N, privileged)
    return out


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


def sensor_settings(noise_std, cutoff_hz) -> tuple[dict[str, float], dict[str, float | None]]:
    """Noise std per group (defaults updated by ``noise_std``) and low-pass cutoffs (Hz or None)."""
    noise = dict(DEFAULT_SENSOR_NOISE_STD)
    cut = dict(DEFAULT_SENSOR_CUTOFF_HZ)
    for arg, given, target, what in (("sensor_noise_std", noise_std, noise, "std"),
                                     ("sensor_cutoff_hz", cutoff_hz, cut, "cutoff")):
        if given is None:
            continue
        if not isinstance(given, dict):
            raise ValueError(f"{arg}={given!r}: must be None or a dict with keys among {list(SENSOR_GROUPS)}")
        for key, value in given.items():
            if key not in SENSOR_GROUPS:
                raise ValueError(f"{arg}[{key!r}]: unknown sensor group; allowed are {list(SENSOR_GROUPS)}")
            if what == "cutoff" and value is None:
                target[key] = None
                continue
            try:
                v = float(value)
            except (TypeError, ValueError):
                v = math.nan
            ok = math.isfinite(v) and (v >= 0 if what == "std" else v > 0) and not isinstance(value, bool)
            if not ok:
                need = "a finite std >= 0 (in the group's unit)" if what == "std" else "None or a cutoff > 0 Hz"
                raise ValueError(f"{arg}[{key!r}]={value!r}: must be {need}")
            target[key] = v
    return noise, cut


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

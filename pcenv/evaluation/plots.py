"""Figures of an evaluation: contact-force traces, a bar chart per speed, learning curves."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path, dpi: int = 110) -> Path:
    """The figure as PNG, written atomically (a reader sees the old figure or the new one)."""
    from pcenv.io import atomic_write_bytes

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write_bytes(path, buf.getvalue())


def _label(name: str) -> str:
    """A policy file by its folder and stem (seed0/final_model: seeds of one run name stay apart)."""
    from pcenv.evaluation.protocol import short_name

    return short_name(name)[:-4] if name.endswith(".zip") else name


def plot_evaluation(result: dict, out_dir: str | Path) -> list[Path]:
    """Write the figures of ``evaluate(..., keep_traces=True)`` into ``out_dir``; returns their paths."""
    plt = _plt()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    rows = result["results"]
    names = list(dict.fromkeys(r["controller"] for r in rows))
    speeds = result["speeds_kmh"]
    n_p = 1 + max(r["pantograph"] for r in rows)
    # bar chart: std per speed and controller (pantograph 0; one panel per pantograph)
    fig, axes = plt.subplots(1, n_p, figsize=(4 + 2.2 * len(speeds), 4), squeeze=False)
    for p in range(n_p):
        ax = axes[0, p]
        w = 0.8 / len(names)
        for i, name in enumerate(names):
            vals = [next(r["std_N"] for r in rows if r["controller"] == name and r["speed_kmh"] == v
                         and r["pantograph"] == p) for v in speeds]
            err = [next(r["std_spread"] for r in rows if r["controller"] == name and r["speed_kmh"] == v
                        and r["pantograph"] == p) for v in speeds]
            ax.bar(np.arange(len(speeds)) + (i - (len(names) - 1) / 2) * w, vals, w, yerr=err, label=_label(name))
        ax.set_xticks(np.arange(len(speeds)), [f"{v:g}" for v in speeds])
        ax.set_xlabel("speed (km/h)")
        ax.set_ylabel("contact force std, 0-20 Hz (N)")
        ax.set_title(f"{result['env']}" + (f", pantograph {p}" if n_p > 1 else ""))
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = out / "std_by_speed.png"
    _save(fig, path)
    plt.close(fig)
    written.append(path)
    # traces: first episode at each speed, every controller, over the section
    traces = result.get("_traces", {})
    x0, x1 = result.get("_section_m", (None, None))
    for v in speeds:
        fig, axes = plt.subplots(n_p, 1, figsize=(10, 3.2 * n_p), squeeze=False)
        for p in range(n_p):
            ax = axes[p, 0]
            for name in names:
                rec = traces.get((name, v))
                if rec is None:
                    continue
                x = rec["position_m"][:, p]
                keep = (x >= x0) & (x <= x1) if x0 is not None else slice(None)
                ax.plot(x[keep], rec["pantograph_force_N"][keep, p], lw=0.8, label=_label(name))
            ax.set_xlabel("position (m)")
            ax.set_ylabel("contact force (N)")
            ax.set_title(f"{v:g} km/h, episode seed {result['episode_seeds'][0]}" + (f", pantograph {p}" if n_p > 1 else ""))
            ax.legend(fontsize=8, ncol=len(names))
        fig.tight_layout()
        path = out / f"traces_{v:g}kmh.png"
        _save(fig, path)
        plt.close(fig)
        written.append(path)
    # learning curves of the policies whose run folder is at hand (progress.csv)
    for name, run in (result.get("_runs") or {}).items():
        path = learning_curve(run, out / f"learning_{_label(name).replace('/', '_')}.png") if run is not None else None
        if path is not None:
            written.append(path)
    return written


def learning_curve(run_dir, path) -> Path | None:
    """Episode std and return against env steps from a run folder's ``progress.csv`` (None if absent)."""
    run = Path(run_dir)
    files = [run / "progress.csv", run.parent / "progress.csv"]
    src = next((f for f in files if f.exists()), None)
    if src is None:
        return None
    with open(src, newline="") as fh:
        data = list(csv.DictReader(fh))
    xkey = "time/total_timesteps"
    keys = [k for k in ("rollout/ep_rew_mean", "episode/std_N", "eval/mean_reward") if data and k in data[0]]
    if not data or xkey not in data[0] or not keys:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, len(keys), figsize=(4.5 * len(keys), 3.5), squeeze=False)
    for ax, key in zip(axes[0], keys):
        pts = [(float(r[xkey]), float(r[key])) for r in data if r.get(key) not in (None, "")]
        if pts:
            ax.plot(*zip(*pts))
        ax.set_xlabel("env steps")
        ax.set_title(key)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
    return Path(path)

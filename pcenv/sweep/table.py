"""The results table of a sweep (one row per case: the grid values, the repeat, the summary
statistics per pantograph, the solver and the wall time), written as CSV and Parquet, and plots
of each statistic against the first grid key (one line per value of the second)."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from pcenv.io import atomic_write_bytes, atomic_write_text
from pcenv.reproduce import jobs as J

TABLE_CSV = "results.csv"
TABLE_PARQUET = "results.parquet"
FAILED_DIR = "failed"  # one record per failed case: its error and config hash
STATS = ("mean_N", "std_N", "stat_max_N", "stat_min_N", "max_N", "min_N", "loss_pct")  # (ForceStats.to_dict)
PLOTTED = ("mean_N", "std_N", "stat_min_N", "max_N", "loss_pct")


def _value(text: str):
    """A grid value as the table holds it: a number where it reads as one, else the text."""
    try:
        return float(text)
    except ValueError:
        return text


def _row(sc, keys, rec: dict | None, error: str | None) -> dict:
    row = {k: _value(sc.values[k]) for k in keys}
    row.update(repeat=sc.repeat, case=sc.case.id, status="failed" if error is not None else "ok", error=error or "")
    if rec is not None:
        summary = rec["summary"]
        for i, pan in enumerate(summary["pantographs"]):
            for s in STATS:
                row[f"p{i}_{s}"] = pan["total"][s]
            for ax, g in pan["accel_peak_g"].items():
                row[f"p{i}_accel_peak_{ax}_g"] = g
        row["uplift_max_mm"] = summary["uplift_max_mm"]
        row["solver"] = rec.get("solver", summary.get("solver"))
        row["wall_s"] = rec.get("wall_s", summary.get("wall_s"))
    return row


def results_table(out: Path, cases, keys, hashes: dict):
    """The table of the cases stored in ``out`` (finished, or failed with this config), in grid order."""
    import pandas as pd

    rows = []
    for sc in cases:
        cid = sc.case.id
        if J.is_done(out, cid, hashes[cid]):
            rows.append(_row(sc, keys, J.read_record(out, cid), None))
            continue
        try:
            failed = json.loads((Path(out) / FAILED_DIR / f"{cid}.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue  # not run (yet): an interrupted sweep
        if failed.get("hash") == hashes[cid]:
            rows.append(_row(sc, keys, None, str(failed.get("error", ""))))
    return pd.DataFrame(rows)


def write_table(out: Path, table) -> list[Path]:
    """``results.csv`` and ``results.parquet``, each written atomically."""
    out = Path(out)
    csv = atomic_write_text(out / TABLE_CSV, table.to_csv(index=False, float_format="%.9g"))
    buf = io.BytesIO()
    table.to_parquet(buf, index=False)
    return [csv, atomic_write_bytes(out / TABLE_PARQUET, buf.getvalue())]


def plot_table(folder: Path, table, keys) -> list[Path]:
    """One PNG per statistic (pantograph 0's and the others'): the statistic against the first
    grid key, one line per value of the second (the mean over repeats, their spread as bars)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = table[table["status"] == "ok"] if len(table) else table
    if not len(ok):
        return []
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    x_key = keys[0]
    line_key = keys[1] if len(keys) > 1 else None
    pans = sorted({int(c.split("_")[0][1:]) for c in ok.columns if c.startswith("p") and c.endswith("_std_N")})
    numeric = all(isinstance(v, float) for v in ok[x_key])
    out = []
    for stat in PLOTTED:
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        groups = [(None, ok)] if line_key is None else list(ok.groupby(line_key, sort=False))
        for label, part in groups:
            for i in pans:
                col = f"p{i}_{stat}"
                agg = part.groupby(x_key, sort=False)[col].agg(["mean", "std", "count"]).reset_index()
                xs = agg[x_key].to_numpy() if numeric else np.arange(len(agg))
                shown = f"{label:g}" if isinstance(label, float) else str(label)
                name = ", ".join(s for s in ((f"{line_key}={shown}" if line_key else ""),
                                             (f"pantograph {i}" if len(pans) > 1 else "")) if s)
                yerr = agg["std"].to_numpy() if (agg["count"] > 1).any() else None
                ax.errorbar(xs, agg["mean"].to_numpy(), yerr=yerr, marker="o", capsize=3, label=name or None)
                if not numeric:
                    ax.set_xticks(xs, [str(v) for v in agg[x_key]])
        ax.set_xlabel(x_key)
        ax.set_ylabel(stat.replace("_N", " (N)").replace("_pct", " (%)"))
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        fig.tight_layout()
        path = folder / f"{stat}.png"
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110)
        plt.close(fig)
        out.append(atomic_write_bytes(path, buf.getvalue()))
    return out

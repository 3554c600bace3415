"""One row of docs/benchmarks.md's "Agreement at the bundled settings" from two `pcenv simulate`
folders (modal and reference): 0-20 Hz statistics from each summary.json, the worst third-octave
band of the unfiltered total force to 200 Hz from each timeseries.csv (Welch, 1.024 s segments, the
bands where the reference holds more than 1e-6 of its peak: pcenv.metrics.spectra.
third_octave_difference_db, as the solvers' agreement tests), and the peak strip acceleration.

    .venv/bin/python scripts/agreement_row.py MODAL_DIR REFERENCE_DIR
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.signal import welch

from pcenv.metrics.spectra import third_octave_difference_db


def _psd(folder: Path):
    ts = pd.read_csv(folder / "timeseries.csv")
    dt = float(ts["t_s"].iloc[1] - ts["t_s"].iloc[0])
    return welch(ts["p0_fy_N"].to_numpy(), fs=1 / dt, nperseg=int(round(1.024 / dt)))


def worst_band_db(mod: Path, ref: Path, f_max: float = 200.0) -> float:
    return float(np.max(np.abs(third_octave_difference_db(*_psd(ref), *_psd(mod), f_max_hz=f_max))))


def main(argv: list[str]) -> int:
    mod, ref = Path(argv[0]), Path(argv[1])
    s = [json.loads((d / "summary.json").read_text())["pantographs"][0] for d in (mod, ref)]
    t = [p["total"] for p in s]
    acc = [p["accel_peak_g"]["y"] for p in s]
    cells = [f"{t[0]['mean_N']:.2f} / {t[1]['mean_N']:.2f}", f"{t[0]['std_N']:.2f} / {t[1]['std_N']:.2f}",
             f"{t[0]['max_N']:.1f} / {t[1]['max_N']:.1f}", f"{t[0]['min_N']:.1f} / {t[1]['min_N']:.1f}",
             f"{t[0]['loss_pct']:.2f} / {t[1]['loss_pct']:.2f}", f"{worst_band_db(mod, ref):.2f} dB",
             f"{acc[0]:.2f} / {acc[1]:.2f} g"]
    print("| mean N | std N | max N | min N | loss % | worst band | peak strip accel. |")
    print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

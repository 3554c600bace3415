"""Contacts across the strips' width on `seed-350-hybrid` (pantograph.contact_width_points; docs/pantographs.md,
"The strip's width"): how the figures converge in the number of Gauss points and what each costs.

For each number of points (default 1, 2, 3, 4, 8) runs the scenario with the modal solver and prints the
0-20 Hz statistics of the total vertical force, the X and Z forces' std, the unfiltered peak strip
accelerations (X, Y), the front strip's pitch at the wire (rms and largest; the section rotation about Z,
scripts/strip_pitch.py's) and the kernel's time per 1 ms step (fastest of 3 whole runs,
nothing recorded: run it on an otherwise idle machine for the timings).

    .venv/bin/python scripts/contact_width_check.py [--points 1,2,3,4,8] [--set key=value ...]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from pcenv.config import load_scenario
from pcenv.simulation import simulate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from normal_cost import time_per_step  # noqa: E402  (the same timing as the normal's cost table)
from strip_pitch import front_strip_pitch  # noqa: E402  (the same pitch as scripts/strip_pitch.py)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", default="1,2,3,4,8")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    a = ap.parse_args(argv)
    print("| points | mean N | std N | max N | min N | loss % | X std N | Z std N | peak a_x / a_y g | "
          "pitch rms / max rad | us per step |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for n in (int(v) for v in a.points.split(",")):
        s = load_scenario("seed-350-hybrid", ["solver.kind=modal", f"pantograph.contact_width_points={n}", *a.overrides])
        p = simulate(s).summary()["pantographs"][0]
        t, acc = p["total"], p["accel_peak_g"]
        pitch = front_strip_pitch(s)[0]
        print(f"| {n} | {t['mean_N']:.2f} | {t['std_N']:.2f} | {t['max_N']:.1f} | {t['min_N']:.1f} | "
              f"{t['loss_pct']:.2f} | {p['force_x']['std_N']:.2f} | {p['force_z']['std_N']:.2f} | "
              f"{acc['x']:.1f} / {acc['y']:.2f} | {np.sqrt(np.mean(pitch**2)):.3f} / {np.abs(pitch).max():.3f} | "
              f"{time_per_step(s)[0]:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

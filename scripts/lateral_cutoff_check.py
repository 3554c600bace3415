"""Does the wires' lateral cut-off (solver.lateral_cutoff_hz, 100 Hz bundled) still hold with the deformed
contact normal? (docs/solver.md, "Lateral modes".) That cut-off was chosen while the undeformed normal
was bundled, when the lateral modes entered the contact only through where the wire lies on the strip;
the deformed normal turns part of the force sideways, so the Z force now drives them.

Runs `pcenv simulate seed-350-hybrid` (modal solver, the bundled deformed normal) with the lateral modes
to each cut-off given (default 50, 100 and 250 Hz, the last the vertical cut-off: every lateral mode the
basis has below it) and prints, for each, the lateral modes kept, the 0-20 Hz statistics of the total
vertical force, the std of the X and Z forces, the unfiltered peak strip accelerations, and the worst
third-octave band (to 200 Hz) of the unfiltered total force against the last cut-off's run.

    .venv/bin/python scripts/lateral_cutoff_check.py [--cutoffs 50,100,250] [--out runs/lateral-cutoff]
        [--set key=value ...]   (more overrides of every run)
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from pcenv.config import load_scenario
from pcenv.solver.build import build_system, make_stepper

sys.path.insert(0, str(Path(__file__).resolve().parent))
from agreement_row import worst_band_db  # noqa: E402  (the same band measure as the agreement rows)


def mode_counts(cutoff_hz: float, extra: list[str]) -> tuple[int, int]:
    """(modes of the contact wire's lateral block, all modes) of the basis at this cut-off (cached by
    the run before)."""
    s = load_scenario("seed-350-hybrid", ["solver.kind=modal", f"solver.lateral_cutoff_hz={cutoff_hz:g}", *extra])
    model = make_stepper(build_system(s), s.solver).model
    return int(model.type_width[2]), int(model.n_modes)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cutoffs", default="50,100,250")
    ap.add_argument("--out", default="runs/lateral-cutoff")
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    a = ap.parse_args(argv)
    cuts = [float(c) for c in a.cutoffs.split(",")]
    out = Path(a.out)
    dirs = []
    for c in cuts:
        d = out / f"lat{c:g}"
        subprocess.run([sys.executable, "-m", "pcenv", "simulate", "seed-350-hybrid", "--quiet", "--set",
                        "solver.kind=modal", "--set", f"solver.lateral_cutoff_hz={c:g}",
                        *[x for o in a.overrides for x in ("--set", o)], "--out", str(d)], check=True)
        dirs.append(d)
    ref = dirs[-1]
    print("| lateral cut-off Hz | lateral modes (of all) | mean N | std N | max N | min N | loss % | X std N | Z std N | "
          "peak a_x / a_y / a_z g | worst band vs last |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for c, d in zip(cuts, dirs):
        summ = json.loads((d / "summary.json").read_text())
        p = summ["pantographs"][0]
        t, acc = p["total"], p["accel_peak_g"]
        lat, total = mode_counts(c, a.overrides)
        modes = f"{lat:,} of {total:,}"
        band = "-" if d == ref else f"{worst_band_db(d, ref):.2f} dB"
        print(f"| {c:g} | {modes} | {t['mean_N']:.2f} | {t['std_N']:.2f} | {t['max_N']:.1f} | {t['min_N']:.1f} | "
              f"{t['loss_pct']:.2f} | {p['force_x']['std_N']:.2f} | {p['force_z']['std_N']:.2f} | "
              f"{acc['x']:.2f} / {acc['y']:.2f} / {acc['z']:.3f} | {band} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

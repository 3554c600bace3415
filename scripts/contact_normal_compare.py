"""The undeformed against the deformed contact normal (pantograph.contact_normal), reference solver.

For each scenario, the same run with both normals: the unfiltered Z force's std, the 1st and 99th
percentiles of F_z / F_y and F_x / F_y (where F_y > 50 N), the 0-20 Hz std of the total vertical
force, contact loss, the strips' unfiltered X and Z acceleration std and the wall time.

    .venv/bin/python scripts/contact_normal_compare.py [--scenario seed-350-hybrid ...] [--set KEY=VALUE ...]
        [--normal deformed]

Defaults: seed-350-hybrid and seed-350-rigid on their 0.25 m mesh at 1 ms (docs/pantographs.md, "The deformed
normal"), en50318 with the hybrid pantograph at 300 km/h.
"""

from __future__ import annotations

import argparse

import numpy as np

from pcenv.config.bundled import load_scenario
from pcenv.simulation import simulate

DEFAULT = {
    "seed-350-hybrid": ["solver.dt_s=0.001"],
    "seed-350-rigid": ["solver.dt_s=0.001"],
    "en50318": ["pantograph=hybrid", "speed_kmh=300", "catenary.mesh.element_length_m=0.5", "solver.dt_s=0.001"],
}


def _row(name: str, normal: str, overrides: list[str]) -> str:
    s = load_scenario(name, ["solver.kind=reference", f"pantograph.contact_normal={normal}", *overrides])
    r = simulate(s)
    sec = r._in_section(0)
    fy, fx, fz = (r.force_component_N(0, k)[sec] for k in (1, 0, 2))
    pressed = fy > 50.0
    pz = np.percentile(fz[pressed] / fy[pressed], [1, 99])
    px = np.percentile(fx[pressed] / fy[pressed], [1, 99])
    st = r.force_stats(0)
    ax = np.mean([r.strip_accel_ms2(0, j, 0)[sec].std() for j in range(2)])
    az = np.mean([r.strip_accel_ms2(0, j, 2)[sec].std() for j in range(2)])
    return (f"| {name} | {normal} | {fz.std():.2f} | {pz[0]:.4f}, {pz[1]:.4f} | {px[0]:.4f}, {px[1]:.4f} | "
            f"{st.std_N:.2f} | {st.loss_pct:.3f} | {ax:.1f} | {az:.2f} | {r.wall_s:.0f} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", action="append", help="bundled scenario (repeatable; default: the three above)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override for every run")
    ap.add_argument("--normal", action="append", choices=("undeformed", "deformed"),
                    help="only this normal (repeatable; default both)")
    args = ap.parse_args(argv)
    names = args.scenario or list(DEFAULT)
    print("| scenario | normal | F_z std (N) | F_z/F_y 1-99 % | F_x/F_y 1-99 % | 0-20 Hz std (N) | loss (%) | "
          "a_x std (m/s^2) | a_z std (m/s^2) | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name in names:
        for normal in args.normal or ("undeformed", "deformed"):
            print(_row(name, normal, DEFAULT.get(name, []) + args.set), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

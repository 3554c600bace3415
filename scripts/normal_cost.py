"""The modal step's cost on `seed-350-hybrid` with each contact normal, with and without friction
(docs/benchmarks.md, "Against the targets"): the fastest of 3 whole runs (nothing recorded) after a
warm-up, microseconds per 1 ms step and times real time, and how many of the wire's mode blocks
(vertical, axial, lateral) the run stepped. Run it on an otherwise idle machine.

    .venv/bin/python scripts/normal_cost.py
"""

from __future__ import annotations

import time

from pcenv.config import load_scenario
from pcenv.solver.build import build_system, make_stepper


def main() -> int:
    print("| normal | friction | us per step | x real time | mode blocks stepped |")
    print("|---|---|---|---|---|")
    for normal in ("undeformed", "deformed"):
        for mu in (None, 0.0):
            extra = [] if mu is None else [f"pantograph.friction_coefficient={mu}"]
            s = load_scenario("seed-350-hybrid", ["solver.kind=modal", f"pantograph.contact_normal={normal}", *extra])
            st = make_stepper(build_system(s), s.solver)
            st.run(20)
            n = int(round(s.duration_s / s.solver.dt_s))
            best = float("inf")
            for _ in range(3):
                st.reset()
                t0 = time.perf_counter()
                st.run(n)
                best = min(best, time.perf_counter() - t0)
            live = st._st.live
            label = "0.2 (bundled)" if mu is None else f"{mu:g}"
            print(f"| {normal} | {label} | {best / n * 1e6:.1f} | {n * s.solver.dt_s / best:.1f} | "
                  f"{int(live.sum())} of {live.size} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

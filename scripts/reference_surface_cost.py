"""The reference solver's wall time on a short deformed-normal case of the seed line (docs/pantographs.md,
"Energy": the cost of interpolating the strip's surface rows). Best of 2 after a warm-up; run it for
two trees in turn (PYTHONPATH=TREE) on an otherwise quiet machine.

    [PYTHONPATH=TREE] .venv/bin/python scripts/reference_surface_cost.py
"""

from __future__ import annotations

import time

from pcenv.config import load_scenario
from pcenv.simulation import simulate

CASE = ["solver.kind=reference", "end_m=160", "section_m=[100, 150]", "catenary.mesh.element_length_m=0.5",
        "pantograph.contact_normal=deformed"]
WARM_UP = ["solver.kind=reference", "end_m=60", "section_m=[40, 50]", "catenary.mesh.element_length_m=0.5",
           "pantograph.contact_normal=deformed"]


def main() -> int:
    simulate(load_scenario("seed-350-hybrid", WARM_UP), progress=False)
    best = float("inf")
    for _ in range(2):
        t0 = time.perf_counter()
        simulate(load_scenario("seed-350-hybrid", CASE), progress=False)
        best = min(best, time.perf_counter() - t0)
    print(f"{best:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

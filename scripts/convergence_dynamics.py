"""Time-step and mesh convergence of the EN 50318 contact-force statistics (reference solver).

Usage: .venv/bin/python scripts/convergence_dynamics.py [speed_kmh]  -> a Markdown table on stdout.
"""

import sys

from pcenv.config import load_scenario
from pcenv.simulation import simulate

speed = sys.argv[1] if len(sys.argv) > 1 else "250"
cases = [(0.5, 0.001), (0.5, 0.0005), (0.25, 0.0005), (0.25, 0.00025), (0.125, 0.00025)]
print(f"| element (m) | dt (ms) | mean (N) | std (N) | stat max (N) | stat min (N) | max (N) | min (N) | uplift (mm) | wall (s) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for h, dt in cases:
    s = load_scenario("en50318", [f"speed_kmh={speed}", f"catenary.mesh.element_length_m={h}", f"solver.dt_s={dt}"])
    r = simulate(s)
    st = r.force_stats()
    print(f"| {h} | {dt * 1e3:g} | {st.mean_N:.2f} | {st.std_N:.2f} | {st.stat_max_N:.2f} | {st.stat_min_N:.2f} | "
          f"{st.max_N:.2f} | {st.min_N:.2f} | {r.uplift_max_mm():.2f} | {r.wall_s:.0f} |", flush=True)

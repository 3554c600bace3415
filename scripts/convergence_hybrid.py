"""Time-step and strip-mode convergence of the hybrid pantograph on the seed line at 350 km/h.

Usage: .venv/bin/python scripts/convergence_hybrid.py -> a Markdown table on stdout.
"""

from pcenv.config import load_scenario
from pcenv.simulation import simulate

BASE = ["catenary.mesh.element_length_m=0.5", "end_m=250", "section_m=[100, 240]"]
cases = [(0.001, 12), (0.0005, 12), (0.00025, 12), (0.0005, 6), (0.0005, 24)]
print("| dt (ms) | strip modes | mean (N) | std (N) | max (N) | min (N) | loss (%) | peak a_y (g) | peak a_x (g) |")
print("|---|---|---|---|---|---|---|---|---|")
for dt, n in cases:
    r = simulate(load_scenario("seed-350-hybrid", BASE + [f"solver.dt_s={dt}", f"pantograph.strip_modes={n}"]))
    st = r.force_stats()
    acc = r.summary()["pantographs"][0]["accel_peak_g"]
    print(f"| {dt * 1e3:g} | {n} | {st.mean_N:.2f} | {st.std_N:.2f} | {st.max_N:.2f} | {st.min_N:.2f} | "
          f"{st.loss_pct:.2f} | {acc['y']:.2f} | {acc['x']:.2f} |", flush=True)

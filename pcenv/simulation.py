"""Run a scenario: build the catenary and pantographs, integrate, wrap the result."""

from __future__ import annotations

import time

import numpy as np

from pcenv.config.schema import ScenarioParams
from pcenv.solver.build import build_system, make_stepper
from pcenv.solver.result import SimulationResult, merge_contacts


def simulate(s: ScenarioParams, progress: bool = False) -> SimulationResult:
    """Simulate one scenario with its solver settings; ``progress`` shows a bar (after the set-up,
    which reports a first-time modal basis build or kernel compilation itself: pcenv/notice.py)."""
    t0 = time.perf_counter()
    system = build_system(s)
    stepper = make_stepper(system, s.solver)  # (it checks the time step before building any modes)
    n_steps = int(round(s.duration_s / s.solver.dt_s))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_steps, desc=f"{s.name} {s.speed_kmh:g} km/h", unit="step", mininterval=0.5)
    try:
        raw = stepper.integrate(s.duration_s, s.solver.output_every, progress=bar.update if bar else None)
    finally:
        if bar is not None:
            bar.close()
    strips = [(c.pantograph, system.pantographs[c.pantograph].strip_of(c.index)) for c in system.collectors]
    collector_of = list(dict.fromkeys(strips))  # one entry per strip, in the collectors' order
    if len(collector_of) < len(strips):  # several contacts across a strip's width: reported per strip
        raw = merge_contacts(raw, [[g for g, k in enumerate(strips) if k == key] for key in collector_of])
    support_x = np.array(s.catenary.support_positions_m[1:-1])
    return SimulationResult(scenario=s, raw=raw, collector_of=collector_of, support_x_m=support_x,
                            wall_s=time.perf_counter() - t0, solver=s.solver.kind)

"""Run a scenario: build the catenary and pantographs, integrate, wrap the result."""

from __future__ import annotations

import time

import numpy as np

from pcenv.catenary.model import CatenaryModel
from pcenv.config.schema import ScenarioParams, SolverParams
from pcenv.irregularity import dropper_height_errors, surface_profile
from pcenv.pantograph import build_pantograph
from pcenv.solver.modal import integrate_modal
from pcenv.solver.reference import check_time_step, integrate
from pcenv.solver.result import SimulationResult
from pcenv.solver.system import CoupledSystem


def build_system(s: ScenarioParams) -> CoupledSystem:
    """The coupled system of a scenario, in its static initial state."""
    cat = CatenaryModel(s.catenary, dropper_height_errors(s.catenary, s.irregularity))
    pans = [build_pantograph(s.pantograph) for _ in s.pantograph_offsets_m]
    starts = [s.start_m - off for off in s.pantograph_offsets_m]
    system = CoupledSystem(cat, pans, s.speed_kmh, starts, surface_profile(s.irregularity, s.catenary.length_m))
    check_time_step(system, s.solver.dt_s)
    return system


def modal_options(sv: SolverParams) -> dict:
    """Keyword options of :class:`pcenv.solver.modal.ModalStepper` from the solver settings."""
    return dict(cutoff_hz=sv.cutoff_hz, lateral_cutoff_hz=sv.lateral_cutoff_hz, residual=sv.residual_flexibility,
                residual_reach_m=sv.residual_reach_m,
                dropper_window_m=sv.dropper_window_m, scheme=sv.modal_scheme, cache=sv.cache,
                max_active_set_iterations=sv.max_active_set_iterations)


def run_solver(system: CoupledSystem, s: ScenarioParams, progress=None):
    """Integrate a built system over the scenario's run with its solver; returns the raw history."""
    sv = s.solver
    if sv.kind == "modal":
        raw, _ = integrate_modal(system, s.duration_s, sv.dt_s, sv.hht_alpha, sv.output_every, progress=progress,
                                 **modal_options(sv))
        return raw
    return integrate(system, s.duration_s, sv.dt_s, sv.hht_alpha, sv.output_every, sv.max_active_set_iterations,
                     progress=progress)


def simulate(s: ScenarioParams, progress: bool = False) -> SimulationResult:
    """Simulate one scenario with its solver settings; ``progress`` shows a bar."""
    t0 = time.perf_counter()
    system = build_system(s)
    n_steps = int(round(s.duration_s / s.solver.dt_s))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_steps, desc=f"{s.name} {s.speed_kmh:g} km/h", unit="step", mininterval=0.5)
    try:
        raw = run_solver(system, s, progress=bar.update if bar else None)
    finally:
        if bar is not None:
            bar.close()
    collector_of = [(c.pantograph, c.index) for c in system.collectors]
    support_x = np.array(s.catenary.support_positions_m[1:-1])
    return SimulationResult(scenario=s, raw=raw, collector_of=collector_of, support_x_m=support_x,
                            wall_s=time.perf_counter() - t0, solver=s.solver.kind)

"""The one place where a scenario becomes a coupled system and a system gets its time integrator.

:func:`build_system` is used by :func:`pcenv.simulate` (and so by ``validate`` and ``reproduce``),
the benchmark and the environments (which pass their shared catenary, their uplift scale and an
episode's running surface); :func:`make_stepper` picks the solver that ``solver.kind`` names, with
the scenario's settings.
"""

from __future__ import annotations

from typing import Any

from pcenv.catenary.model import CatenaryModel
from pcenv.config.schema import ScenarioParams, SolverParams
from pcenv.irregularity import dropper_height_errors, surface_profile
from pcenv.pantograph import build_pantograph
from pcenv.pantograph.uplift import scaled_uplift
from pcenv.solver.modal import ModalStepper
from pcenv.solver.reference import ReferenceStepper
from pcenv.solver.system import CoupledSystem
from pcenv.numerics.threads import single_blas_thread

SCENARIO_SURFACE: Any = object()  # build_system's default profile: the scenario's own running surface


@single_blas_thread
def build_system(s: ScenarioParams, *, speed_kmh: float | None = None, uplift_scale: float | None = None,
                 catenary: CatenaryModel | None = None, profile=SCENARIO_SURFACE) -> CoupledSystem:
    """The coupled system of a scenario, in its static initial state.

    ``speed_kmh``: the running speed (default the scenario's); ``uplift_scale``: each pantograph's
    uplift times this factor (:func:`pcenv.pantograph.uplift.scaled_uplift`; None leaves the model as
    it is); ``catenary``: an already built model of ``s.catenary`` with the scenario's dropper errors
    (default: build it); ``profile``: the running-surface profile the collectors see (a callable
    x_m -> m or None; default the scenario's bumps and random profile).
    """
    cat = catenary if catenary is not None else CatenaryModel(s.catenary, dropper_height_errors(s.catenary,
                                                                                                 s.irregularity))
    pans = [build_pantograph(s.pantograph) for _ in s.pantograph_offsets_m]
    if uplift_scale is not None:
        pans = [scaled_uplift(p, uplift_scale) for p in pans]
    starts = [s.start_m - off for off in s.pantograph_offsets_m]
    if profile is SCENARIO_SURFACE:
        profile = surface_profile(s.irregularity, s.catenary.length_m)
    return CoupledSystem(cat, pans, s.speed_kmh if speed_kmh is None else speed_kmh, starts, profile)


def modal_options(sv: SolverParams) -> dict:
    """Keyword options of :class:`pcenv.solver.modal.ModalStepper` from the solver settings."""
    return dict(cutoff_hz=sv.cutoff_hz, lateral_cutoff_hz=sv.lateral_cutoff_hz, residual=sv.residual_flexibility,
                residual_reach_m=sv.residual_reach_m,
                dropper_window_m=sv.dropper_window_m, scheme=sv.modal_scheme, cache=sv.cache,
                max_active_set_iterations=sv.max_active_set_iterations)


def make_stepper(system: CoupledSystem, sv: SolverParams) -> ModalStepper | ReferenceStepper:
    """The solver ``sv.kind`` names for this system, at ``sv.dt_s`` and with the settings of ``sv``."""
    if sv.kind == "modal":
        return ModalStepper(system, sv.dt_s, sv.hht_alpha, **modal_options(sv))
    return ReferenceStepper(system, sv.dt_s, sv.hht_alpha, sv.max_active_set_iterations)

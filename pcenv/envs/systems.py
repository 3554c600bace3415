"""Coupled systems for the environments: a process-wide catenary cache and per-episode uplift scaling.

Building a catenary (statics and matrices) is the expensive part (about 0.5 s on en50318 and
1 s on the seed line at 0.5 m elements); a built :class:`CatenaryModel` is never modified
afterwards, so it is shared by every environment in the process. Coupled systems and steppers
hold the moving state and belong to one environment.
"""

from __future__ import annotations

from collections import OrderedDict

from pcenv.catenary.model import CatenaryModel
from pcenv.config.schema import IrregularityParams, ScenarioParams
from pcenv.envs.surface import episode_profile
from pcenv.irregularity import dropper_height_errors
from pcenv.solver.build import SCENARIO_SURFACE, build_system
from pcenv.solver.system import CoupledSystem

CATENARY_CACHE_SIZE = 4
_CATENARIES: OrderedDict = OrderedDict()
_STATS = {"catenary_builds": 0}


def catenary_model(s: ScenarioParams) -> CatenaryModel:
    """The (shared, read-only) catenary model of a scenario, built once per parameter set."""
    errors = dropper_height_errors(s.catenary, s.irregularity)
    key = (s.catenary, tuple(float(e) for e in errors))
    model = _CATENARIES.get(key)
    if model is None:
        model = CatenaryModel(s.catenary, errors)
        _STATS["catenary_builds"] += 1
        _CATENARIES[key] = model
        while len(_CATENARIES) > CATENARY_CACHE_SIZE:
            _CATENARIES.popitem(last=False)
    else:
        _CATENARIES.move_to_end(key)
    return model


def catenary_builds() -> int:
    """How many catenary models this process has built (for tests and cost checks)."""
    return _STATS["catenary_builds"]


def build_env_system(s: ScenarioParams, speed_kmh: float, uplift_scale: float,
                     surface: IrregularityParams | None = None) -> CoupledSystem:
    """A coupled system for one environment (:func:`pcenv.solver.build.build_system` on the shared
    catenary, uplift scaled).

    ``surface``: the irregularity whose running surface (bumps and random profile) the collectors
    see (an episode's, :func:`pcenv.envs.surface.episode_profile`), None: the scenario's own. The
    catenary (its statics) always follows the scenario's dropper errors.
    """
    profile = SCENARIO_SURFACE if surface is None else episode_profile(surface, s.catenary.length_m)
    return build_system(s, speed_kmh=speed_kmh, uplift_scale=uplift_scale, catenary=catenary_model(s),
                        profile=profile)

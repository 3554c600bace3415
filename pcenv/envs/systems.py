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
from pcenv.irregularity import dropper_height_errors, surface_profile
from pcenv.pantograph import Pantograph, build_pantograph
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


_SCALED_CLASSES: dict = {}


def scaled_uplift(pantograph: Pantograph, uplift_scale: float = 1.0) -> Pantograph:
    """The pantograph with its static plus aerodynamic uplift times ``uplift_scale``.

    The object becomes an instance of a subclass of its own class that overrides ``uplift_N``
    only, so every other behaviour of the model (contact geometry, sensors, friction) is kept.
    ``uplift_scale`` may be changed later; call ``CoupledSystem.set_speed`` afterwards.
    """
    base = type(pantograph)
    cls = _SCALED_CLASSES.get(base)
    if cls is None:
        def uplift_N(self, speed_kmh: float) -> float:
            return self.uplift_scale * base.uplift_N(self, speed_kmh)

        cls = type(f"ScaledUplift{base.__name__}", (base,), {"uplift_N": uplift_N, "__module__": __name__})
        _SCALED_CLASSES[base] = cls
    pantograph.__class__ = cls
    pantograph.uplift_scale = float(uplift_scale)
    return pantograph


def build_env_system(s: ScenarioParams, speed_kmh: float, uplift_scale: float,
                     surface: IrregularityParams | None = None) -> CoupledSystem:
    """A coupled system for one environment (as :func:`pcenv.simulate.build_system`, uplift scaled).

    ``surface``: the irregularity whose running surface (bumps and random profile) the collectors
    see (an episode's, :func:`pcenv.envs.surface.episode_profile`), None: the scenario's own. The
    catenary (its statics) always follows the scenario's dropper errors.
    """
    cat = catenary_model(s)
    pans = [scaled_uplift(build_pantograph(s.pantograph), uplift_scale) for _ in s.pantograph_offsets_m]
    starts = [s.start_m - off for off in s.pantograph_offsets_m]
    length = s.catenary.length_m
    profile = surface_profile(s.irregularity, length) if surface is None else episode_profile(surface, length)
    return CoupledSystem(cat, pans, speed_kmh, starts, profile)

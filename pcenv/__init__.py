"""pcenv: validated pantograph-catenary dynamics and Gymnasium environments for active control.

The public Python face (docs/python-api.md). Every name loads its module on first use, so
``import pcenv`` stays light (no numba, scipy or solver until they are needed)::

    import pcenv
    s = pcenv.load_scenario("en50318", ["speed_kmh=300"])
    result = pcenv.simulate(s)
    print(result.summary()["std_N"])

Configurations: :func:`load_scenario`, :func:`load_catenary`, :func:`load_pantograph`,
:func:`load_strip` (bundled name, YAML path or dict, with ``key=value`` overrides) and
:func:`available` (the bundled names of a kind). Simulation: :func:`simulate` and its
:class:`SimulationResult`. Building blocks: :func:`build_catenary` / :class:`CatenaryModel`,
:func:`build_pantograph`, :func:`build_system` (the coupled system of a scenario),
:func:`make_stepper` and the two steppers, :class:`ModalStepper` and :class:`ReferenceStepper`.
Environments: the Gymnasium ids in :data:`ENV_IDS` (registered on import when gymnasium is
installed) and :func:`register_envs`.
"""

from importlib import import_module as _import_module
from importlib.util import find_spec as _find_spec

# name -> module that defines it (loaded on first access)
_LAZY = {
    "load_scenario": "pcenv.config.bundled",
    "load_catenary": "pcenv.config.bundled",
    "load_pantograph": "pcenv.config.bundled",
    "load_strip": "pcenv.config.bundled",
    "available": "pcenv.config.bundled",
    "ScenarioParams": "pcenv.config.schema",
    "simulate": "pcenv.simulation",
    "SimulationResult": "pcenv.solver.result",
    "build_catenary": "pcenv.catenary.model",
    "CatenaryModel": "pcenv.catenary.model",
    "build_pantograph": "pcenv.pantograph",
    "build_system": "pcenv.solver.build",
    "make_stepper": "pcenv.solver.build",
    "ModalStepper": "pcenv.solver.modal",
    "ReferenceStepper": "pcenv.solver.reference",
    "ConfigError": "pcenv.errors",
    "SimulationError": "pcenv.errors",
    "PcenvError": "pcenv.errors",
}

__all__ = sorted([*_LAZY, "ENV_IDS", "register_envs", "__version__"])


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(_import_module(_LAZY[name]), name)
        globals()[name] = value  # later lookups skip this function
        return value
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            return version("pcenv")
        except PackageNotFoundError:  # a source tree that is not installed
            return "0+unknown"
    raise AttributeError(f"module 'pcenv' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


from pcenv.envs.registration import ENV_IDS, register_envs  # noqa: E402 (light: no gymnasium import)

# Gymnasium ids (pcenv/Pantograph-v0, ...) are registered on import when gymnasium is installed;
# the simulator itself never needs it.
if _find_spec("gymnasium") is not None:
    register_envs()

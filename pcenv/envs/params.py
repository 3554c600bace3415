"""The environments' arguments as one frozen parameter object, validated by the config loader.

:class:`EnvParams` has one field per configuration argument of
:class:`~pcenv.envs.pantograph_env.PantographEnv` (``stepper_factory`` and ``render_mode`` are
runtime objects and stay with the environment). :meth:`EnvParams.from_mapping` checks a mapping of
them through :func:`pcenv.config.loader.from_dict`: type hints, bounds and each argument's own
reader, every error an :class:`~pcenv.config.loader.ArgumentError` (a ``ConfigError``, hence a
``ValueError``) worded ``name=value: allowed`` (an override string that is not ``key=value`` gets
the scenario loader's own ``ConfigError``); a mistyped name gets the closest one suggested.
Each field holds the checked value in one form: ranges as (lo, hi) pairs, the reward weights and
sensor settings complete, the actuator as :class:`~pcenv.envs.actuator.ActuatorParams`, so
``from_mapping(params.to_dict()) == params`` (the free-form mappings, ``catenary``,
``surface_irregularity`` and ``defects``, come back with lists where they held tuples).

What needs the built scenario stays with the environment: the catenary's content, ``hht_alpha``,
``start_m`` and ``section_m`` (checked by the scenario loader, after the overrides, which may set
them), ``surface_irregularity`` (checked against the line), the wave speed, the solver's step per
element and the layout. Field order is the order the checks run in.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from pcenv.config.loader import ArgumentError, did_you_mean, from_dict, parse_override, to_dict
from pcenv.envs.actuator import ActuatorParams
from pcenv.envs.observation import OBSERVATION_MODES
from pcenv.envs.observation import sensor_cutoff_hz as _cutoffs
from pcenv.envs.observation import sensor_noise_std as _noise
from pcenv.envs.reward import reward_weights as _weights

PANTOGRAPH_MODELS = ("lumped", "rigid", "hybrid")
# Overrides the environment sets itself (they have their own arguments).
OWN_KEYS = {"speed_kmh": "speed_kmh", "end_m": "section_m", "pantograph_offsets_m": "n_pantographs and spacing_m"}


def _pair(value):
    """A number stands for the pair (value, value); a sequence is the pair itself."""
    return value if isinstance(value, (tuple, list, np.ndarray)) else (value, value)


def _section(value):
    return tuple(value) if isinstance(value, (list, tuple, np.ndarray)) else value


def _weights_of_bins(value):
    """None (uniform draws) or the relative weights of equal bins of the speed range."""
    if value is None:
        return None
    if not isinstance(value, (list, tuple, np.ndarray)) or len(value) == 0:
        raise ArgumentError("speed_weights", value, "must be None or a non-empty list of weights >= 0 with a "
                                                    "positive sum, one per equal bin of the speed_kmh range")
    out = []
    for w in value:
        try:
            x = float(w)
        except (TypeError, ValueError):
            x = float("nan")
        if isinstance(w, bool) or not (x >= 0.0 and np.isfinite(x)):
            raise ArgumentError("speed_weights", list(value), f"weight {w!r} must be a finite number >= 0")
        out.append(x)
    if sum(out) <= 0.0:
        raise ArgumentError("speed_weights", list(value), "must have a positive sum")
    return tuple(out)


def _overrides(value) -> tuple:
    """The scenario overrides: None or a list of "dotted.key=value" strings, none of the keys the
    environment sets itself."""
    if value is None:
        value = ()
    if not isinstance(value, (list, tuple)) or not all(isinstance(o, str) for o in value):
        raise ArgumentError("overrides", value, 'must be a list of "dotted.key=value" strings')
    for text in value:
        key = parse_override(text)[0]
        if key in OWN_KEYS:
            raise ArgumentError("overrides", text, f"{key} is set by the environment; use the argument {OWN_KEYS[key]}")
    return tuple(value)


def _arg(default=dataclasses.MISSING, allowed: str | None = None, *, factory=dataclasses.MISSING, **meta):
    """A field whose errors are worded as the environment's arguments are (``name=value: allowed``);
    numbers and sequences as Python code gives them (numpy scalars and arrays too)."""
    meta = {"lenient": True, "error": ArgumentError, **meta}
    if allowed is not None:
        meta["allowed"] = allowed
    return field(default=default, default_factory=factory, metadata=meta)


def _number(default, allowed: str, **bounds):
    return _arg(default, allowed, **bounds)


def _integer(default, low: int):
    return _arg(default, f"must be an integer >= {low}", ge=low)


def _range(default: float, unit: str):
    """A positive value or a (lo, hi) pair with 0 < lo <= hi, kept as the pair."""
    return _arg((default, default), f"must be a number > 0 {unit} or a pair (lo, hi) with 0 < lo <= hi, "
                                    "sampled per episode", parse=_pair, gt=0.0, ordered=True)


@dataclass(frozen=True)
class EnvParams:
    """The configuration arguments of the pantograph environments, checked (see the module doc;
    the meaning of each is in ``docs/environments.md`` and the environments' docstrings)."""

    catenary: str | dict[Any, Any] = _arg("seed", "must be a bundled catenary name, a .yaml path or a dict")
    pantograph_model: Literal[PANTOGRAPH_MODELS] = _arg("hybrid", f"must be one of {list(PANTOGRAPH_MODELS)}")
    n_pantographs: int = _integer(1, 1)
    spacing_m: float = _number(200.0, "must be a distance > 0 m", gt=0.0)
    n_spans: int | None = _integer(None, 1)
    speed_kmh: tuple[float, float] = _range(350.0, "km/h")
    speed_weights: tuple[float, ...] | None = _arg(None, parse=_weights_of_bins, lenient=False)
    uplift_scale: tuple[float, float] = _range(1.0, "")
    tension_scale: tuple[float, float] = _range(1.0, "")
    tension_scale_levels: int | None = _integer(None, 2)
    control_dt_s: float = _number(0.002, "must be a time step > 0 s", gt=0.0)
    dt_s: float = _number(0.001, "must be a time step > 0 s", gt=0.0)
    element_length_m: float = _number(0.5, "must be a length > 0 m", gt=0.0)
    history_len: int = _integer(5, 0)
    action_history_len: int = _integer(3, 0)
    observation: Literal[OBSERVATION_MODES] = _arg("measured", f"must be one of {list(OBSERVATION_MODES)}")
    actuator: ActuatorParams = _arg(factory=ActuatorParams, parse=ActuatorParams.from_any)
    reward_weights: dict[str, float] = _arg(factory=lambda: _weights(None), parse=_weights)
    target_force_N: float | None = _number(None, "must be None (EN 50367) or a force > 0 N", gt=0.0)
    reward_cutoff_hz: float | None = _number(None, "must be None (raw force) or a cutoff > 0 Hz below the solver's "
                                                   "Nyquist frequency", gt=0.0)
    sensor_noise_std: dict[str, float] = _arg(factory=lambda: _noise(None), parse=_noise)
    sensor_cutoff_hz: dict[str, float | None] = _arg(factory=lambda: _cutoffs(None), parse=_cutoffs)
    sensor_noise_scale: float = _number(1.0, "must be a factor >= 0", ge=0.0)
    max_cached_systems: int = _integer(4, 1)
    overrides: tuple[str, ...] = _arg((), parse=_overrides, lenient=False)
    defects: tuple[Any, ...] = _arg((), "must be a list of dicts of LocalDefect fields (height_error_m with span and "
                                        "dropper, or position_m)", lenient=False)
    # checked where the scenario is built (the overrides may set them) and against the line
    hht_alpha: Any = -0.05
    start_m: Any = None
    section_m: Any = _arg(None, parse=_section)
    surface_irregularity: Any = None

    def check(self, path: str = "") -> None:
        if self.reward_cutoff_hz is not None and self.reward_cutoff_hz >= 0.5 / self.dt_s:
            raise ArgumentError("reward_cutoff_hz", self.reward_cutoff_hz,
                                f"must be below the solver's Nyquist frequency {0.5 / self.dt_s:g} Hz")

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def from_mapping(cls, data: Mapping) -> EnvParams:
        """Checked parameters from a mapping of arguments (missing ones take their defaults);
        an unknown name is reported with the closest allowed one."""
        if isinstance(data, cls):
            return data
        if not isinstance(data, Mapping):
            raise ArgumentError("arguments", data, f"must be a mapping of {cls.__name__} fields")
        names = cls.names()
        for key in data:
            if key not in names:
                hint = did_you_mean(key, names) or ";"
                raise ArgumentError(str(key), data[key], f"unknown argument{hint} allowed are {sorted(names)}")
        return from_dict(cls, copy.deepcopy(dict(data)))

    def to_dict(self) -> dict:
        """Plain data (lists for tuples, the actuator as a dict), as ``from_mapping`` reads it back."""
        return to_dict(self)

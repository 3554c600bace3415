"""Controller names, their tuned gains per environment, and the factory."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import yaml

from pcenv.controllers.base import Controller, ObsLayout
from pcenv.controllers.feedback import PassiveController, PIDController, SkyhookController
from pcenv.controllers.lqg import LQGController, design
from pcenv.controllers.repetitive import RepetitiveController

CONTROLLERS: dict[str, type[Controller]] = {
    "passive": PassiveController,
    "pid": PIDController,
    "skyhook": SkyhookController,
    "repetitive": RepetitiveController,
    "lqg": LQGController,
}
TUNED_FILE = Path(__file__).with_name("tuned.yaml")


def env_key(env) -> tuple[str, str]:
    """(environment id, actuator location) under which tuned gains are kept."""
    u = getattr(env, "unwrapped", env)
    spec = getattr(env, "spec", None) or getattr(u, "spec", None)
    env_id = spec.id if spec is not None else getattr(u, "_TITLE", type(u).__name__)
    return env_id, u.actuator_params.location


# fields added after gains were tuned, at the value that keeps the plant as it was: left out of the
# parameters' digest there, so the stored keys still match (any other value changes the digest)
LATER_DEFAULTS = {"contact_normal": "undeformed", "contact_width_points": 1, "contact_width_m": 0.04}


def _params_repr(p) -> str:
    """repr(p) of a parameter dataclass, less the LATER_DEFAULTS fields at their value."""
    if not dataclasses.is_dataclass(p):
        return repr(p)
    parts = [f"{f.name}={getattr(p, f.name)!r}" for f in dataclasses.fields(p)
             if f.repr and not (f.name in LATER_DEFAULTS and getattr(p, f.name) == LATER_DEFAULTS[f.name])]
    return f"{type(p).__qualname__}({', '.join(parts)})"


def plant_key(env) -> dict:
    """What tuned gains depend on besides the id: the line, the pantograph, the steps and the actuator.
    Gains stored for another plant are not applied (a span-periodic feedforward adapted through another
    pantograph's response can diverge)."""
    u = getattr(env, "unwrapped", env)
    a = u.actuator_params
    import hashlib

    text = f"({_params_repr(u.scenario.catenary)}, {_params_repr(u.scenario.pantograph)})"
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    return {"catenary": u.scenario.catenary.name, "n_spans": int(u.scenario.catenary.n_spans),
            "parameters_sha256": digest,  # every catenary and pantograph value (mesh and overrides included)
            "pantograph": u.scenario.pantograph.name, "n_pantographs": int(u.n_pantographs),
            "control_dt_s": float(u.control_dt_s), "dt_s": float(u.dt_s),
            "actuator": {"max_force_N": float(a.max_force_N), "lag_s": float(a.lag_s), "delay_s": float(a.delay_s),
                         "rate_limit_N_s": None if a.rate_limit_N_s is None else float(a.rate_limit_N_s),
                         "location": a.location}}


def load_tuned(path: str | os.PathLike | None = None) -> dict:
    p = Path(path) if path is not None else TUNED_FILE
    if not p.exists():
        return {}
    data = yaml.safe_load(p.read_text()) or {}
    if not isinstance(data, dict):
        raise ValueError(f"{p}: must map environment ids to actuator locations to controller gains")
    return data


def tuned_params(name: str, env_id: str, location: str, path=None, plant: dict | None = None) -> dict:
    """The gains ``pcenv tune`` stored for a controller on an environment id and actuator location
    ({} where none were tuned, or where ``plant`` is given and differs from the one tuned on:
    the controller's defaults then, with a warning)."""
    entry = load_tuned(path).get(env_id, {}).get(location, {}).get(name, {})
    if entry and plant is not None and entry.get("_tuned", {}).get("plant") != plant:
        import warnings

        warnings.warn(f"{name}: the gains tuned for {env_id} ({location}) were tuned on another plant "
                      f"({entry.get('_tuned', {}).get('plant')}); using the defaults. Run `pcenv tune` for this one.",
                      stacklevel=3)
        return {}
    return {k: v for k, v in entry.items() if not k.startswith("_")}


def identified_response(env) -> dict:
    """The command-to-force response of this environment, identified on it now (no tuned one is
    stored): averaged over the tuning speeds, seed 0 (a training seed), sensor noise irrelevant
    (the commands are open loop). Costs six episodes per speed."""
    import numpy as np

    from pcenv.controllers.identify import DEFAULT_FREQUENCIES_HZ, identify_response, tune_speeds

    G = np.mean([identify_response(env, v, seed=0) for v in tune_speeds(env_key(env)[0])], axis=0)
    return {"response_hz": list(DEFAULT_FREQUENCIES_HZ), "response_re": G.real.tolist(), "response_im": G.imag.tolist()}


def make_controller(name: str, env, params: dict | None = None, tuned: bool = True) -> Controller:
    """A controller by name for this environment: tuned gains (if ``tuned``) updated by ``params``."""
    if name not in CONTROLLERS:
        raise ValueError(f"controller {name!r}: unknown; allowed are {sorted(CONTROLLERS)} or a policy file (.zip)")
    cls = CONTROLLERS[name]
    gains = dict(tuned_params(name, *env_key(env), plant=plant_key(env))) if tuned else {}
    gains.update(params or {})
    if name == "repetitive" and not gains.get("response_hz"):
        gains.update(identified_response(env))
    if cls.Params is None:
        if gains:
            raise ValueError(f"controller {name!r} takes no parameters (given {sorted(gains)})")
        return cls(ObsLayout.from_env(env))
    allowed = {f.name for f in dataclasses.fields(cls.Params)}
    bad = sorted(set(gains) - allowed)
    if bad:
        raise ValueError(f"{name}.{bad[0]}: unknown parameter; allowed are {sorted(allowed)}")
    gains = {k: tuple(tuple(x) if isinstance(x, list) else x for x in v) if isinstance(v, list) else v
             for k, v in gains.items()}
    params = cls.Params(**gains)
    if cls is LQGController:
        return cls(ObsLayout.from_env(env), params, design=design(env, params))
    return cls(ObsLayout.from_env(env), params)

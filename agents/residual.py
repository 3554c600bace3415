"""Residual policies: a learned correction added to a classical controller's action.

The action sent to the environment is ``clip(a_base + scale * a_policy, -1, 1)`` (``scale`` one
number, or one per pantograph, where 0 leaves that pantograph to its controller alone), ``a_base`` the
classical controller's action (:mod:`pcenv.controllers`, e.g. the span-periodic feedforward that
adapts within the episode) and ``a_policy`` in [-1, 1] the network's. The network sees the
environment's observation with ``a_base`` appended (one entry per pantograph), so it knows what the
controller is about to do. The controller keeps adapting on the measured force as it does alone
(for the span-periodic feedforward, a constant offset of the network is cancelled by its zeroth
harmonic; PID's integrator does the same; skyhook does not track the force).

One :class:`ResidualComposer` holds that rule; the training wrapper (:class:`ResidualWrapper`) and
the evaluation of a policy file (:class:`agents.policy.PolicyController`) both go through it, so
the two compose the action identically (tested). The controller's gains are resolved once, when the
run is configured (tuned gains of ``pcenv tune`` for this plant, or the controller's defaults), and
travel in the run's config and in every policy file; a later retuning does not change a policy.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from pcenv.errors import first_line

RESIDUAL_KEYS = ("controller", "scale", "params")
# Controllers a residual policy can sit on: those fully defined by their stored gains. The LQG is not:
# its Kalman filter is designed from the environment's sensor noise when it is built.
RESIDUAL_CONTROLLERS = ("pid", "skyhook", "repetitive")


def _error(key: str, value, allowed: str, where: str = ""):
    from agents.config import HyperparamError

    return HyperparamError(key, value, allowed, where)


def check_residual(spec, where: str = "") -> dict | None:
    """The ``residual`` run key checked: None, or ``{controller, scale, params}`` (params may be None
    until :func:`resolve_residual` fills them from the environment); HyperparamError otherwise."""
    if spec is None or spec is False:
        return None
    if not isinstance(spec, dict):
        raise _error("residual", spec, "must be null or a mapping {controller: NAME, scale: S}", where)
    bad = sorted((k for k in spec if k not in RESIDUAL_KEYS), key=str)
    if bad:
        raise _error(f"residual.{bad[0]}", spec[bad[0]], f"unknown key; allowed are {list(RESIDUAL_KEYS)}", where)
    name = spec.get("controller")
    if not isinstance(name, str) or name not in RESIDUAL_CONTROLLERS:
        raise _error("residual.controller", name, f"must be one of {list(RESIDUAL_CONTROLLERS)}", where)
    scale = _check_scale(spec.get("scale", 1.0), where)
    params = spec.get("params")
    if params is not None and not isinstance(params, dict):
        raise _error("residual.params", params, "must be null or a mapping of the controller's gains", where)
    return {"controller": name, "scale": scale, "params": params}


SCALE_ALLOWED = ("must be a number in (0, 2] (the network's share of the actuator's range; default 1), or a "
                 "list of one number in [0, 2] per pantograph, not all 0 (0: that pantograph runs its "
                 "controller alone)")


def _number_in(x, low_open: bool) -> bool:
    try:
        v = float(x)
    except (TypeError, ValueError, OverflowError):
        return False
    return not isinstance(x, bool) and (0.0 < v if low_open else 0.0 <= v) and v <= 2.0


def _check_scale(scale, where: str):
    """A float in (0, 2], or a list of floats in [0, 2] (one per pantograph) with one at least > 0."""
    if isinstance(scale, (list, tuple)):
        if not scale or not all(_number_in(x, False) for x in scale) or not any(float(x) > 0 for x in scale):
            raise _error("residual.scale", scale, SCALE_ALLOWED, where)
        return [float(x) for x in scale]
    if not _number_in(scale, True):
        raise _error("residual.scale", scale, SCALE_ALLOWED, where)
    return float(scale)


def controller_params(controller) -> dict:
    """A controller's gains as plain data (what ``make_controller(..., params=..., tuned=False)`` takes)."""
    from agents.policy import _plain

    p = getattr(controller, "params", None)
    return _plain(dataclasses.asdict(p)) if p is not None else {}


def resolve_residual(spec: dict | None, env, where: str = "") -> dict | None:
    """``spec`` with ``params`` filled: the gains :func:`pcenv.controllers.make_controller` gives on
    ``env`` (tuned for this plant, or the defaults), updated by any ``params`` the spec names. Params
    that name every gain (a resolved spec, as config.yml keeps it on resume) are taken as they are."""
    if spec is None:
        return None
    from pcenv.controllers import CONTROLLERS, make_controller

    n_p = int(env.unwrapped.n_pantographs)
    if isinstance(spec.get("scale"), list) and len(spec["scale"]) != n_p:
        raise _error("residual.scale", spec["scale"], f"a list needs one number per pantograph ({n_p} here)", where)
    params = spec.get("params") or {}
    every = {f.name for f in dataclasses.fields(CONTROLLERS[spec["controller"]].Params)}
    try:
        ctl = make_controller(spec["controller"], env, params=params, tuned=not every <= set(params))
    except (ValueError, TypeError) as exc:
        msg = first_line(exc)
        raise _error("residual.params", params, msg, where) from None
    return {**spec, "params": controller_params(ctl)}


def residual_names(env) -> list[str]:
    """Names of the appended observation entries."""
    return [f"p{p}.base_action" for p in range(int(env.unwrapped.n_pantographs))]


class ResidualComposer:
    """The classical controller of a residual policy and the rule that combines the two actions."""

    def __init__(self, spec: dict, env):
        from pcenv.controllers import make_controller

        if spec.get("params") is None:
            raise ValueError("ResidualComposer: the residual spec has no params (resolve_residual first)")
        self.spec = spec
        self.n_actions = int(env.unwrapped.n_pantographs)
        scale = spec["scale"]
        if isinstance(scale, list):  # one per pantograph (0: that pantograph's controller alone)
            if len(scale) != self.n_actions:
                raise ValueError(f"ResidualComposer: residual.scale {scale!r} needs {self.n_actions} entries")
            self.scale = np.asarray(scale, dtype=np.float32)
        else:
            self.scale = np.float32(scale)
        self.controller = make_controller(spec["controller"], env, params=spec["params"], tuned=False)

    def reset(self) -> None:
        self.controller.reset()

    def base_action(self, obs, episode_start=None) -> np.ndarray:
        """The controller's action for ``obs`` ((n,) or (B, n)), float32 like the environment's."""
        a, _ = self.controller.predict(obs, episode_start=episode_start, deterministic=True)
        return np.asarray(a, dtype=np.float32)

    @staticmethod
    def augment(obs, base: np.ndarray) -> np.ndarray:
        """The network's input: the observation with the controller's action appended."""
        obs = np.asarray(obs, dtype=np.float32)
        return np.concatenate([obs, np.asarray(base, dtype=np.float32)], axis=-1)

    def combine(self, base: np.ndarray, residual) -> np.ndarray:
        """``clip(base + scale * clip(residual, -1, 1), -1, 1)`` as float32 (``scale``: one number,
        or one per pantograph, along the last axis)."""
        r = np.minimum(np.maximum(np.asarray(residual, dtype=np.float32), -1.0), 1.0)
        out = np.asarray(base, dtype=np.float32) + np.asarray(self.scale, dtype=np.float32) * r
        return np.minimum(np.maximum(out, -1.0), 1.0).astype(np.float32)


@functools.cache
def residual_wrapper_class():
    """:class:`ResidualWrapper` (built on first use, once: gymnasium is imported only here)."""
    import gymnasium as gym

    class ResidualWrapper(gym.Wrapper):
        """Training view of a residual policy: observation + controller action in, correction out."""

        def __init__(self, env, spec: dict):
            super().__init__(env)
            self.composer = ResidualComposer(spec, env)
            box = env.observation_space
            n = self.composer.n_actions
            self.observation_space = gym.spaces.Box(  # float32, as ResidualComposer.augment gives
                low=np.concatenate([box.low, -np.ones(n)]).astype(np.float32),
                high=np.concatenate([box.high, np.ones(n)]).astype(np.float32), dtype=np.float32)
            self.observation_names = list(env.unwrapped.observation_names) + residual_names(env)
            self._base = np.zeros(n, dtype=np.float32)

        def reset(self, *, seed=None, options=None):
            obs, info = self.env.reset(seed=seed, options=options)
            self.composer.reset()
            self._base = self.composer.base_action(obs, episode_start=np.array([True]))
            return self.composer.augment(obs, self._base), info

        def step(self, action):
            applied = self.composer.combine(self._base, action)
            obs, reward, terminated, truncated, info = self.env.step(applied)
            info = dict(info)
            info["base_action"] = self._base.copy()
            info["applied_action"] = applied
            self._base = self.composer.base_action(obs)
            return self.composer.augment(obs, self._base), reward, terminated, truncated, info

    return ResidualWrapper

"""``make_env``: a pcenv environment by id with its arguments checked by name (for commands)."""

from __future__ import annotations

import importlib
import inspect

from pcenv.config.loader import did_you_mean
from pcenv.envs.registration import ENV_IDS, register_envs


def init_arguments(cls) -> list[str]:
    """The keyword arguments a class's constructor names: those of the first ``__init__`` in its MRO
    that names any (the subclasses pass ``**kwargs`` on); for a plain callable, its own."""
    for klass in getattr(cls, "__mro__", (cls,)):
        init = klass.__dict__.get("__init__") if isinstance(klass, type) else klass
        if init is None:
            continue
        try:
            params = inspect.signature(init).parameters.values()
        except (TypeError, ValueError):  # a builtin without a signature
            continue
        names = [p.name for p in params if p.name != "self"
                 and p.kind in (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)]
        if names:
            return names
    return []


def env_class(env_id: str):
    """The class of a pcenv environment id (ValueError naming the id otherwise)."""
    if env_id not in ENV_IDS:
        raise ValueError(f"--env {env_id!r}: unknown; pcenv's environments are {sorted(ENV_IDS)}")
    module, name = ENV_IDS[env_id].split(":")
    return getattr(importlib.import_module(module), name)


def env_arguments(env_id: str) -> list[str]:
    """The keyword arguments an environment id accepts."""
    return init_arguments(env_class(env_id))


def make_env(env_id: str, kwargs: dict | None = None):
    """``gymnasium.make(env_id, **kwargs)`` with an unknown id or argument named in a ValueError."""
    import gymnasium as gym

    register_envs()
    kwargs = dict(kwargs or {})
    allowed = env_arguments(env_id)
    bad = sorted(set(kwargs) - set(allowed))
    if bad:
        raise ValueError(f"{env_id} argument {bad[0]!r}: unknown; allowed are {sorted(allowed)}"
                         f"{did_you_mean(bad[0], allowed)}")
    try:
        return gym.make(env_id, **kwargs)
    except gym.error.Error as exc:
        raise ValueError(f"{env_id}: {exc}") from None

"""``make_env``: a pcenv environment by id with its arguments checked by name (for commands)."""

from __future__ import annotations

import importlib
import inspect

from pcenv.envs.registration import ENV_IDS, register_envs


def env_arguments(env_id: str) -> list[str]:
    """The keyword arguments an environment id accepts."""
    if env_id not in ENV_IDS:
        raise ValueError(f"--env {env_id!r}: unknown; pcenv's environments are {sorted(ENV_IDS)}")
    module, name = ENV_IDS[env_id].split(":")
    cls = getattr(importlib.import_module(module), name)
    for klass in cls.__mro__:  # the first __init__ with named arguments (subclasses pass **kwargs on)
        params = inspect.signature(klass.__init__).parameters
        names = [p for p, v in params.items() if p != "self" and v.kind is v.KEYWORD_ONLY or
                 (p != "self" and v.kind is v.POSITIONAL_OR_KEYWORD)]
        if names:
            return names
    return []


def make_env(env_id: str, kwargs: dict | None = None):
    """``gymnasium.make(env_id, **kwargs)`` with an unknown id or argument named in a ValueError."""
    import gymnasium as gym

    register_envs()
    kwargs = dict(kwargs or {})
    allowed = env_arguments(env_id)
    bad = sorted(set(kwargs) - set(allowed))
    if bad:
        raise ValueError(f"{env_id} argument {bad[0]!r}: unknown; allowed are {sorted(allowed)}")
    try:
        return gym.make(env_id, **kwargs)
    except gym.error.Error as exc:
        raise ValueError(f"{env_id}: {exc}") from None

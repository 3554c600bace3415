"""The pcenv environments for Ray (RLlib and Tune): ``pcenv.rllib.register()`` registers every id
with Ray Tune's environment registry, so that an RLlib config names it (``.environment("pcenv/
PantographLite-v0", env_config={...})``); ``env_config`` holds the environment's arguments, checked
by name as ``pcenv evaluate`` checks them. Ray is imported here only (``pip install 'pcenv[ray]'``).

RLlib's PPO on them: ``pcenv train --algo rllib-ppo`` (:mod:`agents.rllib`, whose checkpoints
``pcenv evaluate`` scores). RLlib pins Gymnasium 1.2.2, so it runs in an environment of its own
(``scripts/test_oldest_gymnasium.sh``).
"""

from __future__ import annotations

from pcenv.envs.factory import make_env
from pcenv.envs.registration import ENV_IDS


def env_creator(env_id: str):
    """A Ray environment creator: ``creator(env_config)`` makes ``env_id`` with the config's
    arguments (a dict; RLlib's EnvContext is one) and refuses unknown ones by name."""

    def create(env_config=None):
        return make_env(env_id, dict(env_config or {}))

    create.__name__ = f"make_{env_id.split('/')[-1].replace('-', '_')}"
    return create


def register() -> list[str]:
    """Register every pcenv id with Ray Tune's registry (idempotent); returns the ids."""
    try:
        from ray.tune.registry import register_env
    except ImportError:
        raise ImportError("pcenv.rllib needs Ray, an optional extra: pip install 'pcenv[ray]'") from None
    for env_id in ENV_IDS:
        register_env(env_id, env_creator(env_id))
    return list(ENV_IDS)

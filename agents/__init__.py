"""Reinforcement-learning agents for the pcenv environments (stable-baselines3 and torch live here only).

Importing ``agents`` stays light: torch and stable-baselines3 load with the submodules
(:mod:`agents.train`, :mod:`agents.policy`) or on first access of the names below.

- :func:`agents.train.train`: train PPO, SAC or TD3 from the YAML hyperparameters in
  ``agents/hyperparams/`` (rl-baselines3-zoo layout), writing a run folder (``docs/agents.md``);
- :func:`agents.policy.load_policy`: a saved policy file as a :class:`~agents.policy.PolicyController`.
"""

from __future__ import annotations

_LAZY = {
    "train": "agents.train",
    "TrainResult": "agents.train",
    "load_policy": "agents.policy",
    "PolicyController": "agents.policy",
    "PolicyFileError": "agents.policy",
    "ALGOS": "agents.config",
    "load_hyperparams": "agents.config",
}

__all__ = list(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'agents' has no attribute {name!r}")

"""Passive and classical pantograph controllers (numpy only: no torch, no RL library).

Every controller has the stable-baselines3 policy signature ``predict(obs, state=None,
episode_start=None, deterministic=True) -> (action, state)`` and ``reset()``; build one for an
environment with :func:`make_controller`, which takes the gains tuned for that environment id and
actuator location (``tuned.yaml`` beside this file, written by ``pcenv tune``) unless given.
"""

from __future__ import annotations

from pcenv.controllers.base import Controller, ObsLayout
from pcenv.controllers.feedback import PassiveController, PIDController, SkyhookController
from pcenv.controllers.registry import CONTROLLERS, env_key, make_controller, tuned_params

__all__ = ["CONTROLLERS", "Controller", "ObsLayout", "PassiveController", "PIDController", "SkyhookController",
           "env_key", "make_controller", "tuned_params"]

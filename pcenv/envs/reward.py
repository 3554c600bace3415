"""Reward of the pantograph environments: every term named, the terms sum to the reward.

Per control step (means over its solver steps and over the pantographs or collectors):

- ``force``: -w * mean(((F - F_m) / (0.3 F_m))^2), F a pantograph's total contact force and
  F_m the target mean (EN 50367: 0.00097 v^2 + 70 N, v in km/h); 0.3 F_m is EN 50367's largest
  allowed standard deviation, so a force at that limit costs about w per step;
- ``contact_loss``: -w * share of (solver step, collector) samples with contact force <= 0;
- ``effort``: -w * mean((F_act / F_max)^2) of the applied actuator force;
- ``rate``: -w * mean((a_k - a_{k-1})^2) of the clipped action (range [-1, 1]);
- ``failure``: -w * (control steps left in the episode), only when the solver fails;
- ``force_hf``: -w * mean(((F_raw - F) / (0.3 F_m))^2), the part of the force that the reward's
  low-pass (``reward_cutoff_hz``) takes out of the ``force`` term (so 0 without one): a weight
  between 0 and 1 prices the fast swings (a contact loss after a bump is a ~100 Hz dip) without
  giving the slow ones up; default 0. Last in the order, so that the others sum as before.
- ``contact_margin``: -w * mean((max(0, 1 - F_c / F_floor))^2) over the (solver step, collector)
  samples of the unfiltered collector force F_c, F_floor = 0.5 F_m / (collectors per pantograph):
  a smooth price on a collector's force nearing zero, where ``contact_loss`` counts only the samples
  already lost (1 at F_c = 0, as a lost sample there; 0 above half a collector's share of F_m);
  default 0. After ``force_hf`` for the same reason. Summed per solver step over the collectors,
  then over the steps (each sum in order, as the compiled batch adds them).
"""

from __future__ import annotations

import math

import numpy as np

from pcenv.config.loader import ArgumentError, lenient_float
from pcenv.errors import ConfigError

REWARD_TERMS = ("force", "contact_loss", "effort", "rate", "failure", "force_hf", "contact_margin")
DEFAULT_REWARD_WEIGHTS = {"force": 1.0, "contact_loss": 10.0, "effort": 0.01, "rate": 0.05, "failure": 1.0,
                          "force_hf": 0.0, "contact_margin": 0.0}
SIGMA_SHARE = 0.3  # EN 50367: sigma_max = 0.3 F_m
MARGIN_SHARE = 0.5  # contact_margin's floor: this share of a collector's part of F_m


def target_mean_force_N(speed_kmh):
    """EN 50367 target mean contact force for AC lines, F_m = 0.00097 v^2 + 70 N (v in km/h): a
    float for a number, elementwise for a numpy array (the controllers' batches). The one place of
    the formula."""
    v = np.asarray(speed_kmh, dtype=float) if isinstance(speed_kmh, np.ndarray) else float(speed_kmh)
    return 0.00097 * v ** 2 + 70.0


def reward_weights(weights) -> dict[str, float]:
    """Defaults updated with ``weights`` (a dict); unknown names or bad values raise an
    :class:`~pcenv.config.loader.ArgumentError` (a ValueError)."""
    out = dict(DEFAULT_REWARD_WEIGHTS)
    if weights is None:
        return out
    if not isinstance(weights, dict):
        raise ArgumentError("reward_weights", weights, f"must be None or a dict with keys among {list(REWARD_TERMS)}")
    for key, value in weights.items():
        if key not in REWARD_TERMS:
            raise ArgumentError(f"reward_weights[{key!r}]", value, "unknown term",
                                f"reward_weights[{key!r}]: unknown term; allowed are {list(REWARD_TERMS)}")
        try:
            v = lenient_float(value)
        except ConfigError:
            v = math.nan
        if not v >= 0:  # (False for NaN)
            raise ArgumentError(f"reward_weights[{key!r}]", value, "must be a finite weight >= 0")
        out[key] = v
    return out


def reward_terms(w: dict[str, float], pantograph_force_N: np.ndarray, collector_force_N: np.ndarray,
                 actuator_force_N: np.ndarray, max_force_N: float, action: np.ndarray,
                 previous_action: np.ndarray, target_N: float, steps_left: int = 0,
                 failed: bool = False, raw_force_N: np.ndarray | None = None) -> dict[str, float]:
    """The reward terms of one control step (arrays: one row per solver step of the step);
    ``pantograph_force_N`` is the force the ``force`` term sees (low-passed where the environment
    has a reward cutoff), ``raw_force_N`` the unfiltered one (None: the same)."""
    zero = 0.0
    hf = margin = zero
    if pantograph_force_N.size:
        dev = (pantograph_force_N - target_N) / (SIGMA_SHARE * target_N)
        force = -w["force"] * float(np.add.reduce(dev * dev, axis=None)) / dev.size
        loss = -w["contact_loss"] * float(np.count_nonzero(collector_force_N <= 0.0)) / collector_force_N.size
        rel = actuator_force_N / max_force_N
        effort = -w["effort"] * float(np.add.reduce(rel * rel, axis=None)) / rel.size
        if w["force_hf"] and raw_force_N is not None:
            d = (raw_force_N - pantograph_force_N) / (SIGMA_SHARE * target_N)
            hf = -w["force_hf"] * float(np.add.reduce(d * d, axis=None)) / d.size
        if w["contact_margin"]:
            n_c = collector_force_N.shape[1] // pantograph_force_N.shape[1]
            g = np.maximum(0.0, 1.0 - collector_force_N / (MARGIN_SHARE * target_N / n_c))
            per_step = np.add.reduce(g * g, axis=1)  # (each sum in order: fewer than 8 terms)
            margin = -w["contact_margin"] * float(np.add.reduce(per_step, axis=None)) / g.size
    else:  # the first solver step failed
        force = loss = effort = zero
    da = np.asarray(action, dtype=float) - np.asarray(previous_action, dtype=float)
    rate = -w["rate"] * float(np.add.reduce(da * da, axis=None)) / da.size
    failure = -w["failure"] * float(steps_left) if failed else zero
    return {"force": force + zero, "contact_loss": loss + zero, "effort": effort + zero, "rate": rate + zero,
            "failure": failure + zero, "force_hf": hf + zero, "contact_margin": margin + zero}


def total_reward(terms: dict[str, float]) -> float:
    """The reward: the terms summed in the order of REWARD_TERMS."""
    total = 0.0
    for name in REWARD_TERMS:
        total += terms[name]
    return float(total)

"""``pcenv tune``: a documented, reproducible tuning procedure on training conditions only.

Each controller's gains are found in two stages: ``N_RANDOM`` candidates drawn (seeded) over the
ranges in ``SEARCH`` (log-uniform where the range is positive) beside the defaults, then a
coordinate refinement of the best: every gain in turn is halved and doubled (integers: the
neighbouring values), a change kept when it lowers the objective. The
tuning environment has the training conditions (``pcenv.evaluation.protocol.TRAINING_ENV_KWARGS``:
uplift and tension perturbations, random running-surface irregularities) under the given arguments. The
objective is the mean over the tuning episodes of std / passive std, plus 1 per percent of
contact loss and a penalty where the mean force leaves 5 % of passive's. Tuning episodes run at
``tune_speeds(env_id)`` (inside the training range, none of them a test speed) with seeds
0, 1, ... (training seeds; the test set starts at 1,000,000), so nothing of the test set is seen.
The span-periodic controller first identifies its response G(f) on the same conditions (seed 0,
averaged over the tuning speeds; sensor noise does not enter: the commands are open loop). Deterministic: the same call gives the same gains.
"""

from __future__ import annotations

import dataclasses
import datetime
import math
import shlex
import sys
from pathlib import Path

import numpy as np
import yaml

from pcenv.controllers.identify import tune_speeds

N_RANDOM = 16  # random candidates of the first stage
RANDOM_SEED = 0  # their generator's seed (the procedure is deterministic)
ROUNDS = 1
FACTORS = (0.5, 2.0)
# the gains searched per controller and the range each is drawn from in the first stage
# (log-uniform for (lo, hi) floats with lo > 0, uniform otherwise; integers as ranges of ints)
SEARCH = {
    "pid": {"kp": (0.01, 2.0), "ki": (0.01, 20.0), "kd": (0.0, 0.005), "cutoff_hz": (1.0, 100.0)},
    "skyhook": {"c_Ns_m": (10.0, 2000.0), "k_N_m": (0.0, 3000.0)},
    "repetitive": {"mu": (3e-4, 8e-3), "harmonics": (4, 20), "kp": (0.0, 0.4), "max_hz": (5.0, 25.0)},
    "lqg": {"r_force": (0.01, 10.0), "wire_noise_m": (1e-5, 1e-2), "wire_memory_s": (0.05, 5.0), "modes": (1, 6)},
}
INTEGER_STEPS = {"harmonics": (-2, 2), "modes": (-1, 1)}
# a gain at 0 (off) is refined from these values
ZERO_CANDIDATES = {"kp": (0.05, 0.1), "kd": (0.0005, 0.001), "k_N_m": (100.0, 300.0)}


def _draw(rng, ranges: dict) -> dict:
    out = {}
    for name, (lo, hi) in ranges.items():
        if isinstance(lo, int) and isinstance(hi, int):
            out[name] = int(rng.integers(lo, hi + 1))
        elif lo > 0:
            out[name] = float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        else:
            out[name] = float(rng.uniform(lo, hi))
    return out


def _episodes(env, controller, speeds, seeds):
    """(std, mean, loss %) per episode, averaged over pantographs; None for an episode that failed."""
    from pcenv.evaluation.protocol import run_episode

    out = []
    for v in speeds:
        for s in seeds:
            try:
                m, _ = run_episode(env, controller, int(s), v)
            except RuntimeError:
                out.append(None)
                continue
            out.append((float(m["std_N"].mean()), float(m["mean_N"].mean()), float(m["loss_pct"].mean())))
    return out


def objective(results, passive) -> tuple[float, float, float]:
    """(score, mean std/std_passive, mean loss %): score = std ratio + loss % + 10 x the share by
    which the mean force leaves 5 % of passive's (lower is better; inf if an episode failed)."""
    total = ratio = lost = 0.0
    for r, p in zip(results, passive):
        if r is None:
            return math.inf, math.inf, math.inf
        std, mean, loss = r
        ratio += std / p[0]
        lost += loss
        total += std / p[0] + loss + 10.0 * max(0.0, abs(mean - p[1]) / p[1] - 0.05)
    n = len(results)
    return total / n, ratio / n, lost / n


def _fmt(g: dict, name: str) -> str:
    return " ".join(f"{k}={g[k]:.4g}" for k in SEARCH[name])


def _candidates(value, name):
    if name in INTEGER_STEPS:
        return sorted({max(1, int(value) + d) for d in INTEGER_STEPS[name]} - {int(value)})
    if value == 0:
        return list(ZERO_CANDIDATES.get(name, ()))
    return [value * f for f in FACTORS]


def tune(env_id: str, name: str, env_kwargs: dict | None = None, episodes: int = 2, out=None, progress=True):
    """Tune ``name`` on ``env_id``; writes its entry into the tuned-gains file; returns (entry, path)."""
    from pcenv.controllers.registry import (CONTROLLERS, TUNED_FILE, env_key, identified_response, load_tuned,
                                            make_controller, plant_key)
    from pcenv.envs.factory import make_env

    if name not in SEARCH:
        raise ValueError(f"--controller {name!r}: tunable are {sorted(SEARCH)}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"--episodes={episodes!r}: must be an integer >= 1")
    from pcenv.evaluation.protocol import TRAINING_ENV_KWARGS

    env_kwargs = {**TRAINING_ENV_KWARGS, **(env_kwargs or {})}
    env = make_env(env_id, env_kwargs)
    key = env_key(env)
    seeds = list(range(episodes))
    log = print if progress else (lambda *a, **k: None)
    speeds = tune_speeds(env_id)
    passive = _episodes(env, make_controller("passive", env), speeds, seeds)
    gains = {f.name: f.default for f in dataclasses.fields(CONTROLLERS[name].Params)}
    if name == "repetitive":
        log("identifying the command-to-force response ...")
        gains.update(identified_response(env))

    def score(g):
        ctl = make_controller(name, env, g, tuned=False)
        return objective(_episodes(env, ctl, speeds, seeds), passive)

    def show(label, res):
        log(f"{label}: score {res[0]:.4f} (std ratio {res[1]:.4f}, loss {res[2]:.3f} %)")

    best = score(gains)
    show("defaults", best)
    rng = np.random.default_rng(RANDOM_SEED)
    for i in range(N_RANDOM):  # stage 1: random candidates over the ranges
        trial = {**gains, **_draw(rng, SEARCH[name])}
        res = score(trial)
        show(f"random {i + 1} {_fmt(trial, name)}", res)
        if res[0] < best[0]:
            best, gains = res, trial
    for r in range(ROUNDS):  # stage 2: coordinate refinement of the best
        for par in SEARCH[name]:
            for cand in _candidates(gains[par], par):
                trial = {**gains, par: cand}
                res = score(trial)
                show(f"refine {par}={cand:.4g}", res)
                if res[0] < best[0]:
                    best, gains = res, trial
    env.close()
    entry = {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in gains.items()}
    entry["_tuned"] = {"plant": plant_key(env), "objective": float(best[0]), "std_ratio": float(best[1]), "loss_pct": float(best[2]), "passive_std_N": [p[0] for p in passive],
                       "speeds_kmh": list(speeds), "seeds": seeds, "env_kwargs": env_kwargs,
                       "command": "pcenv tune " + " ".join(shlex.quote(a) for a in sys.argv[2:]) if sys.argv[1:2] == ["tune"]
                       else f"tune({env_id!r}, {name!r}, {env_kwargs!r}, {episodes})",
                       "date": datetime.date.today().isoformat()}
    path = Path(out) if out else TUNED_FILE
    data = load_tuned(path)
    data.setdefault(key[0], {}).setdefault(key[1], {})[name] = entry
    from pcenv.io import atomic_write_text

    atomic_write_text(path, "# Gains written by `pcenv tune` (pcenv/evaluation/tuning.py); do not edit by hand.\n"
                      + yaml.safe_dump(data, sort_keys=True, width=110))
    return entry, path

"""The evaluation protocol: every controller on the same held-out episodes, EN 50367 statistics.

Test set (fixed before any training): speeds 300, 325, 350, 375 and 400 km/h, the running-surface
irregularity ``TEST_SURFACE`` and the environment's default sensor noise; episode k at every
speed is ``reset(seed=TEST_SEED + k, options={"speed_kmh": v})``, so its sensor noise and its
random irregularity (where the environment draws one) come from seeds at or above
``TEST_SEED`` = 1,000,000, which training never uses: ``pcenv train`` seeds its ``n_envs``
environments with ``seed + i`` and refuses ``seed + n_envs > EVAL_SEED`` (500,000), reseeds a resumed
session below ``EVAL_SEED`` too, and runs its periodic evaluation on ``EVAL_SEED + i`` with fewer than
``TEST_SEED - EVAL_SEED`` episodes. Any other speed may be asked for (each once); the same seeds are
used. The environment is built once per call and every controller runs on it; a policy file brings
the environment arguments it was trained with, less the training-time randomisation (speed, uplift
and tension ranges, per-episode irregularity ranges), which the protocol replaces by its own fixed
test conditions. Once the environment is built, each policy is refused where it differs from the
policy's own in what defines the policy's inputs and outputs (observation mode and names, actuator,
history lengths, control period, number of pantographs) or the plant (pantograph model, catenary,
number of spans, scenario overrides, solver time step, sensor filters).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

TEST_SPEEDS_KMH = (300.0, 325.0, 350.0, 375.0, 400.0)
# PantographLite-v0's en50318 line has a wave speed of about 437 km/h and trains at 200-320 km/h
TEST_SPEEDS_BY_ENV = {"pcenv/PantographLite-v0": (200.0, 225.0, 250.0, 275.0, 300.0)}


def test_speeds(env_id: str) -> tuple[float, ...]:
    """The test speeds of an environment id (km/h)."""
    return TEST_SPEEDS_BY_ENV.get(env_id, TEST_SPEEDS_KMH)
# Running-surface irregularity of the test episodes (drawn from each episode's seed): a 1 mm RMS
# random profile (1-50 m wavelengths) and one 5 mm bump in the section. Inside the training ranges.
TEST_SURFACE = {"profile_rms_m": 0.001, "n_bumps": 1, "bump_height_m": 0.005, "bump_length_m": 1.0}
TEST_ENV_KWARGS = {"surface_irregularity": TEST_SURFACE}
# Training conditions (agents/hyperparams use the same; tuning of the classical controllers too):
# per-episode uplift and contact-wire tension perturbations and running-surface irregularities.
TRAINING_SURFACE = {"profile_rms_m": [0.0, 0.002], "n_bumps": [0, 2], "bump_height_m": [0.002, 0.008],
                    "bump_length_m": [0.5, 2.0]}
TRAINING_ENV_KWARGS = {"uplift_scale": [0.9, 1.1], "tension_scale": [0.95, 1.05], "tension_scale_levels": 3,
                       "surface_irregularity": TRAINING_SURFACE}
TRAINING_SPEEDS_KMH = (250.0, 400.0)
TEST_SEED = 1_000_000
# The periodic evaluation of training runs on EVAL_SEED + i (i < TEST_SEED - EVAL_SEED); training's own
# environments are seeded below EVAL_SEED (agents.config and agents.train enforce both).
EVAL_SEED = 500_000
DEFAULT_EPISODES = 3
# arguments that randomise training episodes: the protocol sets these itself
RANDOMISATION_KWARGS = ("speed_kmh", "speed_weights", "uplift_scale", "tension_scale", "tension_scale_levels", "surface_irregularity")
# arguments that define what a policy sees and acts on: a policy is refused where these differ
STRUCTURAL_KWARGS = ("catenary", "pantograph_model", "n_pantographs", "spacing_m", "n_spans", "control_dt_s", "dt_s",
                     "history_len", "action_history_len", "actuator", "observation", "sensor_cutoff_hz",
                     "overrides", "element_length_m")
# (an --env-kwarg the policy's training arguments do not name is checked on the built environment:
# see agents.policy.PolicyController.check_evaluation_env)
RESULT_KEYS = ("mean_N", "std_N", "stat_min_N", "max_N", "loss_pct", "actuator_rms_N")


@dataclass
class Candidate:
    """One controller of an evaluation: its name (as given), the object, the policy's env data."""

    name: str
    controller: object
    env_id: str | None = None
    env_kwargs: dict = field(default_factory=dict)
    run_dir: Path | None = None


def _is_policy(spec: str) -> bool:
    return spec.endswith(".zip") or os.sep in spec or "/" in spec


def load_candidates(specs: list[str]) -> list[Candidate]:
    """Policies are loaded here (torch imported only if a policy is named); classical controllers
    are built once the environment exists."""
    from pcenv.controllers import CONTROLLERS

    out = []
    for spec in specs:
        if Path(spec).is_dir() and (Path(spec) / "pcenv_rllib.json").is_file():  # an RLlib run folder
            from agents.rllib import RLlibController  # Ray's RLlib: only for its checkpoints

            pol = RLlibController(spec)
            out.append(Candidate(spec, pol, pol.env_id, dict(pol.env_kwargs), Path(spec).resolve()))
        elif _is_policy(spec):
            from agents.policy import load_policy  # SB3 and torch: only for learned policies

            pol = load_policy(spec)
            out.append(Candidate(spec, pol, pol.env_id, dict(pol.env_kwargs), Path(spec).resolve().parent))
        elif spec in CONTROLLERS:
            out.append(Candidate(spec, None))
        else:
            raise ValueError(f"--controller {spec!r}: unknown; allowed are {sorted(CONTROLLERS)}, a policy "
                             "file (.zip) or an RLlib run folder (pcenv train --algo rllib-ppo)")
    return out


def _norm(v):
    if isinstance(v, (list, tuple)):
        return [_norm(x) for x in v]
    if isinstance(v, dict):
        return {k: _norm(x) for k, x in sorted(v.items())}
    return v


def resolve_env(env_id: str | None, candidates: list[Candidate], env_kwargs: dict) -> tuple[str, dict]:
    """The environment id and arguments every controller of the call runs on (see the module doc)."""
    policies = [c for c in candidates if c.env_id is not None]
    ids = {c.env_id for c in policies}
    if env_id is None:
        if not ids:
            raise ValueError("--env: required when no policy file is given")
        env_id = sorted(ids)[0]
    for c in policies:
        if c.env_id != env_id:
            raise ValueError(f"policy {c.name}: trained on {c.env_id}, evaluation on {env_id}; evaluate it on its "
                             "own environment")
    base: dict = {k: v for k, v in TEST_ENV_KWARGS.items()}
    for c in policies:
        for key, value in c.env_kwargs.items():
            if key in RANDOMISATION_KWARGS:
                continue
            if key in base and key not in TEST_ENV_KWARGS and _norm(base[key]) != _norm(value):
                raise ValueError(f"policies disagree on {key}: {base[key]!r} ({policies[0].name}) vs {value!r} "
                                 f"({c.name}); evaluate them in separate calls")
            base[key] = value
    for key, value in env_kwargs.items():
        if key in STRUCTURAL_KWARGS and key in base and _norm(base[key]) != _norm(value):
            raise ValueError(f"--env-kwarg {key}={value!r}: the policy was trained with {key}={base[key]!r}")
        base[key] = value
    return env_id, base


def run_episode(env, controller, seed: int, speed_kmh: float):
    """One episode of ``controller`` (deterministic actions): (episode_metrics, solver-rate record);
    RuntimeError if the simulation fails."""
    obs, info = env.reset(seed=seed, options={"speed_kmh": float(speed_kmh)})
    if hasattr(controller, "reset"):
        controller.reset()
    start = True
    while True:
        action, _ = controller.predict(obs, episode_start=np.array([start]), deterministic=True)
        start = False
        obs, _, term, trunc, info = env.step(action)
        if term:
            raise RuntimeError(f"episode at {speed_kmh:g} km/h, seed {seed} failed: {info.get('error')}")
        if trunc:
            return info["episode_metrics"], env.unwrapped.episode_record()


def evaluate(env_id: str | None, controllers: list[str], speeds_kmh=None, episodes: int = DEFAULT_EPISODES,
             seed: int = TEST_SEED, env_kwargs: dict | None = None, progress: bool = True,
             keep_traces: bool = False) -> dict:
    """Run every controller on the same episodes; returns the JSON-ready result (see docs/agents.md).

    ``passive`` is always run (the std reduction is against it); rows are per controller, speed and
    pantograph, statistics averaged over the episodes (``*_spread`` gives their standard deviation)."""
    from pcenv.controllers import make_controller
    from pcenv.envs.factory import make_env

    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"--episodes={episodes!r}: must be an integer >= 1")
    names = list(dict.fromkeys(controllers))
    if "passive" not in names:
        names.insert(0, "passive")
    cands = load_candidates(names)
    env_id, kwargs = resolve_env(env_id, cands, dict(env_kwargs or {}))
    if speeds_kmh is None:
        speeds_kmh = test_speeds(env_id)
    speeds = [float(v) for v in speeds_kmh]
    if not speeds or not all(math.isfinite(v) and v > 0 for v in speeds):
        raise ValueError(f"--speeds={speeds_kmh!r}: must be speeds > 0 km/h")
    speeds = list(dict.fromkeys(speeds))  # each speed once (a repeated one would pool its episodes twice)
    env = make_env(env_id, kwargs)
    try:
        for c in cands:  # policies first: a refusal comes before any controller is built or identified
            if c.controller is None:
                continue
            if hasattr(c.controller, "check_evaluation_env"):
                c.controller.check_evaluation_env(env)  # interface and plant against the policy's own
            elif hasattr(c.controller, "check_env"):
                c.controller.check_env(env)
        for c in cands:
            if c.controller is None:
                c.controller = make_controller(c.name, env)
    except BaseException:
        env.close()
        raise
    n_p = env.unwrapped.n_pantographs
    jobs = [(c, v, k) for v in speeds for c in cands for k in range(episodes)]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc="evaluate", unit="episode")
    per: dict = {}
    traces: dict = {}
    for c, v, k in jobs:
        m, rec = run_episode(env, c.controller, seed + k, v)
        per.setdefault((c.name, v), []).append({key: np.asarray(m[key], dtype=float) for key in RESULT_KEYS})
        if keep_traces and k == 0:
            traces[(c.name, v)] = rec
        if bar is not None:
            bar.update()
    if bar is not None:
        bar.close()
    rows = []
    for v in speeds:
        for c in cands:
            eps = per[(c.name, v)]
            for p in range(n_p):
                row = {"controller": c.name, "speed_kmh": v, "pantograph": p, "episodes": episodes}
                for key in RESULT_KEYS:
                    vals = np.array([e[key][p] for e in eps])
                    row[key] = float(vals.mean())
                    row[key.replace("_N", "").replace("_pct", "") + "_spread"] = float(vals.std())
                rows.append(row)
    ref = {(r["speed_kmh"], r["pantograph"]): r["std_N"] for r in rows if r["controller"] == "passive"}
    for r in rows:
        r["std_reduction_pct"] = 100.0 * (1.0 - r["std_N"] / ref[(r["speed_kmh"], r["pantograph"])])
    out = {"env": env_id, "env_kwargs": _norm(kwargs), "seed": seed, "speeds_kmh": speeds,
           "episode_seeds": [seed + k for k in range(episodes)], "results": rows}
    env.close()
    if keep_traces:
        out["_traces"] = traces
        out["_runs"] = {c.name: c.run_dir for c in cands}
        out["_section_m"] = tuple(env.unwrapped.section_m)
    return out


def summary_by_controller(result: dict) -> list[dict]:
    """Per controller: the std reduction averaged over the speeds and pantographs of the result."""
    out = {}
    for r in result["results"]:
        out.setdefault(r["controller"], []).append(r["std_reduction_pct"])
    return [{"controller": k, "mean_std_reduction_pct": float(np.mean(v))} for k, v in out.items()]


def format_table(result: dict) -> str:
    """A plain-text table, one line per controller, speed and pantograph."""
    rows = result["results"]
    multi = any(r["pantograph"] for r in rows)
    width = max([len(r["controller"]) for r in rows] + [10])
    head = (f"{'controller':<{width}} {'km/h':>6}" + (" pan" if multi else "") +
            f" {'mean N':>8} {'std N':>7} {'stat min':>8} {'max N':>7} {'loss %':>7} {'act rms':>8} {'std red %':>9}")
    lines = [f"{result['env']}: episodes {result['episode_seeds']} per speed", head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['controller']:<{width}} {r['speed_kmh']:>6.0f}" + (f" {r['pantograph']:>3d}" if multi else "") +
                     f" {r['mean_N']:>8.1f} {r['std_N']:>7.2f} {r['stat_min_N']:>8.1f} {r['max_N']:>7.1f}"
                     f" {r['loss_pct']:>7.3f} {r['actuator_rms_N']:>8.1f} {r['std_reduction_pct']:>9.1f}")
    lines.append("")
    lines.append("std reduction against passive, averaged over the speeds: " + ", ".join(
        f"{s['controller']} {s['mean_std_reduction_pct']:.1f} %" for s in summary_by_controller(result)))
    return "\n".join(lines)


def public(result: dict) -> dict:
    """The result without its private (plotting) entries."""
    return {k: v for k, v in result.items() if not k.startswith("_")}


def short_name(name: str) -> str:
    """A policy file by its folder and name (seed0/final_model.zip), a controller by its name."""
    if not name.endswith(".zip"):
        return name
    p = Path(name)
    return f"{p.parent.name}/{p.name}" if p.parent.name else p.name


def format_markdown(result: dict, pantograph: int = 0) -> str:
    """A markdown table of one pantograph's rows: std per speed and its reduction, mean force, loss,
    and the reduction averaged over the speeds."""
    rows = [r for r in result["results"] if r["pantograph"] == pantograph]
    speeds = result["speeds_kmh"]
    names = list(dict.fromkeys(r["controller"] for r in rows))
    head = ("| controller | " + " | ".join(f"{v:g} km/h std N (red. %)" for v in speeds) +
            " | mean red. % | mean force N (passive) at 350 | loss % at 350 | actuator rms N at 350 |")
    lines = [head, "|" + "---|" * (len(speeds) + 5)]
    for name in names:
        mine = {r["speed_kmh"]: r for r in rows if r["controller"] == name}
        cells = [f"{mine[v]['std_N']:.1f} ({mine[v]['std_reduction_pct']:+.1f})" for v in speeds]
        mean_red = float(np.mean([mine[v]["std_reduction_pct"] for v in speeds]))
        at = mine.get(350.0)
        ref = next((r for r in rows if r["controller"] == "passive" and r["speed_kmh"] == 350.0), None)
        extra = (f"{at['mean_N']:.1f} ({ref['mean_N']:.1f}) | {at['loss_pct']:.3f} | {at['actuator_rms_N']:.1f}"
                 if at is not None and ref is not None else "- | - | -")
        label = short_name(name)
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {mean_red:+.1f} | {extra} |")
    return "\n".join(lines)

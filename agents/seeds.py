"""One training per seed (``pcenv train ... --seeds 0,1,2``), then the per-seed evaluation table.

Each seed is :func:`agents.train.train` with that seed, in ``OUT/seed<N>`` (its own run folder:
config, logs, checkpoints, policy files). ``backend="local"`` trains the seeds one after another in
this process; ``backend="ray"`` runs them as Ray Tune trials (a grid over the seeds, ``cpus`` CPUs
each: trials run side by side as the local Ray's ``jobs`` CPUs or the cluster at ``address``
allow; Tune's own records in ``OUT/tune``). Then every final model is evaluated on the same test
episodes (:func:`pcenv.evaluation.evaluate`), and ``OUT/evaluation.json`` and ``evaluation.md``
hold the per-seed rows and their mean and spread.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

from pcenv.errors import ConfigError

BACKENDS = ("local", "ray")


def parse_seeds(text) -> list[int]:
    """``"0,1,2"`` (or a list): distinct integers >= 0, in order."""
    items = text.split(",") if isinstance(text, str) else list(text)
    try:
        seeds = [int(str(s).strip()) for s in items]
    except ValueError:
        raise ConfigError("--seeds", text, "must be integers separated by commas, e.g. 0,1,2") from None
    if not seeds or any(s < 0 for s in seeds) or len(set(seeds)) != len(seeds):
        raise ConfigError("--seeds", text, "must be distinct integers >= 0, e.g. 0,1,2")
    return seeds


def _one_seed(config: dict) -> dict:
    """Train one seed (a Ray Tune trial's function, or called directly); returns its summary."""
    from agents.train import train

    seed = int(config["seed"])
    r = train(config["algo"], config["env_id"], seed=seed, overrides=config["overrides"],
              out_dir=str(Path(config["out"]) / f"seed{seed}"), n_timesteps=config["n_timesteps"], quiet=True,
              hyperparams_file=config["hyperparams_file"],
              command=None if config["command"] is None else f"{config['command']}  # seed {seed}")
    out = {"seed": seed, "final_model": str(r.final_model), "num_timesteps": int(r.num_timesteps),
           "wall_s": float(r.timing.get("wall_s", 0.0))}
    if config.get("tune"):
        from ray import tune

        tune.report(out)
    return out


@dataclass
class SeedsResult:
    out: Path
    runs: list[dict]
    evaluation: dict | None
    wall_s: float


def train_seeds(algo: str, env_id: str, seeds, overrides=(), out_dir=None, n_timesteps: int | None = None,
                backend: str = "local", jobs: int | None = None, address: str | None = None,
                cpus_per_trial: int = 1, hyperparams_file=None, evaluate: bool = True,
                eval_speeds=None, eval_episodes: int | None = None, quiet: bool = False,
                command: str | None = None) -> SeedsResult:
    """Train ``algo`` on ``env_id`` once per seed, then evaluate the final models side by side."""
    t0 = time.perf_counter()
    seeds = parse_seeds(seeds)
    if backend not in BACKENDS:
        raise ConfigError("--backend", backend, f"must be one of {list(BACKENDS)}")
    if address is not None and backend != "ray":
        raise ConfigError("--address", address, "is the Ray cluster to join: give it with --backend ray")
    if algo is None or env_id is None:
        raise ConfigError("--algo/--env", [algo, env_id], "both are needed with --seeds")
    log = (lambda msg: None) if quiet else (lambda msg: print(msg, flush=True))
    out = Path(out_dir or f"runs/train/{algo}-{env_id.split('/')[-1]}-seeds-{time.strftime('%Y%m%d-%H%M%S')}")
    out = out.resolve()  # (Ray Tune runs each trial in a folder of its own)
    out.mkdir(parents=True, exist_ok=True)
    base = {"algo": algo, "env_id": env_id, "overrides": list(overrides or ()), "out": str(out),
            "n_timesteps": n_timesteps, "hyperparams_file": None if hyperparams_file is None
            else str(Path(hyperparams_file).resolve()), "command": command}
    if backend == "local":
        runs = []
        for s in seeds:
            log(f"seed {s}: training into {out / f'seed{s}'}")
            runs.append(_one_seed(dict(base, seed=s)))
    else:
        runs = _on_ray(base, seeds, out, jobs, address, cpus_per_trial, log)
    runs.sort(key=lambda r: r["seed"])
    evaluation = None
    if evaluate:
        evaluation = _evaluate(out, runs, eval_speeds, eval_episodes, quiet)
    from pcenv.io import atomic_write_text

    atomic_write_text(out / "seeds.json", json.dumps({"algo": algo, "env": env_id, "backend": backend, "runs": runs,
                                                      "command": command}, indent=1))
    return SeedsResult(out, runs, evaluation, time.perf_counter() - t0)


def _on_ray(base: dict, seeds: list[int], out: Path, jobs, address, cpus: int, log) -> list[dict]:
    try:
        from ray import tune
    except ImportError:
        raise ConfigError("--backend", "ray", "needs Ray Tune, an optional extra: pip install 'pcenv[ray]'") from None
    from pcenv.sweep.ray_backend import ray_session

    with ray_session(jobs or len(seeds) * cpus, address):
        log(f"{len(seeds)} seeds as Ray Tune trials ({cpus} CPU each)")
        tuner = tune.Tuner(tune.with_resources(_one_seed, {"cpu": cpus}),
                           param_space=dict(base, tune=True, seed=tune.grid_search(seeds)),
                           run_config=tune.RunConfig(storage_path=str(out / "tune"), name="seeds", verbose=0))
        grid = tuner.fit()
    runs, errors = [], []
    for res in grid:
        if res.error is not None:
            errors.append(str(res.error))
        else:
            runs.append({k: res.metrics[k] for k in ("seed", "final_model", "num_timesteps", "wall_s")})
    if errors:
        raise RuntimeError(f"{len(errors)} of {len(seeds)} trials failed; the first: {errors[0]}")
    return runs


def _evaluate(out: Path, runs: list[dict], speeds, episodes, quiet: bool) -> dict:
    """Every seed's final model on the same test episodes, with their mean and spread."""
    from pcenv.evaluation import evaluate, format_table, public
    from pcenv.evaluation.commands import markdown_tables
    from pcenv.evaluation.groups import format_groups, group_rows
    from pcenv.evaluation.protocol import DEFAULT_EPISODES
    from pcenv.io import atomic_write_text

    models = [r["final_model"] for r in runs]
    result = evaluate(None, models, speeds, episodes or DEFAULT_EPISODES, progress=not quiet)
    result["groups"] = group_rows(result, {f"seeds {','.join(str(r['seed']) for r in runs)}": models})
    if not quiet:
        print(format_table(result))
        print()
        print(format_groups(result["groups"]))
    atomic_write_text(out / "evaluation.json", json.dumps(public(result), indent=2))
    atomic_write_text(out / "evaluation.md", markdown_tables(result))
    return result

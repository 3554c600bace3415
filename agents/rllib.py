"""RLlib PPO on the pcenv environments (``pcenv train --algo rllib-ppo --env ID``) and its
checkpoints as controllers that ``pcenv evaluate`` scores beside the SB3 policies.

Hyperparameters come from ``agents/hyperparams/rllib_ppo.yml`` keyed by env id (``--set`` reaches
them by dotted key). The run folder holds ``checkpoint/`` (``Algorithm.save``), ``pcenv_rllib.json``
(the env id and arguments, the seed, the steps, the command and versions: what ``pcenv evaluate``
builds the environment from) and ``progress.csv`` (one row per training iteration). Ray's RLlib is
imported here only; it pins Gymnasium 1.2.2, so it lives in an environment of its own
(``scripts/test_oldest_gymnasium.sh`` makes one and tests this module there).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import yaml

from pcenv.errors import ConfigError

META = "pcenv_rllib.json"
KEYS = ("n_timesteps", "env_kwargs", "training", "env_runners")
HYPERPARAMS = Path(__file__).parent / "hyperparams" / "rllib_ppo.yml"


def _import_rllib():
    try:
        import ray
        from ray.rllib.algorithms.ppo import PPOConfig
    except ImportError:
        raise ConfigError("--algo", "rllib-ppo", "needs Ray's RLlib: pip install 'ray[rllib]' (it pins Gymnasium "
                          "1.2.2: use a second environment, as scripts/test_oldest_gymnasium.sh makes)") from None
    return ray, PPOConfig


def load_hyperparams(env_id: str, overrides=(), path: str | Path | None = None) -> dict:
    """The env id's entry of the YAML, ``--set`` overrides applied, every key checked."""
    from agents.config import apply_overrides

    src = Path(path) if path is not None else HYPERPARAMS
    table = yaml.safe_load(src.read_text())
    if env_id not in table:
        raise ConfigError("--env", env_id, f"has no entry in {src.name}; entries: {sorted(table)}")
    hp, _ = apply_overrides(dict(table[env_id]), overrides)
    for key in hp:
        if key not in KEYS:
            raise ConfigError(key, hp[key], f"unknown key of {src.name}; allowed are {list(KEYS)}")
    n = hp.get("n_timesteps")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError("n_timesteps", n, "must be an integer >= 1")
    for key in ("env_kwargs", "training", "env_runners"):
        if not isinstance(hp.get(key) or {}, dict):
            raise ConfigError(key, hp.get(key), "must be a mapping")
        hp[key] = dict(hp.get(key) or {})
    return hp


def train_rllib(env_id: str, seed: int = 0, overrides=(), out_dir=None, n_timesteps: int | None = None,
                quiet: bool = False, command: str | None = None, num_cpus: int | None = None) -> Path:
    """Train RLlib PPO until ``n_timesteps`` environment steps are sampled; returns the run folder."""
    ray, PPOConfig = _import_rllib()
    from pcenv.envs.factory import make_env
    from pcenv.rllib import register
    from pcenv.sweep.ray_backend import ray_session

    hp = load_hyperparams(env_id, overrides)
    if n_timesteps is not None:
        hp["n_timesteps"] = int(n_timesteps)
    make_env(env_id, hp["env_kwargs"]).close()  # (its arguments checked by name before Ray starts)
    out = Path(out_dir or f"runs/train/rllib-ppo-{env_id.split('/')[-1]}-seed{seed}-{time.strftime('%Y%m%d-%H%M%S')}")
    out = out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    log = (lambda msg: None) if quiet else (lambda msg: print(msg, flush=True))
    register()
    t0 = time.perf_counter()
    with ray_session(num_cpus):
        cfg = PPOConfig().environment(env_id, env_config=hp["env_kwargs"]).debugging(seed=int(seed))
        try:
            cfg = cfg.training(**hp["training"]).env_runners(**hp["env_runners"])
        except TypeError as exc:  # an unknown keyword of RLlib's
            raise ConfigError("training/env_runners", {**hp["training"], **hp["env_runners"]}, str(exc)) from None
        algo = cfg.build_algo()
        rows, steps = [], 0
        while steps < hp["n_timesteps"]:
            r = algo.train()
            steps = int(r.get("num_env_steps_sampled_lifetime", 0))
            ret = r.get("env_runners", {}).get("episode_return_mean", math.nan)
            rows.append({"iteration": len(rows) + 1, "env_steps": steps, "episode_return_mean": ret,
                         "wall_s": time.perf_counter() - t0})
            log(f"iteration {len(rows)}: {steps} env steps, episode return {ret:.1f}")
        algo.save(str(out / "checkpoint"))
        algo.stop()
    import pandas as pd

    from pcenv.io import atomic_write_text

    atomic_write_text(out / "progress.csv", pd.DataFrame(rows).to_csv(index=False))
    meta = {"kind": "rllib-ppo", "env_id": env_id, "env_kwargs": hp["env_kwargs"], "seed": int(seed),
            "env_steps": steps, "iterations": len(rows), "hyperparams": hp, "command": command,
            "wall_s": time.perf_counter() - t0, "versions": {"ray": ray.__version__}}
    atomic_write_text(out / META, json.dumps(meta, indent=1, default=str))  # (last: it marks a finished run)
    return out


def is_rllib_run(path) -> bool:
    p = Path(path)
    return p.is_dir() and (p / META).is_file()


class RLlibController:
    """An RLlib PPO checkpoint's policy (its RLModule), deterministic: the mean action, clipped."""

    def __init__(self, run_dir):
        self.path = Path(run_dir)
        meta = json.loads((self.path / META).read_text())
        self.meta, self.env_id, self.env_kwargs = meta, meta["env_id"], dict(meta["env_kwargs"])
        self.name = self.path.name
        from ray.rllib.core.rl_module import RLModule

        module_dir = self.path / "checkpoint" / "learner_group" / "learner" / "rl_module" / "default_policy"
        self.module = RLModule.from_checkpoint(str(module_dir))
        self.module.eval()

    def reset(self) -> None:
        """Start of an episode (the MLP keeps no state)."""

    def check_env(self, env) -> None:
        spaces = (self.module.observation_space.shape, self.module.action_space.shape)
        if (env.observation_space.shape, env.action_space.shape) != spaces:
            raise ConfigError("--controller", str(self.path), f"observes and acts on {spaces}, the environment "
                              f"{(env.observation_space.shape, env.action_space.shape)}")

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        import torch

        x = torch.as_tensor(np.asarray(obs, dtype=np.float32)[None])
        with torch.no_grad():
            out = self.module.forward_inference({"obs": x})
        n = int(np.prod(self.module.action_space.shape))
        mean = out["action_dist_inputs"][0, :n].numpy()  # (a diagonal Gaussian: means, then log-stds)
        return np.clip(mean, -1.0, 1.0).astype(np.float32).reshape(self.module.action_space.shape), state

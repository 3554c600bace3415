"""Train PPO, SAC or TD3 on a pcenv environment from the YAML hyperparameters (``pcenv train``).

A run folder (default ``runs/train/<algo>-<envname>-seed<N>-<timestamp>``) holds:

- ``config.yml`` (resolved hyperparameters), ``command.txt`` (one line per session), ``versions.json``;
- ``progress.csv`` and ``tb/`` (TensorBoard): SB3's own figures, ``episode/reward_<term>`` (each reward
  term summed over an episode), ``episode/{std_N,mean_N,loss_pct,actuator_rms_N}`` and ``eval/*``;
- ``checkpoints/model_<steps>_steps.zip`` (policy files), ``model_vecnormalize_<steps>_steps.pkl`` and,
  for SAC and TD3, ``model_replay_buffer_<steps>_steps.pkl`` (the latest checkpoint's only);
- ``evaluations.csv`` and ``best_model.zip`` (periodic deterministic evaluation on held-out episodes);
- ``final_model.zip``, ``vecnormalize.pkl``, ``timing.json``.

``resume=RUN_DIR`` (or a checkpoint) continues from the latest checkpoint (model, replay buffer,
VecNormalize, step count) into the same folder, up to ``n_timesteps`` in total. See docs/agents.md.
"""

from __future__ import annotations

import json
import os
import pickle
import platform
import re
import shlex
import sys
import time
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import yaml

from pcenv.errors import ConfigError, first_line
from pcenv.evaluation.protocol import EVAL_SEED
from pcenv.io import atomic_write_bytes, atomic_write_text

from agents.config import OFF_POLICY, InputError, algo_class, algo_kwargs, resolve_config, resolve_hyperparams

CHECKPOINT_RE = re.compile(r"^model_(\d+)_steps\.zip$")


def resume_seed(seed: int, steps: int, n_envs: int) -> int:
    """The seed of a session resumed at ``steps`` (SB3 seeds environment i with it + i): fresh episodes
    after the checkpoint, reproducible, and every environment's seed below ``EVAL_SEED``, so a resume
    never reseeds into the periodic evaluation's seeds nor the test episodes'."""
    return (seed + steps) % max(1, EVAL_SEED - n_envs + 1)


@dataclass
class TrainResult:
    run_dir: Path
    config: dict
    num_timesteps: int
    final_model: Path
    timing: dict
    interrupted: bool = False


# ---------------------------------------------------------------------------------------------
# run folder


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version(), "platform": platform.platform(), "cpu_count": os.cpu_count()}
    for pkg in ("pcenv", "stable_baselines3", "torch", "gymnasium", "numpy", "scipy", "numba"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


def _command_line(algo, env_id, seed, overrides, out_dir, resume, n_timesteps) -> str:
    args = ["pcenv", "train"]
    if resume is not None:
        args += ["--resume", str(resume)]
    else:
        args += ["--algo", algo, "--env", env_id, "--seed", str(seed)]
        for o in overrides:
            args += ["--set", o]
        if out_dir is not None:
            args += ["--out", str(out_dir)]
    if n_timesteps is not None:
        args += ["--n-timesteps", str(n_timesteps)]
    return shlex.join(args)


def _new_run_dir(out_dir, algo: str, env_id: str, seed: int) -> Path:
    if out_dir is None:
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        base = Path("runs") / "train" / f"{algo}-{env_id.split('/')[-1]}-seed{seed}-{stamp}"
        run, k = base, 2
        while run.exists():
            run = base.with_name(f"{base.name}-{k}")
            k += 1
    else:
        run = Path(out_dir)
        if (run / "config.yml").exists():
            raise ConfigError("--out", str(out_dir), "holds a run already; continue it with --resume "
                              f"{out_dir} or choose another folder")
    from pcenv.io import ensure_writable_dir

    return ensure_writable_dir(run)


def find_checkpoint(resume) -> tuple[Path, Path, int]:
    """(run folder, checkpoint zip, its step count) of ``--resume RUN_DIR_OR_CHECKPOINT``."""
    p = Path(resume)
    if p.is_dir():
        run = p
        if not (run / "config.yml").is_file():
            raise ConfigError("--resume", str(resume), "is not a run folder of pcenv train (no config.yml)")
        found = [(int(m.group(1)), f) for f in (run / "checkpoints").glob("model_*_steps.zip")
                 if (m := CHECKPOINT_RE.match(f.name))]
        if not found:
            raise ConfigError("--resume", str(resume), "has no checkpoints/model_<steps>_steps.zip to continue from")
        steps, ckpt = max(found)
        return run, ckpt, steps
    m = CHECKPOINT_RE.match(p.name)
    if p.is_file() and m:
        run = p.parent.parent
        if p.parent.name != "checkpoints" or not (run / "config.yml").is_file():
            raise ConfigError("--resume", str(resume), "must lie in the checkpoints/ folder of a run (next to "
                              "its config.yml)")
        return run, p, int(m.group(1))
    raise ConfigError("--resume", str(resume), "must be a run folder or one of its checkpoints/model_<steps>_steps.zip")


def _checkpoint_files(ckpt: Path, steps: int) -> tuple[Path, Path]:
    d = ckpt.parent
    return d / f"model_replay_buffer_{steps}_steps.pkl", d / f"model_vecnormalize_{steps}_steps.pkl"


def _check_checkpoint(algo: str, hp: dict, run_dir: Path, ckpt: Path, steps: int) -> None:
    buf, vn_file = _checkpoint_files(ckpt, steps)
    if (hp["normalize"]["obs"] or hp["normalize"]["reward"]) and not vn_file.exists():
        raise ConfigError("--resume", str(ckpt), f"has no {vn_file.name} beside it (VecNormalize statistics)")
    if algo in OFF_POLICY and not buf.exists():
        raise ConfigError("--resume", str(ckpt), f"has no {buf.name} beside it (only the latest checkpoint keeps "
                          f"its replay buffer); resume from {run_dir} to take the latest")


# ---------------------------------------------------------------------------------------------
# saving


class _Saver:
    """Policy files (with pcenv.json), checkpoints, VecNormalize statistics: all written atomically."""

    def __init__(self, run_dir: Path, config: dict, env_info: dict):
        self.run_dir, self.config, self.env_info = run_dir, config, env_info
        self.ckpt_dir = run_dir / "checkpoints"

    def meta(self, model, name: str) -> dict:
        from agents.policy import policy_meta

        c = self.config
        return policy_meta(name=name, algo=c["algo"], env_id=c["env_id"], env_kwargs=c["hyperparams"]["env_kwargs"],
                           env_info=self.env_info, vec_normalize=model.get_vec_normalize_env(),
                           num_timesteps=model.num_timesteps, seed=c["seed"],
                           residual=c["hyperparams"].get("residual"))

    def policy(self, model, path: Path, name: str) -> Path:
        from agents.policy import save_policy

        return save_policy(model, path, self.meta(model, name))

    def vecnormalize(self, model, path: Path) -> None:
        vn = model.get_vec_normalize_env()
        if vn is not None:
            atomic_write_bytes(path, pickle.dumps(vn))

    def checkpoint(self, model, steps: int) -> Path:
        self.ckpt_dir.mkdir(parents=True, exist_ok=True)
        path = self.policy(model, self.ckpt_dir / f"model_{steps}_steps.zip", f"{self.run_dir.name}-{steps}steps")
        buf, vn = _checkpoint_files(path, steps)
        self.vecnormalize(model, vn)
        if self.config["algo"] in OFF_POLICY:
            tmp = buf.with_name(f".{buf.stem}.{os.getpid()}.tmp.pkl")
            try:
                model.save_replay_buffer(tmp)
                os.replace(tmp, buf)
            finally:
                tmp.unlink(missing_ok=True)
            for old in self.ckpt_dir.glob("model_replay_buffer_*_steps.pkl"):  # the latest only: they are large
                if old != buf:
                    old.unlink(missing_ok=True)
        return path

    def best(self, model, steps: int) -> None:
        self.policy(model, self.run_dir / "best_model.zip", f"{self.run_dir.name}-best")


# ---------------------------------------------------------------------------------------------
# progress.csv across sessions


def _stash_progress(run_dir: Path, steps: int) -> Path | None:
    prog = run_dir / "progress.csv"
    if not prog.exists():
        return None
    stash = run_dir / f".progress-until-{steps}.csv"
    os.replace(prog, stash)
    return stash


def _merge_progress(run_dir: Path, stash: Path | None, steps: int) -> None:
    if stash is None or not stash.exists():
        return
    import pandas as pd

    frames = []
    for f, cut in ((stash, True), (run_dir / "progress.csv", False)):
        try:
            df = pd.read_csv(f)
        except (FileNotFoundError, pd.errors.EmptyDataError):
            continue
        if cut and "time/total_timesteps" in df:  # rows up to the checkpoint (an older one may be resumed)
            beyond = (df["time/total_timesteps"] > steps).to_numpy()
            if beyond.any():
                df = df.iloc[: int(beyond.argmax())]
        frames.append(df)
    if frames:
        atomic_write_text(run_dir / "progress.csv", pd.concat(frames, ignore_index=True).to_csv(index=False))
    stash.unlink(missing_ok=True)


def _make_logger(run_dir: Path):
    from stable_baselines3.common.logger import CSVOutputFormat, Logger

    formats = [CSVOutputFormat(str(run_dir / "progress.csv"))]
    try:
        from stable_baselines3.common.logger import TensorBoardOutputFormat

        formats.append(TensorBoardOutputFormat(str(run_dir / "tb")))
    except (ImportError, AssertionError):  # tensorboard not installed: progress.csv only
        pass
    return Logger(str(run_dir), formats)


def _progress_kind(quiet: bool) -> str | None:
    if quiet:
        return None
    from importlib.util import find_spec

    return "sb3" if find_spec("rich") is not None and find_spec("tqdm") is not None else "tqdm"


# ---------------------------------------------------------------------------------------------
# training


def train(algo: str | None = None, env_id: str | None = None, seed: int = 0, overrides=(), out_dir=None,
          resume=None, n_timesteps: int | None = None, quiet: bool = False, hyperparams_file=None,
          command: str | None = None) -> TrainResult:
    """Train ``algo`` on ``env_id`` with the hyperparameters of ``agents/hyperparams/<algo>.yml``.

    ``overrides``: ``"dotted.key=value"`` strings (values read by ``yaml.safe_load``);
    ``n_timesteps``: total environment steps (replaces the file's); ``resume``: a run folder or one of
    its checkpoints, continued in place up to ``n_timesteps`` (default the run's). Bad input raises
    :class:`pcenv.errors.ConfigError` (one line naming the key)."""
    t_wall = time.perf_counter()
    overrides = list(overrides or ())
    log = (lambda msg: None) if quiet else (lambda msg: print(msg, flush=True))
    cmd = command or _command_line(algo, env_id, seed, overrides, out_dir, resume, n_timesteps)
    if resume is not None:
        run_dir, ckpt, steps = find_checkpoint(resume)
        try:
            config = yaml.safe_load((run_dir / "config.yml").read_text())
            c_algo, c_env = config["algo"], config["env_id"]
        except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
            raise ConfigError("--resume", str(resume), f"has an unreadable config.yml ({exc})") from None
        for name, given, stored in (("--algo", algo, c_algo), ("--env", env_id, c_env)):
            if given is not None and given != stored:
                raise ConfigError(name, given, f"differs from the run's {stored!r} (config.yml of {run_dir})")
        if overrides:
            raise ConfigError("--set", overrides[0], "cannot be combined with --resume (the run's config.yml holds "
                              "its hyperparameters); start a new run to change them")
        if out_dir is not None and Path(out_dir).resolve() != run_dir.resolve():
            raise ConfigError("--out", str(out_dir), f"cannot be combined with --resume (the run continues in {run_dir})")
        hp = dict(config["hyperparams"])
        if n_timesteps is not None:
            hp["n_timesteps"] = n_timesteps
        resolved, env_info = resolve_hyperparams(c_algo, c_env, hp, str(run_dir / "config.yml"),
                                                 ["n_timesteps"] if n_timesteps is not None else [])
        if resolved["n_timesteps"] <= steps:
            raise ConfigError("--n-timesteps", resolved["n_timesteps"],
                              f"must exceed the {steps} steps of checkpoint {ckpt.name} to continue the run "
                              f"(the run's n_timesteps is {config['hyperparams']['n_timesteps']})")
        _check_checkpoint(c_algo, resolved, run_dir, ckpt, steps)
        config["hyperparams"] = resolved
        atomic_write_text(run_dir / "config.yml", yaml.safe_dump(config, sort_keys=False))
        prev = (run_dir / "command.txt").read_text() if (run_dir / "command.txt").exists() else ""
        atomic_write_text(run_dir / "command.txt", prev + cmd + "\n")
    else:
        if algo is None or env_id is None:
            raise ConfigError("--algo" if algo is None else "--env", None, "is required (or --resume RUN_DIR)")
        config, env_info = resolve_config(algo, env_id, seed, overrides, hyperparams_file, n_timesteps)
        run_dir = _new_run_dir(out_dir, algo, env_id, seed)
        ckpt, steps = None, 0
        atomic_write_text(run_dir / "config.yml", yaml.safe_dump(config, sort_keys=False))
        atomic_write_text(run_dir / "command.txt", cmd + "\n")
        atomic_write_text(run_dir / "versions.json", json.dumps(_versions(), indent=2))
    return _session(config, env_info, run_dir, ckpt, steps, log, quiet, t_wall)


def _session(config, env_info, run_dir: Path, ckpt: Path | None, steps: int, log, quiet: bool,
             t_wall: float) -> TrainResult:
    import torch
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.callbacks import (
        CheckpointCallback,
        EpisodeMetricsCallback,
        PeriodicEvalCallback,
        Timing,
        TimingCallback,
        TqdmCallback,
        evaluations_csv,
    )
    from agents.envs import make_env, make_vec_env

    algo, env_id, seed, hp = config["algo"], config["env_id"], config["seed"], config["hyperparams"]
    torch.set_num_threads(hp["torch_threads"])
    saver = _Saver(run_dir, config, env_info)
    norm = hp["normalize"]
    venv = make_vec_env(env_id, hp["env_kwargs"], hp["n_envs"], hp["vec_env"], hp["start_method"],
                        residual=hp.get("residual"), env_threads=hp.get("env_threads", 1))
    stash = None
    try:
        cls = algo_class(algo)
        if ckpt is not None:
            buf, vn_file = _checkpoint_files(ckpt, steps)
            if norm["obs"] or norm["reward"]:
                venv = VecNormalize.load(str(vn_file), venv)
                venv.training = True
            model = cls.load(str(ckpt), env=venv, device="cpu")
            if algo in OFF_POLICY:
                model.load_replay_buffer(str(buf))
            model.set_random_seed(resume_seed(seed, steps, hp["n_envs"]))  # fresh, reproducible, below EVAL_SEED
            log(f"pcenv train: resuming {run_dir} from {ckpt.name} ({steps} steps) to {hp['n_timesteps']}")
        else:
            if norm["obs"] or norm["reward"]:
                venv = VecNormalize(venv, norm_obs=norm["obs"], norm_reward=norm["reward"], gamma=norm["gamma"],
                                    clip_obs=norm["clip_obs"], clip_reward=norm["clip_reward"],
                                    epsilon=norm["epsilon"])
            kwargs = algo_kwargs(config, int(venv.action_space.shape[0]))
            try:
                model = cls(hp["policy"], venv, seed=seed, device="cpu", verbose=0, **kwargs)
            except (ValueError, TypeError, AssertionError) as exc:
                msg = first_line(exc)
                raise InputError("hyperparams", f"{algo.upper()} refused the hyperparameters of "
                                 f"{config['hyperparams_file']}: {msg}") from None
            log(f"pcenv train: {algo} on {env_id}, seed {seed}, {hp['n_timesteps']} steps, run folder {run_dir}")
        stash = _stash_progress(run_dir, steps) if ckpt is not None else None
        logger = _make_logger(run_dir)
        model.set_logger(logger)

        timing = Timing()
        eval_file = run_dir / "evaluations.csv"
        rows = _read_eval_rows(eval_file, steps) if ckpt is not None else []
        eval_kwargs = {**hp["env_kwargs"], **hp["eval_env_kwargs"]}
        callbacks = [
            TimingCallback(timing),
            EpisodeMetricsCallback(),
            CheckpointCallback(hp["save_freq"], saver.checkpoint, timing),
            PeriodicEvalCallback(lambda: make_env(env_id, eval_kwargs, monitor=False, residual=hp.get("residual")),
                                 hp["eval_freq"],
                                 hp["n_eval_episodes"], timing,
                                 lambda rs: atomic_write_text(eval_file, evaluations_csv(rs)), saver.best,
                                 rows=rows, log=log),
        ]
        progress = _progress_kind(quiet)
        if progress == "tqdm":
            callbacks.append(TqdmCallback())
        remaining = hp["n_timesteps"] - model.num_timesteps
        start_steps = model.num_timesteps
        interrupted = False
        t_learn = time.perf_counter()
        try:
            model.learn(total_timesteps=remaining, callback=CallbackList(callbacks), log_interval=hp["log_interval"],
                        reset_num_timesteps=ckpt is None, progress_bar=progress == "sb3")
        except KeyboardInterrupt:
            interrupted = True
        learn_s = time.perf_counter() - t_learn
        final_steps = model.num_timesteps
        t_save = time.perf_counter()
        saver.checkpoint(model, final_steps)  # again if the callback saved this step: now with its last transition
        if not interrupted:
            saver.policy(model, run_dir / "final_model.zip", run_dir.name)
            saver.vecnormalize(model, run_dir / "vecnormalize.pkl")
        save_s = time.perf_counter() - t_save
        logger.close()
        _merge_progress(run_dir, stash, steps)
        stash = None
        session = _session_timing(timing, learn_s, save_s, time.perf_counter() - t_wall, final_steps - start_steps,
                                  final_steps, hp, interrupted)
        timing_doc = _timing_doc(run_dir / "timing.json", session, algo)
        atomic_write_text(run_dir / "timing.json", json.dumps(timing_doc, indent=2))
    finally:
        if stash is not None:
            _merge_progress(run_dir, stash, steps)
        try:
            venv.close()
        except (BrokenPipeError, EOFError, OSError):  # workers gone after Ctrl-C
            pass
    if interrupted:
        log(f"pcenv train: interrupted at {final_steps} steps; checkpoint saved, continue with "
            f"pcenv train --resume {run_dir}")
        raise KeyboardInterrupt
    log(f"pcenv train: {session['env_steps']} steps in {session['learn_s']:.1f} s "
        f"({session['env_steps_per_s']:.0f} steps/s, learner {100 * session['learner_share']:.0f} %); "
        f"wrote {run_dir / 'final_model.zip'}")
    return TrainResult(run_dir, config, final_steps, run_dir / "final_model.zip", timing_doc, interrupted)


def _read_eval_rows(path: Path, steps: int) -> list[dict]:
    import csv

    if not path.exists():
        return []
    with open(path, newline="") as fh:
        rows = [{k: (int(v) if k == "timesteps" else float(v)) for k, v in r.items()} for r in csv.DictReader(fh)]
    return [r for r in rows if r["timesteps"] <= steps]


def _session_timing(t, learn_s, save_s, wall_s, env_steps, total_steps, hp, interrupted) -> dict:
    collect_s = max(t.rollout_s - t.eval_s - t.checkpoint_s, 0.0)
    busy = collect_s + t.train_s
    return {
        "wall_s": wall_s, "learn_s": learn_s, "setup_s": max(wall_s - learn_s - save_s, 0.0), "save_s": save_s,
        "env_steps": int(env_steps), "total_timesteps": int(total_steps),
        "env_steps_per_s": env_steps / learn_s if learn_s > 0 else None,
        "collect_s": collect_s, "train_s": t.train_s, "eval_s": t.eval_s, "checkpoint_s": t.checkpoint_s,
        "learner_share": t.train_s / busy if busy > 0 else None,
        "env_steps_per_collect_s": env_steps / collect_s if collect_s > 0 else None,
        "n_rollouts": t.n_rollouts, "n_envs": hp["n_envs"], "torch_threads": hp["torch_threads"],
        "interrupted": interrupted,
    }


def _timing_doc(path: Path, session: dict, algo: str) -> dict:
    """timing.json: the sums over every session of the run, and each session."""
    sessions = []
    if path.exists():
        try:
            sessions = json.loads(path.read_text()).get("sessions", [])
        except (OSError, json.JSONDecodeError):
            sessions = []
    sessions.append(session)
    tot = {k: sum(s[k] for s in sessions) for k in ("wall_s", "learn_s", "env_steps", "collect_s", "train_s",
                                                     "eval_s", "checkpoint_s")}
    busy = tot["collect_s"] + tot["train_s"]
    return {
        "algo": algo, **tot, "total_timesteps": session["total_timesteps"],
        "env_steps_per_s": tot["env_steps"] / tot["learn_s"] if tot["learn_s"] > 0 else None,
        "learner_share": tot["train_s"] / busy if busy > 0 else None,
        "n_envs": session["n_envs"], "torch_threads": session["torch_threads"],
        "sessions": sessions,
    }


def main(argv=None) -> int:  # python -m agents.train ... (same as pcenv train)
    from pcenv.cli import main as cli_main

    return cli_main(["train", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())

"""Training callbacks: timing, per-episode reward terms and metrics, checkpoints, periodic evaluation."""

from __future__ import annotations

import csv
import io
import time
from collections import defaultdict
from dataclasses import asdict, dataclass

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from pcenv.evaluation.protocol import EVAL_SEED

METRIC_KEYS = ("std_N", "mean_N", "loss_pct", "actuator_rms_N")
# Seeds of the held-out episodes of the periodic evaluation (EVAL_SEED + i, pcenv.evaluation.protocol):
# apart from the final test episodes of pcenv.evaluation (seeds from TEST_SEED), so best_model.zip is
# not chosen on them, and above every seed training uses (agents.config.check_seed, agents.train).


@dataclass
class Timing:
    """Seconds of one ``learn()``: collecting rollouts vs the learner (between rollouts)."""

    rollout_s: float = 0.0  # on_rollout_start .. on_rollout_end (env steps, action selection, callbacks)
    train_s: float = 0.0  # on_rollout_end .. next on_rollout_start (model.train() and SB3's logging)
    eval_s: float = 0.0  # periodic evaluation (inside rollouts)
    checkpoint_s: float = 0.0  # checkpoints (inside rollouts)
    n_rollouts: int = 0

    def as_dict(self) -> dict:
        return asdict(self)


class TimingCallback(BaseCallback):
    """Timestamps at the rollouts' start and end: collecting vs training time."""

    def __init__(self, timing: Timing):
        super().__init__()
        self.timing = timing
        self._start = self._end = None

    def _on_training_start(self) -> None:
        self._start = self._end = None

    def _on_rollout_start(self) -> None:
        t = time.perf_counter()
        if self._end is not None:
            self.timing.train_s += t - self._end
        self._start, self._end = t, None

    def _on_rollout_end(self) -> None:
        t = time.perf_counter()
        if self._start is not None:
            self.timing.rollout_s += t - self._start
            self.timing.n_rollouts += 1
        self._end = t

    def _on_training_end(self) -> None:
        if self._end is not None:
            self.timing.train_s += time.perf_counter() - self._end
            self._end = None

    def _on_step(self) -> bool:
        return True


def _record_metrics(logger, prefix: str, metrics: dict) -> None:
    for key in METRIC_KEYS:
        if key not in metrics:
            continue
        arr = np.atleast_1d(np.asarray(metrics[key], dtype=float))
        if arr.size == 1:
            logger.record_mean(f"{prefix}/{key}", float(arr[0]))
        else:
            for p, x in enumerate(arr):
                logger.record_mean(f"{prefix}/{key}_p{p}", float(x))


class EpisodeMetricsCallback(BaseCallback):
    """Per finished episode: every ``info["reward_<term>"]`` summed over the episode, and the
    ``info["episode_metrics"]`` fields std_N, mean_N, loss_pct, actuator_rms_N (per pantograph
    ``_p<i>`` with several), each averaged over the episodes of a logging interval (``episode/*``)."""

    def _on_training_start(self) -> None:
        self._sums = [defaultdict(float) for _ in range(self.training_env.num_envs)]

    def _on_step(self) -> bool:
        infos, dones = self.locals.get("infos", ()), self.locals.get("dones", ())
        for i, info in enumerate(infos):
            acc = self._sums[i]
            for k, v in info.items():
                if k.startswith("reward_"):
                    acc[k] += float(v)
            if i < len(dones) and dones[i]:
                for k, v in acc.items():
                    self.logger.record_mean(f"episode/{k}", v)
                if info.get("episode_metrics"):
                    _record_metrics(self.logger, "episode", info["episode_metrics"])
                acc.clear()
        return True


class _Every(BaseCallback):
    """Calls ``fire`` when num_timesteps passes a multiple of ``freq`` environment steps."""

    def __init__(self, freq: int):
        super().__init__()
        self.freq = int(freq)
        self._next = None

    def _on_training_start(self) -> None:
        if self.freq > 0:
            self._next = (self.num_timesteps // self.freq + 1) * self.freq

    def _on_step(self) -> bool:
        if self.freq > 0 and self.num_timesteps >= self._next:
            while self._next <= self.num_timesteps:
                self._next += self.freq
            self.fire()
        return True

    def fire(self) -> None:  # pragma: no cover - overridden
        raise NotImplementedError


class CheckpointCallback(_Every):
    """``save(model, num_timesteps)`` every ``save_freq`` environment steps."""

    def __init__(self, save_freq: int, save, timing: Timing):
        super().__init__(save_freq)
        self.save, self.timing = save, timing

    def fire(self) -> None:
        t = time.perf_counter()
        self.save(self.model, self.num_timesteps)
        self.timing.checkpoint_s += time.perf_counter() - t


EVAL_COLUMNS = ["timesteps", "mean_reward", "std_reward", "mean_ep_length", *(f"mean_{k}" for k in METRIC_KEYS)]


def evaluations_csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=EVAL_COLUMNS, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    return buf.getvalue()


class PeriodicEvalCallback(_Every):
    """Deterministic actions on a fixed held-out set of episodes (seeds EVAL_SEED + i) every
    ``eval_freq`` steps; logs ``eval/*``, keeps ``evaluations.csv`` and calls ``on_best`` when the
    mean return improves (best_model.zip)."""

    def __init__(self, make_env, eval_freq: int, n_episodes: int, timing: Timing, write_rows, on_best,
                 rows=None, log=None):
        super().__init__(eval_freq)
        self.make_env, self.n_episodes, self.timing = make_env, n_episodes, timing
        self.write_rows, self.on_best, self.log = write_rows, on_best, log
        self.rows = list(rows or [])
        self.best = max((r["mean_reward"] for r in self.rows), default=-np.inf)
        self._env = None

    def evaluate(self) -> dict:
        if self._env is None:
            self._env = self.make_env()
        env = self._env
        vn = self.model.get_vec_normalize_env()
        returns, lengths, metrics = [], [], defaultdict(list)
        for i in range(self.n_episodes):
            obs, _ = env.reset(seed=EVAL_SEED + i)
            ret, n = 0.0, 0
            while True:
                x = vn.normalize_obs(obs) if vn is not None else obs
                action, _ = self.model.predict(x, deterministic=True)
                obs, r, term, trunc, info = env.step(action)
                ret += float(r)
                n += 1
                if term or trunc:
                    break
            returns.append(ret)
            lengths.append(n)
            for k in METRIC_KEYS:
                if k in info.get("episode_metrics", {}):
                    metrics[k].append(float(np.mean(info["episode_metrics"][k])))
        row = {"timesteps": int(self.num_timesteps), "mean_reward": float(np.mean(returns)),
               "std_reward": float(np.std(returns)), "mean_ep_length": float(np.mean(lengths))}
        for k in METRIC_KEYS:
            row[f"mean_{k}"] = float(np.mean(metrics[k])) if metrics[k] else float("nan")
        return row

    def fire(self) -> None:
        t = time.perf_counter()
        row = self.evaluate()
        self.rows.append(row)
        self.write_rows(self.rows)
        for k, v in row.items():
            if k != "timesteps":
                self.logger.record(f"eval/{k}", v)
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        improved = row["mean_reward"] > self.best
        if improved:
            self.best = row["mean_reward"]
            self.on_best(self.model, self.num_timesteps)
        self.logger.dump(self.num_timesteps)
        if self.log is not None:
            self.log(f"eval at {self.num_timesteps} steps: return {row['mean_reward']:.1f}, "
                     f"std {row['mean_std_N']:.1f} N, loss {row['mean_loss_pct']:.2f} %"
                     + (" (best so far)" if improved else ""))
        self.timing.eval_s += time.perf_counter() - t

    def _on_training_end(self) -> None:
        if self._env is not None:
            self._env.close()
            self._env = None


class TqdmCallback(BaseCallback):
    """A plain tqdm progress bar (when rich, which SB3's progress bar needs, is missing)."""

    def _on_training_start(self) -> None:
        from tqdm import tqdm

        self._bar = tqdm(total=self.locals["total_timesteps"] - self.model.num_timesteps, unit="step")

    def _on_step(self) -> bool:
        self._bar.update(self.training_env.num_envs)
        return True

    def _on_training_end(self) -> None:
        self._bar.close()

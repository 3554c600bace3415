"""Training smoke runs (SAC and PPO in-process, TD3 through the CLI), the run folder, resume."""

import json
import os
import pickle
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from tests.agents.conftest import ENV_ID, OFF_POLICY  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TIMING_KEYS = {"wall_s", "learn_s", "env_steps", "env_steps_per_s", "collect_s", "train_s", "eval_s",
               "checkpoint_s", "learner_share", "total_timesteps", "n_envs", "torch_threads", "sessions"}


def _member(path, name="pcenv.json"):
    with zipfile.ZipFile(path) as zf:
        return json.loads(zf.read(name))


def test_sac_run_folder(sac_run):
    run = sac_run.run_dir
    assert sac_run.num_timesteps == 256
    # config.yml is the resolved configuration, every hyperparameter included
    assert yaml.safe_load((run / "config.yml").read_text()) == sac_run.config
    hp = sac_run.config["hyperparams"]
    assert hp["n_timesteps"] == 256 and hp["policy_kwargs"]["net_arch"] == [16, 16]
    assert hp["normalize"]["obs"] is True and hp["env_kwargs"]["control_dt_s"] == 0.005
    assert (run / "command.txt").read_text().startswith("pcenv train --algo sac --env pcenv/PantographLite-v0")
    versions = json.loads((run / "versions.json").read_text())
    assert {"pcenv", "stable_baselines3", "torch", "gymnasium", "numpy", "python"} <= set(versions)
    ck = run / "checkpoints"
    for steps in (128, 256):
        assert (ck / f"model_{steps}_steps.zip").is_file()
        assert (ck / f"model_vecnormalize_{steps}_steps.pkl").is_file()
        assert _member(ck / f"model_{steps}_steps.zip")["num_timesteps"] == steps
    # only the latest checkpoint keeps its (large) replay buffer
    assert sorted(p.name for p in ck.glob("model_replay_buffer_*")) == ["model_replay_buffer_256_steps.pkl"]
    for name in ("final_model.zip", "best_model.zip", "vecnormalize.pkl", "evaluations.csv", "progress.csv"):
        assert (run / name).is_file(), name
    assert list((run / "tb").glob("events.out.tfevents.*"))
    timing = json.loads((run / "timing.json").read_text())
    assert TIMING_KEYS <= set(timing)
    assert timing["env_steps"] == 256 and timing["total_timesteps"] == 256
    assert timing["train_s"] > 0 and timing["collect_s"] > 0 and 0 < timing["learner_share"] < 1
    assert timing["env_steps_per_s"] > 0
    # the self-contained policy file
    meta = _member(run / "final_model.zip")
    assert meta["algo"] == "sac" and meta["env_id"] == ENV_ID and meta["num_timesteps"] == 256
    assert meta["env_kwargs"] == hp["env_kwargs"]
    assert meta["observation_space"]["shape"] == [16] and meta["action_space"]["shape"] == [1]
    assert meta["eval_env_kwargs"]["observation"] == "measured"
    assert meta["eval_env_kwargs"]["history_len"] == 5 and meta["eval_env_kwargs"]["actuator"]["max_force_N"] == 150
    with open(run / "vecnormalize.pkl", "rb") as fh:
        vn = pickle.load(fh)
    assert np.array_equal(meta["obs_normalization"]["mean"], vn.obs_rms.mean)
    assert np.array_equal(meta["obs_normalization"]["var"], vn.obs_rms.var)
    assert meta["obs_normalization"]["clip_obs"] == vn.clip_obs
    # logged per episode: the reward terms and the episode metrics; the evaluation
    import pandas as pd

    prog = pd.read_csv(run / "progress.csv")
    for col in ("episode/reward_force", "episode/reward_contact_loss", "episode/std_N", "episode/mean_N",
                "episode/loss_pct", "episode/actuator_rms_N", "eval/mean_reward", "train/critic_loss"):
        assert col in prog and prog[col].notna().any(), col
    evals = pd.read_csv(run / "evaluations.csv")
    assert evals["timesteps"].tolist() == [128, 256]


def test_sac_resume_continues(sac_run, tmp_path):
    from agents.train import train

    run = tmp_path / "run"
    shutil.copytree(sac_run.run_dir, run)
    res = train(resume=run, n_timesteps=384, quiet=True)
    assert res.run_dir == run and res.num_timesteps == 384 == 256 + 128
    ck = run / "checkpoints"
    assert (ck / "model_384_steps.zip").is_file()
    assert sorted(p.name for p in ck.glob("model_replay_buffer_*")) == ["model_replay_buffer_384_steps.pkl"]
    with open(ck / "model_replay_buffer_384_steps.pkl", "rb") as fh:
        buf = pickle.load(fh)
    assert buf.size() == 384  # the first session's transitions were restored, then 128 added
    assert _member(run / "final_model.zip")["num_timesteps"] == 384
    timing = json.loads((run / "timing.json").read_text())
    assert [s["env_steps"] for s in timing["sessions"]] == [256, 128]
    assert timing["env_steps"] == 384 and timing["total_timesteps"] == 384
    assert yaml.safe_load((run / "config.yml").read_text())["hyperparams"]["n_timesteps"] == 384
    assert (run / "command.txt").read_text().splitlines()[1] == f"pcenv train --resume {run} --n-timesteps 384"
    import pandas as pd

    steps = pd.read_csv(run / "progress.csv")["time/total_timesteps"].dropna()
    assert steps.is_monotonic_increasing and steps.iloc[0] <= 256 < steps.iloc[-1] == 384
    assert pd.read_csv(run / "evaluations.csv")["timesteps"].tolist() == [128, 256, 384]
    # a finished run is not resumed without a larger total; an older checkpoint lacks its buffer
    from pcenv.errors import ConfigError

    with pytest.raises(ConfigError, match="must exceed the 384 steps"):
        train(resume=run, quiet=True)
    with pytest.raises(ConfigError, match="only the latest checkpoint keeps its replay buffer"):
        train(resume=ck / "model_128_steps.zip", n_timesteps=512, quiet=True)
    with pytest.raises(ConfigError, match="cannot be combined with --resume"):
        train(resume=run, overrides=["gamma=0.9"], quiet=True)


def test_resume_reseeds_below_the_evaluation_seeds(sac_run, tmp_path, monkeypatch):
    """A run of seed 499,999 resumed at 256 steps: seed + steps would be the periodic evaluation's 500,255."""
    from stable_baselines3.common.base_class import BaseAlgorithm

    from agents.train import train
    from pcenv.evaluation.protocol import EVAL_SEED

    run = tmp_path / "run"
    shutil.copytree(sac_run.run_dir, run)
    cfg = yaml.safe_load((run / "config.yml").read_text())
    cfg["seed"] = EVAL_SEED - 1
    (run / "config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    seeds = []
    real = BaseAlgorithm.set_random_seed

    def spy(self, seed=None):
        seeds.append(seed)
        return real(self, seed)

    monkeypatch.setattr(BaseAlgorithm, "set_random_seed", spy)
    res = train(resume=run, n_timesteps=384, quiet=True)
    assert res.num_timesteps == 384
    # (SB3's load seeds with the model's stored seed first; the session then reseeds)
    assert seeds[-1] == (EVAL_SEED - 1 + 256) % EVAL_SEED == 255 and all(s < EVAL_SEED for s in seeds)


def test_ppo_policy_file(ppo_run):
    from stable_baselines3 import PPO

    from agents.policy import load_policy

    run = ppo_run.run_dir
    assert ppo_run.num_timesteps == 128
    assert (run / "checkpoints" / "model_128_steps.zip").is_file()
    assert not list((run / "checkpoints").glob("model_replay_buffer_*"))  # on-policy: none
    # SB3's own loader ignores the pcenv.json member
    model = PPO.load(run / "final_model.zip", device="cpu")
    policy = load_policy(run / "final_model.zip")
    assert (policy.algo, policy.env_id, policy.num_timesteps) == ("ppo", ENV_ID, 128)
    assert policy.name == run.name and policy.env_kwargs == ppo_run.config["hyperparams"]["env_kwargs"]
    assert policy.observation_shape == (16,) and policy.action_shape == (1,)
    with open(run / "vecnormalize.pkl", "rb") as fh:
        vn = pickle.load(fh)
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(5, 16)).astype(np.float32) * 3
    # predict normalises raw observations exactly as VecNormalize did in training
    expected, _ = model.predict(vn.normalize_obs(obs), deterministic=True)
    got, state = policy.predict(obs)
    assert state is None and np.array_equal(got, expected) and got.shape == (5, 1)
    one, _ = policy.predict(obs[0])
    assert one.shape == (1,) and np.array_equal(one, model.predict(vn.normalize_obs(obs[0]), deterministic=True)[0])
    with pytest.raises(ValueError, match=r"\(3,\)"):
        policy.predict(np.zeros(3))
    policy.reset()


def test_td3_through_cli(tmp_path):
    """The CLI in a subprocess, with two environment worker processes."""
    out = tmp_path / "td3"
    args = [sys.executable, "-m", "pcenv.cli", "train", "--algo", "td3", "--env", ENV_ID, "--seed", "2",
            "--n-timesteps", "128", "--out", str(out), "--quiet"]
    for s in OFF_POLICY + ["n_envs=2"]:  # two SubprocVecEnv workers (forkserver)
        args += ["--set", s]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    meta = _member(out / "final_model.zip")
    assert meta["algo"] == "td3" and meta["num_timesteps"] == 128 and meta["seed"] == 2
    assert (out / "checkpoints" / "model_replay_buffer_128_steps.pkl").is_file()
    cfg = yaml.safe_load((out / "config.yml").read_text())
    assert cfg["hyperparams"]["action_noise"] == {"type": "normal", "sigma": 0.1}
    assert (out / "command.txt").read_text().split()[:3] == ["pcenv", "train", "--algo"]
    timing = json.loads((out / "timing.json").read_text())
    assert timing["env_steps"] == 128 and timing["n_envs"] == 2


def test_episode_metrics_per_pantograph():
    from agents.callbacks import _record_metrics

    class Log:
        def __init__(self):
            self.got = {}

        def record_mean(self, key, value):
            self.got[key] = value

    one, two = Log(), Log()
    _record_metrics(one, "episode", {"std_N": np.array([30.0]), "mean_N": np.array([180.0]), "min_N": np.array([1.0])})
    assert one.got == {"episode/std_N": 30.0, "episode/mean_N": 180.0}
    _record_metrics(two, "episode", {"loss_pct": np.array([0.0, 1.5]), "actuator_rms_N": np.array([10.0, 20.0])})
    assert two.got == {"episode/loss_pct_p0": 0.0, "episode/loss_pct_p1": 1.5, "episode/actuator_rms_N_p0": 10.0,
                       "episode/actuator_rms_N_p1": 20.0}

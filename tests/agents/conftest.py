"""Tiny training settings: PantographLite-v0 on a 10 m section at a 5 ms control step (58 steps an
episode), networks of 16 units, evaluation and checkpoints every 128 steps."""

import pytest

ENV_ID = "pcenv/PantographLite-v0"
QUICK_ENV = ["env_kwargs={start_m: 40.0, section_m: [50.0, 60.0], control_dt_s: 0.005}", "eval_env_kwargs={}"]
COMMON = QUICK_ENV + ["policy_kwargs.net_arch=[16,16]", "eval_freq=128", "save_freq=128", "n_eval_episodes=1",
                      "n_envs=1", "torch_threads=1"]
OFF_POLICY = COMMON + ["learning_starts=64", "buffer_size=2000", "batch_size=32", "train_freq=8",
                       "gradient_steps=2"]
PPO = COMMON + ["n_steps=64", "batch_size=32", "n_epochs=2", "policy_kwargs.net_arch={pi: [16], vf: [16]}"]


@pytest.fixture(scope="session")
def sac_run(tmp_path_factory):
    """A 256-step SAC run (observations normalised) in a fresh folder."""
    pytest.importorskip("stable_baselines3")
    from agents.train import train

    out = tmp_path_factory.mktemp("sac") / "run"
    return train("sac", ENV_ID, seed=1, overrides=OFF_POLICY, out_dir=out, n_timesteps=256, quiet=True)


@pytest.fixture(scope="session")
def ppo_run(tmp_path_factory):
    """A 128-step PPO run (observations and rewards normalised)."""
    pytest.importorskip("stable_baselines3")
    from agents.train import train

    out = tmp_path_factory.mktemp("ppo") / "run"
    return train("ppo", ENV_ID, seed=0, overrides=PPO, out_dir=out, n_timesteps=128, quiet=True)

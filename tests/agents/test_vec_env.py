"""SB3's VecEnv over pcenv's native vector environment (agents/vec_env.py): it gives SB3 what a
DummyVecEnv of Monitor-wrapped single environments gives, and trains."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from agents.envs import make_env, make_vec_env  # noqa: E402
from tests.agents.conftest import ENV_ID, PPO  # noqa: E402

KW = {"start_m": 40.0, "section_m": [50.0, 60.0], "control_dt_s": 0.005}


def _lockstep(residual=None, n=3, steps=200, seed=4, info_keys=None):
    """Step NativeVecEnv and DummyVecEnv side by side with the same seeds and actions."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.vec_env import NativeVecEnv

    native = (make_vec_env(ENV_ID, KW, n, "native", residual=residual) if info_keys is None
              else NativeVecEnv(ENV_ID, n, KW, info_keys=info_keys, residual=residual))
    dummy = DummyVecEnv([lambda: make_env(ENV_ID, KW, residual=residual) for _ in range(n)])
    for v in (native, dummy):
        v.seed(seed)
    o1, o2 = native.reset(), dummy.reset()
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(seed)
    ends = 0
    for _ in range(steps):
        a = rng.uniform(-1, 1, size=(n, 1)).astype(np.float32)
        o1, r1, d1, i1 = native.step(a)
        o2, r2, d2, i2 = dummy.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(d1, d2)
        for b in range(n):
            for key in info_keys or ():
                if key in i2[b]:
                    assert i1[b][key] == i2[b][key], key
        for b in np.flatnonzero(d1):
            if info_keys:
                assert native.reset_infos[b]["n_steps"] == dummy.reset_infos[b]["n_steps"]
            ends += 1
            np.testing.assert_array_equal(i1[b]["terminal_observation"], i2[b]["terminal_observation"])
            assert i1[b]["TimeLimit.truncated"] == i2[b]["TimeLimit.truncated"]
            assert i1[b]["episode"]["r"] == i2[b]["episode"]["r"]  # (Monitor's sum, rounded to 6 decimals)
            assert i1[b]["episode"]["l"] == i2[b]["episode"]["l"]
            for key, value in i2[b]["episode_metrics"].items():
                np.testing.assert_array_equal(i1[b]["episode_metrics"][key], value)
    native.close()
    dummy.close()
    return ends


def test_native_vec_env_steps_as_a_dummy_vec_env_of_monitored_envs():
    assert _lockstep() >= 3  # every copy ended an episode at least once (58 steps each)


def test_info_keys_come_at_every_step_and_reset_infos_follow_the_autoresets():
    assert _lockstep(n=2, steps=130, info_keys=("reward_force", "n_steps", "episode_metrics")) >= 2


def test_native_vec_env_composes_a_residual_policy_as_the_wrappers_do():
    from agents.residual import check_residual, resolve_residual
    from pcenv.envs.pantograph_env import PantographLiteEnv

    spec = resolve_residual(check_residual({"controller": "repetitive", "scale": 0.5}), PantographLiteEnv(**KW))
    assert _lockstep(residual=spec, n=2, steps=130) >= 2


def test_ppo_on_the_native_vector_env_learns_what_it_learns_on_a_dummy_vec_env(tmp_path):
    """The same seed, the same steps: the policy trained on the native vector environment (two
    threads, observations and rewards normalised) has the parameters of the one trained on a
    DummyVecEnv of two single environments."""
    import torch
    import yaml
    from stable_baselines3 import PPO as PPOAlgo

    from agents.train import train

    runs = {}
    for vec in ("native", "dummy"):
        extra = ["env_threads=2"] if vec == "native" else []
        runs[vec] = train("ppo", ENV_ID, seed=0, overrides=PPO + ["n_envs=2", f"vec_env={vec}"] + extra,
                          out_dir=tmp_path / vec, n_timesteps=256, quiet=True)
    hp = yaml.safe_load((runs["native"].run_dir / "config.yml").read_text())["hyperparams"]
    assert hp["vec_env"] == "native" and hp["env_threads"] == 2
    assert runs["native"].num_timesteps == runs["dummy"].num_timesteps >= 256
    a, b = (PPOAlgo.load(str(runs[v].final_model), device="cpu").policy.state_dict() for v in ("native", "dummy"))
    assert a.keys() == b.keys()
    for key in a:
        assert torch.equal(a[key], b[key]), key


def test_env_threads_without_the_native_env_is_refused():
    from agents.config import HyperparamError, resolve_config

    with pytest.raises(HyperparamError, match="env_threads"):
        resolve_config("ppo", ENV_ID, 0, PPO + ["vec_env=dummy", "env_threads=2"])

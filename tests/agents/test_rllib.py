"""RLlib PPO (``pcenv train --algo rllib-ppo``) on PantographLite-v0: one short training, its
checkpoint scored by ``pcenv evaluate`` beside passive, the same numbers twice. Runs where Ray's
RLlib is installed (scripts/test_oldest_gymnasium.sh's environment: RLlib pins Gymnasium 1.2.2)."""

import json

import numpy as np
import pytest

from pcenv.errors import ConfigError

QUICK = ["env_kwargs={start_m: 40.0, section_m: [50.0, 60.0], control_dt_s: 0.005}",
         "training={train_batch_size_per_learner: 128, minibatch_size: 64, num_epochs: 1}"]


def test_hyperparams_are_checked_by_key():
    from agents.rllib import load_hyperparams

    hp = load_hyperparams("pcenv/PantographLite-v0", QUICK)
    assert hp["training"]["train_batch_size_per_learner"] == 128 and hp["env_runners"] == {"num_env_runners": 0}
    with pytest.raises(ConfigError, match="unknown key"):
        load_hyperparams("pcenv/PantographLite-v0", ["learning_rate=1e-3"])
    with pytest.raises(ConfigError, match="no entry"):
        load_hyperparams("pcenv/Nope-v0")


def test_a_short_training_writes_a_checkpoint_that_evaluate_scores(tmp_path):
    pytest.importorskip("ray.rllib")
    from agents.rllib import RLlibController, train_rllib
    from pcenv.evaluation import evaluate

    run = train_rllib("pcenv/PantographLite-v0", seed=0, overrides=QUICK, out_dir=tmp_path / "run", n_timesteps=128,
                      quiet=True, num_cpus=1)
    meta = json.loads((run / "pcenv_rllib.json").read_text())
    assert meta["env_steps"] >= 128 and meta["iterations"] >= 1 and (run / "checkpoint").is_dir()
    pol = RLlibController(run)
    a, _ = pol.predict(np.zeros(pol.module.observation_space.shape, dtype=np.float32))
    assert a.shape == (1,) and np.all(np.abs(a) <= 1.0)
    kw = dict(speeds_kmh=[300.0], episodes=1, progress=False)
    one = evaluate(None, [str(run)], **kw)
    two = evaluate(None, [str(run)], **kw)
    names = [r["controller"] for r in one["results"]]
    assert names == ["passive", str(run)]
    assert one["results"] == two["results"]  # deterministic
    assert one["env_kwargs"]["section_m"] == [50.0, 60.0]  # the run's environment arguments


def test_an_rllib_run_and_an_sb3_policy_in_one_evaluation(tmp_path):
    """Both kinds of learned policy on the same episodes of one ``pcenv evaluate`` call (the RLlib
    environment has stable-baselines3 too)."""
    pytest.importorskip("ray.rllib")
    pytest.importorskip("stable_baselines3")
    from agents.rllib import train_rllib
    from agents.train import train
    from pcenv.evaluation import evaluate

    from .conftest import ENV_ID, PPO

    run = train_rllib(ENV_ID, seed=0, overrides=QUICK, out_dir=tmp_path / "rllib", n_timesteps=128, quiet=True,
                      num_cpus=1)
    sb3 = train("ppo", ENV_ID, seed=0, overrides=PPO, out_dir=tmp_path / "sb3", n_timesteps=128, quiet=True)
    res = evaluate(None, [str(run), str(sb3.final_model)], speeds_kmh=[300.0], episodes=1, progress=False)
    names = [r["controller"] for r in res["results"]]
    assert names == ["passive", str(run), str(sb3.final_model)]
    stds = [r["std_N"] for r in res["results"]]
    assert all(s > 0 for s in stds) and len(set(stds)) == 3  # three controllers, three different forces

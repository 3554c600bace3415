"""Training across seeds (``pcenv train --seeds``): a run folder per seed, the same policy as a
single run of that seed, the per-seed evaluation table; on Ray Tune the same runs as locally."""

import json

import pytest

from pcenv.errors import ConfigError

from .conftest import ENV_ID, PPO

EVAL = dict(eval_speeds=[300.0], eval_episodes=1)


def _policy_digest(path):
    import hashlib
    import zipfile

    with zipfile.ZipFile(path) as z:  # the weights, not the zip's time stamps
        return hashlib.sha256(z.read("policy.pth")).hexdigest()


def test_seeds_are_parsed_and_checked():
    from agents.seeds import parse_seeds

    assert parse_seeds("0, 2,1") == [0, 2, 1]
    for bad in ("", "0,0", "-1", "a,b"):
        with pytest.raises(ConfigError, match="--seeds"):
            parse_seeds(bad)


def test_local_seeds_train_each_seed_as_its_single_run_and_evaluate_them_together(tmp_path):
    pytest.importorskip("stable_baselines3")
    from agents.seeds import train_seeds
    from agents.train import train

    r = train_seeds("ppo", ENV_ID, "0,1", overrides=PPO, out_dir=tmp_path / "seeds", n_timesteps=128, quiet=True,
                    **EVAL)
    assert [x["seed"] for x in r.runs] == [0, 1]
    single = train("ppo", ENV_ID, seed=1, overrides=PPO, out_dir=tmp_path / "single", n_timesteps=128, quiet=True)
    assert _policy_digest(r.runs[1]["final_model"]) == _policy_digest(single.final_model)  # same seed, same bits
    assert _policy_digest(r.runs[0]["final_model"]) != _policy_digest(single.final_model)
    ev = json.loads((r.out / "evaluation.json").read_text())
    names = {row["controller"] for row in ev["results"]}
    assert {x["final_model"] for x in r.runs} <= names and "passive" in names
    assert "seeds 0,1" in (r.out / "evaluation.md").read_text()


def test_ray_tune_trials_give_the_local_runs(tmp_path):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("ray.tune")
    from agents.seeds import train_seeds

    local = train_seeds("ppo", ENV_ID, "0,1", overrides=PPO, out_dir=tmp_path / "local", n_timesteps=128,
                        quiet=True, evaluate=False)
    on_ray = train_seeds("ppo", ENV_ID, "0,1", overrides=PPO, out_dir=tmp_path / "ray", n_timesteps=128,
                         quiet=True, evaluate=False, backend="ray", jobs=2)
    assert [x["seed"] for x in on_ray.runs] == [0, 1]
    for a, b in zip(local.runs, on_ray.runs):
        assert _policy_digest(a["final_model"]) == _policy_digest(b["final_model"])
        assert b["final_model"].startswith(str(tmp_path / "ray"))

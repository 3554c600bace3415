"""Residual policies: the spec's checks, the composition rule, and training and evaluation composing
the same actions."""

import json
import pickle
import zipfile

import numpy as np
import pytest
import yaml

from pcenv.notice import strip_notices

pytest.importorskip("stable_baselines3")

from agents.config import HyperparamError  # noqa: E402
from agents.residual import ResidualComposer, check_residual, resolve_residual  # noqa: E402
from tests.agents.conftest import ENV_ID, OFF_POLICY  # noqa: E402

SPEC = "residual={controller: pid, scale: 0.5}"


@pytest.mark.parametrize("spec, field", [
    ({"controller": "nope"}, "residual.controller"),
    ({"controller": "passive"}, "residual.controller"),
    ({"controller": "lqg"}, "residual.controller"),
    ({"controller": ["pid"]}, "residual.controller"),
    ({"controller": "pid", "scale": 10 ** 400}, "residual.scale"),
    ({"controller": "pid", "scale": "big"}, "residual.scale"),
    ({"controller": "pid", 1: 2, "b": 3}, "residual.1"),
    ({"controller": "pid", "scale": 0}, "residual.scale"),
    ({"controller": "pid", "scale": 2.5}, "residual.scale"),
    ({"controller": "pid", "scale": True}, "residual.scale"),
    ({"controller": "pid", "gain": 1}, "residual.gain"),
    ({"controller": "pid", "params": [1]}, "residual.params"),
    ({"controller": "pid", "scale": []}, "residual.scale"),
    ({"controller": "pid", "scale": [0.0, 0]}, "residual.scale"),
    ({"controller": "pid", "scale": [1.0, -0.5]}, "residual.scale"),
    ({"controller": "pid", "scale": [1.0, 2.5]}, "residual.scale"),
    ({"controller": "pid", "scale": [1.0, True]}, "residual.scale"),
    ({"controller": "pid", "scale": [1.0, float("nan")]}, "residual.scale"),
    ("pid", "residual"),
])
def test_bad_residual_specs_name_the_field(spec, field):
    with pytest.raises(HyperparamError) as exc:
        check_residual(spec, where="test.yml")
    msg = str(exc.value)
    assert msg.startswith(f"{field} = ") and "(in test.yml)" in msg and "\n" not in msg


def test_residual_spec_defaults():
    assert check_residual(None) is None
    assert check_residual({"controller": "repetitive"}) == {"controller": "repetitive", "scale": 1.0, "params": None}


def test_a_scale_per_pantograph_leaves_a_zero_one_to_its_controller():
    """scale [s0, s1]: each pantograph's correction scaled by its own number; 0 gives the
    controller's action exactly (the network's output for it has no effect); the list must have one
    entry per pantograph of the environment."""
    assert check_residual({"controller": "repetitive", "scale": [1, 0]})["scale"] == [1.0, 0.0]
    comp = ResidualComposer.__new__(ResidualComposer)
    comp.scale = np.float32([1.0, 0.0])
    base = np.array([[0.2, -0.3], [0.1, 0.7]], dtype=np.float32)
    res = np.array([[0.5, 0.9], [-2.0, -1.0]], dtype=np.float32)
    out = comp.combine(base, res)
    assert np.array_equal(out[:, 1], base[:, 1])
    assert np.array_equal(out[:, 0], np.float32([0.2 + 0.5, 0.1 - 1.0]))
    one = ResidualComposer.__new__(ResidualComposer)
    one.scale = np.float32(1.0)  # the same bits as one number
    assert np.array_equal(one.combine(base[:, :1], res[:, :1]), out[:, :1])
    import gymnasium as gym

    env = gym.make(ENV_ID)
    try:
        with pytest.raises(HyperparamError, match=r"^residual.scale = \[1.0, 0.0\]: a list needs one number per "
                                                  r"pantograph \(1 here\)"):
            resolve_residual({"controller": "pid", "scale": [1.0, 0.0], "params": None}, env)
    finally:
        env.close()


def test_combine_adds_the_scaled_correction_and_clips():
    comp = ResidualComposer.__new__(ResidualComposer)
    comp.scale = 0.5
    base = np.array([0.2, 0.9, -0.8], dtype=np.float32)
    res = np.array([0.4, 0.6, -3.0], dtype=np.float32)  # the last one clipped to -1 first
    out = comp.combine(base, res)
    assert out.dtype == np.float32
    assert np.array_equal(out, np.float32([0.2 + 0.5 * 0.4, 1.0, -1.0]))
    aug = ResidualComposer.augment(np.zeros((2, 3)), np.ones((2, 1)))
    assert aug.shape == (2, 4) and aug.dtype == np.float32 and np.array_equal(aug[:, 3], [1, 1])


def test_repetitive_residual_takes_the_tuned_gains():
    """Resolved on Pantograph-v0 at the head, the residual's controller carries what tuned.yaml
    holds for that plant (the identified response included), fixed in the spec."""
    from pcenv.controllers.registry import env_key, plant_key, tuned_params
    from pcenv.envs.factory import make_env

    env = make_env("pcenv/Pantograph-v0", {"actuator": {"location": "head"}})
    try:
        tuned = tuned_params("repetitive", *env_key(env), plant=plant_key(env))
        spec = resolve_residual(check_residual({"controller": "repetitive", "scale": 0.5}), env)
    finally:
        env.close()
    assert tuned, "tuned.yaml has no repetitive entry for Pantograph-v0 at the head"
    for k, v in tuned.items():
        got = spec["params"][k]
        assert (list(got) if isinstance(got, (list, tuple)) else got) == (list(v) if isinstance(v, (list, tuple))
                                                                          else v), k
    assert spec["scale"] == 0.5 and len(spec["params"]["response_hz"]) >= 2


@pytest.fixture(scope="module")
def residual_run(tmp_path_factory):
    from agents.train import train

    out = tmp_path_factory.mktemp("residual") / "run"
    return train("sac", ENV_ID, seed=2, overrides=OFF_POLICY + [SPEC], out_dir=out, n_timesteps=128, quiet=True)


def test_residual_run_records_its_controller(residual_run):
    run = residual_run.run_dir
    cfg = yaml.safe_load((run / "config.yml").read_text())
    res = cfg["hyperparams"]["residual"]
    assert res["controller"] == "pid" and res["scale"] == 0.5
    assert {"kp", "ki", "kd"} <= set(res["params"])  # the gains were fixed when the run was configured
    with zipfile.ZipFile(run / "final_model.zip") as zf:
        meta = json.loads(zf.read("pcenv.json"))
    assert meta["residual"] == res
    assert meta["observation_space"]["shape"] == [16]  # what the policy takes: the environment's observation
    assert len(meta["obs_normalization"]["mean"]) == 17  # what the network takes: plus the controller's action


def test_the_wrapper_passes_check_env(residual_run):
    import gymnasium as gym
    from stable_baselines3.common.env_checker import check_env

    import pcenv  # noqa: F401
    from agents.residual import residual_wrapper_class

    hp = residual_run.config["hyperparams"]
    env = residual_wrapper_class()(gym.make(ENV_ID, **hp["env_kwargs"]), hp["residual"])
    try:
        check_env(env, warn=True)
        assert env.observation_space.shape == (17,) and env.observation_names[-1] == "p0.base_action"
    finally:
        env.close()


def test_training_and_evaluation_compose_the_same_actions(residual_run):
    """The training wrapper with the raw model and VecNormalize, and the policy file evaluated through
    the protocol (PolicyController bound to its environment), apply identical actions to the bit."""
    import gymnasium as gym

    import pcenv  # noqa: F401
    from agents.policy import PolicyFileError, load_policy
    from agents.residual import residual_wrapper_class
    from pcenv.evaluation.protocol import run_episode

    run = residual_run.run_dir
    hp = residual_run.config["hyperparams"]
    kwargs = {**hp["env_kwargs"], **hp["eval_env_kwargs"]}
    with open(run / "vecnormalize.pkl", "rb") as fh:
        vn = pickle.load(fh)
    policy = load_policy(run / "final_model.zip")
    with pytest.raises(PolicyFileError, match="bind it to its environment"):
        policy.predict(np.zeros(16, dtype=np.float32))

    env = residual_wrapper_class()(gym.make(ENV_ID, **kwargs), hp["residual"])
    obs, _ = env.reset(seed=11, options={"speed_kmh": 250.0})
    applied, base = [], []
    while True:
        a, _ = policy.model.predict(vn.normalize_obs(obs[None, :]), deterministic=True)
        obs, _, term, trunc, info = env.step(a[0])
        applied.append(info["applied_action"])
        base.append(info["base_action"])
        assert not term
        if trunc:
            break
    train_metrics = info["episode_metrics"]
    env.close()

    class Recorder:
        def __init__(self, inner):
            self.inner, self.actions = inner, []

        def reset(self):
            self.inner.reset()

        def predict(self, obs, **kw):
            a, s = self.inner.predict(obs, **kw)
            self.actions.append(np.array(a))
            return a, s

    env = gym.make(ENV_ID, **kwargs)
    policy.check_evaluation_env(env)  # binds the controller
    rec = Recorder(policy)
    metrics, _ = run_episode(env, rec, seed=11, speed_kmh=250.0)
    env.close()
    assert len(rec.actions) == len(applied) > 20
    assert np.array_equal(np.array(rec.actions), np.array(applied))
    assert np.array_equal(np.asarray(metrics["std_N"]), np.asarray(train_metrics["std_N"]))
    # the correction is there: the applied action is not the controller's alone
    assert np.max(np.abs(np.array(applied) - np.array(base))) > 1e-3


def test_a_residual_run_resumes_with_its_controller(residual_run, tmp_path):
    import shutil

    from agents.train import train

    run = tmp_path / "run"
    shutil.copytree(residual_run.run_dir, run)
    before = yaml.safe_load((run / "config.yml").read_text())["hyperparams"]["residual"]
    res = train(resume=run, n_timesteps=192, quiet=True)
    assert res.num_timesteps == 192
    assert yaml.safe_load((run / "config.yml").read_text())["hyperparams"]["residual"] == before
    with zipfile.ZipFile(run / "final_model.zip") as zf:
        meta = json.loads(zf.read("pcenv.json"))
    assert meta["residual"] == before and meta["format_version"] == 2


def test_a_bound_residual_policy_takes_batches(residual_run):
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    import pcenv  # noqa: F401
    from agents.policy import load_policy

    hp = residual_run.config["hyperparams"]
    policy = load_policy(residual_run.run_dir / "final_model.zip")
    venv = DummyVecEnv([lambda: gym.make(ENV_ID, **hp["env_kwargs"])] * 2)
    policy.bind(venv)  # the first environment stands for all
    obs = venv.reset()
    a, _ = policy.predict(obs, episode_start=np.array([True, True]))
    assert a.shape == (2, 1) and a.dtype == np.float32 and np.all(np.abs(a) <= 1)
    venv.close()


def test_a_bad_residual_is_one_line_and_exit_2(tmp_path):
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "pcenv.cli", "train", "--algo", "sac", "--env", ENV_ID, "--out",
                          str(tmp_path / "r"), "--set", "residual={controller: lqg}", "--quiet"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 2, out.stderr
    lines = strip_notices(out.stderr).strip().splitlines()
    assert len(lines) == 1 and "residual.controller = 'lqg'" in lines[0] and "(in --set)" in lines[0], out.stderr

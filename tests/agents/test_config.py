"""Hyperparameter files and overrides: every key checked, one clear line naming it (exit 2 in the CLI)."""

import inspect

import pytest
import yaml

pytest.importorskip("stable_baselines3")

from agents.config import ALGOS, HYPERPARAMS_DIR, resolve_config  # noqa: E402
from pcenv.errors import ConfigError  # noqa: E402
from tests.agents.conftest import ENV_ID, QUICK_ENV  # noqa: E402

ENV_IDS = ("pcenv/Pantograph-v0", "pcenv/DoublePantograph-v0", "pcenv/PantographLite-v0")


def _resolve(algo="sac", overrides=(), check_env=False, **kw):
    return resolve_config(algo, ENV_ID, 0, list(overrides), check_env=check_env, **kw)[0]


@pytest.mark.parametrize("algo", ALGOS)
def test_bundled_files_resolve(algo):
    data = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
    assert set(data) == set(ENV_IDS)
    for env_id in ENV_IDS:
        cfg, _ = resolve_config(algo, env_id, 0, check_env=False)
        hp = cfg["hyperparams"]
        assert hp["policy_kwargs"]["net_arch"] and hp["n_timesteps"] > 0
        assert hp["env_kwargs"]["speed_kmh"][0] < hp["env_kwargs"]["speed_kmh"][1]
        assert hp["env_kwargs"]["tension_scale_levels"] == 3
    # the training conditions build (arguments and values checked by the environment itself)
    from pcenv.envs.pantograph_env import PantographEnv

    if "surface_irregularity" in inspect.signature(PantographEnv.__init__).parameters:
        cfg, info = resolve_config(algo, "pcenv/Pantograph-v0", 0, check_env=True)
        assert info["observation_shape"] == [23] and "surface_irregularity" in cfg["hyperparams"]["env_kwargs"]


def test_training_surface_matches_the_evaluation_protocol():
    protocol = pytest.importorskip("pcenv.evaluation.protocol")
    if not hasattr(protocol, "TRAINING_SURFACE"):
        pytest.skip("pcenv.evaluation.protocol has no TRAINING_SURFACE")
    for algo in ALGOS:
        data = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
        for env_id in ENV_IDS:
            kw = data[env_id]["env_kwargs"]
            assert kw["surface_irregularity"] == protocol.TRAINING_SURFACE, (algo, env_id)
            for key in ("uplift_scale", "tension_scale", "tension_scale_levels"):
                assert kw[key] == protocol.TRAINING_ENV_KWARGS[key], (algo, env_id, key)


def test_overrides_reach_dotted_keys():
    hp = _resolve(overrides=["n_timesteps=500", "env_kwargs.speed_kmh=300", "policy_kwargs.net_arch=[64,64]",
                             "normalize.reward=true", "train_freq=[1, episode]", "learning_rate=lin_7e-4",
                             "policy_kwargs.log_std_init=-2"])["hyperparams"]
    assert hp["n_timesteps"] == 500 and hp["env_kwargs"]["speed_kmh"] == 300
    assert hp["policy_kwargs"]["net_arch"] == [64, 64] and hp["policy_kwargs"]["log_std_init"] == -2.0
    assert hp["normalize"]["reward"] is True and hp["normalize"]["obs"] is True
    assert hp["train_freq"] == [1, "episode"] and hp["learning_rate"] == "lin_7e-4"
    # the constructor's objects: activation by name, a schedule, a tuple train_freq, action noise
    import torch.nn as nn

    from agents.config import algo_kwargs

    from stable_baselines3.common.torch_layers import FlattenExtractor

    kw = algo_kwargs(resolve_config("td3", ENV_ID, 0, ["learning_rate=lin_1e-3", "policy_kwargs.activation_fn=tanh",
                                                       "policy_kwargs.features_extractor_class=flatten"],
                                    check_env=False)[0], 1)
    assert kw["policy_kwargs"]["activation_fn"] is nn.Tanh and kw["learning_rate"](0.5) == pytest.approx(5e-4)
    assert kw["policy_kwargs"]["features_extractor_class"] is FlattenExtractor
    assert kw["action_noise"]().shape == (1,)


@pytest.mark.parametrize("override, match", [
    ("learning_rte=1e-3", r"learning_rte = '1e-3': unknown hyperparameter of SAC; did you mean 'learning_rate'\?.*\(in --set\)"),
    ("n_steps_per_env=4", r"n_steps_per_env = 4: unknown hyperparameter of SAC"),
    ("policy_kwargs.net_arc=[8]", r"policy_kwargs.net_arc = \[8\]: unknown argument of SACPolicy; did you mean 'net_arch'"),
    ("policy_kwargs.activation_fn=Relu", r"policy_kwargs.activation_fn = 'Relu': must be one of \['elu', 'gelu'"),
    ("policy_kwargs.net_arch=[64, -1]", r"policy_kwargs.net_arch = \[64, -1\]: must be a list of layer sizes"),
    ("policy_kwargs.net_arch={pi: [8], vf: [8]}", r"policy_kwargs.net_arch.vf = \[8\]: unknown net_arch head"),
    ("normalize.obz=true", r"normalize.obz = True: unknown normalize key; did you mean 'obs'"),
    ("gamma=1.5", r"gamma = 1.5: must be a number > 0.0 and <= 1.0"),
    ("batch_size=12.5", r"batch_size = 12.5: must be an integer >= 1"),
    ("train_freq=[4, minute]", r"train_freq = \[4, 'minute'\]: must be an integer >= 1 or \[n, step\|episode\]"),
    ("action_noise={type: gaussian, sigma: 0.1}", r"action_noise.type = 'gaussian': must be one of \['normal'"),
    ("ent_coef=auto_x", r"ent_coef = 'auto_x'"),
    ("replay_buffer_class=HerReplayBuffer", r"replay_buffer_class = 'HerReplayBuffer': takes a Python class"),
    ("policy_kwargs.features_extractor_class=MyNet", r"features_extractor_class = 'MyNet': must be one of \['flatten'"),
    ("policy_kwargs.optimizer_class=Adam", r"policy_kwargs.optimizer_class = 'Adam': takes a Python class"),
    ("n_timesteps", r"--set = 'n_timesteps': must be KEY=VALUE"),
    ("n_timesteps=[", r"the value is not valid YAML"),
    ("normalize=1", r"normalize = 1: must be a mapping"),
])
def test_bad_override_names_the_key(override, match):
    with pytest.raises(ConfigError, match=match):
        _resolve(overrides=[override])


def test_typo_in_a_file_names_the_file(tmp_path):
    f = tmp_path / "mine.yml"
    f.write_text(yaml.safe_dump({ENV_ID: {"n_timesteps": 100, "learnig_starts": 10}}))
    with pytest.raises(ConfigError, match=r"learnig_starts = 10: unknown hyperparameter of SAC; did you mean "
                                          r"'learning_starts'\?.*\(in .*mine.yml\)"):
        _resolve(hyperparams_file=f)
    with pytest.raises(ConfigError, match=r"--env = 'pcenv/Nope-v0': has no entry in .*sac.yml; entries: "):
        resolve_config("sac", "pcenv/Nope-v0", 0, check_env=False)
    with pytest.raises(ConfigError, match=r"--algo = 'a2c': must be one of \['ppo', 'sac', 'td3'\]"):
        resolve_config("a2c", ENV_ID, 0, check_env=False)


def test_env_kwargs_checked_against_the_environment():
    with pytest.raises(ConfigError, match=r"env_kwargs.sped_kmh = 300: unknown argument of pcenv/PantographLite-v0; "
                                          r"did you mean 'speed_kmh'\? allowed: \[.*'catenary'"):
        _resolve(overrides=QUICK_ENV + ["env_kwargs.sped_kmh=300"], check_env=True)
    # values: the environment is built, so its own checks apply
    with pytest.raises(ConfigError, match=r"env_kwargs \(in --set\): speed_kmh=-5: must be a number > 0"):
        _resolve(overrides=QUICK_ENV + ["env_kwargs.speed_kmh=-5"], check_env=True)
    with pytest.raises(ConfigError, match=r"eval_env_kwargs \(in --set\): observation='full'"):
        _resolve(overrides=QUICK_ENV + ["eval_env_kwargs.observation=full"], check_env=True)


def test_cli_exits_2_with_one_line(capsys):
    from pcenv.cli import main

    assert main(["train", "--algo", "sac", "--env", ENV_ID, "--set", "learning_rte=1e-3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pcenv train: error: learning_rte = '1e-3': unknown hyperparameter")
    assert main(["train", "--env", ENV_ID]) == 2
    assert "--algo" in capsys.readouterr().err
    assert main(["train", "--resume", "/nonexistent/run"]) == 2
    assert "must be a run folder" in capsys.readouterr().err


def test_training_seeds_stay_below_the_evaluation_seeds():
    from agents import callbacks, config
    from agents.train import resume_seed
    from pcenv.evaluation import protocol

    assert config.EVAL_SEED is protocol.EVAL_SEED and callbacks.EVAL_SEED is protocol.EVAL_SEED
    assert protocol.EVAL_SEED == 500_000 and protocol.TEST_SEED == 1_000_000
    bound = protocol.EVAL_SEED
    # environment i of a run takes seed + i: all of them below the periodic evaluation's seeds
    assert resolve_config("sac", ENV_ID, bound - 2, ["n_envs=2"], check_env=False)[0]["seed"] == bound - 2
    for seed, n_envs in ((bound - 1, 2), (bound, 1), (protocol.TEST_SEED, 1)):
        with pytest.raises(ConfigError, match=rf"^--seed = {seed}: must be at most {bound - n_envs} with "
                                              rf"n_envs={n_envs}: .*below {bound}"):
            resolve_config("sac", ENV_ID, seed, [f"n_envs={n_envs}"], check_env=False)
    # the periodic evaluation's episodes stay below the test episodes
    assert _resolve(overrides=[f"n_eval_episodes={protocol.TEST_SEED - bound}"])["hyperparams"]["n_eval_episodes"] == (
        protocol.TEST_SEED - bound)
    with pytest.raises(ConfigError, match=rf"n_eval_episodes = {protocol.TEST_SEED - bound + 1}: must be at most "):
        _resolve(overrides=[f"n_eval_episodes={protocol.TEST_SEED - bound + 1}"])
    # a resumed session is reseeded below the bound too, deterministically
    for seed, steps, n_envs in ((0, 256, 1), (bound - 1, 10_000, 1), (bound - 4, 3 * bound + 7, 4), (123, 10**12, 8)):
        r = resume_seed(seed, steps, n_envs)
        assert 0 <= r and r + n_envs - 1 < bound and r == resume_seed(seed, steps, n_envs)
    assert resume_seed(1, 256, 1) == 257  # away from the bound: seed + steps, as before


def test_env_arguments_and_checks_come_from_pcenv_envs_factory(monkeypatch):
    from agents import config
    from pcenv.envs import factory

    assert config.env_arguments(ENV_ID) == factory.env_arguments(ENV_ID)
    assert "speed_kmh" in config.env_arguments("pcenv/DoublePantograph-v0")
    monkeypatch.setattr(factory, "init_arguments", lambda cls: ["only_this"])
    assert config.env_arguments(ENV_ID) == ["only_this"]
    monkeypatch.undo()
    built = []
    real = factory.make_env

    def spy(env_id, kwargs=None):
        built.append((env_id, dict(kwargs)))
        return real(env_id, kwargs)

    monkeypatch.setattr(factory, "make_env", spy)
    info = config.check_env_kwargs(ENV_ID, {"start_m": 40.0, "section_m": [50.0, 60.0]}, "env_kwargs", "--set")
    assert built == [(ENV_ID, {"start_m": 40.0, "section_m": [50.0, 60.0]})] and info["observation_shape"] == [16]

"""The environments' arguments as one frozen EnvParams, checked by the config loader."""

from __future__ import annotations

import dataclasses
import inspect
import json
import pickle

import numpy as np
import pytest

from pcenv.config.loader import ArgumentError
from pcenv.envs import presets
from pcenv.envs.actuator import ActuatorParams
from pcenv.envs.factory import make_env
from pcenv.envs.params import EnvParams
from pcenv.envs.pantograph_env import DoublePantographEnv, PantographEnv, PantographLiteEnv
from pcenv.errors import ConfigError

from .conftest import QUICK

RUNTIME = ("stepper_factory", "render_mode")  # runtime objects: the environment's own, not parameters


def test_the_fields_are_the_signatures_configuration_arguments_with_its_defaults():
    sig = inspect.signature(PantographEnv.__init__).parameters
    names = [k for k in sig if k not in ("self", *RUNTIME)]
    assert sorted(EnvParams.names()) == sorted(names)
    assert EnvParams.from_mapping({k: sig[k].default for k in names}) == EnvParams()
    assert EnvParams.from_mapping({}) == EnvParams()


def test_a_typo_names_the_key_and_suggests_the_close_one():
    with pytest.raises(ConfigError, match=r"^sped_kmh=300: unknown argument; did you mean 'speed_kmh'\? allowed are "
                                          r"\[.*'catenary'"):
        EnvParams.from_mapping({"sped_kmh": 300})
    with pytest.raises(ConfigError, match=r"^zzz=1: unknown argument; allowed are \["):
        EnvParams.from_mapping({"zzz": 1})
    with pytest.raises(ValueError, match=r"pcenv/PantographLite-v0 argument 'sped_kmh': unknown; allowed are "
                                         r"\[.*\]; did you mean 'speed_kmh'\?"):
        make_env("pcenv/PantographLite-v0", {"sped_kmh": 300})


def test_a_typo_in_the_presets_suggests_the_close_one(tmp_path, monkeypatch):
    bad = tmp_path / "presets.yaml"
    bad.write_text("pcenv/Pantograph-v0: {}\npcenv/DoublePantograph-v0: {n_pantograph: 2}\n")
    monkeypatch.setattr(presets, "PRESETS_FILE", bad)
    with pytest.raises(ValueError, match=r"DoublePantograph-v0\.n_pantograph: unknown argument; allowed are \[.*\]; "
                                         r"did you mean 'n_pantographs'\?"):
        presets.load_presets(["pcenv/Pantograph-v0", "pcenv/DoublePantograph-v0"], PantographEnv.__init__)


# one bad value per field checked here, and the start of the message (the field and the value as given)
BAD = {
    "catenary": (3, "catenary=3: must be a bundled catenary name"),
    "pantograph_model": ("flexible", "pantograph_model='flexible': must be one of ['lumped', 'rigid', 'hybrid']"),
    "n_pantographs": (np.int64(0), "n_pantographs=np.int64(0): must be an integer >= 1"),
    "spacing_m": ("far", "spacing_m='far': must be a distance > 0 m"),
    "n_spans": (2.5, "n_spans=2.5: must be an integer >= 1"),
    "speed_kmh": ([300.0, 200.0], "speed_kmh=[300.0, 200.0]: must be a number > 0 km/h or a pair (lo, hi)"),
    "speed_weights": ([1, -1], "speed_weights=[1, -1]: weight -1 must be a finite number >= 0"),
    "uplift_scale": ((1.0, -2), "uplift_scale=-2: must be a number > 0  or a pair"),
    "tension_scale": ((1.0, 1.1, 1.2), "tension_scale=(1.0, 1.1, 1.2): must be a number > 0  or a pair"),
    "tension_scale_levels": (1, "tension_scale_levels=1: must be an integer >= 2"),
    "control_dt_s": (0, "control_dt_s=0: must be a time step > 0 s"),
    "dt_s": (float("nan"), "dt_s=nan: must be a time step > 0 s"),
    "element_length_m": (True, "element_length_m=True: must be a length > 0 m"),
    "history_len": (-1, "history_len=-1: must be an integer >= 0"),
    "action_history_len": ("3", "action_history_len='3': must be an integer >= 0"),
    "observation": ("full", "observation='full': must be one of ['measured', 'privileged']"),
    "actuator": ({"max_force_N": 0.0}, "actuator.max_force_N=0.0: must be a finite force > 0 N"),
    "reward_weights": ({"force": -1.0}, "reward_weights['force']=-1.0: must be a finite weight >= 0"),
    "target_force_N": (-5.0, "target_force_N=-5.0: must be None (EN 50367) or a force > 0 N"),
    "reward_cutoff_hz": (600.0, "reward_cutoff_hz=600.0: must be below the solver's Nyquist frequency 500 Hz"),
    "sensor_noise_std": ({"force_N": -1.0}, "sensor_noise_std['force_N']=-1.0: must be a finite std >= 0"),
    "sensor_cutoff_hz": ({"force_N": 0.0}, "sensor_cutoff_hz['force_N']=0.0: must be None or a cutoff > 0 Hz"),
    "sensor_noise_scale": (-0.5, "sensor_noise_scale=-0.5: must be a factor >= 0"),
    "max_cached_systems": (0, "max_cached_systems=0: must be an integer >= 1"),
    "overrides": ("solver.dt_s=0.001", "overrides='solver.dt_s=0.001': must be a list of \"dotted.key=value\""),
    "defects": ({"height_error_m": 0.01}, "defects={'height_error_m': 0.01}: must be a list of dicts"),
}
# checked when the scenario is built (the overrides may set them) or against the built line
SCENARIO = {
    "hht_alpha": (0.5, "solver.hht_alpha = 0.5: must be at most 0.0"),
    "start_m": ("x", "start_m = 'x': must be a number"),
    "section_m": ((10.0, 400.0), "section_m = [10.0, 400.0]: every pantograph must cover it"),
    "surface_irregularity": ({"rms_m": 0.005}, "surface_irregularity: unknown key 'rms_m'"),
}


def test_every_field_is_covered():
    assert sorted([*BAD, *SCENARIO]) == sorted(EnvParams.names())


@pytest.mark.parametrize("name", sorted(BAD))
def test_a_bad_value_names_the_field_and_the_value(name):
    value, message = BAD[name]
    with pytest.raises(ArgumentError) as caught:
        EnvParams.from_mapping({name: value})
    assert str(caught.value).startswith(message), str(caught.value)
    assert isinstance(caught.value, ConfigError) and isinstance(caught.value, ValueError)
    assert caught.value.path.startswith(name)
    with pytest.raises(ArgumentError) as env_caught:  # the environment says the same, first
        PantographEnv(**{name: value})
    assert str(env_caught.value) == str(caught.value)


@pytest.mark.parametrize("name", sorted(SCENARIO))
def test_the_scenario_checks_the_rest(name):
    value, message = SCENARIO[name]
    EnvParams.from_mapping({name: value})  # not checked here
    with pytest.raises(ValueError) as caught:
        PantographEnv(**{name: value})
    assert str(caught.value).startswith(message), str(caught.value)


def test_errors_pickle_with_their_message():
    with pytest.raises(ArgumentError) as caught:
        EnvParams.from_mapping({"speed_kmh": -10.0})
    back = pickle.loads(pickle.dumps(caught.value))
    assert type(back) is ArgumentError and str(back) == str(caught.value) == (
        "speed_kmh=-10.0: must be a number > 0 km/h or a pair (lo, hi) with 0 < lo <= hi, sampled per episode")
    assert (back.path, back.value) == ("speed_kmh", -10.0)


RICH = dict(catenary="en50318", pantograph_model="lumped", speed_kmh=np.array([200.0, 260.0]),
            n_pantographs=np.int64(1), uplift_scale=(0.9, 1.1), tension_scale=[0.95, 1.0], tension_scale_levels=3, control_dt_s=0.005,
            history_len=np.int32(2), action_history_len=0, observation="privileged",
            actuator={"max_force_N": 100.0, "location": "head"}, reward_weights={"effort": 0.1},
            target_force_N=110, reward_cutoff_hz=20.0, sensor_noise_std={"force_N": 3.0},
            sensor_cutoff_hz={"accel_ms2": 50.0}, sensor_noise_scale=0.5, overrides=["solver.cutoff_hz=200"],
            defects=[{"height_error_m": 0.01, "position_m": 55.0}], start_m=40.0, section_m=[50.0, 60.0],
            surface_irregularity={"profile_rms_m": [0.0, 0.002]})


def test_one_checked_form_and_a_plain_data_round_trip():
    p = EnvParams.from_mapping(RICH)
    assert (p.speed_kmh, p.uplift_scale, p.tension_scale) == ((200.0, 260.0), (0.9, 1.1), (0.95, 1.0))
    assert type(p.n_pantographs) is int and type(p.history_len) is int and type(p.target_force_N) is float
    assert p.actuator == ActuatorParams(max_force_N=100.0, location="head")
    assert p.reward_weights["effort"] == 0.1 and p.reward_weights["force"] == 1.0
    assert p.sensor_cutoff_hz["accel_ms2"] == 50.0 and p.sensor_cutoff_hz["force_N"] is None
    assert p.overrides == ("solver.cutoff_hz=200",) and p.section_m == (50.0, 60.0)
    for params in (p, EnvParams()):
        plain = params.to_dict()
        assert json.loads(json.dumps(plain)) == plain  # plain data
        assert EnvParams.from_mapping(plain) == params
        assert EnvParams.from_mapping(params) is params
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.speed_kmh = (1.0, 2.0)


def test_the_parameters_do_not_share_the_given_mappings():
    given = {"profile_rms_m": 0.002}
    p = EnvParams.from_mapping({"surface_irregularity": given})
    given["profile_rms_m"] = 0.5
    assert p.surface_irregularity == {"profile_rms_m": 0.002}
    p.to_dict()["surface_irregularity"]["profile_rms_m"] = 0.7
    assert p.surface_irregularity == {"profile_rms_m": 0.002}


@pytest.mark.parametrize("cls, kwargs", [
    (PantographEnv, {}),
    (PantographLiteEnv, RICH),
    (PantographLiteEnv, QUICK["pcenv/PantographLite-v0"]),
    (DoublePantographEnv, QUICK["pcenv/DoublePantograph-v0"]),
])
def test_the_environment_reads_its_parameters(cls, kwargs):
    env = cls(**kwargs)
    p = env.params
    assert p == EnvParams.from_mapping({**cls._DEFAULTS, **kwargs})
    assert (env.speed_range_kmh, env.uplift_scale_range, env.tension_scale_range) == (p.speed_kmh, p.uplift_scale,
                                                                                      p.tension_scale)
    assert env.actuator_params == p.actuator and env.observation_mode == p.observation
    assert (env.reward_weights, env.sensor_noise_std, env.sensor_cutoff_hz) == (p.reward_weights, p.sensor_noise_std,
                                                                                p.sensor_cutoff_hz)
    for name in ("n_pantographs", "spacing_m", "tension_scale_levels", "control_dt_s", "history_len",
                 "action_history_len", "target_force_N", "reward_cutoff_hz", "sensor_noise_scale",
                 "max_cached_systems", "overrides", "surface_irregularity", "pantograph_model"):
        assert getattr(env, name) == getattr(p, name), name
    # what the built scenario decides (the overrides may change it) stays the environment's
    assert env.dt_s == env.scenario.solver.dt_s and env.n_spans == env.scenario.catenary.n_spans
    assert pickle.loads(pickle.dumps(env)).params == p


@pytest.mark.parametrize("model", ["hybrid", "rigid"])
def test_the_environments_pin_the_undeformed_normal_and_an_override_wins(model):
    """The bundled pantograph files take the deformed normal; the environments keep the undeformed one
    (docs/environments.md, "Contact normal": an open item), and the user's override comes after."""
    from pcenv.config import load_scenario

    assert load_scenario(f"seed-350-{model}").pantograph.contact_normal == "deformed"
    quick = dict(QUICK["pcenv/Pantograph-v0"], pantograph_model=model)
    assert PantographEnv(**quick).scenario.pantograph.contact_normal == "undeformed"
    env = PantographEnv(**quick, overrides=["pantograph.contact_normal=deformed"])
    assert env.scenario.pantograph.contact_normal == "deformed"


@pytest.mark.parametrize("model", ["hybrid", "rigid"])
def test_the_environments_pin_one_contact_per_strip_and_refuse_more(model):
    """The bundled hybrid file spreads the contact over each strip's width (two points); the environments
    keep one per strip (their sensing and reward are per strip) and refuse an override of more, naming it."""
    from pcenv.config import load_scenario
    from pcenv.config.loader import ArgumentError

    assert load_scenario("seed-350-hybrid").pantograph.contact_width_points == 2
    quick = dict(QUICK["pcenv/Pantograph-v0"], pantograph_model=model)
    env = PantographEnv(**quick)
    assert env.scenario.pantograph.contact_width_points == 1 and env.n_collectors == 2
    with pytest.raises(ArgumentError, match=r"pantograph.contact_width_points=2: the environments take one"):
        PantographEnv(**quick, overrides=["pantograph.contact_width_points=2"])

"""The evaluation protocol: same episodes for every controller, bit-identical for a seed, clear refusals."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pcenv.evaluation import TEST_SEED, evaluate, format_table
from pcenv.evaluation.protocol import TEST_ENV_KWARGS, TRAINING_SURFACE, Candidate, resolve_env
from pcenv.notice import strip_notices
from tests.envs.conftest import quick

LITE = "pcenv/PantographLite-v0"
KW = quick(LITE)


@pytest.fixture(scope="module")
def result():
    return evaluate(LITE, ["pid", "skyhook"], speeds_kmh=(230.0, 250.0), episodes=2, env_kwargs=KW, progress=False)


def test_rows_follow_the_schema_and_passive_is_the_reference(result):
    assert result["env"] == LITE and result["episode_seeds"] == [TEST_SEED, TEST_SEED + 1]
    rows = result["results"]
    assert [(r["controller"], r["speed_kmh"]) for r in rows] == [
        ("passive", 230.0), ("pid", 230.0), ("skyhook", 230.0), ("passive", 250.0), ("pid", 250.0), ("skyhook", 250.0)]
    for r in rows:
        assert {"controller", "speed_kmh", "episodes", "mean_N", "std_N", "stat_min_N", "max_N", "loss_pct",
                "actuator_rms_N", "std_reduction_pct"} <= set(r)
        assert r["episodes"] == 2
    passive = [r for r in rows if r["controller"] == "passive"]
    assert all(r["std_reduction_pct"] == 0.0 and r["actuator_rms_N"] == 0.0 for r in passive)
    pid = next(r for r in rows if r["controller"] == "pid" and r["speed_kmh"] == 250.0)
    ref = next(r for r in passive if r["speed_kmh"] == 250.0)
    assert pid["std_reduction_pct"] == pytest.approx(100 * (1 - pid["std_N"] / ref["std_N"]), abs=1e-12)
    assert pid["actuator_rms_N"] > 0.0
    json.dumps(result)  # JSON-ready as it is
    assert "std reduction against passive" in format_table(result)


def test_evaluation_is_bit_identical_for_a_seed_and_changes_with_it(result):
    again = evaluate(LITE, ["pid", "skyhook"], speeds_kmh=(230.0, 250.0), episodes=2, env_kwargs=KW, progress=False)
    assert json.dumps(again) == json.dumps(result)
    other = evaluate(LITE, ["pid"], speeds_kmh=(250.0,), episodes=1, seed=TEST_SEED + 7, env_kwargs=KW, progress=False)
    first = next(r for r in result["results"] if r["controller"] == "pid" and r["speed_kmh"] == 250.0)
    moved = next(r for r in other["results"] if r["controller"] == "pid")
    assert moved["std_N"] != first["std_N"]  # other sensor-noise seeds: another episode


def test_the_episodes_do_not_depend_on_which_controllers_or_speeds_are_asked(result):
    alone = evaluate(LITE, ["passive"], speeds_kmh=(250.0,), episodes=2, env_kwargs=KW, progress=False)
    a = alone["results"][0]
    b = next(r for r in result["results"] if r["controller"] == "passive" and r["speed_kmh"] == 250.0)
    assert a == b


def test_policies_are_refused_where_their_environment_differs():
    pol = Candidate("a.zip", object(), "pcenv/Pantograph-v0", {"actuator": {"location": "head"}, "speed_kmh": [250, 400]})
    other = Candidate("b.zip", object(), "pcenv/Pantograph-v0", {"actuator": {"location": "frame"}})
    env_id, kw = resolve_env(None, [pol], {})
    # training ranges dropped, the protocol's test irregularity in their place
    assert env_id == "pcenv/Pantograph-v0" and kw == {"actuator": {"location": "head"}, **TEST_ENV_KWARGS}
    with pytest.raises(ValueError, match="policies disagree on actuator"):
        resolve_env(None, [pol, other], {})
    with pytest.raises(ValueError, match="trained on pcenv/Pantograph-v0, evaluation on pcenv/PantographLite-v0"):
        resolve_env(LITE, [pol], {})
    with pytest.raises(ValueError, match="--env-kwarg actuator=.*trained with actuator="):
        resolve_env(None, [pol], {"actuator": {"location": "frame"}})
    assert resolve_env(None, [pol], {"sensor_noise_scale": 0.0})[1]["sensor_noise_scale"] == 0.0


@pytest.mark.parametrize("argv, message", [
    (["--env", LITE, "--controller", "lqr"], "--controller 'lqr': unknown"),
    (["--env", LITE], "--controller: give at least one"),
    (["--env", LITE, "--controller", "pid", "--speeds", "fast"], "--speeds 'fast'"),
    (["--env", LITE, "--controller", "pid", "--episodes", "0"], "--episodes=0"),
    (["--env", LITE, "--controller", "pid", "--env-kwarg", "speedy"], "--env-kwarg 'speedy'"),
    (["--env", LITE, "--controller", "pid", "--env-kwarg", "bogus=1"], "bogus"),
    (["--env", "pcenv/Nope-v0", "--controller", "pid"], "Nope-v0"),
])
def test_bad_input_is_one_clear_line_and_exit_2(argv, message):
    out = subprocess.run([sys.executable, "-m", "pcenv.cli", "evaluate", *argv, "--quiet"], capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 2, out.stderr
    lines = strip_notices(out.stderr).strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pcenv evaluate: error:") and message in lines[0], out.stderr


def test_cli_writes_the_json_and_the_figures(tmp_path):
    args = ["--env", LITE, "--controller", "pid", "--speeds", "250", "--episodes", "1", "--quiet",
            "--json", str(tmp_path / "r.json"), "--plot", str(tmp_path / "fig")]
    for k, v in KW.items():
        args += ["--env-kwarg", f"{k}={list(v) if isinstance(v, tuple) else v}"]
    out = subprocess.run([sys.executable, "-m", "pcenv.cli", "evaluate", *args], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    data = json.loads((tmp_path / "r.json").read_text())
    assert [r["controller"] for r in data["results"]] == ["passive", "pid"]
    assert sorted(p.name for p in (tmp_path / "fig").iterdir()) == ["std_by_speed.png", "traces_250kmh.png"]
    direct = evaluate(LITE, ["pid"], speeds_kmh=(250.0,), episodes=1, env_kwargs=KW, progress=False)
    assert data["results"] == direct["results"]
    assert np.isfinite([r["std_N"] for r in data["results"]]).all()


# ---------------------------------------------------------------------------------------------
# policies on another environment (no SB3 needed: a policy record of a real environment, zero actions)

TRAIN_KW = {**KW, "speed_kmh": [200.0, 320.0], "uplift_scale": [0.9, 1.1], "tension_scale": [0.95, 1.05],
            "tension_scale_levels": 3, "surface_irregularity": TRAINING_SURFACE}


class _ZeroModel:
    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(np.shape(obs)[:-1] + (1,), dtype=np.float32), None


def _policy(name, env_kwargs, env_id=LITE):
    from agents.config import describe_env
    from agents.policy import PolicyController, policy_meta
    from pcenv.envs.factory import make_env

    env = make_env(env_id, env_kwargs)
    meta = policy_meta(name=name, algo="sac", env_id=env_id, env_kwargs=env_kwargs, env_info=describe_env(env))
    env.close()
    return PolicyController(_ZeroModel(), meta, name)


@pytest.fixture
def policies(monkeypatch):
    """``head.zip`` (trained with the actuator at the head) and ``frame.zip`` (the default, not named)."""
    import agents.policy

    pols = {"frame.zip": _policy("frame.zip", TRAIN_KW),
            "head.zip": _policy("head.zip", {**TRAIN_KW, "actuator": {"location": "head"}})}
    monkeypatch.setattr(agents.policy, "load_policy", lambda spec: pols[spec])
    return pols


def test_a_policy_runs_on_its_own_environment_with_the_test_conditions(policies):
    res = evaluate(None, ["frame.zip"], speeds_kmh=(250.0,), episodes=1, progress=False)
    assert res["env"] == LITE and [r["controller"] for r in res["results"]] == ["passive", "frame.zip"]
    # the training randomisation replaced by the test conditions
    assert res["env_kwargs"] == {k: (list(v) if isinstance(v, tuple) else v) for k, v in
                                 {**KW, **TEST_ENV_KWARGS}.items()}
    zero = res["results"][1]
    assert zero["actuator_rms_N"] == 0.0 and zero["std_N"] == res["results"][0]["std_N"]


def test_an_env_kwarg_the_policy_did_not_name_is_refused(policies):
    with pytest.raises(ValueError, match=r"^policy frame.zip: actuator.location is 'head' in the evaluation "
                                         r"environment, the policy was trained with 'frame'"):
        evaluate(None, ["frame.zip"], speeds_kmh=(250.0,), episodes=1, env_kwargs={"actuator": {"location": "head"}},
                 progress=False)


def test_policies_of_two_actuator_locations_are_not_run_on_one(policies):
    for order in (["frame.zip", "head.zip"], ["head.zip", "frame.zip"]):
        with pytest.raises(ValueError, match=r"^policy frame.zip: actuator.location is 'head'"):
            evaluate(None, order, speeds_kmh=(250.0,), episodes=1, progress=False)


@pytest.mark.parametrize("extra, message", [
    ({"actuator": {"location": "frame", "max_force_N": 100.0}}, "actuator.max_force_N is 100.0 .* trained with 150.0"),
    ({"control_dt_s": 0.01}, "control_dt_s is 0.01 .* trained with 0.005"),
    ({"history_len": 4}, "history_len is 4 .* trained with 5"),
    ({"pantograph_model": "rigid"}, "pantograph_model is 'rigid' .* trained with 'lumped'"),
    ({"n_spans": 12}, "n_spans is 12 .* trained with 10"),
    ({"overrides": ["catenary.dropper.stiffness_N_m=120000"]},
     r"overrides is \['catenary.dropper.stiffness_N_m=120000'\] .* trained with \[\]"),
    ({"dt_s": 0.0005}, "dt_s is 0.0005 .* trained with 0.001"),
    ({"sensor_cutoff_hz": {"force_N": 100.0}}, r"sensor_cutoff_hz.force_N is 100.0 .* trained with None"),
    ({"element_length_m": 0.25}, "catenary.mesh.element_length_m is 0.25 .* trained with 0.5"),
    ({"catenary": "seed"}, "catenary"),
])
def test_the_evaluation_environment_must_be_the_policys_own(extra, message):
    from agents.policy import PolicyFileError
    from pcenv.envs.factory import make_env

    pol = _policy("frame.zip", TRAIN_KW)
    pol.check_evaluation_env(make_env(LITE, {**KW, **TEST_ENV_KWARGS}))  # the test conditions fit
    pol.check_evaluation_env(make_env(LITE, {**KW, "speed_kmh": 300.0, "uplift_scale": 1.05}))
    env = make_env(LITE, {**KW, **TEST_ENV_KWARGS, **extra})
    with pytest.raises(PolicyFileError, match=message) as e:
        pol.check_evaluation_env(env)
    assert "\n" not in str(e.value) and str(e.value).startswith("policy frame.zip: ")
    env.close()


def test_observation_names_are_compared():
    from agents.policy import PolicyFileError
    from pcenv.envs.factory import make_env

    pol = _policy("frame.zip", TRAIN_KW)
    pol.meta["observation_names"] = list(reversed(pol.meta["observation_names"]))
    with pytest.raises(PolicyFileError, match=r"observation_names\[0\] is 'p0.F_t\[0\]'"):
        pol.check_evaluation_env(make_env(LITE, KW))


def test_repeated_speeds_are_evaluated_once():
    res = evaluate(LITE, ["pid"], speeds_kmh=(250.0, 250.0), episodes=1, env_kwargs=KW, progress=False)
    assert res["speeds_kmh"] == [250.0]
    assert [(r["controller"], r["speed_kmh"], r["episodes"]) for r in res["results"]] == [
        ("passive", 250.0, 1), ("pid", 250.0, 1)]


def test_figures_are_written_atomically(tmp_path, monkeypatch):
    import pcenv.io
    from pcenv.evaluation.plots import learning_curve, plot_evaluation

    written = []
    real = pcenv.io.atomic_write_bytes

    def spy(path, data):
        written.append(Path(path).name)
        assert data.startswith(b"\x89PNG")
        return real(path, data)

    monkeypatch.setattr(pcenv.io, "atomic_write_bytes", spy)
    rows = [{"controller": c, "speed_kmh": 250.0, "pantograph": 0, "std_N": s, "std_spread": 0.1}
            for c, s in (("passive", 30.0), ("pid", 25.0))]
    rec = {"position_m": np.array([[50.0], [55.0], [60.0]]),
           "pantograph_force_N": np.array([[150.0], [170.0], [160.0]])}
    result = {"env": LITE, "results": rows, "speeds_kmh": [250.0], "episode_seeds": [TEST_SEED],
              "_traces": {("passive", 250.0): rec, ("pid", 250.0): rec}, "_section_m": (50.0, 60.0)}
    paths = plot_evaluation(result, tmp_path / "fig")
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "progress.csv").write_text("time/total_timesteps,rollout/ep_rew_mean\n100,-1.0\n200,-0.5\n")
    paths.append(learning_curve(tmp_path / "run", tmp_path / "fig" / "learning.png"))
    assert sorted(written) == sorted(p.name for p in paths) == ["learning.png", "std_by_speed.png", "traces_250kmh.png"]
    assert sorted(p.name for p in (tmp_path / "fig").iterdir()) == sorted(written)  # no temporary file left

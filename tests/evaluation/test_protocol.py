"""The evaluation protocol: same episodes for every controller, bit-identical for a seed, clear refusals."""

import json
import subprocess
import sys

import numpy as np
import pytest

from pcenv.evaluation import TEST_SEED, evaluate, format_table
from pcenv.evaluation.protocol import TEST_ENV_KWARGS, Candidate, resolve_env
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
    lines = out.stderr.strip().splitlines()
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

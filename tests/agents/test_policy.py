"""load_policy: clear one-line errors for unusable files; check_env refuses other observation shapes;
importing ``agents`` (and the policy module) loads neither torch nor stable-baselines3."""

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from pcenv.notice import strip_notices

ROOT = Path(__file__).resolve().parents[2]


def test_import_is_light():
    code = ("import sys, agents, agents.policy, agents.config; "
            "print(sorted(m for m in ('torch', 'stable_baselines3') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def _one_line(exc) -> str:
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


def test_bad_policy_files(tmp_path, sac_run):
    from agents.policy import PolicyFileError, load_policy
    from pcenv.errors import ConfigError

    with pytest.raises(PolicyFileError, match="does not exist") as e:
        load_policy(tmp_path / "missing.zip")
    assert isinstance(e.value, ConfigError) and isinstance(e.value, ValueError)  # CLI exit 2
    text = tmp_path / "notes.zip"
    text.write_text("not a zip")
    with pytest.raises(PolicyFileError, match="is not a zip archive") as e:
        load_policy(text)
    _one_line(e)
    good = sac_run.run_dir / "final_model.zip"
    truncated = tmp_path / "truncated.zip"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(PolicyFileError, match="corrupt"):  # (its torch members are zips themselves)
        load_policy(truncated)
    # a plain SB3 zip, without pcenv.json
    plain = tmp_path / "plain.zip"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(plain, "w") as dst:
        for name in src.namelist():
            if name != "pcenv.json":
                dst.writestr(name, src.read(name))
    with pytest.raises(PolicyFileError, match="has no pcenv.json member") as e:
        load_policy(plain)
    _one_line(e)
    # pcenv.json present but the model's members damaged
    damaged = tmp_path / "damaged.zip"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(damaged, "w") as dst:
        for name in src.namelist():
            dst.writestr(name, b"garbage" if name.endswith(".pth") or name == "data" else src.read(name))
    with pytest.raises(PolicyFileError, match="cannot load the sac model") as e:
        load_policy(damaged)
    _one_line(e)
    bad_json = tmp_path / "bad_json.zip"
    shutil.copy(plain, bad_json)
    with zipfile.ZipFile(bad_json, "a") as zf:
        zf.writestr("pcenv.json", "{not json")
    with pytest.raises(PolicyFileError, match="pcenv.json is not valid JSON"):
        load_policy(bad_json)


def test_check_env_refuses_other_shapes(sac_run):
    import gymnasium as gym

    from agents.policy import PolicyFileError, load_policy

    policy = load_policy(sac_run.run_dir / "best_model.zip")
    assert policy.name.endswith("-best")
    env = gym.make(policy.env_id, **policy.env_kwargs)
    policy.check_env(env)  # the training environment fits
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs)
    assert env.action_space.contains(action)
    env.close()
    interface = gym.make(policy.env_id, **policy.eval_env_kwargs)  # what an evaluation passes
    policy.check_env(interface)
    interface.close()
    other = gym.make("pcenv/PantographLite-v0", **{**policy.env_kwargs, "observation": "privileged"})
    with pytest.raises(PolicyFileError, match=r"observation space has shape \(19,\), the policy .* expects \(16,\)") as e:
        policy.check_env(other)
    _one_line(e)
    other.close()
    from types import SimpleNamespace

    fake = SimpleNamespace(observation_space=gym.spaces.Box(-1, 1, (16,)), action_space=gym.spaces.Box(-1, 1, (2,)))
    with pytest.raises(PolicyFileError, match=r"action space has shape \(2,\), the policy .* gives \(1,\)"):
        policy.check_env(fake)


def test_evaluate_refuses_a_policy_on_another_actuator(sac_run, tmp_path):
    """The bundled hyperparameters set no actuator: an --env-kwarg naming one is checked on the built
    environment against the policy's own (exit 2, one line)."""
    policy = sac_run.run_dir / "final_model.zip"
    out = subprocess.run([sys.executable, "-m", "pcenv.cli", "evaluate", "--controller", str(policy), "--speeds",
                          "250", "--episodes", "1", "--env-kwarg", "actuator.location=head", "--quiet"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2, out.stderr
    lines = strip_notices(out.stderr).strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"pcenv evaluate: error: policy {policy}: actuator.location is "
                                                   "'head' in the evaluation environment, the policy was trained "
                                                   "with 'frame'"), out.stderr

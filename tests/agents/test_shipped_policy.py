"""The shipped policies beat passive on held-out episodes (the protocol's test seeds)."""

from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from pcenv.evaluation import evaluate  # noqa: E402

POLICIES = Path(__file__).resolve().parents[2] / "agents" / "policies"
SHIPPED = POLICIES / "pantograph-v0-head-residual-sac" / "seed0" / "final_model.zip"
PLAIN_SAC = POLICIES / "pantograph-v0-head-sac-seed0" / "final_model.zip"
DOUBLE = POLICIES / "doublepantograph-v0-head-residual-sac" / "seed0" / "final_model.zip"
PPO = POLICIES / "pantograph-v0-head-residual-ppo" / "seed0" / "final_model.zip"
PPO_256 = POLICIES / "pantograph-v0-head-residual-ppo-net256" / "seed0" / "final_model.zip"
# (seed 0 of the linear-rate set ships its 800k checkpoint, picked on validation episodes: docs/agents.md)
PPO_LIN = POLICIES / "pantograph-v0-head-residual-ppo-lin" / "seed0" / "model_800000_steps.zip"
PPO_SCALE1 = POLICIES / "pantograph-v0-head-residual-ppo-scale1" / "seed0" / "final_model.zip"


def _rows(res, name):
    return next(r for r in res["results"] if r["controller"] == name)


def test_shipped_pantograph_policy_cuts_the_std_by_a_fifth_and_beats_its_controller_at_350_kmh():
    """The residual policy on the span-periodic feedforward: at least 20 % below passive's std (the
    issue's test) and below the feedforward's alone on the same two episodes (the learned part helps)."""
    res = evaluate(None, [str(SHIPPED), "repetitive"], speeds_kmh=(350.0,), episodes=2, progress=False)
    assert res["env"] == "pcenv/Pantograph-v0"
    assert res["env_kwargs"]["actuator"]["location"] == "head"  # from the policy file, not given here
    row, passive, ctl = _rows(res, str(SHIPPED)), _rows(res, "passive"), _rows(res, "repetitive")
    assert row["std_reduction_pct"] >= 20.0, row
    assert row["loss_pct"] <= passive["loss_pct"]
    assert row["std_N"] < ctl["std_N"], (row, ctl)
    assert abs(row["mean_N"] / passive["mean_N"] - 1.0) <= 0.05, (row["mean_N"], passive["mean_N"])


def test_plain_sac_policy_cuts_the_std_by_a_fifth_at_350_kmh():
    res = evaluate(None, [str(PLAIN_SAC)], speeds_kmh=(350.0,), episodes=2, progress=False)
    row, passive = _rows(res, str(PLAIN_SAC)), _rows(res, "passive")
    assert row["std_reduction_pct"] >= 20.0, row
    assert row["loss_pct"] <= passive["loss_pct"]


def test_shipped_double_pantograph_policy_cuts_both_pantographs_std_by_a_fifth_at_350_kmh():
    res = evaluate(None, [str(DOUBLE)], speeds_kmh=(350.0,), episodes=1, progress=False)
    assert res["env"] == "pcenv/DoublePantograph-v0" and res["env_kwargs"]["actuator"]["location"] == "head"
    for p in (0, 1):
        row = next(r for r in res["results"] if r["controller"] == str(DOUBLE) and r["pantograph"] == p)
        passive = next(r for r in res["results"] if r["controller"] == "passive" and r["pantograph"] == p)
        assert row["std_reduction_pct"] >= 20.0, row
        assert row["loss_pct"] <= passive["loss_pct"]
        assert abs(row["mean_N"] / passive["mean_N"] - 1.0) <= 0.05, (row["mean_N"], passive["mean_N"])


@pytest.mark.parametrize("policy", [PPO, PPO_256, PPO_LIN, PPO_SCALE1], ids=["ppo", "ppo-net256", "ppo-lin", "ppo-scale1"])
def test_shipped_ppo_policy_beats_its_controller_at_350_kmh(policy):
    """The residual PPO policies (trained on 16 copies of the native vector environment; networks
    [128, 128] and [256, 256], and [256, 256] with a linear learning rate, at half and at the whole
    actuator range): at least 20 % below passive's std and below the feedforward's alone on
    the same two held-out episodes, the mean force within 5 % of passive's."""
    res = evaluate(None, [str(policy), "repetitive"], speeds_kmh=(350.0,), episodes=2, progress=False)
    assert res["env"] == "pcenv/Pantograph-v0" and res["env_kwargs"]["actuator"]["location"] == "head"
    row, passive, ctl = _rows(res, str(policy)), _rows(res, "passive"), _rows(res, "repetitive")
    assert row["std_reduction_pct"] >= 20.0, row
    assert row["std_N"] < ctl["std_N"], (row, ctl)
    assert row["loss_pct"] <= passive["loss_pct"]
    assert abs(row["mean_N"] / passive["mean_N"] - 1.0) <= 0.05, (row["mean_N"], passive["mean_N"])

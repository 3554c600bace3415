"""The shipped Pantograph-v0 policy beats passive on held-out episodes (the protocol's test seeds)."""

from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from pcenv.evaluation import evaluate  # noqa: E402

SHIPPED = Path(__file__).resolve().parents[2] / "agents" / "policies" / "pantograph-v0-head-sac-seed0" / "final_model.zip"


def test_shipped_pantograph_policy_cuts_the_std_by_a_fifth_at_350_kmh():
    res = evaluate(None, [str(SHIPPED)], speeds_kmh=(350.0,), episodes=2, progress=False)
    assert res["env"] == "pcenv/Pantograph-v0"
    assert res["env_kwargs"]["actuator"]["location"] == "head"  # from the policy file, not given here
    row = next(r for r in res["results"] if r["controller"] == str(SHIPPED))
    passive = next(r for r in res["results"] if r["controller"] == "passive")
    assert row["std_reduction_pct"] >= 20.0, row
    assert row["loss_pct"] <= passive["loss_pct"]

"""The reward's terms in closed form (pcenv/envs/reward.py), the fast-swing term ``force_hf``
among them."""

import numpy as np
import pytest

from pcenv.envs.reward import DEFAULT_REWARD_WEIGHTS, REWARD_TERMS, reward_terms, total_reward


def _terms(weights, F, raw=None):
    w = dict(DEFAULT_REWARD_WEIGHTS, **weights)
    Fc = np.column_stack([F[:, 0] / 2, F[:, 0] / 2])
    return reward_terms(w, F, Fc, np.zeros_like(F), 150.0, np.zeros(1), np.zeros(1), 100.0, raw_force_N=raw)


def test_force_hf_is_the_weighted_mean_square_of_what_the_low_pass_took_out():
    F = np.array([[100.0], [110.0]])  # the force term's (low-passed) force
    raw = np.array([[90.0], [130.0]])  # the unfiltered one: deviations -10 and +20 N
    t = _terms({"force_hf": 2.0}, F, raw)
    assert t["force_hf"] == pytest.approx(-2.0 * (10.0 ** 2 + 20.0 ** 2) / 2 / 30.0 ** 2, rel=1e-15)
    assert t["force"] == pytest.approx(-(0.0 + 10.0 ** 2) / 2 / 30.0 ** 2, rel=1e-15)  # unchanged by it
    assert total_reward(t) == sum(t[k] for k in REWARD_TERMS)
    assert REWARD_TERMS.index("force_hf") == 5  # after the first five: they sum in their old order
    assert _terms({}, F, raw)["force_hf"] == 0.0  # default weight 0
    assert _terms({"force_hf": 2.0}, F, None)["force_hf"] == 0.0  # no low-pass: nothing taken out
    assert _terms({"force_hf": 2.0}, F, F.copy())["force_hf"] == 0.0


def test_force_hf_in_the_environment_is_zero_without_a_cutoff_and_prices_fast_swings_with_one():
    import gymnasium as gym

    import pcenv  # noqa: F401

    kw = dict(start_m=40.0, section_m=(50.0, 70.0), surface_irregularity=dict(n_bumps=1, bump_height_m=0.005))
    seen = {}
    for cutoff in (None, 20.0):
        env = gym.make("pcenv/PantographLite-v0", reward_cutoff_hz=cutoff, reward_weights={"force_hf": 1.0}, **kw)
        env.reset(seed=2)
        vals = []
        for _ in range(200):
            _, r, term, trunc, info = env.step(np.zeros(1))
            vals.append(info["reward_force_hf"])
            assert r == pytest.approx(sum(info[f"reward_{k}"] for k in REWARD_TERMS), abs=1e-12)
            if term or trunc:
                break
        env.close()
        seen[cutoff] = np.array(vals)
    assert np.all(seen[None] == 0.0)
    assert np.all(seen[20.0] <= 0.0) and seen[20.0].min() < -1e-4


def test_contact_margin_is_the_mean_squared_shortfall_below_half_a_collectors_share():
    F = np.array([[100.0], [100.0]])  # one pantograph, target 100 N, two collectors: floor 0.5 * 100 / 2 = 25 N
    w = dict(DEFAULT_REWARD_WEIGHTS, contact_margin=3.0)
    Fc = np.array([[50.0, 20.0], [0.0, 30.0]])  # shortfalls 0, 5 / 25, 1 (lost), 0
    t = reward_terms(w, F, Fc, np.zeros_like(F), 150.0, np.zeros(1), np.zeros(1), 100.0)
    assert t["contact_margin"] == pytest.approx(-3.0 * (0.2 ** 2 + 1.0) / 4, rel=1e-15)
    assert t["contact_loss"] == pytest.approx(-10.0 * 1 / 4, rel=1e-15)  # unchanged by it
    assert REWARD_TERMS[-1] == "contact_margin" and REWARD_TERMS[-2] == "force_hf"
    assert total_reward(t) == sum(t[k] for k in REWARD_TERMS)
    assert reward_terms(dict(DEFAULT_REWARD_WEIGHTS), F, Fc, np.zeros_like(F), 150.0, np.zeros(1), np.zeros(1),
                        100.0)["contact_margin"] == 0.0  # default weight 0
    above = np.array([[25.0, 60.0], [25.0, 25.0]])  # at or above the floor: free
    assert reward_terms(w, F, above, np.zeros_like(F), 150.0, np.zeros(1), np.zeros(1), 100.0)["contact_margin"] == 0.0


def test_contact_margin_in_the_environment_prices_every_lost_sample_at_one_and_dips_before():
    """With a 8 mm bump and random full-force actions: a step's margin term, in units of its
    weight, is at least its share of lost samples (each lost sample costs exactly 1), and some steps
    without a lost sample cost something (the dip is priced before it reaches zero)."""
    import gymnasium as gym

    import pcenv  # noqa: F401

    kw = dict(start_m=40.0, section_m=(50.0, 70.0), surface_irregularity=dict(n_bumps=2, bump_height_m=0.008))
    env = gym.make("pcenv/Pantograph-v0", reward_weights={"contact_margin": 2.0}, **kw)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    lost_steps = early = 0
    for _ in range(400):
        _, r, term, trunc, info = env.step(rng.uniform(-1, 1, size=1))
        share_lost = -info["reward_contact_loss"] / 10.0
        priced = -info["reward_contact_margin"] / 2.0
        assert priced >= share_lost - 1e-15 and priced <= 1.0
        lost_steps += share_lost > 0
        early += share_lost == 0 and priced > 0
        assert r == pytest.approx(sum(info[f"reward_{k}"] for k in REWARD_TERMS), abs=1e-12)
        if term or trunc:
            break
    env.close()
    assert early > 0

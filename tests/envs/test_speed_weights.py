"""The stratified speed draw (``speed_weights``): its distribution, its stream, its errors."""

import gymnasium as gym
import numpy as np
import pytest

import pcenv.envs  # noqa: F401  (registers the ids)
from pcenv.config.loader import ArgumentError

RANGE = (200.0, 320.0)


def _env(**kw):
    return gym.make("pcenv/PantographLite-v0", speed_kmh=RANGE, **kw).unwrapped


def _draws(env, n, seed=3):
    env.reset(seed=seed)
    return np.array([env._speed_draw() for _ in range(n)])


def test_bin_shares_follow_the_weights():
    w = [1.0, 2.0, 0.0, 4.0]
    v = _draws(_env(speed_weights=w), 20000)
    assert v.min() >= RANGE[0] and v.max() <= RANGE[1]
    share = np.histogram(v, bins=len(w), range=RANGE)[0] / v.size
    expected = np.array(w) / sum(w)
    # binomial standard error at n = 20000 is at most 0.0035: 5 sigma
    assert np.max(np.abs(share - expected)) < 0.018
    assert share[2] == 0.0  # an empty bin is never drawn


def test_uniform_inside_a_bin():
    v = _draws(_env(speed_weights=[0.0, 1.0]), 20000)
    assert v.min() >= 260.0
    inner = np.histogram(v, bins=4, range=(260.0, 320.0))[0] / v.size
    assert np.max(np.abs(inner - 0.25)) < 0.018


def test_equal_weights_are_the_uniform_draw():
    a = _draws(_env(), 200)
    b = _draws(_env(speed_weights=[1.0, 1.0, 1.0]), 200)
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-9)
    assert not np.array_equal(a, _draws(_env(speed_weights=[3.0, 1.0]), 200))


def test_later_draws_of_a_reset_are_unchanged_by_the_weights():
    kw = {"surface_irregularity": {"n_bumps": [0, 2], "bump_height_m": [0.002, 0.008]}}
    plain, weighted = _env(**kw), _env(speed_weights=[5.0, 1.0], **kw)
    for seed in (0, 11):
        _, i0 = plain.reset(seed=seed)
        _, i1 = weighted.reset(seed=seed)
        assert i0["irregularity_seed"] == i1["irregularity_seed"]
        assert i0["uplift_scale"] == i1["uplift_scale"]
    # the weighted draw puts most episodes into the first half
    speeds = [weighted.reset(seed=s)[1]["speed_kmh"] for s in range(40)]
    assert np.mean(np.array(speeds) < 260.0) > 0.65


def test_no_effect_on_a_single_speed():
    env = gym.make("pcenv/PantographLite-v0", speed_kmh=250.0, speed_weights=[1.0, 9.0]).unwrapped
    assert _draws(env, 5).tolist() == [250.0] * 5


@pytest.mark.parametrize("bad, words", [
    ([], "non-empty list"), ([1, -1], "weight -1"), ([0, 0], "positive sum"), ("x", "non-empty list"),
    ([True], "weight True"), ([1, float("nan")], "weight nan"), ({"a": 1}, "non-empty list"),
])
def test_bad_weights_name_the_field(bad, words):
    with pytest.raises(ArgumentError, match="speed_weights") as exc:
        _env(speed_weights=bad)
    assert words in str(exc.value)

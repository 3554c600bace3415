"""Same seed -> same episode bit for bit: repeated, in vector envs (sync and async), after pickling."""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import pcenv  # noqa: F401
from pcenv.envs.pantograph_env import PantographEnv, PantographLiteEnv

from .conftest import QUICK, assert_same_episode, run_episode

LITE = "pcenv/PantographLite-v0"
# speed, uplift and noise all drawn from the env's np_random
RANDOM = dict(QUICK[LITE], speed_kmh=(200.0, 260.0), uplift_scale=(0.9, 1.1))


def same(a, b):
    assert_same_episode(a, b)


def test_same_seed_same_episode_and_other_seed_differs():
    env1, env2 = PantographLiteEnv(**RANDOM), PantographLiteEnv(**RANDOM)
    a, b = run_episode(env1, 7), run_episode(env2, 7)
    same(a, b)
    again = run_episode(env1, 7)  # same env again (cached system, new uplift stepper)
    same(a, again)
    c = run_episode(env2, 8)
    assert c["info"][0]["speed_kmh"] != a["info"][0]["speed_kmh"]
    assert 200.0 <= a["info"][0]["speed_kmh"] <= 260.0 and 0.9 <= a["info"][0]["uplift_scale"] <= 1.1
    # the episode length follows the drawn speed
    assert len(a["rew"]) == env1.episode_steps(a["info"][0]["speed_kmh"])


def test_noise_comes_from_np_random_only():
    quiet = PantographLiteEnv(**QUICK[LITE], sensor_noise_scale=0.0)
    o1, _ = quiet.reset(seed=1)
    o2, _ = quiet.reset(seed=2)
    np.testing.assert_array_equal(o1, o2)  # nothing random left at a fixed speed
    noisy = PantographLiteEnv(**QUICK[LITE])
    n1, _ = noisy.reset(seed=1)
    n2, _ = noisy.reset(seed=2)
    assert not np.array_equal(n1, n2)
    f_t = noisy.observation_names.index("p0.F_t[0]")
    assert abs(n1[f_t] - o1[f_t]) * 100.0 < 10.0  # 2 N noise on a 120 N force (scale 100 N)


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec_matches_single_envs(mode):
    n_envs, n_steps, seeds = 2, 40, [11, 12]
    venv = gym.make_vec(LITE, num_envs=n_envs, vectorization_mode=mode, **RANDOM)
    try:
        obs, infos = venv.reset(seed=seeds)
        rng = np.random.default_rng(0)
        actions = rng.uniform(-1, 1, (n_steps, n_envs, 1)).astype(np.float32)
        v_obs, v_rew = [obs], []
        for k in range(n_steps):
            obs, rew, term, trunc, infos = venv.step(actions[k])
            assert not (term.any() or trunc.any())
            v_obs.append(obs)
            v_rew.append(rew)
    finally:
        venv.close()
    for i, seed in enumerate(seeds):
        env = gym.make(LITE, **RANDOM)
        s_obs = [env.reset(seed=seed)[0]]
        s_rew = []
        for k in range(n_steps):
            o, r, *_ = env.step(actions[k, i])
            s_obs.append(o)
            s_rew.append(r)
        np.testing.assert_array_equal(np.array(v_obs)[:, i], np.array(s_obs))
        np.testing.assert_array_equal(np.array(v_rew)[:, i], np.array(s_rew))


def test_pickle_fresh_and_mid_episode():
    env = PantographLiteEnv(**RANDOM)
    clone = pickle.loads(pickle.dumps(env))
    same(run_episode(env, 5), run_episode(clone, 5))
    # unseeded reset continues the pickled generator
    env.reset(seed=9)
    clone = pickle.loads(pickle.dumps(env))
    a = run_episode(env, 21)  # reseeds: identical anyway
    b = run_episode(clone, 21)
    same(a, b)
    # mid-episode: the copy replays the episode and continues identically
    env.reset(seed=4)
    acts = np.random.default_rng(1).uniform(-1, 1, (30, 1))
    for k in range(10):
        env.step(acts[k])
    blob = pickle.dumps(env)
    assert len(blob) < 200_000  # no solver state inside
    clone, deep = pickle.loads(blob), copy.deepcopy(env)
    for k in range(10, 30):
        o1, r1, *_ = env.step(acts[k])
        o2, r2, *_ = clone.step(acts[k])
        o3, r3, *_ = deep.step(acts[k])
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(o1, o3)
        assert r1 == r2 == r3


def test_pickle_through_gymnasium_make():
    env = gym.make("pcenv/Pantograph-v0", **QUICK["pcenv/Pantograph-v0"])
    clone = pickle.loads(pickle.dumps(env))
    assert isinstance(clone.unwrapped, PantographEnv)
    o1, _ = env.reset(seed=3)
    o2, _ = clone.reset(seed=3)
    np.testing.assert_array_equal(o1, o2)
    a = np.array([0.3], dtype=np.float32)
    np.testing.assert_array_equal(env.step(a)[0], clone.step(a)[0])


def test_hybrid_env_pickles_mid_episode():
    from tests.envs.conftest import quick

    env = gym.make("pcenv/Pantograph-v0", **quick("pcenv/Pantograph-v0", pantograph_model="hybrid"))
    env.reset(seed=3)
    for _ in range(3):
        env.step(np.array([0.2], dtype=np.float32))
    clone = pickle.loads(pickle.dumps(env))
    a = np.array([-0.4], dtype=np.float32)
    o1, r1, *_ = env.step(a)
    o2, r2, *_ = clone.step(a)
    assert np.array_equal(o1, o2)
    assert r1 == pytest.approx(r2, rel=1e-9)  # the replayed copy agrees to round-off in the reward

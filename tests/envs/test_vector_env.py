"""The native vector environments (pcenv/envs/vector_env.py): every copy is, to the bit, a single
environment reset with the copy's seed and stepped with its actions, over whole episodes and their
autoresets; Gymnasium's vector API (spaces, autoreset modes, info masks); bad input named."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import pcenv  # noqa: F401  (registers the ids)
from pcenv.envs.vector_env import PantographVectorEnv

# short sections: episodes of a few hundred control steps
SHORT = {
    "pcenv/Pantograph-v0": dict(start_m=40.0, section_m=(50.0, 70.0)),
    "pcenv/DoublePantograph-v0": dict(start_m=215.0, section_m=(240.0, 250.0)),
    "pcenv/PantographLite-v0": dict(start_m=40.0, section_m=(50.0, 70.0)),
}
TRAINING = dict(speed_kmh=[250.0, 400.0], uplift_scale=[0.9, 1.1], tension_scale=[0.95, 1.05], tension_scale_levels=3,
                surface_irregularity=dict(profile_rms_m=[0.0, 0.002], n_bumps=[0, 2], bump_height_m=[0.002, 0.008],
                                          bump_length_m=[0.5, 2.0]),
                actuator=dict(location="head"), reward_cutoff_hz=20)


def make_vec(env_id, n, **kwargs):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def _same(x, y) -> bool:
    if isinstance(y, dict):
        return all(_same(x[k], v) for k, v in y.items())
    if isinstance(y, str):
        return x == y
    return np.array_equal(np.asarray(x), np.asarray(y))


def _pick(vector_value, b):
    """Copy b's entry of a vector info value (nested dicts: each key's)."""
    if isinstance(vector_value, dict):
        return {k: _pick(v, b) for k, v in vector_value.items() if not k.startswith("_")}
    return vector_value[b]


def compare(env_id, n_copies, seed, n_steps=None, threads=1, loose=(), fused=True, **kwargs):
    """Step the vector env and n single envs side by side (next-step autoreset on both); returns
    the largest difference of the ``loose`` info keys (all else must be equal to the bit).
    ``fused=False``: the vector env's numpy end of step, where it would take the fused one."""
    venv = make_vec(env_id, n_copies, threads=threads, **kwargs)
    if not fused:
        venv.unwrapped._fusable = False
    singles = [gym.make(env_id, **kwargs).unwrapped for _ in range(n_copies)]
    obs, info = venv.reset(seed=seed)
    for b, env in enumerate(singles):
        o, i = env.reset(seed=seed + b)
        np.testing.assert_array_equal(obs[b], o)
        assert info["_speed_kmh"][b] and info["speed_kmh"][b] == i["speed_kmh"]
    rng = np.random.default_rng(seed)
    if n_steps is None:  # past the longest episode: every copy autoresets once
        n_steps = max(e.episode_steps(e._ep.speed_kmh) for e in singles) + 3
    done = [False] * n_copies
    worst, resets = 0.0, 0
    for _ in range(n_steps):
        a = rng.uniform(-1.2, 1.2, size=(n_copies,) + singles[0].action_space.shape)
        obs, rew, term, trunc, info = venv.step(a)
        for b, env in enumerate(singles):
            if done[b]:
                o, i = env.reset()
                r, te, tr, done[b] = 0.0, False, False, False
                resets += 1
            else:
                o, r, te, tr, i = env.step(a[b])
                done[b] = te or tr
            np.testing.assert_array_equal(obs[b], o)
            assert rew[b] == r and term[b] == te and trunc[b] == tr
            for key, value in i.items():
                assert info[f"_{key}"][b], key
                if key in loose:
                    worst = max(worst, float(np.max(np.abs(info[key][b] - value) / np.abs(value))))
                else:
                    assert _same(_pick(info[key], b), value), key
            extra = [k for k in info if not k.startswith("_") and info[f"_{k}"][b] and k not in i]
            assert not extra, extra
    venv.close()
    assert resets >= n_copies or n_steps < 50
    return worst


@pytest.mark.parametrize("env_id", list(SHORT))
def test_every_copy_is_its_single_environment_to_the_bit(env_id):
    compare(env_id, 3 if env_id != "pcenv/DoublePantograph-v0" else 2, seed=11, **SHORT[env_id])


@pytest.mark.parametrize("env_id", ["pcenv/Pantograph-v0", "pcenv/DoublePantograph-v0"])
def test_the_numpy_end_of_step_is_the_single_envs_too(env_id):
    """The path that the fused step replaces (actuator and kernel, then the end of the step outside
    the kernel's call): kept for sensor low-pass and the privileged signals, and equal to the bit."""
    venv = make_vec(env_id, 2, **SHORT[env_id])
    venv.reset(seed=0)
    assert venv.unwrapped._fusable  # (the default takes the fused step)
    venv.close()
    compare(env_id, 2, seed=12, fused=False, reward_cutoff_hz=20, **SHORT[env_id])


def test_the_reward_low_pass_of_two_pantographs_is_the_single_envs():
    """The compiled low-pass (scipy's sosfilt recursion) and the force term's sum over two
    pantographs: the single environment adds the filtered samples in rows (sosfilt along axis 0
    returns a column-major view, whose sum numpy took column by column before session 19)."""
    compare("pcenv/DoublePantograph-v0", 2, seed=12, reward_cutoff_hz=20, reward_weights={"force_hf": 0.5},
            **SHORT["pcenv/DoublePantograph-v0"])


def test_training_randomisation_grouped_by_tension_on_two_threads():
    """Speeds, uplift, three tension levels (three catenaries), running-surface bumps, the head
    actuator and the reward's low-pass: the shipped training set-up, copies over two threads."""
    compare("pcenv/Pantograph-v0", 4, seed=3, threads=2, **SHORT["pcenv/Pantograph-v0"], **TRAINING)


def test_the_fast_swing_reward_term_in_the_batch_is_the_single_envs():
    """``force_hf`` (the part of the force the reward's low-pass takes out) in the compiled reward."""
    compare("pcenv/Pantograph-v0", 3, seed=4, reward_cutoff_hz=20, reward_weights={"force_hf": 0.5},
            surface_irregularity=dict(n_bumps=1, bump_height_m=0.005), **SHORT["pcenv/Pantograph-v0"])


@pytest.mark.parametrize("env_id", ["pcenv/Pantograph-v0", "pcenv/DoublePantograph-v0"])
def test_the_contact_margin_term_in_the_batch_is_the_single_envs(env_id):
    """``contact_margin`` in the compiled reward: per solver step over the collectors (four on the
    Double: eight samples a step, summed in two ordered stages as the single environment does)."""
    compare(env_id, 2, seed=7, reward_weights={"contact_margin": 5.0},
            surface_irregularity=dict(n_bumps=2, bump_height_m=0.008), **SHORT[env_id])


def test_privileged_observation_filters_noise_and_a_rate_limit():
    compare("pcenv/Pantograph-v0", 3, seed=5, observation="privileged", speed_kmh=[300.0, 380.0],
            sensor_cutoff_hz={"force_N": 50.0, "accel_ms2": 100.0}, sensor_noise_scale=2.0,
            actuator=dict(rate_limit_N_s=20000.0, delay_s=0.003), **SHORT["pcenv/Pantograph-v0"])


def test_privileged_observation_without_low_pass_and_histories_in_the_compiled_end_of_a_step():
    """No sensor low-pass: the end of a step is one compiled pass (batch_jit.observe), here with
    every kind of observation entry it gathers: the true contact force and the wire's uplift and
    velocity (privileged), force and action histories, noise on every sensed group."""
    compare("pcenv/Pantograph-v0", 3, seed=8, observation="privileged", history_len=3, action_history_len=2,
            sensor_noise_scale=3.0, **SHORT["pcenv/Pantograph-v0"])


def test_episodes_with_and_without_a_running_surface_profile():
    """Some draws give no bump (no profile at all), others one: the batch holds any episode's table."""
    compare("pcenv/PantographLite-v0", 4, seed=0, surface_irregularity=dict(n_bumps=[0, 1], bump_height_m=0.005),
            **SHORT["pcenv/PantographLite-v0"])


def test_the_deformed_normal_in_the_batch_is_the_single_envs():
    """The follower contact (two more interface rows per pressed collector) through the batched
    kernel: every copy equal to the bit to a single environment."""
    compare("pcenv/Pantograph-v0", 2, seed=4, overrides=["pantograph.contact_normal=deformed"],
            speed_kmh=[300.0, 380.0], **SHORT["pcenv/Pantograph-v0"])


def test_the_surface_table_takes_memory_only_when_an_episode_has_one():
    """Without a running-surface profile the batch holds no table; the first episode with one
    widens it to the line's grid (5 mm over the whole line: 8 bytes a point per copy)."""
    venv = make_vec("pcenv/PantographLite-v0", 2, **SHORT["pcenv/PantographLite-v0"])
    venv.reset(seed=0)
    (batch,) = venv.unwrapped._batch.batches.values()
    assert batch.copies.profile_m.shape == (2, 0)
    plain = venv.unwrapped.nbytes
    venv.close()
    venv = make_vec("pcenv/PantographLite-v0", 2, surface_irregularity=dict(n_bumps=1, bump_height_m=0.005),
                    **SHORT["pcenv/PantographLite-v0"])
    venv.reset(seed=0)
    (batch,) = venv.unwrapped._batch.batches.values()
    n_grid = batch.copies.profile_m.shape[1]
    assert n_grid == batch._full_grid and n_grid > 1000
    assert venv.unwrapped.nbytes == plain + 2 * n_grid * 8
    assert np.all(batch.copies.profile_n > 0)
    venv.close()


def test_many_substeps_are_equal_to_the_bit_too():
    """With 10 solver steps per control step the batch takes numpy's path, and the mean force in
    info is summed in order on both sides (numpy's own sum of a record's slice depended on where
    the slice lay in memory, and differed in the last bits before): everything equal to the bit."""
    assert compare("pcenv/PantographLite-v0", 3, seed=2, control_dt_s=0.01, **SHORT["pcenv/PantographLite-v0"]) == 0.0


def test_spaces_and_the_vector_api():
    venv = make_vec("pcenv/PantographLite-v0", 4, **SHORT["pcenv/PantographLite-v0"])
    assert isinstance(venv, PantographVectorEnv) and venv.num_envs == 4
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    single = gym.make("pcenv/PantographLite-v0", **SHORT["pcenv/PantographLite-v0"])
    assert venv.single_observation_space == single.observation_space
    assert venv.single_action_space == single.action_space
    assert venv.observation_space.shape == (4,) + single.observation_space.shape
    assert venv.action_space.shape == (4, 1) and venv.action_space.dtype == np.float32
    obs, info = venv.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == venv.observation_space.shape and venv.observation_space.contains(obs)
    obs, rew, term, trunc, info = venv.step(venv.action_space.sample())
    assert rew.shape == (4,) and rew.dtype == np.float64 and term.dtype == np.bool_ and trunc.dtype == np.bool_
    assert info["contact_force_N"].shape == (4, 1, 1) and info["_contact_force_N"].all()
    assert "episode_metrics" not in info
    # a copy's seed is seed + i, as SyncVectorEnv's: copy 1 of seed 0 is copy 0 of seed 1
    a, _ = venv.reset(seed=0)
    b, _ = venv.reset(seed=1)
    np.testing.assert_array_equal(a[1], b[0])
    venv.close()
    assert venv.closed
    with pytest.raises(RuntimeError, match="closed"):
        venv.step(np.zeros((4, 1)))


def _run_to_end(venv, a):
    for k in range(10_000):
        out = venv.step(a)
        if (out[2] | out[3]).any():
            return k, out
    raise AssertionError("no episode ended")


def test_next_step_autoreset_and_episode_metrics_at_the_last_step():
    kw = dict(SHORT["pcenv/PantographLite-v0"], speed_kmh=[240.0, 260.0])
    venv = make_vec("pcenv/PantographLite-v0", 2, **kw)
    venv.reset(seed=4)
    a = np.zeros((2, 1))
    _, (obs, rew, term, trunc, info) = _run_to_end(venv, a)
    ended = np.flatnonzero(term | trunc)
    assert trunc[ended].all() and info["_episode_metrics"][ended].all()
    assert not info["_episode_metrics"][~(term | trunc)].any()
    assert info["episode_metrics"]["std_N"].shape == (2, 1) and info["episode_metrics"]["std_N"][ended[0], 0] > 0
    # the next step resets the ended copy: reward 0, its reset info, the others step on
    obs2, rew2, term2, trunc2, info2 = venv.step(a)
    b = int(ended[0])
    assert rew2[b] == 0.0 and not term2[b] and not trunc2[b]
    assert info2["_n_steps"][b] and info2["n_steps"][b] > 0 and info2["t_s"][b] == 0.0
    assert not info2["_command_force_N"][b] and info2["_command_force_N"][1 - b] or ended.size == 2
    venv.close()


def test_same_step_autoreset_gives_the_final_observation_and_info():
    kw = dict(SHORT["pcenv/PantographLite-v0"])
    venv = make_vec("pcenv/PantographLite-v0", 2, autoreset_mode="same_step", **kw)
    ref = make_vec("pcenv/PantographLite-v0", 2, **kw)
    venv.reset(seed=8)
    ref.reset(seed=8)
    a = np.full((2, 1), 0.3)
    k, (obs, rew, term, trunc, info) = _run_to_end(venv, a)
    _, (obs_r, rew_r, term_r, trunc_r, info_r) = _run_to_end(ref, a)
    np.testing.assert_array_equal(rew, rew_r)
    b = int(np.flatnonzero(term | trunc)[0])
    np.testing.assert_array_equal(info["final_obs"][b], obs_r[b])
    # the top level holds the new episode's reset info alone, as SyncVectorEnv's
    assert info["_n_steps"][b] and info["t_s"][b] == 0.0
    assert not info["_command_force_N"][b] and not info.get("_episode_metrics", np.zeros(2, bool))[b]
    assert info["final_info"]["_episode_metrics"][b]
    assert info["final_info"]["episode_metrics"]["std_N"][b] == info_r["episode_metrics"]["std_N"][b]
    obs_next, *_ = ref.step(a)  # the reference resets on the next step
    np.testing.assert_array_equal(obs[b], obs_next[b])
    venv.close()
    ref.close()


def test_disabled_autoreset_needs_a_masked_reset():
    venv = make_vec("pcenv/PantographLite-v0", 2, autoreset_mode="disabled", **SHORT["pcenv/PantographLite-v0"])
    venv.reset(seed=0)
    a = np.zeros((2, 1))
    _, (_, _, term, trunc, _) = _run_to_end(venv, a)
    with pytest.raises(RuntimeError, match="is over"):
        venv.step(a)
    mask = term | trunc
    obs, info = venv.reset(options={"reset_mask": mask})
    assert info["_n_steps"].tolist() == mask.tolist()
    venv.step(a)
    venv.close()


def test_bad_input_is_refused_naming_the_copy_and_the_field():
    kw = SHORT["pcenv/PantographLite-v0"]
    venv = make_vec("pcenv/PantographLite-v0", 3, **kw)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions.*shape \(3, 2\).*\(3, 1\)"):
        venv.step(np.zeros((3, 2)))
    bad = np.zeros((3, 1))
    bad[2, 0] = np.nan
    with pytest.raises(ValueError, match=r"actions\[2\].*copy 2's action must be finite"):
        venv.step(bad)
    with pytest.raises(ValueError, match="dtype"):
        venv.step(np.array([["a"], ["b"], ["c"]]))
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": np.ones(2, dtype=bool)})
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=[1, 2])
    with pytest.raises(ValueError, match=r"options\['bogus'\]"):
        venv.reset(options={"bogus": 1})
    # the state was not touched by the refused calls: stepping goes on
    venv.step(np.zeros((3, 1)))
    with pytest.raises(TypeError, match="cannot be pickled"):
        pickle.dumps(venv)
    venv.close()
    for args, match in [(dict(num_envs=0), "num_envs"), (dict(num_envs=2, threads=0), "threads"),
                        (dict(num_envs=2, autoreset_mode="later"), "autoreset_mode"),
                        (dict(num_envs=2, render_mode="rgb_array"), "render_mode"),
                        (dict(num_envs=2, tension_scale=[0.95, 1.05]), "tension_scale_levels")]:
        with pytest.raises(ValueError, match=match):
            make_vec_raw("pcenv/PantographLite-v0", kw, args)
    from pcenv.envs.stepper import reference_stepper

    with pytest.raises(ValueError, match=r"solver.kind='reference': must be 'modal'"):
        make_vec_raw("pcenv/PantographLite-v0", kw, dict(num_envs=2, overrides=["solver.kind=reference"]))
    with pytest.raises(ValueError, match=r"solver.kind='reference'.*stepper_factory=reference_stepper"):
        make_vec_raw("pcenv/PantographLite-v0", kw, dict(num_envs=2, stepper_factory=reference_stepper))
    levels = make_vec("pcenv/PantographLite-v0", 2, tension_scale=[0.95, 1.05], tension_scale_levels=3, **kw)
    levels.reset(seed=1)
    state = levels.unwrapped._rngs[0].bit_generator.state
    with pytest.raises(ValueError, match=r"options\['tension_scale'\].*tension levels exactly \(0.95, 1.0, 1.05\)"):
        levels.reset(seed=5, options={"tension_scale": 0.97})
    assert levels.unwrapped._rngs[0].bit_generator.state == state  # a refused reset touches nothing
    levels.close()


def make_vec_raw(env_id, kw, args):
    from pcenv.envs.vector_env import PantographLiteVectorEnv

    n = args.pop("num_envs")
    return PantographLiteVectorEnv(n, **args, **kw)


def test_memory_per_copy_is_reported():
    venv = make_vec("pcenv/Pantograph-v0", 2, **SHORT["pcenv/Pantograph-v0"])
    venv.reset(seed=0)
    per_copy = venv.nbytes / 2
    assert 1e5 < per_copy < 16e6  # 256 copies within 4 GB
    venv.close()


def test_a_failing_copy_ends_as_its_single_environment_and_the_others_go_on():
    """Copy 1's pantograph is thrown 20 m up in the middle of its episode (in both): the solver
    stops it as diverged; its last step (the failure penalty, the error, the observation) is the
    single environment's, and the other copies step on unchanged (with the reward's low-pass and
    its fast-swing and margin terms: the step where a copy fails takes the numpy reward)."""
    env_id = "pcenv/PantographLite-v0"
    kw = dict(SHORT[env_id], reward_cutoff_hz=20, reward_weights={"force_hf": 0.5, "contact_margin": 5.0})
    venv = make_vec(env_id, 3, **kw)
    singles = [gym.make(env_id, **kw).unwrapped for _ in range(3)]
    venv.reset(seed=6)
    for b, env in enumerate(singles):
        env.reset(seed=6 + b)
    rng = np.random.default_rng(1)
    for k in range(40):
        if k == 20:
            venv.unwrapped._batch.batch_of(1).states.p[1] += 20.0
            singles[1]._ep.entry.stepper._st.p[:] += 20.0
        a = rng.uniform(-1, 1, size=(3, 1))
        obs, rew, term, trunc, info = venv.step(a)
        for b, env in enumerate(singles):
            if k > 20 and b == 1:
                continue
            o, r, te, tr, i = env.step(a[b])
            np.testing.assert_array_equal(obs[b], o)
            assert rew[b] == r and term[b] == te and trunc[b] == tr
            for key, value in i.items():
                assert _same(_pick(info[key], b), value), key
        if k == 20:
            assert term[1] and not term[[0, 2]].any()
            assert "diverged" in info["error"][1] and info["_error"].tolist() == [False, True, False]
            assert rew[1] < -50  # the failure term: the steps left


def test_a_reset_in_mid_episode_continues_each_copys_random_stream():
    """The noise is drawn ahead in blocks; a reset in mid-episode (no seed) must leave each copy's
    generator where the single environment's is, so the next episode draws the same."""
    env_id, kw = "pcenv/Pantograph-v0", dict(SHORT["pcenv/Pantograph-v0"], speed_kmh=[300.0, 360.0])
    venv = make_vec(env_id, 2, **kw)
    singles = [gym.make(env_id, **kw).unwrapped for _ in range(2)]
    venv.reset(seed=9)
    for b, env in enumerate(singles):
        env.reset(seed=9 + b)
    a = np.zeros((2, 1))
    for _ in range(30):
        venv.step(a)
        for env in singles:
            env.step(a[0])
    obs, info = venv.reset()
    for b, env in enumerate(singles):
        o, i = env.reset()
        np.testing.assert_array_equal(obs[b], o)
        assert info["speed_kmh"][b] == i["speed_kmh"]
    for _ in range(5):
        obs, *_ = venv.step(a)
        for b, env in enumerate(singles):
            np.testing.assert_array_equal(obs[b], env.step(a[0])[0])

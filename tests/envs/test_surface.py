"""Per-episode random running surface (surface_irregularity, options['irregularity_seed']) and the
line length argument (n_spans, DoublePantograph-v0 on 17 spans)."""

import dataclasses

import numpy as np
import pytest

from pcenv.config.schema import IrregularityParams, LocalDefect, RandomProfile
from pcenv.envs._docs import argument_table
from pcenv.envs.pantograph_env import DoublePantographEnv, PantographEnv, PantographLiteEnv
from pcenv.envs.stepper import reference_stepper
from pcenv.envs.surface import DEFAULT_WAVELENGTH_M, SEED_MAX, draw_surface, episode_profile, parse_surface
from pcenv.irregularity import random_profile_samples, surface_profile

from .conftest import QUICK, assert_record_matches_simulation, assert_same_episode, run_episode

SEED = QUICK["pcenv/Pantograph-v0"]  # rigid, start 40 m, section 50-60 m, 5 ms control steps
LITE = QUICK["pcenv/PantographLite-v0"]
SURF = {"profile_rms_m": 0.005, "n_bumps": 2, "bump_height_m": (0.005, 0.01)}
LONG = dict(SEED, section_m=(50.0, 150.0), sensor_noise_scale=0.0)  # 226 control steps


def passive(env, seed=0, options=None):
    """Action 0 for a whole episode: (reset info, last info, solver-rate record)."""
    _, info0 = env.reset(seed=seed, options=options)
    while True:
        _, _, term, trunc, info = env.step(np.zeros(env.action_space.shape))
        assert not term, info.get("error")
        if trunc:
            return info0, info, env.episode_record()


def same(a, b):
    assert_same_episode(a, b)


# ---------------------------------------------------------------- the default path is untouched
def test_default_draws_nothing_extra_and_equals_explicit_off():
    kw = dict(SEED, speed_kmh=(300.0, 360.0), uplift_scale=(0.9, 1.1))
    default, off = PantographEnv(**kw), PantographEnv(**kw, surface_irregularity=None)
    on = PantographEnv(**kw, surface_irregularity={"profile_rms_m": 0.002})
    _, info = default.reset(seed=3)
    # gymnasium seeds np_random as default_rng(seed); a reset draws speed, uplift, then the noise
    ref = np.random.default_rng(3)
    v, up = ref.uniform(300.0, 360.0), ref.uniform(0.9, 1.1)
    after_draws = ref.bit_generator.state
    ref.standard_normal(len(default.sensing.noisy))
    assert (info["speed_kmh"], info["uplift_scale"]) == (v, up)
    assert default.np_random.bit_generator.state == ref.bit_generator.state
    assert "irregularity_seed" not in info and "surface_irregularity" not in info
    # with the argument: one integer more, after speed, uplift and tension
    _, info_on = on.reset(seed=3)
    ref.bit_generator.state = after_draws
    assert info_on["irregularity_seed"] == int(ref.integers(0, SEED_MAX, endpoint=True))
    ref.standard_normal(len(on.sensing.noisy))
    assert on.np_random.bit_generator.state == ref.bit_generator.state
    assert (info_on["speed_kmh"], info_on["uplift_scale"]) == (v, up)
    # None is the default: the same episodes bit for bit, random actions and noise included
    same(run_episode(default, 4), run_episode(off, 4))
    assert default.episode_irregularity == default.scenario.irregularity == IrregularityParams()


def test_an_empty_surface_irregularity_changes_no_force():
    # {} draws a seed (so the noise differs) but no profile or bump: noise-free, the same forces
    kw = dict(SEED, sensor_noise_scale=0.0)
    plain, empty = PantographEnv(**kw), PantographEnv(**kw, surface_irregularity={})
    a, b = run_episode(plain, 2), run_episode(empty, 2)
    same(a, b)
    c = run_episode(empty, 5)  # a second episode on the cached stepper
    same(run_episode(plain, 5), c)


# ---------------------------------------------------------------- physics and reproducibility
def test_episode_reproduces_simulate_of_its_own_irregularity():
    from pcenv.simulation import simulate

    env = PantographEnv(**SEED, surface_irregularity=SURF)
    plain = passive(PantographEnv(**SEED))[2]
    for seed in (0, 1):  # the first episode builds the system with its surface, the second sets it
        info0, _, rec = passive(env, seed=seed)
        irr = env.episode_irregularity
        assert irr.random_profile.rms_m == 0.005 and len(irr.defects) == 2
        bumps = info0["surface_irregularity"]
        assert np.all((bumps["bump_position_m"] >= 50.0) & (bumps["bump_position_m"] <= 60.0))
        np.testing.assert_array_equal(bumps["bump_position_m"], [d.position_m for d in irr.defects])
        res = simulate(dataclasses.replace(env.scenario, irregularity=irr))
        n = assert_record_matches_simulation(rec, res, env.n_collectors)
        # and the irregularity acts: tens of newtons against the plain line
        assert np.max(np.abs(rec["pantograph_force_N"][:n, 0] - plain["pantograph_force_N"][:n, 0])) > 20.0


@pytest.mark.parametrize("kind", ["modal", "reference"])
def test_setting_a_profile_equals_building_with_it(kind):
    """set_surface_profile on a cached stepper runs exactly as a stepper built with that surface."""
    kw = dict(LITE, surface_irregularity={"profile_rms_m": 0.003, "n_bumps": (1, 3), "bump_height_m": 0.01})
    if kind == "reference":
        kw["stepper_factory"] = reference_stepper
    cached, fresh = PantographLiteEnv(**kw), PantographLiteEnv(**kw)
    passive(cached, seed=0, options={"irregularity_seed": 11})
    _, _, a = passive(cached, options={"irregularity_seed": 12})  # set on the cached stepper
    _, _, b = passive(fresh, seed=0, options={"irregularity_seed": 12})  # built with it
    assert cached.episode_irregularity == fresh.episode_irregularity
    np.testing.assert_array_equal(a["contact_force_N"], b["contact_force_N"])
    _, _, c = passive(fresh, options={"irregularity_seed": 11})
    assert np.max(np.abs(c["pantograph_force_N"] - a["pantograph_force_N"])) > 5.0


def test_cached_episodes_with_uplift_draws_equal_fresh_ones():
    """A new surface and a new uplift on the cached system: the episode of a fresh env given both."""
    kw = dict(LITE, uplift_scale=(0.9, 1.1), surface_irregularity={"profile_rms_m": (0.001, 0.003)})
    env = PantographLiteEnv(**kw)
    for seed in (0, None, None):
        info, _, rec = passive(env, seed=seed)
        opts = {k: info[k] for k in ("uplift_scale", "irregularity_seed")}
        _, _, ref = passive(PantographLiteEnv(**kw), seed=0, options=opts)
        np.testing.assert_array_equal(rec["contact_force_N"], ref["contact_force_N"])


def test_same_seed_same_episode_other_irregularity_seed_other_force():
    kw = dict(SEED, surface_irregularity=SURF)
    env1, env2 = PantographEnv(**kw), PantographEnv(**kw)
    a, b = run_episode(env1, 7), run_episode(env2, 7)
    same(a, b)
    assert a["info"][0]["irregularity_seed"] == b["info"][0]["irregularity_seed"]
    assert env1.episode_irregularity == env2.episode_irregularity
    again = run_episode(env1, 7)  # the same env again (its cached system gets the surface set again)
    same(a, again)
    # the option names the episode's irregularity whatever the env's seed, and changes no other draw
    i1, _, r1 = passive(env1, seed=1, options={"irregularity_seed": 5})
    irr1 = env1.episode_irregularity
    i2, _, r2 = passive(env2, seed=2, options={"irregularity_seed": 5})
    assert i1["irregularity_seed"] == i2["irregularity_seed"] == 5 and env2.episode_irregularity == irr1
    np.testing.assert_array_equal(r1["contact_force_N"], r2["contact_force_N"])  # action 0: noise aside
    env2.reset(seed=1)
    env2.step(np.zeros(1))
    env1.reset(seed=1, options={"irregularity_seed": 5})
    env1.step(np.zeros(1))
    assert env1.np_random.bit_generator.state == env2.np_random.bit_generator.state
    _, _, r3 = passive(env1, seed=1, options={"irregularity_seed": 6})
    assert env1.episode_irregularity != irr1
    assert np.max(np.abs(r3["pantograph_force_N"] - r1["pantograph_force_N"])) > 20.0


def test_a_5mm_profile_raises_the_passive_force_std():
    """Physical check: the collectors follow a rougher surface, the contact force varies more."""
    std = {}
    for rms in (0.0, 0.002, 0.005):
        env = PantographEnv(**LONG, surface_irregularity={"profile_rms_m": rms})
        std[rms] = [passive(env, options={"irregularity_seed": s})[1]["episode_metrics"]["std_N"][0] for s in (1, 2)]
    plain = passive(PantographEnv(**LONG))[1]["episode_metrics"]["std_N"][0]
    assert std[0.0] == [plain, plain]  # rms 0: no profile, the plain line
    assert plain < min(std[0.002]) and max(std[0.002]) < min(std[0.005])
    assert min(std[0.005]) > 1.3 * plain  # 54 N without; 78-94 N at 5 mm (0-20 Hz, 50-150 m)


# ---------------------------------------------------------------- what is drawn
def test_draws_stay_in_their_ranges():
    spec = parse_surface({"profile_rms_m": (0.001, 0.004), "profile_exponent": (1.5, 2.5), "n_bumps": (0, 3),
                          "bump_height_m": (0.005, 0.01), "bump_length_m": (0.5, 2.0)}, (100.0, 400.0), 500.0)
    n_seen, signs = set(), set()
    for seed in range(200):
        irr, drawn = draw_surface(spec, seed, IrregularityParams())
        rp = irr.random_profile
        assert 0.001 <= rp.rms_m <= 0.004 and 1.5 <= rp.exponent <= 2.5 and rp.wavelength_m == DEFAULT_WAVELENGTH_M
        n = len(irr.defects)
        n_seen.add(n)
        for d in irr.defects:
            assert 100.0 <= d.position_m <= 400.0 and 0.005 <= abs(d.height_error_m) <= 0.01
            assert 0.5 <= d.length_m <= 2.0
            signs.add(np.sign(d.height_error_m))
        assert draw_surface(spec, seed, IrregularityParams())[0] == irr  # a seed names it
    assert n_seen == {0, 1, 2, 3} and signs == {-1.0, 1.0}
    h, _ = random_profile_samples(rp)
    assert np.sqrt(np.mean(h[:-1] ** 2)) == pytest.approx(rp.rms_m, rel=1e-9)  # the RMS is exact
    assert rp.length_m >= 500.0  # the profile does not repeat along the line
    given = parse_surface({"n_bumps": 4, "bump_height_m": (-0.02, -0.01), "bump_sign": "given"}, (0.0, 10.0), 500.0)
    irr, _ = draw_surface(given, 3, IrregularityParams(defects=(LocalDefect(0.01, span=1, dropper=2),)))
    assert irr.random_profile is None and irr.defects[0].span == 1  # the scenario's own defects stay
    assert all(-0.02 <= d.height_error_m <= -0.01 for d in irr.defects[1:]) and len(irr.defects) == 5


def test_episode_surface_is_surface_profile_to_the_bit():
    """The environments' profile (bumps evaluated only where they reach) is surface_profile's."""
    spec = parse_surface({"profile_rms_m": 0.004, "n_bumps": 8, "bump_height_m": (0.0, 0.02),
                          "bump_length_m": (0.3, 3.0)}, (100.0, 400.0), 500.0)
    grid = np.arange(0.0, 500.0 + 5e-3, 5e-3)  # as the modal solver samples it
    rng = np.random.default_rng(0)
    for seed in range(5):
        irr, _ = draw_surface(spec, seed, IrregularityParams())
        ours, theirs = episode_profile(irr, 500.0), surface_profile(irr, 500.0)
        np.testing.assert_array_equal(ours(grid), theirs(grid))
        x = rng.uniform(90.0, 410.0, (40, 3))  # unsorted, 2-d
        np.testing.assert_array_equal(ours(x), theirs(x))
        for xs in list(x.ravel()[:20]) + [float(d.position_m) for d in irr.defects]:
            assert ours(xs) == theirs(xs)
    bumps_only = IrregularityParams(defects=(LocalDefect(-0.01, position_m=200.0, length_m=1.0),))
    np.testing.assert_array_equal(episode_profile(bumps_only, 500.0)(grid), surface_profile(bumps_only, 500.0)(grid))
    assert episode_profile(IrregularityParams(), 500.0) is None


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("value, match", [
    ([("profile_rms_m", 0.005)], r"surface_irregularity=\[.*\]: must be None or a dict with keys among"),
    ({"rms_m": 0.005}, r"surface_irregularity: unknown key 'rms_m'; allowed keys are \['profile_rms_m', "),
    ({"profile_rms_m": -0.001}, r"surface_irregularity\['profile_rms_m'\]=-0.001: must be a number in \[0, 0.1\] m"),
    ({"profile_rms_m": 0.5}, r"surface_irregularity\['profile_rms_m'\]=0.5: must be a number in \[0, 0.1\]"),
    ({"profile_rms_m": (0.004, 0.002)}, r"\['profile_rms_m'\]=\(0.004, 0.002\): .* pair \(lo, hi\) with 0 <= lo"),
    ({"profile_rms_m": (0.001, 0.002, 0.003)}, r"\['profile_rms_m'\]=\(0.001, 0.002, 0.003\)"),
    ({"profile_rms_m": "5 mm"}, r"\['profile_rms_m'\]='5 mm'"),
    ({"profile_rms_m": float("nan")}, r"\['profile_rms_m'\]=nan"),
    ({"profile_rms_m": 0.002, "profile_wavelength_m": 20.0}, r"\['profile_wavelength_m'\]=20.0: must be a pair"),
    ({"profile_rms_m": 0.002, "profile_wavelength_m": (50.0, 1.0)}, r"\['profile_wavelength_m'\]=\(50.0, 1.0\): "
                                                                    r".*0.1 <= min < max"),
    ({"profile_rms_m": 0.002, "profile_wavelength_m": (0.01, 1.0)}, r"\['profile_wavelength_m'\]=\(0.01, 1.0\)"),
    ({"profile_rms_m": 0.002, "profile_wavelength_m": (0.1, 3.0e5)}, r"\['profile_wavelength_m'\]=.*gives an "
                                                                      r"invalid random profile"),
    ({"profile_rms_m": 0.002, "profile_exponent": 7.0}, r"\['profile_exponent'\]=7.0: must be a number in \[0, 6\]"),
    ({"profile_exponent": 2.0}, r"\['profile_exponent'\]=2.0: has no effect without profile_rms_m"),
    ({"profile_wavelength_m": (1.0, 20.0)}, r"\['profile_wavelength_m'\]=\(1.0, 20.0\): has no effect without"),
    ({"n_bumps": 2.0, "bump_height_m": 0.01}, r"\['n_bumps'\]=2.0: must be an integer in \[0, 1000\]"),
    ({"n_bumps": True, "bump_height_m": 0.01}, r"\['n_bumps'\]=True: must be an integer"),
    ({"n_bumps": (3, 1), "bump_height_m": 0.01}, r"\['n_bumps'\]=\(3, 1\)"),
    ({"n_bumps": 2}, r"surface_irregularity\['bump_height_m'\] is required when n_bumps > 0"),
    ({"bump_height_m": 0.01}, r"\['bump_height_m'\]=0.01: has no effect without n_bumps"),
    ({"n_bumps": 1, "bump_height_m": -0.01}, r"\['bump_height_m'\]=-0.01: must be a number in \[0, 0.2\] m "
                                             r"\(the size; bump_sign='random' picks the sign\)"),
    ({"n_bumps": 1, "bump_height_m": 0.3, "bump_sign": "given"}, r"\['bump_height_m'\]=0.3: .*\[-0.2, 0.2\]"),
    ({"n_bumps": 1, "bump_height_m": 0.01, "bump_length_m": 0.0}, r"\['bump_length_m'\]=0.0: must be a number "
                                                                  r"in \(0, 10\] m"),
    ({"n_bumps": 1, "bump_height_m": 0.01, "bump_sign": "up"}, r"\['bump_sign'\]='up': must be one of "
                                                               r"\['random', 'given'\]"),
])
def test_bad_surface_irregularity_names_key_value_and_allowed(value, match):
    with pytest.raises(ValueError, match=match):
        PantographEnv(**SEED, surface_irregularity=value)


def test_surface_irregularity_and_a_scenario_profile_are_exclusive():
    with pytest.raises(ValueError, match=r"surface_irregularity=.*sets a random profile .* the scenario has one "
                                         r"already \(irregularity.random_profile, from overrides\)"):
        PantographEnv(**SEED, surface_irregularity={"profile_rms_m": 0.002},
                      overrides=["irregularity.random_profile={seed: 1, wavelength_m: [1, 50], rms_m: 0.002}"])
    # bumps go with the scenario's profile: both are on the surface
    env = PantographEnv(**SEED, surface_irregularity={"n_bumps": 1, "bump_height_m": 0.01},
                        overrides=["irregularity.random_profile={seed: 1, wavelength_m: [1, 50], rms_m: 0.002}"])
    env.reset(seed=0)
    assert env.episode_irregularity.random_profile.seed == 1 and len(env.episode_irregularity.defects) == 1


def test_bad_irregularity_seed_options(lite_quick):
    with pytest.raises(ValueError, match=r"options\['irregularity_seed'\]=3: needs surface_irregularity"):
        lite_quick.reset(options={"irregularity_seed": 3})
    env = PantographLiteEnv(**LITE, surface_irregularity={"profile_rms_m": 0.002})
    for bad in (-1, 2**63, 1.0, True, "7", None):
        with pytest.raises(ValueError, match=r"options\['irregularity_seed'\]=.*: must be an integer in "
                                             r"\[0, 2\*\*63 - 1\]"):
            env.reset(options={"irregularity_seed": bad})
    _, info = env.reset(options={"irregularity_seed": np.int64(2**63 - 1)})
    assert info["irregularity_seed"] == 2**63 - 1 and type(info["irregularity_seed"]) is int
    assert info["surface_irregularity"]["profile_rms_m"] == 0.002 and info["surface_irregularity"]["bump_height_m"].size == 0


# ---------------------------------------------------------------- line length
def test_n_spans_sets_the_line_and_combines_with_overrides():
    env = PantographEnv(n_spans=12)
    assert (env.n_spans, env.scenario.catenary.length_m) == (12, 600.0)
    assert (env.start_m, env.section_m) == (25.0, (100.0, 500.0))  # the general rule on a 600 m line
    double = DoublePantographEnv(overrides=["catenary.dropper.stiffness_N_m=2e5"])
    assert double.n_spans == 17 and double.scenario.catenary.dropper.stiffness_N_m == 2e5
    longer = DoublePantographEnv(overrides=["catenary.n_spans=20"])  # the override is applied last
    assert (longer.n_spans, longer.start_m, longer.section_m) == (20, 225.0, (300.0, 700.0))
    assert DoublePantographEnv(n_spans=10, spacing_m=100.0).section_m == (200.0, 300.0)
    for bad in (0, 2.5, True, "17"):
        with pytest.raises(ValueError, match=rf"n_spans={bad!r}: must be an integer >= 1"):
            PantographEnv(n_spans=bad)


def test_docs_argument_table_is_the_generated_one():
    from pathlib import Path

    doc = (Path(__file__).parents[2] / "docs" / "environments.md").read_text()
    assert argument_table(PantographEnv, DoublePantographEnv, PantographLiteEnv) in doc
    assert "- `n_spans=17`:" in DoublePantographEnv.__doc__ and "- `n_spans=None`:" in PantographEnv.__doc__
    assert "- `surface_irregularity=None`:" in PantographLiteEnv.__doc__
    assert "300-600 m" in DoublePantographEnv.__doc__


def test_pickled_mid_episode_and_checked_by_gymnasium():
    import pickle
    import warnings

    from gymnasium.utils.env_checker import check_env

    env = PantographLiteEnv(**LITE, surface_irregularity={"profile_rms_m": (0.001, 0.004), "n_bumps": (0, 2),
                                                          "bump_height_m": 0.01})
    env.reset(seed=4, options={"irregularity_seed": 9})
    acts = np.random.default_rng(1).uniform(-1, 1, (30, 1))
    for k in range(10):
        env.step(acts[k])
    clone = pickle.loads(pickle.dumps(env))  # replays the episode from its seed and options
    for k in range(10, 30):
        o1, r1, *_ = env.step(acts[k])
        o2, r2, *_ = clone.step(acts[k])
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2
    assert clone.episode_irregularity == env.episode_irregularity
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    assert [str(w.message) for w in caught] == []

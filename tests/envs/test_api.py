"""Spaces, actions, observations, rewards, info, errors, docstrings and rendering."""

import warnings

import gymnasium as gym
import numpy as np
import pytest

import pcenv  # noqa: F401
from pcenv.envs.pantograph_env import DoublePantographEnv, PantographEnv, PantographLiteEnv
from pcenv.envs._docs import SECTIONS
from pcenv.envs.reward import REWARD_TERMS

from .conftest import QUICK


@pytest.mark.parametrize("cls", [PantographEnv, DoublePantographEnv, PantographLiteEnv])
def test_docstring_has_gymnasium_sections(cls):
    doc = cls.__doc__
    for section in SECTIONS:
        assert f"\n## {section}\n" in doc, section
    assert "| index | name | unit | scale | bounds (scaled) | meaning |" in doc
    assert "(privileged) true (vertical) contact force" in doc
    # the table is that of the class's own default pantograph: 2 strips (rigid) or 1 head (lumped)
    hist = "| 8-12 | `p0.F_t_hist[k][j]` |" if cls is PantographLiteEnv else "| 10-19 | `p0.F_t_hist[k][j]` |"
    assert hist in doc
    assert "hybrid" in doc


def test_spaces_and_layout():
    env = PantographEnv(**QUICK["pcenv/Pantograph-v0"])
    assert env.action_space == gym.spaces.Box(-1, 1, (1,), np.float32)
    names = env.observation_names
    # rigid: 2 strips; 2 F_t + 2 a + disp + vel + actuator + speed + sin + cos + 5 x 2 history + 3 actions
    assert len(names) == 2 + 2 + 6 + 10 + 3 == env.observation_space.shape[0]
    assert names[:4] == ["p0.F_t[0]", "p0.F_t[1]", "p0.a_strip[0]", "p0.a_strip[1]"]
    assert np.all(np.isfinite(env.observation_space.low)) and np.all(np.isfinite(env.observation_space.high))
    priv = PantographEnv(observation="privileged", **QUICK["pcenv/Pantograph-v0"])
    assert priv.observation_names[-6:] == ["p0.F_c[0]", "p0.F_c[1]", "p0.wire_uplift[0]", "p0.wire_uplift[1]",
                                           "p0.wire_vel[0]", "p0.wire_vel[1]"]
    double = DoublePantographEnv(**QUICK["pcenv/DoublePantograph-v0"])
    assert double.action_space.shape == (2,)
    assert double.observation_names[len(names)] == "p1.F_t[0]"
    assert double.offsets_m == (0.0, 200.0)


def test_the_entries_say_the_order_and_the_observation_is_gathered_by_them():
    """Each entry names its signal and index; the plan fills every entry once, the noise goes to the
    entries' own slots, and the observation is the per-pantograph concatenation it always was."""
    import math

    from pcenv.envs.observation import SENSOR_GROUPS, SIGNALS, scale_and_clip

    env = DoublePantographEnv(observation="privileged", **QUICK["pcenv/DoublePantograph-v0"])
    s = env.sensing
    assert {e.source for e in s.entries} == set(SIGNALS)
    keys = [(e.source, e.index) for e in s.entries if e.source != "speed_kmh"]  # (one speed for every pantograph)
    assert len(set(keys)) == len(keys)
    filled = np.concatenate([np.arange(s.size)[dst] for _, dst, _ in s.plan])
    assert sorted(filled.tolist()) == list(range(s.size))
    for g in SENSOR_GROUPS:  # within a group: pantograph by pantograph, collector by collector
        slots = [i for group, i in s.noise_slots if group == g]
        per_pantograph = 2 if g in ("force_N", "accel_ms2") else 1
        assert slots == list(range(len(slots))) and len(slots) == env.n_pantographs * per_pantograph
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.array([0.3, -0.2]))
    ep, nc = env._ep, env.n_collectors
    true = s.sense(ep.entry, ep.rec_act[ep.n_rec - 1], ep.rec_Fc[ep.n_rec - 1])
    meas = s.measure(ep.filt, np.random.default_rng(1))
    parts, t = [], ep.entry.stepper.t_s
    for p in range(env.n_pantographs):
        c = slice(p * nc, (p + 1) * nc)
        x = env.start_m - env.offsets_m[p] + ep.entry.system.speed_m_s * t
        ph = 2.0 * math.pi * (x % env._span_m) / env._span_m
        parts += [meas["force_N"][c], meas["accel_ms2"][c], [meas["frame_disp_m"][p], meas["frame_vel_ms"][p],
                  meas["actuator_N"][p], ep.speed_kmh, math.sin(ph), math.cos(ph)], ep.ft_hist[:, c].ravel(),
                  ep.act_hist[:, p], true["contact_N"][c], *s.wire_state(ep.entry, p, t)]
    raw = np.concatenate([np.asarray(q, dtype=float).ravel() for q in parts])
    np.testing.assert_array_equal(s.observation(ep, meas, true), scale_and_clip(raw, s.scale, s.low, s.high))


def test_default_layouts_fit_their_lines():
    single = PantographEnv()
    assert (single.start_m, single.section_m) == (25.0, (100.0, 400.0))
    assert single.episode_steps(350.0) == int(np.ceil(375.0 / (350 / 3.6 * 0.002)))
    double = DoublePantographEnv()  # 17 spans: the seed-double study's layout, six spans for both
    assert (double.n_spans, double.scenario.catenary.length_m) == (17, 850.0)
    assert (double.start_m, double.section_m) == (225.0, (300.0, 600.0))
    assert double.section_m[1] + 200.0 + 350 / 3.6 * 0.002 + 0.3 <= 850.0
    assert double.episode_steps(350.0) == int(np.ceil(575.0 / (350 / 3.6 * 0.002))) == 2958
    short = DoublePantographEnv(n_spans=10)  # the paper's 500 m line: the general rule, one span
    assert (short.start_m, short.section_m) == (215.0, (240.0, 295.0))
    assert short.section_m[1] + 200.0 + 350 / 3.6 * 0.002 + 0.3 <= 500.0
    lite = PantographLiteEnv()
    assert (lite.start_m, lite.section_m, lite.scenario.pantograph.name) == (30.0, (240.0, 360.0), "en50318-2mass")
    assert PantographEnv(pantograph_model="lumped").scenario.pantograph.name == "dsa380"
    assert single.scenario.catenary.mesh.element_length_m == 0.5 and single.dt_s == 0.001


def check_rollout(env, n_steps, seed):
    """Random actions (beyond the bounds too) for n_steps with resets; returns (observations, episodes)."""
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    seen, episodes = [obs], 0
    for _ in range(n_steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1.5, 1.5, env.action_space.shape))
        assert obs.dtype == np.float32 and np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        assert isinstance(r, float) and np.isfinite(r)
        assert abs(sum(info[f"reward_{k}"] for k in REWARD_TERMS) - r) <= 1e-12
        assert info["reward_force"] < 0.0 and info["reward_failure"] == 0.0
        assert not term, info.get("error")
        seen.append(obs)
        if trunc:
            episodes += 1
            m = info["episode_metrics"]
            assert m["loss_pct"].shape == (env.n_pantographs,) and np.all(np.isfinite(m["std_N"]))
            obs, info = env.reset()
            seen.append(obs)
    return np.array(seen), episodes


def test_random_rollout_default_env_2000_steps():
    env = PantographEnv()  # the registered defaults: rigid, seed line, 350 km/h, 500 Hz control
    seen, episodes = check_rollout(env, 2000, seed=1)
    assert env.episode_steps(350.0) == 1929 and episodes == 1  # crosses one episode end
    at_bound = (seen <= env.observation_space.low) | (seen >= env.observation_space.high)
    names = env.observation_names
    sensors = [i for i, n in enumerate(names) if "span_" not in n and "hist" not in n and "speed" not in n]
    assert at_bound[:, sensors].mean() < 1e-3  # the scales leave room: almost nothing is clipped
    spread = seen[:, sensors].std(axis=0)
    assert np.all(spread > 0.05) and np.all(spread < 3.0), dict(zip([names[i] for i in sensors], spread))


def test_action_validation_and_clipping():
    env = PantographLiteEnv(**QUICK["pcenv/PantographLite-v0"])
    env.reset(seed=0)
    for bad, match in [([np.nan], "must be finite"), ([np.inf], "must be finite"),
                       (np.zeros(2), r"shape \(2,\): must have shape \(1,\)"), (0.5, r"shape \(\)"),
                       (np.zeros((1, 1)), r"shape \(1, 1\)"), (["x"], "numeric")]:
        with pytest.raises(ValueError, match=match):
            env.step(bad)
    # out of range: clipped to +/-1, i.e. +/-150 N command; the applied force reaches it after delay and lag
    _, _, _, _, info = env.step(np.array([7.0]))
    assert info["command_force_N"].tolist() == [150.0]
    assert info["actuator_force_N"][0] == 0.0  # 5 ms control step = the 5 ms delay: nothing applied yet
    for _ in range(12):
        _, _, _, _, info = env.step(np.array([7.0]))
    assert info["actuator_force_N"][0] == pytest.approx(150.0, rel=1e-4)
    for _ in range(12):
        _, _, _, _, info = env.step(np.array([-1e6]))
    assert info["command_force_N"].tolist() == [-150.0]
    assert info["actuator_force_N"][0] == pytest.approx(-150.0, rel=1e-4)


def test_step_before_reset_and_after_end():
    env = PantographLiteEnv(**QUICK["pcenv/PantographLite-v0"])
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1))
    env.reset(seed=0)
    n = 0
    while not env.step(np.zeros(1))[3]:
        n += 1
    assert n + 1 == env.episode_steps(250.0)
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step(np.zeros(1))


def test_info_contents(lite_quick):
    env = lite_quick
    obs, info = env.reset(seed=3)
    assert info["speed_kmh"] == 250.0 and info["target_force_N"] == pytest.approx(0.00097 * 250**2 + 70)
    assert info["contact_force_N"].shape == (1, 1) and info["contact_force_N"][0, 0] == pytest.approx(120.0)
    assert info["n_steps"] == env.episode_steps(250.0)
    _, _, _, _, info = env.step(np.zeros(1))
    for key in ("t_s", "position_m", "contact_force_N", "pantograph_force_N", "actuator_force_N",
                "command_force_N", "mean_pantograph_force_N", "target_force_N", "speed_kmh"):
        assert key in info
    assert info["t_s"] == pytest.approx(0.005)
    assert info["position_m"][0] == pytest.approx(40.0 + 250 / 3.6 * 0.005)


@pytest.mark.parametrize("kwargs, match", [
    (dict(pantograph_model="flexible"), r"pantograph_model='flexible': must be one of \['lumped', 'rigid', 'hybrid'\]"),
    (dict(catenary="nowhere"), "catenary = 'nowhere': unknown catenary"),
    (dict(speed_kmh=-10.0), "speed_kmh=-10.0: must be a number > 0"),
    (dict(speed_kmh=(300.0, 200.0)), r"speed_kmh=\(300.0, 200.0\)"),
    (dict(speed_kmh=600.0), "speed_kmh ?= ?600.0: must be below 95% of the contact wire's wave speed"),
    (dict(element_length_m=0.25, dt_s=0.003, control_dt_s=0.003, actuator={"delay_s": 0.006}),
     "speed_kmh=350.0: too fast for dt_s=0.003"),
    (dict(control_dt_s=0.0015), r"control_dt_s=0.0015: must be a whole multiple of the solver time step"),
    (dict(section_m=(100.0, 499.8)), "the leading collector would leave the 500 m line"),
    (dict(section_m=(10.0, 400.0)), r"section_m = \[10.0, 400.0\]: every pantograph must cover it"),
    (dict(n_pantographs=0), "n_pantographs=0: must be an integer >= 1"),
    (dict(observation="full"), "observation='full': must be one of"),
    (dict(reward_weights={"speed": 1.0}), r"reward_weights\['speed'\]: unknown term"),
    (dict(reward_weights={"force": -1.0}), r"reward_weights\['force'\]=-1.0: must be a finite weight >= 0"),
    (dict(sensor_noise_std={"force": 1.0}), r"sensor_noise_std\['force'\]: unknown sensor group"),
    (dict(sensor_cutoff_hz={"force_N": 0.0}), r"sensor_cutoff_hz\['force_N'\]=0.0"),
    (dict(actuator={"delay_s": 0.0025}), "actuator.delay_s=0.0025"),
    (dict(overrides=["speed_kmh=300"]), "speed_kmh is set by the environment; use the argument speed_kmh"),
    (dict(overrides="solver.dt_s=0.001"), "overrides="),
    (dict(overrides=["catenary.n_spans=0"]), "catenary.n_spans = 0: must be at least 1"),
    (dict(defects=[{"height_error_m": 0.5, "position_m": 200.0}]), r"irregularity.defects\[0\].height_error_m"),
    (dict(tension_scale=(0.1, 1.0)), "wave speed"),
    (dict(render_mode="video"), "render_mode='video'"),
])
def test_bad_arguments_name_argument_value_and_allowed(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PantographEnv(**kwargs)


def test_hybrid_refused_while_its_model_is_missing(monkeypatch):
    from pcenv.envs import pantograph_env

    monkeypatch.setattr(pantograph_env, "available", lambda kind: ["dsa380", "en50318-2mass", "rigid"])
    with pytest.raises(ValueError, match="pantograph_model='hybrid': the flexible .* not available yet; use"):
        PantographEnv(pantograph_model="hybrid")


def test_bad_reset_options(lite_quick):
    with pytest.raises(ValueError, match=r"options\['speed'\]=200.0: unknown option; allowed are"):
        lite_quick.reset(options={"speed": 200.0})
    with pytest.raises(ValueError, match=r"options\['speed_kmh'\]=450.0: must be below 95%"):
        lite_quick.reset(options={"speed_kmh": 450.0})


def test_render_rgb_array_and_human():
    env = DoublePantographEnv(render_mode="rgb_array", **QUICK["pcenv/DoublePantograph-v0"])
    env.reset(seed=0)
    for _ in range(20):
        env.step(np.ones(2))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[1] > frame.shape[0]  # two pantographs side by side
    assert frame.std() > 10  # something is drawn
    fig = env.unwrapped._view.fig
    assert env.unwrapped._view.messenger_shown is False  # the modal solver cannot read the messenger
    assert len(fig.axes) == 4 and all(ax.lines for ax in fig.axes)  # 2 panels x 2 pantographs, none empty
    env.close()
    human = PantographLiteEnv(render_mode="human", **QUICK["pcenv/PantographLite-v0"])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        human.reset(seed=0)
        human.step(np.zeros(1))
        assert human.render() is None
    assert [str(w.message) for w in caught] == []
    human.close()


def test_render_draws_the_messenger_where_the_solver_reads_it():
    from pcenv.envs.stepper import reference_stepper

    env = PantographLiteEnv(render_mode="rgb_array", stepper_factory=reference_stepper,
                            **QUICK["pcenv/PantographLite-v0"])
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(1))
    env.render()
    view = env.unwrapped._view
    assert view.messenger_shown is True
    assert len(view.fig.axes) == 3 and all(ax.lines for ax in view.fig.axes)
    heights = view.fig.axes[0].lines[0].get_ydata()
    contact = view.fig.axes[1].lines[0].get_ydata()
    assert np.isfinite(heights).all() and heights.min() > contact.max()  # the messenger above the contact wire
    env.close()


def test_solver_overrides_choose_and_set_the_stepper():
    """Without a stepper_factory the environment steps with the solver its scenario names, with the
    scenario's settings (as pcenv.simulate does): solver.* overrides are not ignored."""
    from pcenv.solver.modal import ModalStepper
    from pcenv.solver.reference import ReferenceStepper

    env = PantographLiteEnv(**QUICK["pcenv/PantographLite-v0"])
    env.reset(seed=0)
    st = env.unwrapped._ep.entry.stepper
    assert isinstance(st, ModalStepper) and st.cutoff_hz == 250.0
    env = PantographLiteEnv(overrides=["solver.cutoff_hz=200"], **QUICK["pcenv/PantographLite-v0"])
    env.reset(seed=0)
    assert env.unwrapped._ep.entry.stepper.cutoff_hz == 200.0
    env = PantographLiteEnv(overrides=["solver.kind=reference"], **{**QUICK["pcenv/PantographLite-v0"],
                                                                    "dt_s": 0.0005})
    env.reset(seed=0)
    assert isinstance(env.unwrapped._ep.entry.stepper, ReferenceStepper)
    assert env.unwrapped.scenario.solver.kind == "reference"
    # the built-in factories take the same path (their solver's overrides apply) and must agree with solver.kind
    from pcenv.envs.stepper import reference_stepper

    env = PantographLiteEnv(stepper_factory=reference_stepper, overrides=["solver.max_active_set_iterations=9"],
                            **{**QUICK["pcenv/PantographLite-v0"], "dt_s": 0.0005})
    env.reset(seed=0)
    assert isinstance(env.unwrapped._ep.entry.stepper, ReferenceStepper) and env.unwrapped._ep.entry.stepper.max_iter == 9
    with pytest.raises(ValueError, match="stepper_factory=.reference_stepper.: selects the reference solver but "
                                         "solver.kind is 'modal'"):
        PantographLiteEnv(stepper_factory=reference_stepper, overrides=["solver.kind=modal"],
                          **QUICK["pcenv/PantographLite-v0"])


def test_a_stepper_that_changes_step_keeps_every_step():
    """The environments call ``step_pantographs`` only where the class that defines ``step`` last
    defines it too: a subclass or a delegating wrapper that changes ``step`` is not bypassed."""
    from pcenv.envs.pantograph_env import _pantograph_step
    from pcenv.solver.modal import ModalStepper

    class Sub(ModalStepper):
        def step(self, extra_force=None):  # pragma: no cover - never called here
            raise AssertionError

    class Wrapper:
        def __init__(self, inner):
            self.inner = inner

        def __getattr__(self, name):
            return getattr(self.inner, name)

        def step(self, extra_force=None):  # pragma: no cover
            raise AssertionError

    class SubRun(ModalStepper):
        def run(self, *args, **kwargs):  # pragma: no cover
            raise AssertionError

    plain = ModalStepper.__new__(ModalStepper)
    assert _pantograph_step(plain).__func__ is ModalStepper.step_pantographs
    assert _pantograph_step(Sub.__new__(Sub)) is None
    assert _pantograph_step(SubRun.__new__(SubRun)) is None  # ModalStepper.step goes through run
    assert _pantograph_step(Wrapper(plain)) is None
    patched = ModalStepper.__new__(ModalStepper)
    patched.step = lambda extra_force=None: None  # e.g. mock.patch.object
    assert _pantograph_step(patched) is None


def test_the_pantograph_force_path_gives_the_full_vector_path_to_the_bit():
    """Two pantographs: the environment stepping through ``step_pantographs`` and through ``step``
    with the full force vector (a subclass that redefines ``step`` as itself) give the same
    observations, rewards and contact forces."""
    from pcenv.envs import DoublePantographEnv
    from pcenv.envs.stepper import modal_stepper
    from pcenv.solver.modal import ModalStepper

    class FullVector(ModalStepper):
        def step(self, extra_force=None):
            assert extra_force is not None and extra_force.shape == (self.system.n_dof,)
            super().step(extra_force)

    def full_vector(system, dt_s, alpha):
        return FullVector(system, dt_s, alpha)

    out = []
    for factory in (modal_stepper, full_vector):
        env = DoublePantographEnv(**QUICK["pcenv/DoublePantograph-v0"], stepper_factory=factory)
        obs, _ = env.reset(seed=0)
        rng = np.random.default_rng(2)
        rows = [obs]
        for _ in range(15):
            obs, r, _, _, info = env.step(rng.uniform(-1.0, 1.0, 2))
            rows.append(np.concatenate([obs, [r], info["contact_force_N"].ravel()]))
        out.append(rows)
    for a, b in zip(*out):
        assert np.array_equal(a, b)
    assert np.abs(out[0][-1][-4:]).max() > 10.0  # contact forces came through

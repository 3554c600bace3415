"""Classical controllers: the shared interface, closed-form outputs, AFC convergence, tuned gains."""

import math
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import pcenv  # noqa: F401
from pcenv.controllers import CONTROLLERS, ObsLayout, make_controller
from pcenv.controllers.feedback import PIDController, SkyhookController
from pcenv.controllers.repetitive import RepetitiveController
from tests.envs.conftest import quick

FLAT = dict(response_hz=(0.1, 100.0), response_re=(1.0, 1.0), response_im=(0.0, 0.0))


@pytest.fixture(scope="module")
def env():
    e = gym.make("pcenv/Pantograph-v0", **quick("pcenv/Pantograph-v0", pantograph_model="hybrid"))
    yield e
    e.close()


def _obs(layout, force_N=None, accel=0.0, vel=0.0, disp=0.0, speed=350.0, phase=0.0):
    """An observation vector with the given physical values (per collector force split equally)."""
    x = np.zeros(layout.scale.size)
    s = layout.scale
    if force_N is not None:
        x[layout.F_t[0]] = force_N / layout.n_collectors / s[layout.F_t[0]]
    x[layout.a_strip[0]] = accel / s[layout.a_strip[0]]
    x[layout.frame_vel] = vel / s[layout.frame_vel]
    x[layout.frame_disp] = disp / s[layout.frame_disp]
    x[layout.speed] = speed / s[layout.speed]
    x[layout.span_sin], x[layout.span_cos] = math.sin(phase), math.cos(phase)
    return x


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_every_controller_has_the_sb3_interface(env, name):
    ctl = make_controller(name, env)
    obs, _ = env.reset(seed=0)
    a, state = ctl.predict(obs, state=None, episode_start=np.array([True]), deterministic=True)
    assert state is None and a.shape == env.action_space.shape and a.dtype == np.float32
    assert env.action_space.contains(a)
    batch, _ = ctl.predict(np.stack([obs, obs, obs]))
    assert batch.shape == (3, *env.action_space.shape)
    np.testing.assert_array_equal(batch[0], batch[2])  # rows are independent copies
    ctl.reset()
    with pytest.raises(ValueError, match="observation of shape"):
        ctl.predict(obs[:-1])


def test_layout_estimates_the_contact_force_from_F_t_and_the_strip_accelerations(env):
    lay = ObsLayout.from_env(env)
    x = _obs(lay, force_N=150.0, accel=10.0)
    expected = 150.0 + lay.collector_mass_kg.sum() * 10.0  # F_c = F_t + M_t a, summed over the strips
    assert lay.contact_force_N(x[None])[0, 0] == pytest.approx(expected, rel=1e-6)
    assert lay.speed_kmh(x[None])[0, 0] == pytest.approx(350.0, rel=1e-6)


def test_pid_first_steps_in_closed_form(env):
    lay = ObsLayout.from_env(env)
    kp, ki = 0.5, 3.0
    ctl = PIDController(lay, kp=kp, ki=ki, kd=0.0, cutoff_hz=1e6)
    target = 0.00097 * 350.0 ** 2 + 70.0
    x = _obs(lay, force_N=target - 20.0)
    dt = lay.control_dt_s
    a1, _ = ctl.predict(x)
    a2, _ = ctl.predict(x)
    # u_k = kp e + ki e dt (k - 1): the integral holds the errors before this step
    assert a1[0] * lay.max_force_N == pytest.approx(kp * 20.0, rel=1e-5)
    assert a2[0] * lay.max_force_N == pytest.approx(kp * 20.0 + ki * 20.0 * dt, rel=1e-5)
    ctl.predict(x, episode_start=np.array([True]))
    a3, _ = ctl.predict(x)
    assert a3[0] == pytest.approx(a2[0], rel=1e-6)  # episode_start cleared the integrator


def test_pid_integrator_stops_while_saturated(env):
    lay = ObsLayout.from_env(env)
    ctl = PIDController(lay, kp=0.0, ki=1000.0, cutoff_hz=1e6)
    low = _obs(lay, force_N=0.0)  # 190 N below the target: saturates within a step
    for _ in range(200):
        a, _ = ctl.predict(low)
    assert a[0] == 1.0
    held = ctl._i.copy()
    target = 0.00097 * 350.0 ** 2 + 70.0
    step = 1000.0 * target * lay.control_dt_s  # one step's increment of the integral
    assert held[0, 0] <= lay.max_force_N + step  # it stopped within a step of saturating (unclamped: 200 steps)
    # back near the target from above: the output leaves saturation at once (no wind-up to unwind)
    high = _obs(lay, force_N=0.00097 * 350.0 ** 2 + 70.0 + 50.0)
    steps = 0
    while ctl.predict(high)[0][0] >= 1.0:
        steps += 1
    assert steps <= math.ceil(step / (1000.0 * 50.0 * lay.control_dt_s))  # unclamped: about 760 steps


def test_skyhook_force_is_minus_c_v_minus_k_z(env):
    lay = ObsLayout.from_env(env)
    ctl = SkyhookController(lay, c_Ns_m=300.0, k_N_m=1000.0)
    a, _ = ctl.predict(_obs(lay, vel=0.1, disp=-0.02))
    assert a[0] * lay.max_force_N == pytest.approx(-300.0 * 0.1 + 1000.0 * 0.02, rel=1e-5)


def test_repetitive_cancels_a_span_periodic_disturbance_at_the_rate_of_theory(env):
    """A plant of unit gain: e = d(phi) + u. The harmonic's amplitude shrinks by (1 - mu/2) per step."""
    lay = ObsLayout.from_env(env)
    mu, steps_per_span = 0.01, 200
    ctl = RepetitiveController(lay, mu=mu, harmonics=4, min_gain=0.0, **FLAT)
    target = 0.00097 * 350.0 ** 2 + 70.0
    u = 0.0
    errs = []
    for k in range(6 * steps_per_span):
        phi = 2 * math.pi * k / steps_per_span
        e = 40.0 * math.cos(2 * phi + 0.3) + u
        a, _ = ctl.predict(_obs(lay, force_N=target + e, speed=350.0, phase=phi))
        u = float(a[0]) * lay.max_force_N
        errs.append(e)
    errs = np.array(errs)
    amp = [np.sqrt(2 * np.mean(errs[i * steps_per_span:(i + 1) * steps_per_span] ** 2)) for i in range(6)]
    assert amp[-1] < 0.01 * 40.0
    # span by span the amplitude follows (1 - mu/2)^steps within 15 % (the rate AFC theory gives)
    ratio = amp[2] / amp[1]
    assert ratio == pytest.approx((1 - mu / 2) ** steps_per_span, rel=0.15)


def test_repetitive_with_the_wrong_phase_diverges(env):
    """The stability condition is real: a model 180 degrees off makes the error grow."""
    lay = ObsLayout.from_env(env)
    wrong = dict(response_hz=(0.1, 100.0), response_re=(-1.0, -1.0), response_im=(0.0, 0.0))
    ctl = RepetitiveController(lay, mu=0.01, harmonics=4, min_gain=0.0, **wrong)
    target = 0.00097 * 350.0 ** 2 + 70.0
    u, errs = 0.0, []
    for k in range(400):
        phi = 2 * math.pi * k / 200
        e = 40.0 * math.cos(2 * phi) + u
        a, _ = ctl.predict(_obs(lay, force_N=target + e, phase=phi))
        u = float(a[0]) * lay.max_force_N
        errs.append(abs(e))
    assert max(errs[200:]) > 2 * 40.0


def test_bad_gains_name_the_field(env):
    with pytest.raises(ValueError, match="pid.kp"):
        make_controller("pid", env, {"kp": -1.0})
    with pytest.raises(ValueError, match="pid.gain: unknown parameter"):
        make_controller("pid", env, {"gain": 1.0})
    with pytest.raises(ValueError, match="controller 'lqr'"):
        make_controller("lqr", env)
    with pytest.raises(ValueError, match="response_hz"):
        make_controller("repetitive", env, {"response_hz": [1.0]}, tuned=False)


def test_importing_the_controllers_and_the_evaluation_never_imports_torch():
    code = ("import sys, pcenv.controllers, pcenv.evaluation, pcenv.evaluation.commands, pcenv.cli;"
            "print('torch' in sys.modules, 'stable_baselines3' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


@pytest.mark.parametrize("location", ["head", "frame"])
def test_each_tuned_classical_controller_beats_passive_on_a_held_out_episode(location):
    """The bundled tuned gains, one test-set episode at 350 km/h (seed 1,000,000, its irregularity)."""
    from pcenv.evaluation import evaluate

    res = evaluate("pcenv/Pantograph-v0", ["pid", "skyhook", "lqg", "repetitive"], speeds_kmh=(350.0,), episodes=1,
                   env_kwargs={"actuator": {"location": location}}, progress=False)
    red = {r["controller"]: r["std_reduction_pct"] for r in res["results"]}
    assert all(red[c] > 0.0 for c in ("pid", "skyhook", "lqg", "repetitive")), red
    # the strongest of them cuts it by more than a quarter (head: the span-periodic feedforward; frame: skyhook)
    best = "repetitive" if location == "head" else "skyhook"
    assert max(red, key=red.get) == best and red[best] > 25.0, red


def test_lqg_model_keeps_only_modes_the_actuator_contact_or_sensor_see(env):
    """The flexible pan-head's roll and lateral pairs (3.4 Hz, ...) are orthogonal to the uplift, the
    contact rows and the frame sensor: the design model skips them and keeps the next visible modes."""
    import scipy.linalg as sla

    from pcenv.controllers.lqg import LQGParams, design

    d = design(env, LQGParams(modes=3, wire_stiffness_N_m=3400.0))
    pg = env.unwrapped._pantograph
    R = np.asarray(pg.contact_rows, float)
    k_eq = 1.0 / (1.0 / pg.contact_stiffness_N_m + R.shape[0] / 3400.0)
    w2, phi = sla.eigh(np.asarray(pg.stiffness) + k_eq * R.T @ R, np.asarray(pg.mass))
    up = np.asarray(pg.uplift_dofs, float)
    seen = np.max(np.abs(np.vstack([up @ phi, R @ phi, up @ phi / (up @ up)])), axis=0)
    seen = seen > 1e-6 * seen.max()
    assert not seen.all()  # there are invisible modes on this pantograph
    expected = (np.sqrt(w2) / (2 * np.pi))[seen][:3]
    np.testing.assert_allclose(d.mode_hz, expected, rtol=1e-12)
    # static gain of the model from command to contact force: the series springs' share of a unit force
    n = d.A.shape[0]
    g0 = (d.H @ np.linalg.solve(np.eye(n) - d.A, d.B)).item()
    assert 0.0 < g0 <= 1.0 + 1e-9


def test_repetitive_leaves_harmonics_beyond_the_identified_band_alone(env):
    lay = ObsLayout.from_env(env)
    ctl = RepetitiveController(lay, harmonics=10, max_hz=100.0, min_gain=0.0,
                               response_hz=(0.5, 10.0), response_re=(1.0, 1.0), response_im=(0.0, 0.0))
    ginv = ctl._gain_inverse(np.array([[0.0, 5.0, 10.0, 10.5, 30.0]]), 0)
    np.testing.assert_array_equal(ginv[0, 3:], 0.0)
    assert np.all(np.abs(ginv[0, :3]) > 0.9)


def test_repetitive_bad_numbers_name_the_field(env):
    with pytest.raises(ValueError, match="repetitive.leak='x'"):
        make_controller("repetitive", env, {"leak": "x", **FLAT}, tuned=False)
    with pytest.raises(ValueError, match="repetitive.response_re="):
        make_controller("repetitive", env, {**FLAT, "response_re": ("a", "b")}, tuned=False)


def test_repetitive_adapt_s_holds_the_learned_command_after_that_time(env):
    """With adapt_s the amplitudes learn as without it up to that time, then stay fixed: the
    command repeats span after span (unit-gain plant, span-periodic disturbance)."""
    lay = ObsLayout.from_env(env)
    steps_per_span, dt = 200, lay.control_dt_s
    free = RepetitiveController(lay, mu=0.01, harmonics=4, min_gain=0.0, **FLAT)
    held = RepetitiveController(lay, mu=0.01, harmonics=4, min_gain=0.0, adapt_s=2 * steps_per_span * dt, **FLAT)
    target = 0.00097 * 350.0 ** 2 + 70.0
    u = {"free": 0.0, "held": 0.0}
    cmds = {"free": [], "held": []}
    for k in range(4 * steps_per_span):
        phi = 2 * math.pi * k / steps_per_span
        for name, ctl in (("free", free), ("held", held)):
            e = 40.0 * math.cos(2 * phi + 0.3) + u[name]
            a, _ = ctl.predict(_obs(lay, force_N=target + e, speed=350.0, phase=phi))
            u[name] = float(a[0]) * lay.max_force_N
            cmds[name].append(u[name])
    f, h = np.array(cmds["free"]), np.array(cmds["held"])
    n = 2 * steps_per_span
    np.testing.assert_array_equal(f[:n], h[:n])  # the same while both adapt
    assert np.abs(h[-steps_per_span:] - h[-2 * steps_per_span:-steps_per_span]).max() < 1e-9
    assert np.abs(f[-steps_per_span:] - f[-2 * steps_per_span:-steps_per_span]).max() > 1e-6  # free still learns
    with pytest.raises(ValueError, match="adapt_s"):
        RepetitiveController(lay, adapt_s=-1.0, **FLAT)


def test_the_bundled_tuned_gains_apply_to_the_bundled_environments():
    """Every stored entry's plant matches its environment as built today: a new parameter field (at the
    value that keeps the plant) must not silently send a controller back to its defaults."""
    import gymnasium as gym

    from pcenv.controllers.registry import load_tuned, plant_key

    checked = 0
    for env_id, locations in load_tuned().items():
        for location, controllers in locations.items():
            env = gym.make(env_id, actuator={"location": location})
            key = plant_key(env)
            for name, entry in controllers.items():
                assert entry["_tuned"]["plant"] == key, (env_id, location, name)
                checked += 1
            env.close()
    assert checked >= 6

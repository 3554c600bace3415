"""The actuator model alone: delay, lag, rate limit, saturation, and its argument checks."""

import math

import numpy as np
import pytest

from pcenv.envs.actuator import Actuator, ActuatorParams, action_to_command_N

DT = 0.001


def response(params, commands):
    act = Actuator(params, DT)
    return np.array([act.step([c])[0] for c in commands])


def test_transport_delay_in_whole_solver_steps():
    # no lag: the output is the command exactly delay_s later
    f = response(ActuatorParams(lag_s=0.0, delay_s=0.005), [100.0] * 10)
    assert f[:5].tolist() == [0.0] * 5  # t = 1..5 ms: the command has not arrived
    assert f[5:].tolist() == [100.0] * 5  # from t = 6 ms (the step after 5 ms) on
    g = response(ActuatorParams(lag_s=0.0, delay_s=0.0), [100.0, -30.0, 7.0])
    assert g.tolist() == [100.0, -30.0, 7.0]


def test_delay_then_first_order_lag_exact():
    p = ActuatorParams()  # 5 ms delay, 5 ms lag
    f = response(p, [150.0] * 40)
    assert np.all(f[:5] == 0.0)
    k = np.arange(1, 36)  # steps after the command arrived
    expect = 150.0 * (1.0 - np.exp(-k * DT / 0.005))
    np.testing.assert_allclose(f[5:], expect, rtol=1e-12)
    # after one time constant past the delay: 63.2 %
    assert f[5 + 4] == pytest.approx(150.0 * (1 - math.exp(-1.0)), rel=1e-12)


def test_command_change_appears_only_after_delay():
    p = ActuatorParams(lag_s=0.002, delay_s=0.003)
    cmds = [50.0] * 20 + [-50.0] * 20
    f = response(p, cmds)
    # the output keeps rising towards +50 for 3 steps after the command flips, then falls
    assert np.all(np.diff(f[19:23]) > 0)
    assert f[23] < f[22]


def test_rate_limit_and_saturation():
    f = response(ActuatorParams(lag_s=0.0, delay_s=0.0, rate_limit_N_s=10_000.0), [150.0] * 20)
    np.testing.assert_allclose(f[:15], 10.0 * np.arange(1, 16))  # 10 N per 1 ms step
    assert f[15:].tolist() == [150.0] * 5
    g = response(ActuatorParams(lag_s=0.0, delay_s=0.0, max_force_N=80.0), [500.0, -500.0])
    assert g.tolist() == [80.0, -80.0]


def test_action_mapping_is_the_only_scale():
    np.testing.assert_array_equal(action_to_command_N(np.array([0.0, 0.5, -1.0, 3.0, -7.0]), 150.0),
                                  [0.0, 75.0, -150.0, 150.0, -150.0])


@pytest.mark.parametrize("kwargs, match", [
    (dict(max_force_N=0.0), "actuator.max_force_N=0.0"),
    (dict(lag_s=-1e-3), "actuator.lag_s"),
    (dict(delay_s=float("nan")), "actuator.delay_s"),
    (dict(rate_limit_N_s=0.0), "actuator.rate_limit_N_s"),
    (dict(location="roof"), "actuator.location='roof'.*frame.*head"),
])
def test_bad_params(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ActuatorParams(**kwargs)


def test_delay_must_be_whole_steps():
    with pytest.raises(ValueError, match=r"actuator.delay_s=0.0025: must be a whole number of solver steps"):
        Actuator(ActuatorParams(delay_s=0.0025), 0.001)
    with pytest.raises(ValueError, match="unknown key"):
        ActuatorParams.from_any({"lag": 0.01})


def test_several_actuators_follow_the_array_form_to_the_bit():
    """Three actuators with delay, lag, rate limit and saturation: each step equals the model
    written with array operations (delay line, lag, rate clip, saturation)."""
    p = ActuatorParams(max_force_N=120.0, lag_s=0.004, delay_s=0.003, rate_limit_N_s=20000.0)
    act = Actuator(p, DT, 3)
    k = 1.0 - math.exp(-DT / p.lag_s)
    dmax = p.rate_limit_N_s * DT
    line, force = np.zeros((3, 3)), np.zeros(3)
    rng = np.random.default_rng(0)
    peak = 0.0
    for i in range(200):
        cmd = rng.uniform(-200.0, 200.0, 3)
        c = np.minimum(np.maximum(cmd, -p.max_force_N), p.max_force_N)
        delayed = line[i % 3].copy()
        line[i % 3] = c
        change = np.minimum(np.maximum(k * (delayed - force), -dmax), dmax)
        force = np.minimum(np.maximum(force + change, -p.max_force_N), p.max_force_N)
        out = act.step(cmd)
        assert np.array_equal(out, force)
        peak = max(peak, float(np.abs(force).max()))
    assert peak > 50.0  # the commands came through
    out[0] = 1e9  # a copy: the actuator's state is not the caller's
    assert act.force_N[0] != 1e9

"""The open-loop bound (pcenv.controllers.oracle): iterative learning over repeated passes of one episode."""

import gymnasium as gym
import numpy as np
import pytest

import pcenv  # noqa: F401
from pcenv.controllers.identify import identify_response
from pcenv.controllers.oracle import oracle_feedforward

SPEED = 250.0
FREQS = (1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 17.0, 20.0)


@pytest.fixture(scope="module")
def case():
    # two spans of the en50318 line in the section, the actuator at the head
    env = gym.make("pcenv/PantographLite-v0", start_m=40.0, section_m=(60.0, 160.0), control_dt_s=0.005,
                   actuator={"location": "head"})
    G = identify_response(env, SPEED, FREQS, seed=3)
    yield env, G
    env.close()


def test_learning_over_passes_cuts_the_std_each_pass_and_keeps_the_mean(case):
    env, G = case
    r = oracle_feedforward(env, 3, SPEED, passes=4, response=(FREQS, G))
    std = [float(h["std_N"][0]) for h in r.history]
    # each pass meets exactly the disturbance of the last, so with the right phase the error shrinks every pass
    assert all(b < a for a, b in zip(std, std[1:])), std
    assert r.best_pass == 4 and std[4] < 0.6 * std[0], std
    # the error is taken against the passive mean: the mean force stays (EN 50367's mean is the target's)
    assert abs(float(r.best["mean_N"][0]) - float(r.history[0]["mean_N"][0])) < 0.02 * float(r.history[0]["mean_N"][0])
    max_N = env.unwrapped.actuator_params.max_force_N
    assert np.max(np.abs(r.command_N)) <= max_N and np.max(np.abs(r.command_N)) > 0.0


def test_the_span_periodic_bound_is_periodic_and_no_better_than_the_free_one(case):
    env, G = case
    free = oracle_feedforward(env, 3, SPEED, passes=3, response=(FREQS, G))
    per = oracle_feedforward(env, 3, SPEED, passes=3, response=(FREQS, G), span_harmonics=8)
    assert per.best["std_N"][0] < per.history[0]["std_N"][0]
    # the periodic command is a subset of the free ones: on the same passes it cannot do better
    assert per.best["std_N"][0] > free.best["std_N"][0]
    # the command repeats with the span: two control steps one span apart carry the same force
    u = env.unwrapped
    steps_per_span = u.scenario.catenary.span_length_m / (SPEED / 3.6) / u.control_dt_s
    k = np.arange(50, 150)
    shifted = np.interp(k + steps_per_span, np.arange(len(per.command_N)), per.command_N[:, 0])
    np.testing.assert_allclose(shifted, per.command_N[k, 0], atol=1e-6 * env.unwrapped.actuator_params.max_force_N
                               + 0.05 * np.ptp(per.command_N[:, 0]))


@pytest.mark.parametrize("kwargs, field", [({"passes": 0}, "passes"), ({"gain": 1.5}, "gain"),
                                           ({"regularisation": 0.0}, "regularisation"),
                                           ({"span_harmonics": -1}, "span_harmonics"), ({"reidentify": -1}, "reidentify")])
def test_bad_arguments_name_the_field(case, kwargs, field):
    env, G = case
    with pytest.raises(ValueError, match=field):
        oracle_feedforward(env, 3, SPEED, response=(FREQS, G), **kwargs)


def test_the_response_about_a_zero_command_is_the_response_about_passive(case):
    env, G = case
    n = 100  # fewer rows than the episode has steps: the last is held
    G0 = identify_response(env, SPEED, FREQS[:4], seed=3, base_actions=np.zeros((n, 1)))
    np.testing.assert_array_equal(G0, G[:, :4])
    # about a command that lifts the head by a constant 30 N the response moves, but stays close (a linear plant)
    G1 = identify_response(env, SPEED, FREQS[:4], seed=3, base_actions=np.full((n, 1), 0.2))
    assert not np.array_equal(G1, G0) and np.max(np.abs(G1 - G0) / np.abs(G0)) < 0.2

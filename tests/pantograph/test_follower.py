"""The follower contact's geometric stiffness and its stability (pcenv.pantograph.follower)."""

import numpy as np
import pytest

from pcenv.config import load_pantograph
from pcenv.pantograph import build_pantograph
from pcenv.pantograph.follower import matrices, spectrum, step_radius

F0 = 93.4  # N per strip at 350 km/h


@pytest.fixture(scope="module")
def hybrid():
    return build_pantograph(load_pantograph("hybrid"))


def test_the_whole_tangent_is_symmetric_and_the_direction_half_is_not(hybrid):
    _, _, _, half = matrices(hybrid, 0.2, F0, 5e4, consistent=False)
    _, _, _, whole = matrices(hybrid, 0.2, F0, 5e4, consistent=True)
    scale = np.abs(whole).max()
    assert scale > 0.0
    np.testing.assert_allclose(whole, whole.T, atol=1e-12 * scale)
    assert np.abs(half - half.T).max() > 1e-3 * scale


def test_a_rigid_strip_s_follower_term_is_its_roll_turning_the_force_sideways():
    # the rolled flat strip's normal is (0, 1, -theta): the force F0 gains -F0 theta along Z
    rigid = build_pantograph(load_pantograph("rigid"))
    m = rigid.DOF_PER_STRIP
    half = matrices(rigid, 0.2, F0, 5e4)[3]
    expected = np.zeros_like(half)
    for j in range(2):
        expected[m * j + 3, m * j + 1] = -F0  # on the lateral translation z, by the roll theta
    np.testing.assert_allclose(half, expected, atol=1e-12)
    whole = matrices(rigid, 0.2, F0, 5e4, consistent=True)[3]
    h = 0.00691 - F0 / 5e4
    np.testing.assert_allclose(np.diag(whole)[[1, m + 1]], F0 * h, rtol=1e-12)  # the lever on the roll


def test_one_trapezoidal_step_of_an_undamped_oscillator_is_neutral():
    # Newmark's average acceleration (alpha = 0) keeps |lambda| = 1 at any step; HHT alpha < 0 damps
    M, C, K, Z = np.eye(1), np.zeros((1, 1)), np.array([[4.0e4]]), np.zeros((1, 1))
    assert step_radius(M, C, K, Z, 1e-3, 0.0, implicit=True) == pytest.approx(1.0, abs=1e-12)
    assert step_radius(M, C, K, Z, 1e-2, -0.05, implicit=True) < 1.0


@pytest.mark.parametrize("consistent", [False, True])
def test_the_follower_term_is_stable_as_physics_and_implicit_but_the_3d_turn_not_one_step_late(hybrid, consistent):
    # the whole 3D turn of the normal (the strip's pitch turning the force, as first tried)
    ev = spectrum(hybrid, 0.2, F0, 5e4, follower=True, consistent=consistent, in_plane=False)
    assert ev.real.max() < 1e-8  # no growing mode of the linearised pantograph
    M, C, K, Kg = matrices(hybrid, 0.2, F0, 5e4, consistent, in_plane=False)
    assert step_radius(M, C, K, Kg, 1e-3, -0.05, implicit=True) <= 1.0 + 1e-9
    assert step_radius(M, C, K, Kg, 1e-3, -0.05, implicit=False) > 1.001  # grows: the explicit coupling


@pytest.mark.parametrize("consistent", [False, True])
def test_the_in_plane_follower_term_is_two_orders_smaller_and_stable_implicit(hybrid, consistent):
    # the model's normal: a wire along X pushes normal to its axis, so the pitch does not turn it
    ev = spectrum(hybrid, 0.2, F0, 5e4, follower=True, consistent=consistent)
    assert ev.real.max() < 1e-8
    M, C, K, Kg = matrices(hybrid, 0.2, F0, 5e4, consistent)
    Kg3 = matrices(hybrid, 0.2, F0, 5e4, consistent, in_plane=False)[3]
    assert np.abs(Kg).max() < 0.05 * np.abs(Kg3).max()
    assert step_radius(M, C, K, Kg, 1e-3, -0.05, implicit=True) <= 1.0 + 1e-9
    assert step_radius(M, C, K, Kg, 1e-3, -0.05, implicit=False) < 1.0001

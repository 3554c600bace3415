"""The active-set solution of slack droppers and contact is exact and consistent."""

import numpy as np
import pytest

from pcenv.catenary import CatenaryModel
from pcenv.catenary.analysis import StaticSolver
from pcenv.config import load_catenary
from pcenv.errors import SimulationError
from pcenv.numerics.active_set import solve_active_set


@pytest.fixture(scope="module")
def model():
    return CatenaryModel(load_catenary("en50318", ["mesh.element_length_m=0.5"]))


def test_large_uplift_at_a_dropper_slackens_it_and_balances(model):
    dr = model.geo.droppers[40]
    wp = model.wire_point(dr.x_m)
    force = 1500.0  # far above the dropper's ~86 N preload
    f = np.zeros(model.n_dof)
    f[wp.dofs_v] += force * wp.weights_v
    solver = StaticSolver(model)
    u = solver.solve(f)
    tension = model.dropper_preload_N + model.dropper_k * (model.dropper_B @ u)
    # tension-only: the laws hold exactly at the solution
    slack = tension < 0
    assert slack[40], "the loaded dropper must go slack"
    # equilibrium: K u = f + sum over slack droppers of (P + k s) b  (the correction force)
    corr = model.dropper_B.T @ np.where(slack, tension, 0.0)
    resid = model.K @ u - f - corr
    assert np.abs(resid).max() < 1e-8 * force
    # linear (taut) solution lifts less: slackening softens the line
    u_lin = solver.lu.solve(f)
    assert wp.weights_v @ u[wp.dofs_v] > 1.05 * (wp.weights_v @ u_lin[wp.dofs_v])


def test_small_uplift_is_linear(model):
    wp = model.wire_point(model.params.span_length_m * 5 + 30.0)
    f = np.zeros(model.n_dof)
    f[wp.dofs_v] += 10.0 * wp.weights_v
    solver = StaticSolver(model)
    np.testing.assert_allclose(solver.solve(f), solver.lu.solve(f), rtol=0, atol=1e-14)


def test_scalar_contact_law_closed_form():
    # one contact: s = s_pred - G lam, lam = k (s + o) if s + o > 0
    k, G, o = 5e4, 1e-5, 0.0
    lam, active, _ = solve_active_set(np.array([0.003]), np.array([[G]]), np.array([k]), np.array([o]),
                                      np.array([1.0]), 1.0, np.array([False]))
    assert active[0]
    assert lam[0] == pytest.approx(k * 0.003 / (1 + k * G), rel=1e-12)
    lam, active, _ = solve_active_set(np.array([-0.003]), np.array([[G]]), np.array([k]), np.array([o]),
                                      np.array([1.0]), 1.0, np.array([True]))
    assert not active[0] and lam[0] == 0.0


def test_unsettled_active_set_raises_simulation_error():
    # the first guess (inactive) is wrong, so one iteration cannot settle it
    with pytest.raises(SimulationError, match="did not settle"):
        solve_active_set(np.array([0.003]), np.array([[1e-5]]), np.array([5e4]), np.zeros(1),
                         np.array([1.0]), 1.0, np.zeros(1, dtype=bool), max_iter=1)

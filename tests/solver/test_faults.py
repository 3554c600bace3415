"""A run that goes wrong stops with an error naming the step, the time and the cause."""

import numpy as np
import pytest

from pcenv.config import load_scenario
from pcenv.errors import SimulationError
from pcenv.simulation import build_system
from pcenv.solver.reference import integrate
from tests.conftest import QUICK


def test_non_finite_state_stops_with_step_and_time():
    s = load_scenario("en50318", QUICK)
    system = build_system(s)
    # corrupt the wire geometry beyond x = 40 m: the contact gap becomes NaN there
    system.profile = lambda x: float("nan") if x > 40.0 else 0.0
    with pytest.raises(SimulationError) as exc:
        integrate(system, 1.0, s.solver.dt_s, s.solver.hht_alpha)
    err = exc.value
    # the pantograph starts at 30 m and passes 40 m after 10 m / 69.4 m/s = 0.144 s
    assert err.step is not None and err.time_s == pytest.approx(0.144, abs=0.01)
    assert "step" in str(err) and "t =" in str(err)


def test_diverging_state_is_caught_before_results(monkeypatch):
    s = load_scenario("en50318", QUICK)
    system = build_system(s)
    system.f_const = system.f_const * 1e9  # an absurd uplift throws the pantograph off
    with pytest.raises(SimulationError, match="exceeds 10 m|non-finite"):
        integrate(system, 0.5, s.solver.dt_s, s.solver.hht_alpha)
    assert np.isfinite(system.f_const).all()

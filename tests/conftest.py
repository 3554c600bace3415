"""Shared fixtures: quick settings keep the default suite fast on 2 cores."""

import pytest

from pcenv.config import load_scenario

# Coarser mesh and step than the validated defaults; convergence tests compare them.
QUICK = ["catenary.mesh.element_length_m=0.5", "solver.dt_s=0.001"]


@pytest.fixture(scope="session")
def quick_en50318_250():
    from pcenv.simulation import simulate

    return simulate(load_scenario("en50318", QUICK))

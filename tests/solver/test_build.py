"""The one builder of systems and steppers: the solver that solver.kind names, with its settings;
integrate() resets and records a whole run; the uplift scale reaches the static contact force."""

from __future__ import annotations

import numpy as np
import pytest

from pcenv.config.bundled import load_scenario
from pcenv.errors import ConfigError
from pcenv.solver.build import build_system, make_stepper
from pcenv.solver.modal import ModalStepper
from pcenv.solver.reference import ReferenceStepper

SMALL = ["catenary.n_spans=4", "catenary.mesh.element_length_m=1.0", "start_m=30", "end_m=110",
         "section_m=[60, 100]"]


def _scenario(*extra):
    return load_scenario("en50318", [*SMALL, *extra])


def test_make_stepper_builds_the_named_solver_with_its_settings():
    s = _scenario("solver.cutoff_hz=180", "solver.dropper_window_m=30")
    st = make_stepper(build_system(s), s.solver)
    assert isinstance(st, ModalStepper) and st.cutoff_hz == 180.0 and st.dropper_window_m == 30.0
    assert st.dt_s == s.solver.dt_s == 0.001
    r = _scenario("solver.kind=reference", "solver.max_active_set_iterations=7")
    st = make_stepper(build_system(r), r.solver)
    assert isinstance(st, ReferenceStepper) and st.max_iter == 7 and st.dt_s == 0.0005


def test_make_stepper_refuses_a_step_that_skips_elements():
    s = _scenario("solver.dt_s=0.01", "speed_kmh=400")
    with pytest.raises(ConfigError, match="solver.dt_s"):
        make_stepper(build_system(s), s.solver)


@pytest.mark.parametrize("kind", ["modal", "reference"])
def test_integrate_resets_first_so_every_call_records_the_same_run(kind):
    s = _scenario(f"solver.kind={kind}")
    st = make_stepper(build_system(s), s.solver)
    a = st.integrate(0.2, 2)
    for _ in range(17):  # a half-run state must not leak into the next record
        st.step()
    b = st.integrate(0.2, 2)
    assert a.t_s.size == int(round(0.2 / s.solver.dt_s)) // 2 + 1
    for name in ("t_s", "contact_force_N", "collector_x_m", "support_uplift_m", "collector_accel_xyz_ms2"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_the_uplift_scale_scales_the_static_contact_force():
    s = _scenario()
    base = make_stepper(build_system(s), s.solver)
    scaled = make_stepper(build_system(s, uplift_scale=1.2), s.solver)
    f0, f1 = float(np.sum(base.lam_c)), float(np.sum(scaled.lam_c))
    assert f0 > 50.0
    assert f1 == pytest.approx(1.2 * f0, rel=1e-9)  # at rest the contact carries the uplift

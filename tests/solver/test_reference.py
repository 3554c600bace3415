"""Coupled dynamics with the reference integrator: robust physical checks."""

import numpy as np
import pytest

from pcenv.config import load_scenario
from pcenv.errors import ConfigError
from pcenv.simulation import simulate
from tests.conftest import QUICK


def test_mean_contact_force_equals_static_uplift_at_low_speed():
    s = load_scenario("en50318", QUICK + ["speed_kmh=20", "solver.dt_s=0.005", "end_m=200",
                                          "section_m=[60, 180]", "catenary.mesh.element_length_m=1.0"])
    st = simulate(s).force_stats()
    assert st.mean_N == pytest.approx(120.0, rel=0.01)
    assert st.std_N < 0.05 * 120.0  # quasi-static: the force barely moves
    assert st.loss_pct == 0.0


def test_std_grows_with_speed(quick_en50318_250):
    slow = simulate(load_scenario("en50318", QUICK + ["speed_kmh=150"])).force_stats()
    mid = quick_en50318_250.force_stats()
    assert slow.std_N < mid.std_N
    # and the mean stays at the static uplift within a few percent
    for st in (slow, mid):
        assert st.mean_N == pytest.approx(120.0, rel=0.03)


def test_time_step_convergence(quick_en50318_250):
    fine = simulate(load_scenario("en50318", QUICK + ["solver.dt_s=0.0005"])).force_stats()
    coarse = quick_en50318_250.force_stats()
    assert fine.std_N == pytest.approx(coarse.std_N, rel=0.02)
    assert fine.mean_N == pytest.approx(coarse.mean_N, rel=0.002)


@pytest.mark.slow
def test_mesh_convergence():
    stds = []
    for h in (0.5, 0.25):
        s = load_scenario("en50318", [f"catenary.mesh.element_length_m={h}", "solver.dt_s=0.0005"])
        stds.append(simulate(s).force_stats().std_N)
    assert stds[0] == pytest.approx(stds[1], rel=0.02)


def test_same_input_same_result_bit_for_bit(quick_en50318_250):
    again = simulate(load_scenario("en50318", QUICK))
    assert np.array_equal(again.raw.contact_force_N, quick_en50318_250.raw.contact_force_N)
    assert np.array_equal(again.raw.support_uplift_m, quick_en50318_250.raw.support_uplift_m)


def test_force_and_uplift_are_finite_and_physical(quick_en50318_250):
    r = quick_en50318_250
    assert np.isfinite(r.raw.contact_force_N).all()
    assert (r.raw.contact_force_N >= 0).all()  # unilateral contact
    assert r.raw.contact_force_N[0, 0] == pytest.approx(120.0, rel=1e-9)  # static start
    assert 0.0 < r.uplift_max_mm() < 200.0


def test_two_pantographs_each_carry_the_static_uplift():
    s = load_scenario("en50318", QUICK + ["pantograph_offsets_m=[0, 100]", "start_m=130",
                                          "section_m=[240, 360]", "end_m=570"])
    r = simulate(s)
    front, rear = r.force_stats(0), r.force_stats(1)
    assert front.mean_N == pytest.approx(120, rel=0.03)
    assert rear.mean_N == pytest.approx(120, rel=0.03)
    # the rear pantograph runs on a wire the front one has set moving: it sees a different force
    assert abs(rear.std_N - front.std_N) > 0.01 * front.std_N


def test_too_large_time_step_is_refused_before_the_run():
    s = load_scenario("en50318", QUICK + ["solver.dt_s=0.01"])
    with pytest.raises(ConfigError) as exc:
        simulate(s)
    assert exc.value.path == "solver.dt_s"


def test_speed_at_wave_speed_is_refused():
    with pytest.raises(ConfigError) as exc:
        load_scenario("en50318", ["speed_kmh=430"])
    assert exc.value.path == "speed_kmh"


def test_kicked_pantograph_settles_back_to_its_static_force():
    from pcenv.simulation import build_system
    from pcenv.solver.reference import ReferenceStepper

    s = load_scenario("en50318", QUICK + ["catenary.mesh.element_length_m=1.0", "speed_kmh=1"])
    system = build_system(s)
    st = ReferenceStepper(system, 0.005, s.solver.hht_alpha)
    head = system.collectors[0].dof_offset
    st.v[head] = 0.3  # kick the head upwards at 0.3 m/s
    forces = []
    for _ in range(3000):  # 15 s
        st.step()
        forces.append(st.lam_c[0])
    forces = np.array(forces)
    assert forces.max() > 150.0  # the kick really moved the contact force
    assert abs(forces[-200:].mean() - 120.0) < 0.6  # back at the static uplift (0.5 %)
    assert np.ptp(forces[-200:]) < 0.03 * np.ptp(forces[:200])  # and the oscillation has died down

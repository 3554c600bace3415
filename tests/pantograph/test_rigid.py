"""The rigid two-strip pantograph: closed forms and its coupling to the line."""

from dataclasses import replace

import numpy as np
import pytest

from pcenv.config import load_pantograph, load_scenario
from pcenv.pantograph import build_pantograph
from pcenv.simulation import simulate
from pcenv.solver.system import SLIP_REG_M_S
from tests.conftest import QUICK


@pytest.fixture(scope="module")
def rigid():
    return build_pantograph(load_pantograph("rigid"))


def test_strip_roll_frequency_closed_form(rigid):
    p = rigid.params
    f_roll = np.sqrt(p.suspension_stiffness_N_m * p.suspension_half_track_m**2 / p.strip_roll_inertia_kg_m2) / (2 * np.pi)
    f = rigid.free_frequencies_hz()
    # roll is decoupled from bounce: the two strips give the same roll frequency twice
    assert np.sum(np.isclose(f, f_roll, rtol=1e-9)) == 2


def test_longitudinal_and_lateral_sway_closed_form():
    # each strip on its guidance along X and Z: sqrt(k / m), once per strip, decoupled from the rest
    p = replace(load_pantograph("rigid"), longitudinal_stiffness_N_m=15000.0, lateral_stiffness_N_m=30000.0)
    f = build_pantograph(p).free_frequencies_hz()
    for k in (15000.0, 30000.0):
        f_sway = np.sqrt(k / p.strip_mass_kg) / (2 * np.pi)
        assert np.sum(np.isclose(f, f_sway, rtol=1e-9)) == 2


def test_strip_surface_moves_with_the_strip_translations(rigid):
    q = np.zeros(rigid.n_dof)
    q[[2, 3, 6, 7]] = [0.001, 0.002, 0.003, 0.004]  # x, z of the front strip, then of the rear one
    for j, (x, z) in enumerate([(0.001, 0.002), (0.003, 0.004)]):
        g = rigid.contact_geometry(j, 0.2)
        assert g.rows @ q == pytest.approx([x, 0.0, z])
        np.testing.assert_array_equal(g.normal, [0.0, 1.0, 0.0])
        np.testing.assert_array_equal(rigid.sensor_rows(j), rigid.contact_geometry(j, 0.0).rows)


def test_contact_row_follows_the_lateral_position(rigid):
    q = np.zeros(rigid.n_dof)
    q[1] = 0.01  # front strip rolls by 10 mrad
    assert rigid.contact_row(0, 0.3) @ q == pytest.approx(0.003)
    assert rigid.contact_row(0, -0.3) @ q == pytest.approx(-0.003)
    assert rigid.contact_row(1, 0.3) @ q == 0.0


def test_head_mass_and_stiffness_match_the_three_mass_set(rigid):
    # the rigid model distributes the DSA380 head over two strips: the same total mass and stiffness
    dsa = load_pantograph("dsa380")
    p = rigid.params
    assert 2 * p.strip_mass_kg == pytest.approx(dsa.masses_kg[0])
    assert 2 * p.suspension_stiffness_N_m == pytest.approx(dsa.stiffness_N_m[0])
    assert p.frame_masses_kg == dsa.masses_kg[1:]


def test_two_strips_share_the_uplift_on_the_line():
    s = load_scenario("en50318", QUICK + ["pantograph=rigid", "end_m=400"])
    r = simulate(s)
    uplift = 70.0 + 0.00095 * 250**2 + 0.0017 * 250 - 0.2
    total = r.force_stats(0)
    assert total.mean_N == pytest.approx(uplift, rel=0.03)
    front, rear = r.force_stats(0, 0), r.force_stats(0, 1)
    assert front.mean_N + rear.mean_N == pytest.approx(total.mean_N, rel=1e-9)
    assert front.mean_N == pytest.approx(uplift / 2, rel=0.1)
    # each strip fluctuates less than the total but more than half of it: besides moving together
    # the strips also move against each other (an antiphase mode, undamped in the DSA380 head set)
    for st in (front, rear):
        assert total.std_N / 2 < st.std_N < total.std_N
    summary = r.summary()
    assert len(summary["pantographs"][0]["collectors"]) == 2


def test_friction_gives_a_longitudinal_force_on_the_3d_line():
    s = load_scenario("seed-350-dsa380", QUICK + ["pantograph=rigid", "end_m=200", "section_m=[100, 180]",
                                                  "pantograph.contact_normal=undeformed"])
    r = simulate(s)
    fx, fy, fz = (r.force_component_N(0, k) for k in range(3))
    mu = s.pantograph.friction_coefficient
    assert mu > 0
    # flat rigid strips, the undeformed normal: vertical, and they slide along X at the train speed (their own
    # and the wire's axial rates, a few cm/s, move the factor by under 1e-13); the regularised
    # Coulomb law gives mu V / sqrt(V^2 + reg^2) of the normal force, 1 - 5.3e-11 here
    v = s.speed_kmh / 3.6
    np.testing.assert_allclose(fx, mu * fy * v / np.hypot(v, SLIP_REG_M_S), rtol=1e-12)
    assert np.abs(fx / np.where(fy > 0, fy, 1.0) - mu)[fy > 0].max() > 1e-12  # the law, not a bare mu
    assert np.all(fz == 0.0)
    summary = r.summary()["pantographs"][0]
    assert summary["force_x"]["mean_N"] == pytest.approx(mu * summary["total"]["mean_N"], rel=1e-9)
    assert summary["force_z"] is None
    # the strips now move along X on their guidance, driven by friction; nothing drives Z
    ax = r.raw.collector_accel_xyz_ms2[:, :, 0]
    assert np.all(ax.std(axis=0) > 0.1)
    assert np.all(r.raw.collector_accel_xyz_ms2[:, :, 2] == 0.0)

"""The rigid-flexible pantograph: strip modes, line-to-surface contact, the stiff-strip limit."""

import numpy as np
import pytest

from pcenv.config import load_pantograph, load_scenario
from pcenv.pantograph import build_pantograph
from pcenv.pantograph.strip import TABLE2_HZ
from pcenv.simulation import simulate
from pcenv.solver.build import build_system
from pcenv.solver.reference import integrate
from tests.conftest import QUICK


@pytest.fixture(scope="module")
def hybrid():
    return build_pantograph(load_pantograph("hybrid"))


def test_strip_frequencies_on_the_pantograph_match_table_2(hybrid):
    np.testing.assert_allclose(hybrid.strip_frequencies_hz(5), TABLE2_HZ, rtol=0.05)


def test_same_frame_and_strip_mass_as_the_rigid_model(hybrid):
    rigid = load_pantograph("rigid")
    assert hybrid.collector_mass_kg == pytest.approx([rigid.strip_mass_kg] * 2, rel=1e-4)
    assert hybrid.params.frame_masses_kg == rigid.frame_masses_kg
    np.testing.assert_allclose(hybrid.collector_offsets_m, [0.3, -0.3])


def test_normal_is_vertical_on_the_flat_and_tilts_outwards_on_the_horns(hybrid):
    flat = hybrid.contact_geometry(0, 0.3)
    np.testing.assert_allclose(flat.normal, [0, 1, 0], atol=1e-12)
    assert flat.height_m == pytest.approx(0.0, abs=1e-12)
    for z in (0.8, -0.8):
        horn = hybrid.contact_geometry(0, z)
        assert np.sign(horn.normal[2]) == np.sign(z) and abs(horn.normal[2]) > 0.1
        assert horn.height_m < 0  # the horn drops away
        assert np.linalg.norm(horn.normal) == pytest.approx(1.0)


def test_the_surface_is_linear_between_its_grid_points_and_continuous_across_them(hybrid):
    """The rows are computed on a 10 um grid and interpolated between (snapped to the grid, the gap
    jumped at every grid line and the force was not the penalty potential's gradient)."""
    q = np.random.default_rng(0).normal(scale=1e-3, size=hybrid.n_dof)
    z0, h = 0.51230, 1e-5  # a grid point on the horn's side, where the rows change fastest

    def point(z):
        rows, n0, dN, height = hybrid.surface_point(0, z)
        return np.concatenate([rows.ravel(), n0, dN.ravel(), [height]])

    a, b = point(z0), point(z0 + h)
    assert np.abs(b - a).max() > 1e-8  # the surface does change over one grid step
    mid = point(z0 + 0.3 * h)
    n_rows = 3 * hybrid.n_dof
    np.testing.assert_allclose(mid[:n_rows], (a + 0.3 * (b - a))[:n_rows], rtol=0, atol=1e-15)  # a + s (b - a)
    for z in (z0, z0 + h):  # no jump at a grid point
        np.testing.assert_allclose(point(z - 1e-10), point(z + 1e-10), rtol=1e-8, atol=1e-12)
    g = [hybrid.contact_geometry(0, z, q) for z in (z0 - 1e-10, z0 + 1e-10)]
    np.testing.assert_allclose(g[0].normal, g[1].normal, rtol=0, atol=1e-10)
    # the modal kernel's tables still sample the nearest grid point
    rows_t = hybrid.table_point(0, z0 + 0.3 * h)[0]
    np.testing.assert_array_equal(rows_t, hybrid.surface_point(0, z0)[0])


def test_static_contact_force_is_the_uplift_share_along_the_normal():
    # the wire rides on the horn at the supports when the stagger exceeds the flat half-length
    s = load_scenario("seed-350-rigid", QUICK + ["pantograph=hybrid", "catenary.stagger_m=0.8",
                                                 "start_m=100", "end_m=200", "section_m=[120, 180]"])
    system = build_system(s)
    hist = integrate(system, s.solver.dt_s, s.solver.dt_s, s.solver.hht_alpha)
    uplift = system.pantographs[0].uplift_N(350.0)
    f = hist.contact_force_xyz_N[0]  # t = 0, both strips; friction adds mu F_n along X
    u0 = system.initial_state()  # the normal where the (laterally deflected) wire meets the horn
    n = [system.contact_geometry(c, system.collector_x(c, 0.0), u0).normal for c in system.collectors]
    for j in range(2):
        lam = uplift / 2
        mu = s.pantograph.friction_coefficient
        np.testing.assert_allclose(f[j], lam * n[j] + [mu * lam, 0, 0], rtol=1e-9)
        assert abs(f[j, 2]) > 0.1 * abs(f[j, 1])  # on the horn part of the force turns into Z


def test_very_stiff_strips_approach_the_rigid_model():
    stiff = ["pantograph.strip.central.material.E_Pa=7.0e13", "pantograph.strip.horn.material.E_Pa=7.0e13",
             "pantograph.strip.central.material.G_Pa=2.6e13", "pantograph.strip.horn.material.G_Pa=2.6e13"]
    base = QUICK + ["speed_kmh=300", "end_m=400"]
    hyb = simulate(load_scenario("en50318", base + ["pantograph=hybrid"] + stiff)).force_stats()
    rig = simulate(load_scenario("en50318", base + ["pantograph=rigid"])).force_stats()
    for key in ("mean_N", "std_N", "max_N", "min_N"):
        assert getattr(hyb, key) == pytest.approx(getattr(rig, key), rel=0.05), key


def test_building_the_hybrid_pantograph_twice_gives_the_same_model():
    """The strip's modes come from a fixed start vector: two builds in one process agree bit for
    bit (ARPACK's own random start made them differ, which broke the replay of a pickled env)."""
    from pcenv.config.bundled import load_pantograph
    from pcenv.pantograph import build_pantograph

    p = load_pantograph("hybrid")
    a, b = build_pantograph(p), build_pantograph(p)
    for x, y in ((a.mass, b.mass), (a.stiffness, b.stiffness), (a.damping, b.damping),
                 (a.contact_geometry(0, 0.3).rows, b.contact_geometry(0, 0.3).rows)):
        assert np.array_equal(x, y)

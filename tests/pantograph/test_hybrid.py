"""The rigid-flexible pantograph: strip modes, line-to-surface contact, the stiff-strip limit, contacts across
the strips' width (both heads)."""

import dataclasses

import numpy as np
import pytest

from pcenv.config import load_pantograph, load_scenario
from pcenv.pantograph import build_pantograph
from pcenv.pantograph.strip import TABLE2_HZ
from pcenv.simulation import simulate
from pcenv.solver.build import build_system
from pcenv.solver.reference import integrate
from tests.conftest import QUICK


SEED_SHORT = QUICK + ["start_m=110", "end_m=125", "section_m=[111, 124]"]


@pytest.fixture(scope="module")
def hybrid():
    return build_pantograph(load_pantograph("hybrid"))


def test_strip_frequencies_on_the_pantograph_match_table_2(hybrid):
    np.testing.assert_allclose(hybrid.strip_frequencies_hz(5), TABLE2_HZ, rtol=0.05)


def test_same_frame_and_strip_mass_as_the_rigid_model(hybrid):
    rigid = load_pantograph("rigid")
    n = hybrid.params.contact_width_points  # contacts per strip (the bundled file: 2 across the width)
    assert hybrid.collector_mass_kg.reshape(2, n).sum(axis=1) == pytest.approx([rigid.strip_mass_kg] * 2, rel=1e-4)
    assert hybrid.params.frame_masses_kg == rigid.frame_masses_kg
    np.testing.assert_allclose(hybrid.collector_offsets_m.reshape(2, n).mean(axis=1), [0.3, -0.3])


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
    shares = system.pantographs[0].static_shares()  # two strips, each its contacts across the width
    for j in range(len(system.collectors)):
        lam = uplift * shares[j]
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


def _wide(n: int):
    return build_pantograph(dataclasses.replace(load_pantograph("hybrid"), contact_width_points=n))


@pytest.mark.parametrize("n", [2, 3])
def test_contacts_across_the_width_integrate_a_uniform_penalty(n):
    """n Gauss points across each strip's 40 mm: their stiffnesses sum to the strip's k_c and, for a
    twist (pitch) of the strip, they give no net force and the rotational stiffness of a penalty spread
    evenly over the width, k_c w^2 / 12 (exact for n >= 2)."""
    pg, one = _wide(n), _wide(1)
    w, kc = pg.params.contact_width_m, pg.contact_stiffness_N_m
    assert pg.n_collectors == 2 * n and [pg.strip_of(j) for j in range(2 * n)] == [j // n for j in range(2 * n)]
    off = pg.collector_offsets_m.reshape(2, n)
    np.testing.assert_allclose(off.mean(axis=1), one.collector_offsets_m, rtol=0, atol=1e-15)
    assert np.all(np.abs(off - off.mean(axis=1, keepdims=True)) < w / 2)
    k = np.array([pg.collector_stiffness_N_m(j) for j in range(2 * n)]).reshape(2, n)
    np.testing.assert_allclose(k.sum(axis=1), kc, rtol=1e-14)
    assert pg.static_shares().sum() == pytest.approx(1.0, rel=1e-14)
    np.testing.assert_allclose(pg.collector_mass_kg.reshape(2, n).sum(axis=1), one.collector_mass_kg, rtol=1e-14)
    rng = np.random.default_rng(3)
    for z in (0.0, 0.31, -0.52):
        q = rng.standard_normal(pg.n_dof)
        centre = one.contact_geometry(0, z).rows[1] @ q
        twist = pg.strip.surface(z).twist @ q[:pg._m]
        d = np.array([pg.contact_geometry(j, z).rows[1] @ q - centre for j in range(n)])  # front strip's points
        np.testing.assert_allclose(d, (off[0] - 0.3) * twist, rtol=1e-12, atol=1e-15)  # y + x_off rz
        assert abs(k[0] @ d) <= 1e-12 * kc * abs(twist) * w
        assert (k[0] @ d**2) == pytest.approx(kc * w**2 / 12 * twist**2, rel=1e-12)
    # the accelerometer stays at each strip's centre
    for j in range(2 * n):
        np.testing.assert_array_equal(pg.sensor_rows(j), one.sensor_rows(pg.strip_of(j)))


def test_width_contacts_are_reported_per_strip():
    """Two contacts per strip in the step, one column per strip in the result: at rest each strip
    carries half the uplift (both solvers' first record)."""
    base = SEED_SHORT + ["pantograph.contact_width_points=2"]
    for kind in ("reference", "modal"):
        r = simulate(load_scenario("seed-350-hybrid", base + [f"solver.kind={kind}"]))
        assert r.collector_of == [(0, 0), (0, 1)] and r.raw.contact_force_N.shape[1] == 2
        uplift = build_system(r.scenario).pantographs[0].uplift_N(350.0)
        np.testing.assert_allclose(r.raw.contact_force_N[0], [uplift / 2] * 2, rtol=1e-9)
        np.testing.assert_allclose(r.raw.collector_x_m[0], [110.3, 109.7], rtol=1e-12)


def test_the_rigid_strips_take_contacts_across_the_width_too():
    """The same points on the rigid head (pantograph.contact_width_points): a rigid strip does not
    pitch, so each point moves as its strip's centre line; their stiffnesses sum to k_c."""
    rigid = load_pantograph("rigid")
    one = build_pantograph(rigid)
    pg = build_pantograph(dataclasses.replace(rigid, contact_width_points=2))
    assert pg.n_collectors == 4 and pg.static_shares() == pytest.approx([0.25] * 4, rel=1e-15)
    np.testing.assert_allclose(pg.collector_offsets_m.reshape(2, 2).mean(axis=1), one.collector_offsets_m, atol=1e-15)
    assert pg.collector_stiffness_N_m(0) + pg.collector_stiffness_N_m(1) == pytest.approx(one.contact_stiffness_N_m)
    for j in range(4):
        np.testing.assert_array_equal(pg.contact_geometry(j, 0.4).rows, one.contact_geometry(j // 2, 0.4).rows)
        np.testing.assert_array_equal(pg.surface_point(j, 0.4)[2], one.surface_point(j // 2, 0.4)[2])

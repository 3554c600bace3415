"""The contact along the deformed strip (pantograph.contact_normal: deformed) and friction along the
sliding velocity, in the reference solver (closed-form force splits, the sliding direction, energy)
and the modal kernel's geometry (its agreement with the reference: tests/solver/modal/test_stepper.py)."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from pcenv.config.bundled import load_scenario
from pcenv.simulation import build_system
from pcenv.solver.modal import ModalStepper
from pcenv.solver.reference import ReferenceStepper
from pcenv.solver.system import _in_plane

# en50318 made 3D (stagger and lateral wire DOFs) and coarse, so the wire meets the strips off-centre
LINE_3D = ["catenary.mesh.element_length_m=1.0", "catenary.stagger_m=0.2", "catenary.mesh.lateral=true",
           "start_m=45", "solver.kind=reference"]
THETA = 0.01  # rad
# the energy tests' case: no friction, no damping; the pantograph kicked with 4.45 mJ
CONSERVATIVE = ["pantograph.friction_coefficient=0", "pantograph.strip_damping_ratio=0",
                "pantograph.frame_damping_Ns_m=[0, 0]", "catenary.damping.alpha_1_s=0", "catenary.damping.beta_s=0"]
KICK_J = 0.5 * 3.56 * 0.05**2


def _system(pantograph, normal="deformed", extra=()):
    # one contact per strip, as these tests were written (the width's own contacts: WIDE below)
    s = load_scenario("en50318", LINE_3D + [f"pantograph={pantograph}", f"pantograph.contact_normal={normal}",
                                            "pantograph.contact_width_points=1", *extra])
    return build_system(s)


def _rolled_state(sy, pantograph):
    """The static state with strip 0 rolled rigidly by THETA (+ raises its +Z end)."""
    u = sy.initial_state()
    c = sy.collectors[0]
    pg = sy.pantographs[0]
    q = np.zeros(c.n_dof)
    if pantograph == "rigid":
        q[1] = THETA
    else:  # the mounts at z = -d and +d move by -d theta and +d theta: a rigid roll of the strip
        d = pg.strip.params.mount.half_spacing_m
        q[pg.strip.interface_index(0, "y")] = -d * THETA
        q[pg.strip.interface_index(1, "y")] = d * THETA
    u[c.dof_offset:c.dof_offset + c.n_dof] += q
    return u


@pytest.mark.parametrize("pantograph", ["rigid", "hybrid"])
def test_a_rolled_strip_splits_the_normal_force_by_its_angle(pantograph):
    sy = _system(pantograph)
    u = _rolled_state(sy, pantograph)
    c = sy.collectors[0]
    x = sy.collector_x(c, 0.0)
    n = sy.contact_geometry(c, x, u).normal
    # the surface y = y0 + z theta has the normal (0, 1, -theta)/norm: F_z / F_y = -theta, no X part
    np.testing.assert_allclose(n, np.array([0.0, 1.0, -THETA]) / np.hypot(1.0, THETA), atol=1e-9)
    dofs, w, _ = sy.contact_vector(0, x, u)
    wp = sy.catenary.wire_point(x)
    on_w = np.isin(dofs, wp.dofs_w)
    # the force -lam b pushes the wire sideways by lam n_z through its lateral DOFs
    np.testing.assert_allclose(np.sort(w[on_w]), np.sort(-n[2] * wp.weights_w), rtol=1e-12)
    # with the undeformed normal the same state keeps the force vertical
    sy0 = _system(pantograph, "undeformed")
    np.testing.assert_array_equal(sy0.contact_geometry(sy0.collectors[0], x, u).normal, [0.0, 1.0, 0.0])


def test_a_pitched_strip_does_not_turn_the_force_of_a_wire_along_x():
    # a cylinder's contact force is normal to its axis: the strip's pitch (twist about Z) tilts its
    # surface normal in X but leaves the force in the Y-Z plane
    sy = _system("hybrid")
    u = sy.initial_state()
    c = sy.collectors[0]
    pg = sy.pantographs[0]
    for mount in (0, 1):
        u[c.dof_offset + pg.strip.interface_index(mount, "rz")] += 0.05
    x = sy.collector_x(c, 0.0)
    q = u[c.dof_offset:c.dof_offset + c.n_dof]
    surface = pg.contact_geometry(0, float(sy.catenary.geo.stagger_m(x)), q).normal
    assert abs(surface[0]) > 0.04  # the surface itself is pitched
    assert sy.contact_geometry(c, x, u).normal[0] == 0.0


def test_friction_follows_the_relative_sliding_velocity():
    sy = _system("rigid", extra=["pantograph.friction_coefficient=0.2"])
    sy.set_speed(36.0)  # 10 m/s
    u = sy.initial_state()
    c = sy.collectors[0]
    x = sy.collector_x(c, 0.0)
    wp = sy.catenary.wire_point(x)
    v = np.zeros(sy.n_dof)
    v[wp.dofs_w] = 1.0  # the wire sweeps sideways (at x: its interpolation of these DOFs)
    w_dot = wp.weights_w @ v[wp.dofs_w]
    assert abs(w_dot) > 0.5
    e = sy.sliding_direction(0, x, u, v)
    np.testing.assert_allclose(e, np.array([10.0, 0.0, -w_dot]) / np.hypot(10.0, w_dot), atol=1e-8)
    v[:] = 0.0
    v[c.dof_offset + 3] = -2.0  # the strip slides sideways at -2 m/s
    e = sy.sliding_direction(0, x, u, v)
    np.testing.assert_allclose(e, np.array([10.0, 0.0, -2.0]) / np.hypot(10.0, 2.0), atol=1e-8)
    # the friction row: backward on the strip's X and Z, forward on the wire's lateral DOFs
    dofs, w = sy.sliding_vector(0, x, u, v)
    np.testing.assert_allclose(w[dofs == c.dof_offset + 2], e[0])
    np.testing.assert_allclose(w[dofs == c.dof_offset + 3], e[2])
    np.testing.assert_allclose(np.sort(w[np.isin(dofs, wp.dofs_w)]), np.sort(-e[2] * wp.weights_w))


@pytest.mark.parametrize("pantograph, normal", [("hybrid", "undeformed"), ("hybrid", "deformed"),
                                                ("rigid", "deformed")])
def test_the_modal_kernel_slides_along_the_relative_velocity_as_the_reference(pantograph, normal):
    """The modal kernel's friction direction and row against the reference's, in a state where
    the wire moves along all three axes (random modal velocities) and the strip too: the same
    direction (the wire's velocity at the point from its modes, the strip's rows, the train
    speed, the tangent plane of the normal, deformed in a rolled state), the same row (to the
    kernel's surface tables, linear across the strip)."""
    from pcenv.solver.modal import contact as mc
    from pcenv.solver.modal import kernel as kern

    sy = _system(pantograph, normal, ["catenary.mesh.axial=true", "pantograph.friction_coefficient=0.2"])
    sy.set_speed(36.0)  # 10 m/s: the wire's and strip's velocities below turn the direction visibly
    st = ModalStepper(sy, 1e-3, cutoff_hz=80.0)
    u = sy.initial_state()
    if normal == "deformed":  # rolled by -THETA, which presses the wire's side of the strip harder
        u = 2.0 * u - _rolled_state(sy, pantograph)
    n_cat = sy.catenary.n_dof
    nm, npan = st.model.n_modes, sy.n_dof - n_cat
    rng = np.random.default_rng(3)
    qd = rng.normal(size=nm) * 0.05
    pd = rng.normal(size=npan) * 0.5
    # (the few axial modes below the cut-off: scaled so that the wire's axial rate is 0.5 m/s)
    wp = sy.catenary.wire_point(sy.collector_x(sy.collectors[0], 0.0))
    ax = slice(st._mod.type_m0[4], st._mod.type_m0[4] + st._mod.type_width[4])
    st._st.qd[:] = qd
    qd[ax] *= 0.5 / abs(wp.weights_u @ st.catenary_value(wp.dofs_u, 1))
    st._st.qd[:] = qd
    wk = st._wk
    c = sy.collectors[0]
    x = sy.collector_x(c, 0.0)
    assert np.all(u[wp.dofs_w] == 0.0)  # the kernel's state below has no wire displacement: the same point
    # the penetration in state u (the reference's h = r - penetration), as the kernel's contact force
    lam = 0.0
    if normal == "deformed":
        q = u[c.dof_offset:c.dof_offset + c.n_dof]
        geo0 = _in_plane(sy.pantographs[0].contact_geometry(c.index, sy._lateral(c, x, u, wp), q))
        d, w, off = sy._approach(0, geo0, x, wp, u)
        lam = c.k_c * float(w @ u[d] + off)
        assert lam > 0.0
    ne, off, e, xi, h_c, code = kern.geometry(0, x, np.zeros(nm), u[n_cat:], True, lam, st._cat, st._mod, st._col,
                                              wk.ent_node[0], wk.ent_type[0], wk.ent_w[0], wk.prow_all[0], wk.rows,
                                              wk.normal, wk.dn, np.full(5, -2.0))
    assert code == 0
    slide = np.zeros(3)
    live = np.ones_like(st._st.live)  # every block moving (qd above)
    mc.sliding_direction(0, e, xi, sy.speed_m_s, qd, pd, live, st._cat, st._mod, st._col, wk.rows, wk.normal, slide)
    v = np.zeros(sy.n_dof)
    for dofs in (wp.dofs_u, wp.dofs_v, wp.dofs_w):
        v[dofs] = st.catenary_value(dofs, 1)
    v[n_cat:] = pd
    assert abs(wp.weights_u @ v[wp.dofs_u]) == pytest.approx(0.5)  # the wire's axial rate counts (m/s)
    ref = sy.sliding_direction(0, x, u, v)
    # (the kernel's strip rows are its surface table's, linear across the strip: up to 1e-4 relative)
    np.testing.assert_allclose(slide, ref, atol=1e-6)
    assert abs(ref[2]) > 5e-3  # it slides sideways
    if normal == "deformed":
        assert abs(ref[1]) > 1e-5  # the tilted tangent plane takes a vertical part
    # the row g: e . rows on the strip, -e on the wire's point, as the reference's sliding vector
    grow, g_node, g_type, g_w = np.zeros(wk.grow.shape[1]), np.zeros(10, np.int64), np.zeros(10, np.int64), np.zeros(10)
    ng = mc.friction_row(0, e, xi, slide, st._cat, st._col, wk.rows, grow, g_node, g_type, g_w, True, True)
    dofs, w = sy.sliding_vector(0, x, u, v)
    got = {int(st._cat.node_dof[g_node[i], g_type[i]]): g_w[i] for i in range(ng)}
    got.update({c.dof_offset + i: grow[i] for i in range(c.n_dof) if grow[i] != 0.0})
    want = {int(d): float(wi) for d, wi in zip(dofs, w)}
    assert set(got) == set(want)
    for d in want:
        assert got[d] == pytest.approx(want[d], rel=1e-4, abs=1e-6)


def _energy_drift(normal: str, dt_s: float, duration_s: float = 0.2, extra=()) -> tuple[float, float]:
    """Max |E(t) - E(0)| and the perturbation's energy for the undamped, frictionless line at rest
    with the pantograph's DOFs kicked (random velocities, 4.45 mJ), trapezoidal rule (alpha = 0)."""
    sy = _system("hybrid", normal, (*CONSERVATIVE, *extra))
    sy.set_speed(0.0)  # a standing contact: the system is autonomous, its energy a constant
    st = ReferenceStepper(sy, dt_s, 0.0)
    n_cat = sy.catenary.n_dof
    v = np.zeros(sy.n_dof)
    v[n_cat:] = np.random.default_rng(0).normal(size=sy.n_dof - n_cat)
    kick = KICK_J
    v *= np.sqrt(kick / (0.5 * v @ (sy.M @ v)))
    st.v = v
    st.a = spla.spsolve(sy.M.tocsc(), sy.f_const - sy.K @ st.u + st.fnl)  # consistent with the kick

    def energy():
        u, v = st.u, st.v
        e = 0.5 * v @ (sy.M @ v) + 0.5 * u @ (sy.K @ u) - sy.f_const @ u
        for j, c in enumerate(sy.collectors):
            d, w, off = sy.contact_vector(j, sy.collector_x(c, st.t_s), u)
            e += 0.5 * c.k_c * max(w @ u[d] + off, 0.0) ** 2
        return e

    e0 = energy()
    drift = 0.0
    for _ in range(int(round(duration_s / dt_s))):
        st.step()
        assert st.slack_droppers == 0 and st.lam_c.min() > 0  # no switch of the piecewise laws
        drift = max(drift, abs(energy() - e0))
    return drift, kick


def test_the_follower_contact_conserves_energy_to_second_order_and_the_undeformed_normal_does_not():
    drift, kick = _energy_drift("deformed", 1e-3)
    drift_half, _ = _energy_drift("deformed", 5e-4)
    assert drift < 2e-6 * kick  # measured 7.5e-7 of the kick (4.8e-5 at every step while the surface
    # rows were snapped to their 10 um grid, the gap jumping by the slope times up to 5 um)
    assert 3.0 < drift / drift_half < 5.0  # the trapezoidal rule's order 2; measured 3.8
    # the undeformed normal's force is not the gradient of its gap when the point slides over the
    # bent strip (the gap changes by the slope times the slide)
    drift0, _ = _energy_drift("undeformed", 1e-3)
    assert drift0 > 100 * drift


def _modal_energy_drift(normal: str, dt_s: float, duration_s: float = 0.2, extra=()) -> float:
    """The modal kernel's max |E(t) - E(0)| over the kick's energy, for the same undamped, frictionless
    standing contact as ``_energy_drift``: modes and pantographs by the trapezoidal rule (HHT alpha = 0),
    no quasi-static residual (its compliance would hold energy that the follower rows leave out, by
    design: docs/pantographs.md). E = modal energy + pantographs' energy + the penalty's lam^2 / 2 k_c."""
    sy = _system("hybrid", normal, (*CONSERVATIVE, *extra))
    sy.set_speed(0.0)
    st = ModalStepper(sy, dt_s, 0.0, scheme="hht", residual=False, cutoff_hz=80.0)
    n_cat = sy.catenary.n_dof
    m, k = sy.M.tocsc()[n_cat:, n_cat:].toarray(), sy.K.tocsc()[n_cat:, n_cat:].toarray()
    f, s = sy.f_const[n_cat:], st._st
    v = np.random.default_rng(0).normal(size=sy.n_dof - n_cat)
    kick = KICK_J
    s.pd[:] = v * np.sqrt(kick / (0.5 * v @ (m @ v)))
    s.pdd[:] = np.linalg.solve(m, f - k @ s.p + s.fnl_p)  # consistent with the kick
    omega2, k_c = st.model.omega2, np.array([c.k_c for c in sy.collectors])

    def energy():
        return (0.5 * s.qd @ s.qd + 0.5 * omega2 @ s.q**2 + 0.5 * s.pd @ (m @ s.pd) + 0.5 * s.p @ (k @ s.p)
                - f @ s.p + np.sum(s.lam_c**2 / (2.0 * k_c)))

    e0, drift = energy(), 0.0
    for _ in range(int(round(duration_s / dt_s))):
        st.step()
        assert st.slack_droppers == 0 and st.lam_c.min() > 0  # no switch of the piecewise laws
        drift = max(drift, abs(energy() - e0))
    return drift / kick


def test_the_modal_kernel_with_the_follower_contact_conserves_energy_to_second_order():
    drift = _modal_energy_drift("deformed", 1e-3)
    drift_half = _modal_energy_drift("deformed", 5e-4)
    assert drift < 1e-5  # of the kick; measured 3.0e-6 (3.1e-6 with the modes to 250 Hz)
    assert 3.0 < drift / drift_half < 5.0  # the trapezoidal rule's order 2; measured 3.7
    # the undeformed normal is not conservative over the bent strip, and its drift does not converge
    drift0 = _modal_energy_drift("undeformed", 1e-3)
    assert drift0 > 100 * drift
    assert _modal_energy_drift("undeformed", 5e-4) > 0.5 * drift0


WIDE = ("pantograph.contact_width_points=2",)  # the bundled hybrid's two contacts across each strip


def test_contacts_across_the_width_conserve_energy_to_second_order_in_both_solvers():
    """The follower contact at two points across each strip's width (each its own penalty, its point
    moving with the strip's pitch): the same conservation as with one, in the reference and the modal
    kernel (measured: reference 7.9e-7 of the kick at 1 ms, ratio 3.7; modal 2.9e-6, ratio 3.6; with one
    contact 7.5e-7, 3.8 and 3.0e-6, 3.7)."""
    drift, kick = _energy_drift("deformed", 1e-3, extra=WIDE)
    drift_half, _ = _energy_drift("deformed", 5e-4, extra=WIDE)
    assert drift < 2e-6 * kick
    assert 3.0 < drift / drift_half < 5.0
    m1, m2 = _modal_energy_drift("deformed", 1e-3, extra=WIDE), _modal_energy_drift("deformed", 5e-4, extra=WIDE)
    assert m1 < 1e-5
    assert 3.0 < m1 / m2 < 5.0


@pytest.mark.parametrize("pantograph", ["rigid", "hybrid"])
def test_the_modal_kernel_turns_the_normal_of_a_rolled_strip_as_the_reference(pantograph):
    """The modal kernel's contact geometry in a rolled state: the closed-form normal, as the
    reference's; the undeformed normal stays vertical there."""
    from pcenv.solver.modal import kernel as kern

    out = {}
    for normal in ("deformed", "undeformed"):
        sy = _system(pantograph, normal)
        st = ModalStepper(sy, 1e-3, cutoff_hz=80.0)
        u = _rolled_state(sy, pantograph)
        n_cat = sy.catenary.n_dof
        p = u[n_cat:]
        wk = st._wk
        c = sy.collectors[0]
        x = sy.collector_x(c, 0.0)
        nm = st.model.n_modes
        code = kern.geometry(0, x, np.zeros(nm), p, True, 0.0, st._cat, st._mod, st._col, wk.ent_node[0],
                             wk.ent_type[0], wk.ent_w[0], wk.prow_all[0], wk.rows, wk.normal, wk.dn,
                             np.full(5, -2.0))[-1]
        assert code == 0
        out[normal] = wk.normal.copy()
        if normal == "deformed":
            ref = sy.contact_geometry(c, x, u).normal
            np.testing.assert_allclose(out[normal], ref, atol=1e-9)
    np.testing.assert_allclose(out["deformed"], np.array([0.0, 1.0, -THETA]) / np.hypot(1.0, THETA), atol=1e-9)
    np.testing.assert_array_equal(out["undeformed"], [0.0, 1.0, 0.0])


@pytest.mark.parametrize("pantograph", ["hybrid", "rigid"])
def test_on_the_seed_line_the_deformed_normal_gives_z_forces_and_x_is_not_a_fixed_multiple(pantograph):
    from pcenv.simulation import simulate

    short = ["catenary.n_spans=2", "catenary.mesh.element_length_m=1.0", "start_m=10", "end_m=90",
             "section_m=[20, 80]", "solver.dt_s=0.001", "solver.kind=reference", f"pantograph={pantograph}"]
    out = {}
    for normal in ("undeformed", "deformed"):
        r = simulate(load_scenario("seed-350-hybrid", short + [f"pantograph.contact_normal={normal}"]))
        sec = r._in_section(0)
        out[normal] = [r.force_component_N(0, k)[sec] for k in range(3)]
    fx, fy, fz = out["deformed"]
    assert fz.std() > 2.0  # the rolled, bent strip turns the force sideways (N)
    ratio = fx / fy
    assert ratio.max() - ratio.min() > 1e-4  # friction over the normal's vertical part and its direction
    fx0, fy0, fz0 = out["undeformed"]
    assert fz0.std() < 0.1 * fz.std()

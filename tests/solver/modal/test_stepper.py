"""The modal (fast) solver against the reference integrator, and its parts."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.signal import welch

from pcenv.config.bundled import load_scenario
from pcenv.errors import SimulationError
from pcenv.metrics.spectra import third_octave_difference_db
from pcenv.simulation import build_system, simulate
from pcenv.solver import cache as cache_mod
from pcenv.solver.modal import ModalStepper, integrate_modal
from pcenv.solver.modal.basis import compute_modes, eigenvalues_below
from pcenv.solver.modal.model import model_key
from tests.conftest import QUICK

# each solver at its own step (solver.dt_s: null): the reference at 0.5 ms, the modal solver at 1 ms
SEED_QUICK = ["catenary.mesh.element_length_m=0.5", "end_m=260", "section_m=[100, 250]"]
HHT = ["solver.modal_scheme=hht"]  # modes stepped by the reference's own rule


def _pair(name, overrides, modal=()):
    ref = simulate(load_scenario(name, overrides + ["solver.kind=reference"]))
    mod = simulate(load_scenario(name, overrides + ["solver.kind=modal", *modal]))
    return ref, mod


def _psd(res):
    """Welch PSD of the total contact force in 1.024 s segments (the same frequency grid at any step)."""
    dt = float(res.raw.t_s[1] - res.raw.t_s[0])
    return welch(res.raw.contact_force_N.sum(1), fs=1 / dt, nperseg=int(round(1.024 / dt)))


def _band_db(ref, mod, f_max=200.0):
    """Band-averaged (1/3 octave) PSD of the total contact force: modal over reference, in dB,
    in the bands where the reference holds more than 1e-6 of its peak."""
    return third_octave_difference_db(*_psd(ref), *_psd(mod), f_max_hz=f_max)


def _assert_agree(ref, mod):
    r, m = ref.force_stats(), mod.force_stats()
    assert m.mean_N == pytest.approx(r.mean_N, rel=0.005)
    assert m.std_N == pytest.approx(r.std_N, rel=0.02)
    assert m.max_N == pytest.approx(r.max_N, rel=0.05)
    assert m.min_N == pytest.approx(r.min_N, rel=0.05, abs=1.0)
    assert abs(m.loss_pct - r.loss_pct) <= 0.1
    db = _band_db(ref, mod)
    assert db.size >= 10
    assert np.max(np.abs(db)) < 1.0, db  # spectra overlay within 1 dB in every band to 200 Hz


@pytest.mark.parametrize("speed", [250, 300])
def test_modal_agrees_with_reference_on_en50318_at_the_same_step(speed):
    """Modes stepped by the reference's HHT rule at the same 1 ms: what differs is only the
    modal reduction (modes above the cut-off quasi-static, the dropper window)."""
    ref, mod = _pair("en50318", QUICK + [f"speed_kmh={speed}"], HHT)
    _assert_agree(ref, mod)


def test_modal_at_its_own_step_agrees_with_reference_at_its_own_step_on_en50318():
    """The bundled settings: exact modal propagation at 1 ms against the reference at 0.5 ms."""
    ref, mod = _pair("en50318", ["catenary.mesh.element_length_m=0.5", "speed_kmh=300"])
    assert (ref.scenario.solver.dt_s, mod.scenario.solver.dt_s) == (0.0005, 0.001)
    _assert_agree(ref, mod)


def test_modal_agrees_with_reference_on_seed_hybrid():
    """The undeformed normal, friction solved in the step in both: the vertical force and the
    strip-centre accelerations, and friction's X and Z forces. With a vertical normal the Z force
    is friction alone, from the lateral sliding of the vibrating wire and strip (about 0.01 N
    std): it agrees as well (measured: X std +0.44 %, Z std +0.13 %)."""
    ref, mod = _pair("seed-350-hybrid", SEED_QUICK)
    assert (ref.scenario.solver.dt_s, mod.scenario.solver.dt_s) == (0.0005, 0.001)
    _assert_agree(ref, mod)
    # the strip-centre accelerations too (unfiltered peaks within 5 %)
    a_r = np.abs(ref.raw.collector_accel_ms2).max()
    a_m = np.abs(mod.raw.collector_accel_ms2).max()
    assert a_m == pytest.approx(a_r, rel=0.05)
    for axis, floor in ((0, 5.0), (2, 1e-3)):
        f_r = ref.force_component_N(0, axis)[ref._in_section(0)]
        f_m = mod.force_component_N(0, axis)[mod._in_section(0)]
        assert f_r.std() > floor
        assert f_m.std() == pytest.approx(f_r.std(), rel=0.02)


@pytest.mark.parametrize("pantograph,extra", [("hybrid", ()), pytest.param("rigid", (), marks=pytest.mark.slow),
                                               pytest.param("hybrid", ("pantograph.contact_width_points=2",),
                                                            marks=pytest.mark.slow, id="hybrid-width2")])
def test_modal_agrees_with_reference_with_the_deformed_normal(pantograph, extra):
    """The follower contact (the deformed strip's normal, its geometric stiffness in the step) in
    both solvers: the same margins as the undeformed case, and the Z force and the strip-centre
    accelerations too (measured on hybrid: std 0.35 %, worst band 0.57 dB, Z std 0.2 %, peak
    acceleration 2.1 %); also with two contacts across each strip's width."""
    ref, mod = _pair(f"seed-350-{pantograph}", SEED_QUICK + ["pantograph.contact_normal=deformed", *extra])
    _assert_agree(ref, mod)
    fz_r = ref.force_component_N(0, 2)[ref._in_section(0)]
    fz_m = mod.force_component_N(0, 2)[mod._in_section(0)]
    assert fz_r.std() > 5.0  # the Z force is there ...
    assert fz_m.std() == pytest.approx(fz_r.std(), rel=0.02)  # ... and agrees
    assert fz_m.mean() == pytest.approx(fz_r.mean(), abs=0.02 * fz_r.std())
    a_r = np.abs(ref.raw.collector_accel_ms2).max()
    a_m = np.abs(mod.raw.collector_accel_ms2).max()
    assert a_m == pytest.approx(a_r, rel=0.05)


def test_modes_of_a_small_pencil_match_dense_eigh():
    rng = np.random.default_rng(1)
    n = 120
    A = sp.diags([rng.random(n) + 2, -0.5 * np.ones(n - 1), 0.1 * np.ones(n - 3)], [0, 1, 3])
    A = A + sp.triu(A, 1).T
    B = sp.diags([rng.random(n) + 1, 0.1 * np.ones(n - 1)], [0, 1])
    B = B + sp.triu(B, 1).T
    w, V = sla.eigh(A.toarray(), B.toarray())
    lam_max = 1.5
    lam = eigenvalues_below(A, B, lam_max)
    assert np.allclose(lam, w[w <= lam_max], rtol=1e-12, atol=1e-13)
    (blk,) = compute_modes(A, B, np.sqrt(lam_max) / (2 * np.pi))
    assert np.allclose(blk.lam, w[w <= lam_max], rtol=1e-12)
    phi = blk.phi
    assert np.allclose(phi.T @ B @ phi, np.eye(phi.shape[1]), atol=1e-10)
    assert np.allclose(A @ phi, B @ phi * blk.lam, atol=1e-10)


def test_catenary_modes_match_the_generalised_eigenproblem():
    s = load_scenario("en50318", QUICK + ["catenary.n_spans=2", "start_m=10", "end_m=100", "section_m=[20, 90]"])
    cat = build_system(s).catenary
    blocks = compute_modes(cat.K, cat.M, 60.0)
    w = sla.eigh(cat.K.toarray(), cat.M.toarray(), eigvals_only=True)
    ref = w[w <= (2 * np.pi * 60.0) ** 2]
    got = np.sort(np.concatenate([b.lam for b in blocks]))
    assert got.size == ref.size
    assert np.allclose(got, ref, rtol=1e-9)


def test_static_state_is_exact_at_the_contact_with_residual_flexibility():
    """Modes below 100 Hz plus the residual flexibility reproduce the exact static contact point
    (the collector's reference height then equals the reference solver's); modes alone do not."""
    s = load_scenario("en50318", QUICK)
    sy = build_system(s)
    exact = ModalStepper(sy, s.solver.dt_s, cutoff_hz=100.0, residual=True)
    assert exact._y_ref[0] == pytest.approx(sy._y_ref[0], abs=1e-9)
    modes_only = ModalStepper(sy, s.solver.dt_s, cutoff_hz=100.0, residual=False)
    assert abs(modes_only._y_ref[0] - sy._y_ref[0]) > 1e-5  # > 10 um: the omitted modes matter


def test_cache_key_changes_with_any_parameter_and_entries_are_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("PCENV_CACHE_DIR", str(tmp_path))
    base = QUICK + ["catenary.n_spans=3", "start_m=20", "end_m=150", "section_m=[60, 120]"]
    s = load_scenario("en50318", base)
    sy = build_system(s)
    k1 = model_key(sy.catenary, 200.0, 2.0)
    assert k1 == model_key(build_system(s).catenary, 200.0, 2.0)
    for ov in ("catenary.contact_wire.tension_N=20100", "catenary.dropper.stiffness_N_m=90000",
               "catenary.messenger_wire.mass_per_length_kg_m=1.08", "catenary.steady_arm.vertical_stiffness_N_m=301"):
        other = build_system(load_scenario("en50318", base + [ov])).catenary
        assert model_key(other, 200.0, 2.0) != k1, ov
    assert model_key(sy.catenary, 150.0, 2.0) != k1
    st1 = ModalStepper(sy, s.solver.dt_s)
    assert not st1.cache_hit
    files = list((tmp_path / "modal").glob("*.npz"))
    assert len(files) == 1
    st2 = ModalStepper(build_system(s), s.solver.dt_s)
    assert st2.cache_hit
    assert np.array_equal(st1.model.omega2, st2.model.omega2)
    files[0].write_bytes(b"not a zip file")  # a damaged entry is rebuilt, not used
    st3 = ModalStepper(build_system(s), s.solver.dt_s)
    assert not st3.cache_hit and np.array_equal(st3.model.omega2, st1.model.omega2)
    monkeypatch.setenv("PCENV_CACHE_DIR", str(tmp_path / "other"))
    assert cache_mod.cache_dir() == tmp_path / "other"


def test_same_run_twice_is_bit_identical():
    s = load_scenario("en50318", QUICK + ["end_m=150", "section_m=[60, 140]"])
    a, _ = integrate_modal(build_system(s), 0.5, s.solver.dt_s)
    b, _ = integrate_modal(build_system(s), 0.5, s.solver.dt_s)
    assert np.array_equal(a.contact_force_N, b.contact_force_N)
    assert np.array_equal(a.collector_accel_xyz_ms2, b.collector_accel_xyz_ms2)


def test_stepping_one_at_a_time_equals_a_run():
    s = load_scenario("seed-350-hybrid", SEED_QUICK)
    st = ModalStepper(build_system(s), s.solver.dt_s)
    for _ in range(200):
        st.step()
    f1 = st.lam_c.copy()
    st.reset()
    st.run(200)
    assert np.array_equal(st.lam_c, f1)
    assert st.t_s == pytest.approx(200 * s.solver.dt_s)


def test_state_views_read_pantograph_and_contact_wire_dofs():
    s = load_scenario("seed-350-hybrid", SEED_QUICK)
    sy = build_system(s)
    st = ModalStepper(sy, s.solver.dt_s)
    st.run(100)
    n_cat = sy.catenary.n_dof
    pan = st.u[n_cat:]
    assert pan.shape == (sy.n_dof - n_cat,) and np.isfinite(pan).all()
    wp = sy.catenary.wire_point(sy.collector_x(sy.collectors[0], st.t_s))
    up = st.u[wp.dofs_v]
    assert np.isfinite(up).all() and np.max(np.abs(up)) > 1e-4  # the wire is lifted under the pantograph
    mw = sy.catenary.free_index(("mw", 100), "v")
    assert np.isnan(st.u[np.array([mw])]).all()  # messenger DOFs are not kept
    full = np.asarray(st.u)
    assert full.shape == (sy.n_dof,)


def test_a_non_finite_state_stops_with_step_and_time():
    s = load_scenario("en50318", QUICK + ["end_m=150", "section_m=[60, 140]"])
    st = ModalStepper(build_system(s), s.solver.dt_s)
    st.run(10)
    st._st.q[5] = np.nan
    with pytest.raises(SimulationError, match=r"step 11 .*non-finite"):
        st.run(5)


@pytest.mark.parametrize("scenario, scheme, extra", [("en50318", "exact", ""), ("en50318", "hht", ""),
                                                     ("seed-350-hybrid", "exact", ""),
                                                     ("seed-350-hybrid", "exact", "pantograph.contact_normal=deformed")])
def test_pure_python_path_gives_the_compiled_result(tmp_path, scenario, scheme, extra):
    """NUMBA_DISABLE_JIT=1 runs the same kernel as Python: the results agree to the bit (both step
    rules; the seed line adds the 3D wire, two collectors on hybrid strips, friction, blocks at rest,
    and with the deformed normal the follower rows).
    The kernel is compiled without fast-math and its sums are in explicit lanes (pcenv/solver/modal/
    lanes.py), so Python's IEEE arithmetic in the same order gives the same numbers."""
    code = (
        "import json, sys; from pcenv.config.bundled import load_scenario;"
        "from pcenv.simulation import build_system; from pcenv.solver.modal import integrate_modal;"
        f"s = load_scenario('{scenario}', ['catenary.n_spans=2', 'catenary.mesh.element_length_m=1.0',"
        f"'start_m=10', 'end_m=90', 'section_m=[20, 80]', 'solver.dt_s=0.001'{', ' + repr(extra) if extra else ''}]);"
        f"h, st = integrate_modal(build_system(s), 0.05, s.solver.dt_s, cutoff_hz=80.0, scheme='{scheme}');"
        "print(json.dumps(h.contact_force_N.sum(1).tolist()))"
    )
    env = dict(os.environ, PCENV_CACHE_DIR=str(tmp_path))
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    out = {}
    for jit in ("0", "1"):
        env["NUMBA_DISABLE_JIT"] = jit
        r = subprocess.run([sys.executable, "-c", code], env=env, cwd=root, capture_output=True, text=True,
                           timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        out[jit] = np.array(json.loads(r.stdout.strip().splitlines()[-1]))
    assert out["0"].size == 51
    assert np.array_equal(out["0"], out["1"])


@pytest.mark.parametrize("normal", ["undeformed", pytest.param("deformed", marks=pytest.mark.slow)])
def test_modal_agrees_with_two_rigid_pantographs_and_irregularities(normal):
    """Several pantographs, the rigid pan-head (roll, stagger), a dropper height error and a
    positional bump: the same agreement as on the single-pantograph cases. Both at 0.5 ms with the
    modes by the reference's rule: the rear pantograph loses contact here, and the reference's
    filtered minimum is not converged at 0.5 ms (-3.26 N; -3.93 N at 0.25 ms, where the exact
    modal scheme gives -4.20 N and -4.31 N at 0.5 ms), so the same rule isolates the modal model.
    With the deformed normal the four collectors take the follower rows' general path (the one
    pantograph's fast path is the other cases')."""
    ov = ["catenary.mesh.element_length_m=0.5", "solver.dt_s=0.0005", "pantograph=rigid",
          "pantograph_offsets_m=[0, 60]", "start_m=85", "end_m=260", "section_m=[100, 195]",
          "irregularity={defects: [{span: 3, dropper: 2, height_error_m: 0.01}, "
          "{position_m: 200.0, length_m: 2.0, height_error_m: -0.005}]}", f"pantograph.contact_normal={normal}"]
    ref, mod = _pair("seed-350-dsa380", ov, HHT)
    for p in range(2):
        r, m = ref.force_stats(p), mod.force_stats(p)
        assert m.mean_N == pytest.approx(r.mean_N, rel=0.005)
        assert m.std_N == pytest.approx(r.std_N, rel=0.02)
        assert m.max_N == pytest.approx(r.max_N, rel=0.05)
        assert m.min_N == pytest.approx(r.min_N, rel=0.05, abs=1.0)
        assert abs(m.loss_pct - r.loss_pct) <= 0.1


def test_cache_is_pruned_least_recently_used_first(tmp_path, monkeypatch):
    monkeypatch.setenv("PCENV_CACHE_DIR", str(tmp_path))
    for i, name in enumerate("abc"):
        cache_mod.cached_arrays("modal", name, lambda: {"x": np.zeros(125_000)})  # 1 MB each
        os.utime(tmp_path / "modal" / f"{name}.npz", (1000 + i, 1000 + i))
    cache_mod.cached_arrays("modal", "a", lambda: pytest.fail("a is cached"))  # a read refreshes "a"
    gone = cache_mod.prune(tmp_path, limit_bytes=2.1e6)
    assert [g.stem for g in gone] == ["b"]  # the least recently used one
    assert sorted(p.stem for p in (tmp_path / "modal").glob("*.npz")) == ["a", "c"]
    monkeypatch.setenv("PCENV_CACHE_MAX_GB", "0.0015")  # 1.5 MB: writing "d" leaves only "d"
    cache_mod.cached_arrays("modal", "d", lambda: {"x": np.zeros(125_000)})
    assert sorted(p.stem for p in (tmp_path / "modal").glob("*.npz")) == ["d"]

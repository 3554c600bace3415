"""Copies of one modal system stepped in one compiled call (pcenv/solver/modal/batch.py): each copy
steps exactly as a ModalStepper set up as that copy, failures stay in their copy, threads change
nothing."""

from __future__ import annotations

import numpy as np
import pytest

from pcenv.config.bundled import load_scenario
from pcenv.simulation import build_system
from pcenv.solver.modal import ModalStepper
from pcenv.solver.modal.batch import GroupedBatch, ModalBatch
from pcenv.solver.modal.kernel import ERR_DIVERGED

SEED_QUICK = ["catenary.mesh.element_length_m=0.5", "end_m=260", "section_m=[100, 250]"]
SPEEDS = (300.0, 330.0, 350.0)
N_CALLS, N_SUB = 60, 2


@pytest.fixture(scope="module")
def stepper():
    s = load_scenario("seed-350-hybrid", SEED_QUICK)
    return ModalStepper(build_system(s), s.solver.dt_s)


def _forces(st, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(0.0, 20.0, size=(N_CALLS, len(SPEEDS), N_SUB, st._no_extra.size))


def _single(st, speed, forces):
    """lam_c after every solver step and the final modal state of one stepper."""
    st.reset(speed)
    lam = []
    for k in range(forces.shape[0]):
        for s in range(N_SUB):
            st.step_pantographs(forces[k, s])
            lam.append(st.lam_c.copy())
    return np.array(lam), st._st.q.copy(), st.step_index


def _batched(st, forces, threads=1):
    mb = ModalBatch(st, len(SPEEDS), N_SUB, threads=threads)
    for b, v in enumerate(SPEEDS):
        st.reset(v)
        mb.load(b, st)
    lam = []
    rows = np.arange(len(SPEEDS))
    for k in range(forces.shape[0]):
        mb.f_extra[:] = forces[k]
        out = mb.run(rows)
        assert (out.code == 0).all() and (out.done == N_SUB).all()
        lam.append(out.lam_c.copy())
    mb.close()
    return np.array(lam), mb  # lam: (calls, B, n_sub, nc)


def test_every_copy_steps_to_the_bit_as_its_own_stepper(stepper):
    forces = _forces(stepper)
    lam_b, mb = _batched(stepper, forces)
    for b, v in enumerate(SPEEDS):
        lam, q, step = _single(stepper, v, forces[:, b])
        np.testing.assert_array_equal(lam_b[:, b].reshape(-1, lam.shape[1]), lam)
        np.testing.assert_array_equal(mb.states.q[b], q)
        assert mb.copies.step[b] == step == N_CALLS * N_SUB
    # the copies really differ (speeds and forces), so equality is not trivial
    assert not np.array_equal(lam_b[:, 0], lam_b[:, 1])


def test_threads_give_the_same_bits(stepper):
    forces = _forces(stepper, seed=1)
    lam_1, mb1 = _batched(stepper, forces, threads=1)
    lam_2, mb2 = _batched(stepper, forces, threads=2)
    np.testing.assert_array_equal(lam_1, lam_2)
    np.testing.assert_array_equal(mb1.states.p, mb2.states.p)


def test_a_failing_copy_reports_its_error_and_the_others_go_on(stepper):
    forces = _forces(stepper, seed=2)
    forces[5:, 1] = 1e9  # copy 1 is thrown off the line: the kernel stops it as diverged
    mb = ModalBatch(stepper, len(SPEEDS), N_SUB)
    for b, v in enumerate(SPEEDS):
        stepper.reset(v)
        mb.load(b, stepper)
    rows = np.arange(len(SPEEDS))
    failed_at = None
    for k in range(N_CALLS):
        mb.f_extra[:] = forces[k]
        out = mb.run(rows)
        if out.code[1] != 0:
            failed_at = k
            break
    assert failed_at is not None and out.code[1] == ERR_DIVERGED and out.done[1] < N_SUB
    assert (out.code[[0, 2]] == 0).all()
    err = mb.error(1)
    assert "diverged" in str(err) and err.step == mb.copies.step[1]
    # the others are still their own steppers' copies
    lam, q, _ = _single(stepper, SPEEDS[0], forces[:failed_at + 1, 0])
    np.testing.assert_array_equal(mb.states.q[0], q)


def test_load_refuses_another_catenary(stepper):
    other = load_scenario("seed-350-hybrid", SEED_QUICK + ["catenary.contact_wire.tension_N=27000"])
    st2 = ModalStepper(build_system(other), other.solver.dt_s)
    mb = ModalBatch(stepper, 2, N_SUB)
    with pytest.raises(ValueError, match="catenary is not the batch's"):
        mb.load(0, st2)
    # grouped: one batch per system, each copy stepped in its own, outputs shared
    gb = GroupedBatch(2, N_SUB, max_groups=2)
    stepper.reset(350.0)
    gb.load(0, "a", stepper)
    st2.reset(350.0)
    gb.load(1, "b", st2)
    gb.f_extra[:] = 0.0
    out = gb.run(np.arange(2))
    assert (out.code == 0).all() and (gb.step == N_SUB).all()
    lam_a, _, _ = _single(stepper, 350.0, np.zeros((1, N_SUB, stepper._no_extra.size)))
    lam_b, _, _ = _single(st2, 350.0, np.zeros((1, N_SUB, st2._no_extra.size)))
    np.testing.assert_array_equal(out.lam_c[0], lam_a)
    np.testing.assert_array_equal(out.lam_c[1], lam_b)
    assert not np.array_equal(lam_a, lam_b)
    with pytest.raises(ValueError, match="more than 2 systems"):
        gb.load(0, "c", stepper)
    assert gb.nbytes > 0

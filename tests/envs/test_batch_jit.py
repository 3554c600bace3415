"""Compiled pieces of the vector environments' step (pcenv/envs/batch_jit.py) against the numpy
arithmetic they stand for, to the bit, including the edge cases numpy decides in its own way."""

from __future__ import annotations

import numpy as np
import pytest

from pcenv.envs.batch_jit import clip_actions, readings
from pcenv.envs.sensing import SensorLayout


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_clip_actions_is_numpys_clip_to_the_bit_and_refuses_non_finite(dtype):
    raw = np.array([[-3.0, -1.0], [-0.0, 0.0], [0.25, 1.0], [1.0 + 1e-7, 7.5], [-1.0 - 1e-7, 1e-30]], dtype=dtype)
    out = np.empty(raw.shape)
    assert clip_actions(raw, out)
    want = np.minimum(np.maximum(raw, -1.0), 1.0).astype(float)
    np.testing.assert_array_equal(out, want)
    assert np.array_equal(np.signbit(out), np.signbit(want))  # -0.0 stays -0.0, as numpy keeps it
    for bad in (np.nan, np.inf, -np.inf):
        r = raw.copy()
        r[3, 1] = bad
        assert not clip_actions(r, np.empty(raw.shape))


class _Pan:
    def __init__(self, off, n, rows, frame):
        self.off, self.n, self.rows, self.frame = off, n, rows, frame


def test_readings_add_each_pantographs_products_in_order():
    """Two pantographs of different sizes (padded in the layout): each reading is the sum of its
    products from the pantograph's first DOF on, as a plain loop adds them."""
    rng = np.random.default_rng(4)
    pans = [_Pan(10, 5, rng.normal(size=(2, 5)), rng.normal(size=5)),
            _Pan(15, 3, rng.normal(size=(2, 3)), rng.normal(size=3))]
    lay = SensorLayout(pans, base=10)
    assert lay.lo.tolist() == [0, 5] and lay.n_acc == 4 and lay.acc_pan.tolist() == [0, 0, 1, 1]
    P, PD, PDD = (rng.normal(size=(3, 8)) * 10.0 ** rng.integers(-6, 6, size=(3, 8)) for _ in range(3))
    acc, disp, vel = np.empty((3, 4)), np.empty((3, 2)), np.empty((3, 2))
    readings(P, PD, PDD, lay.lo, lay.n, lay.acc_rows, lay.acc_pan, lay.frame, acc, disp, vel)

    def seq(w, x):
        s = 0.0
        for a, b in zip(w.tolist(), x.tolist()):
            s = s + a * b
        return s

    for b in range(3):
        r = 0
        for i, p in enumerate(pans):
            sl = slice(p.off - 10, p.off - 10 + p.n)
            for row in p.rows:
                assert acc[b, r] == seq(row, PDD[b, sl])
                r += 1
            assert disp[b, i] == seq(p.frame, P[b, sl]) and vel[b, i] == seq(p.frame, PD[b, sl])


def test_the_compiled_low_pass_is_scipys_sosfilt_to_the_bit():
    """batch_jit.sos_filter against scipy.signal.sosfilt (axis 1 of (copies, steps, pantographs),
    its state updated in place) on random forces and states: the same numbers, not close ones."""
    from scipy.signal import butter, sosfilt

    from pcenv.envs.batch_jit import sos_filter

    rng = np.random.default_rng(0)
    for order, cutoff_hz in ((2, 20.0), (4, 50.0)):
        sos = butter(order, cutoff_hz, fs=1000.0, output="sos")
        for _ in range(50):
            F = rng.normal(190.0, 60.0, (5, 2, 2))
            zi = rng.normal(0.0, 50.0, (sos.shape[0], 5, 2, 2))
            want, want_zi = sosfilt(sos, F, axis=1, zi=zi)
            got, got_zi = np.empty_like(F), zi.copy()
            sos_filter(sos, F, got_zi, got)
            assert np.array_equal(got, want) and np.array_equal(got_zi, want_zi)

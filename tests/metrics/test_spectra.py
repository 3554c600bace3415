import numpy as np
import pytest

from pcenv.metrics import band_rms, dominant_frequency, welch_spectrum

FS = 4000.0
T = np.arange(0.0, 10.0, 1.0 / FS)
SINE_110 = np.sin(2 * np.pi * 110.0 * T)


def test_sine_dominant_frequency_and_band_rms():
    f, p = welch_spectrum(SINE_110, FS, resolution_hz=1.0)
    assert f[1] - f[0] == pytest.approx(FS / 4096)  # 2**12 is closest to 4000 samples
    assert f[-1] == pytest.approx(FS / 2)
    assert dominant_frequency(f, p, (50.0, 500.0)) == pytest.approx(110.0, abs=2.0)
    assert band_rms(f, p, (100.0, 120.0)) == pytest.approx(1.0 / np.sqrt(2.0), rel=0.03)
    assert band_rms(f, p, (300.0, 1000.0)) < 0.01


def test_psd_units_scale_with_amplitude_squared():
    f, p1 = welch_spectrum(SINE_110, FS)
    _, p3 = welch_spectrum(3.0 * SINE_110, FS)
    np.testing.assert_allclose(p3, 9.0 * p1, rtol=1e-9, atol=1e-15)
    assert band_rms(f, p3, (100.0, 120.0)) == pytest.approx(3.0 / np.sqrt(2.0), rel=0.03)


def test_white_noise_total_rms_equals_std():
    rng = np.random.default_rng(0)
    x = 2.0 * rng.standard_normal(T.size)
    f, p = welch_spectrum(x, FS, resolution_hz=10.0)
    assert f[1] - f[0] == pytest.approx(FS / 512)  # 400 -> 2**9
    assert band_rms(f, p, (0.0, FS / 2)) == pytest.approx(2.0, rel=0.03)


def test_nperseg_limited_by_signal_length():
    f, _ = welch_spectrum(SINE_110[:1000], FS, resolution_hz=0.1)
    assert f[1] - f[0] == pytest.approx(FS / 512)


def test_constant_detrend_removes_dc():
    f, p = welch_spectrum(50.0 + SINE_110, FS)
    assert p[0] < 1e-3  # only leakage from the 110 Hz line is left
    _, p_raw = welch_spectrum(50.0 + SINE_110, FS, detrend=False)
    assert p_raw[0] > 1.0


def test_dominant_frequency_picks_max_inside_band_inclusive():
    f = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    p = np.array([9.0, 1.0, 5.0, 2.0, 7.0])
    assert dominant_frequency(f, p, (1.0, 3.0)) == 2.0
    assert dominant_frequency(f, p, (3.0, 4.0)) == 4.0
    assert dominant_frequency(f, p, (0.0, 4.0)) == 0.0


def test_band_rms_trapezoid():
    f = np.array([0.0, 1.0, 2.0, 3.0])
    p = np.array([4.0, 4.0, 2.0, 0.0])
    assert band_rms(f, p, (0.0, 3.0)) == pytest.approx(np.sqrt(4.0 + 3.0 + 1.0))
    assert band_rms(f, p, (1.0, 2.0)) == pytest.approx(np.sqrt(3.0))


def test_empty_band_raises():
    f, p = welch_spectrum(SINE_110, FS)
    with pytest.raises(ValueError, match="band_hz"):
        dominant_frequency(f, p, (5000.0, 6000.0))
    with pytest.raises(ValueError, match="band_hz"):
        band_rms(f, p, (5000.0, 6000.0))
    with pytest.raises(ValueError, match="band_hz"):
        dominant_frequency(f, p, (200.0, 100.0))


def test_nan_inputs_raise():
    x = SINE_110.copy()
    x[7] = np.nan
    with pytest.raises(ValueError, match="signal"):
        welch_spectrum(x, FS)
    f, p = welch_spectrum(SINE_110, FS)
    p[3] = np.nan
    with pytest.raises(ValueError, match="psd"):
        dominant_frequency(f, p, (0.0, 500.0))
    with pytest.raises(ValueError, match="psd"):
        band_rms(f, p, (0.0, 500.0))


@pytest.mark.parametrize(
    "kwargs, name",
    [({"fs_hz": 0.0}, "fs_hz"), ({"resolution_hz": -1.0}, "resolution_hz"), ({"detrend": "cubic"}, "detrend")],
)
def test_invalid_arguments_raise(kwargs, name):
    args = {"fs_hz": FS, **kwargs}
    with pytest.raises(ValueError, match=name):
        welch_spectrum(SINE_110, **args)


def test_mismatched_spectrum_raises():
    with pytest.raises(ValueError, match="equal lengths"):
        band_rms([0.0, 1.0, 2.0], [1.0, 1.0], (0.0, 2.0))


def test_third_octave_difference_is_the_band_ratio_in_db_on_either_grid():
    from pcenv.metrics.spectra import third_octave_difference_db

    f_ref = np.arange(0.0, 500.0, 0.1)
    p_ref = 1.0 / (1.0 + f_ref)  # falls with frequency
    f = np.arange(0.0, 500.0, 0.05)  # another grid
    p = 2.0 / (1.0 + f) * np.where(f >= 64.0, 2.0, 1.0)  # x2 everywhere, x4 from 64 Hz
    db = third_octave_difference_db(f_ref, p_ref, f, p, f_max_hz=200.0)
    # bands [2**(k/3), 2**((k+1)/3)) from 1 Hz while they start below 200 Hz: k = 0 .. 22
    assert db.size == 23
    # x2 below 64 Hz = 2**6 (k < 18), x4 from there (the grids' band averages differ by < 0.1 dB)
    np.testing.assert_allclose(db[:18], 10 * np.log10(2.0), atol=0.1)
    np.testing.assert_allclose(db[18:], 10 * np.log10(4.0), atol=0.1)
    # bands where the reference is under the floor are left out
    quiet = np.where(f_ref < 100.0, p_ref, 1e-12)
    assert third_octave_difference_db(f_ref, quiet, f, p, f_max_hz=200.0).size == 20

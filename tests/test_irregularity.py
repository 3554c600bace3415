"""Contact-wire irregularities: dropper defects, bumps, random PSD profiles, random dropper errors."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import welch
from scipy.stats import truncnorm

from pcenv.config import from_dict, load_scenario
from pcenv.config.schema import DropperLengthErrors, IrregularityParams, RandomProfile
from pcenv import irregularity as irregularity_module
from pcenv.errors import ConfigError
from pcenv.irregularity import (
    dropper_height_errors,
    profile_grid,
    psd_level_m3,
    random_dropper_errors,
    random_profile_samples,
    surface_profile,
    target_psd,
)

from .conftest import QUICK

SEEDS = range(8)


def _rp(**kw) -> RandomProfile:
    base = dict(seed=0, wavelength_m=(1.0, 50.0), psd_m3=1.0e-7, exponent=2.0, step_m=0.1, length_m=4000.0)
    base.update(kw)
    return from_dict(RandomProfile, base, "irregularity.random_profile")


def _irr(**kw) -> IrregularityParams:
    return from_dict(IrregularityParams, kw, "irregularity")


# --------------------------------------------------------------------------- local defects (kept)
def test_dropper_defects_and_bumps_unchanged():
    cat = load_scenario("en50318").catenary
    irr = _irr(defects=[{"height_error_m": 0.02, "span": 2, "dropper": 3},
                        {"height_error_m": -0.01, "position_m": 100.0, "length_m": 2.0}])
    err = dropper_height_errors(cat, irr)
    assert err.shape == (90,) and err[2 * 9 + 3] == 0.02 and np.count_nonzero(err) == 1
    p = surface_profile(irr)
    assert p(100.0) == pytest.approx(-0.01) and p(100.5) == pytest.approx(-0.005)
    assert p(101.0) == 0.0 and p(50.0) == 0.0
    assert np.allclose(p(np.array([100.0, 100.5, 101.0])), [-0.01, -0.005, 0.0])
    assert surface_profile(IrregularityParams()) is None
    assert not dropper_height_errors(cat, IrregularityParams()).any()


# --------------------------------------------------------------------------- random profile: PSD
@pytest.mark.parametrize("exponent", [0.0, 2.0, 4.0])
def test_profile_psd_matches_target_in_band(exponent):
    """Welch estimate of the running surface (as the collectors see it), averaged over 8 seeds:
    every log-spaced sub-band of [1, 50] m within 15 % of the requested PSD."""
    estimates = []
    for seed in SEEDS:
        rp = _rp(seed=seed, exponent=exponent)
        n, step = profile_grid(rp)
        p = surface_profile(_irr(random_profile=dataclasses.asdict(rp)))
        y = p(np.arange(n) * step)  # on the grid: the stored samples, through the callable
        f, P = welch(y, fs=1.0 / step, nperseg=4096)
        estimates.append(P)
    P = np.mean(estimates, axis=0)
    S = target_psd(rp, f)
    edges = np.geomspace(1.2 / 50.0, 0.8 / 1.0, 7)  # a little inside the band edges (window leakage)
    for a, b in zip(edges, edges[1:]):
        m = (f >= a) & (f < b)
        assert m.sum() >= 5
        assert P[m].mean() == pytest.approx(S[m].mean(), rel=0.15), (a, b)
    outside = (f < 0.5 / 50.0) | (f > 2.0 / 1.0)
    assert P[outside].sum() < 2e-3 * P.sum()  # only the Hann window's leakage


def test_profile_periodogram_is_exact_over_one_period():
    """Over one period the profile is a sum of harmonics f_j = j / length_m with amplitude
    sqrt(2 S(f_j) df): its periodogram is the target PSD at every harmonic, zero elsewhere."""
    rp = _rp(seed=3, exponent=3.0)
    h, step = random_profile_samples(rp)
    y = h[:-1]
    n = y.size
    X = np.fft.rfft(y)
    f = np.arange(X.size) / rp.length_m
    periodogram = 2.0 * np.abs(X) ** 2 / n**2 * rp.length_m  # one-sided, m^2 per cycle/m
    S = target_psd(rp, f)
    inside = S > 0
    assert np.allclose(periodogram[inside], S[inside], rtol=1e-9)
    assert periodogram[~inside].sum() < 1e-20 * periodogram.sum()
    assert f[inside].min() >= 1.0 / 50.0 - 1e-12 and f[inside].max() <= 1.0 + 1e-12


def test_profile_rms_and_mean():
    rms = 0.004
    rp = _rp(psd_m3=None, rms_m=rms, wavelength_m=(0.5, 100.0), step_m=0.05, length_m=10000.0)
    h, _ = random_profile_samples(rp)
    y = h[:-1]
    assert np.sqrt(np.mean(y**2)) == pytest.approx(rms, rel=1e-9)  # exact over the period
    assert abs(y.mean()) < 1e-12 * rms  # no DC term
    assert psd_level_m3(rp) > 0 and target_psd(rp, [0.005, 2.1]).tolist() == [0.0, 0.0]
    # a line-long window (2 km) of several seeds: RMS near the target, mean near zero
    win = []
    for seed in SEEDS:
        p = surface_profile(_irr(random_profile=dict(dataclasses.asdict(rp), seed=seed)))
        w = p(np.arange(0.0, 2000.0, 0.05))
        win.append(w)
        assert abs(w.mean()) < 0.25 * rms
    assert np.sqrt(np.mean(np.square(win))) == pytest.approx(rms, rel=0.1)


def test_profile_level_from_psd_matches_rms_integral():
    """With psd_m3 the variance is the integral of S over the band (here exponent 2: closed form)."""
    rp = _rp(length_m=20000.0)
    h, _ = random_profile_samples(rp)
    lo, hi = 1.0 / 50.0, 1.0 / 1.0
    var = rp.psd_m3 * (1.0 / lo - 1.0 / hi)  # integral of A / f^2 (reference wavelength 1 m)
    assert np.var(h[:-1]) == pytest.approx(var, rel=0.01)


def test_profile_interpolates_linearly_and_repeats():
    rp = _rp()
    h, step = random_profile_samples(rp)
    p = surface_profile(_irr(random_profile=dataclasses.asdict(rp)))
    i = 1234
    assert p(i * step) == pytest.approx(h[i], abs=1e-15)
    assert p((i + 0.25) * step) == pytest.approx(0.75 * h[i] + 0.25 * h[i + 1], abs=1e-15)
    assert p(10.0 + rp.length_m) == pytest.approx(p(10.0), abs=1e-15)  # periodic from x = 0
    xs = np.linspace(0.0, 600.0, 1001)
    assert np.array_equal(p(xs), np.array([p(float(x)) for x in xs]))  # scalar and array paths agree
    assert isinstance(p(5.0), float)
    with pytest.raises(ValueError):
        h[0] = 1.0  # the cached samples are read-only


def test_profile_and_bumps_add():
    rp = _rp()
    bump = {"height_error_m": 0.01, "position_m": 300.0, "length_m": 1.0}
    both = surface_profile(_irr(random_profile=dataclasses.asdict(rp), defects=[bump]))
    alone = surface_profile(_irr(random_profile=dataclasses.asdict(rp)))
    assert both(300.0) == pytest.approx(alone(300.0) + 0.01, abs=1e-15)
    assert both(310.0) == alone(310.0)


def test_profile_step_is_rounded_down():
    rp = _rp(step_m=0.3, length_m=1000.0)
    n, step = profile_grid(rp)
    assert n % 2 == 0 and step <= 0.3 and n * step == pytest.approx(1000.0)


def test_profile_reproducible_and_seed_dependent():
    a, _ = random_profile_samples(_rp(seed=11))
    a = a.copy()
    irregularity_module._samples.cache_clear()  # generate again, not from the cache
    b, _ = random_profile_samples(_rp(seed=11))
    c, _ = random_profile_samples(_rp(seed=12))
    assert np.array_equal(a, b)
    assert np.corrcoef(a, c)[0, 1] < 0.2


def test_profile_longer_than_line_required_when_known():
    irr = _irr(random_profile=dataclasses.asdict(_rp(length_m=400.0, wavelength_m=(1.0, 50.0))))
    assert surface_profile(irr, 400.0) is not None
    with pytest.raises(ConfigError) as err:
        surface_profile(irr, 600.0)
    assert err.value.path == "irregularity.random_profile.length_m" and "600" in err.value.allowed


# --------------------------------------------------------------------------- random dropper errors
@pytest.mark.parametrize("distribution", ["normal", "uniform"])
def test_dropper_error_statistics(distribution):
    n, std = 20000, 0.005
    tol_mean = 4.0 * std / math.sqrt(n)
    for seed in range(4):
        e = random_dropper_errors(DropperLengthErrors(seed=seed, std_m=std, distribution=distribution), n)
        assert abs(e.mean()) < tol_mean
        assert e.std() == pytest.approx(std, rel=4.0 / math.sqrt(2 * n) * (2.0 if distribution == "normal" else 1.0))
        if distribution == "uniform":
            assert np.abs(e).max() <= math.sqrt(3.0) * std
            assert np.abs(e).max() > 0.99 * math.sqrt(3.0) * std


def test_dropper_error_truncation():
    n, std, cut = 20000, 0.005, 0.006
    e = random_dropper_errors(DropperLengthErrors(seed=1, std_m=std, max_abs_m=cut), n)
    assert np.abs(e).max() <= cut and np.abs(e).max() > 0.99 * cut
    expected = truncnorm(-cut / std, cut / std, scale=std).std()
    assert e.std() == pytest.approx(expected, rel=0.03)
    assert abs(e.mean()) < 4.0 * expected / math.sqrt(n)
    u = random_dropper_errors(DropperLengthErrors(seed=1, std_m=std, distribution="uniform", max_abs_m=cut), n)
    assert np.abs(u).max() <= cut and u.std() == pytest.approx(cut / math.sqrt(3.0), rel=0.03)
    # the same draws, mapped monotonically: truncation keeps the ordering of the untruncated errors
    full = random_dropper_errors(DropperLengthErrors(seed=1, std_m=std), n)
    assert np.array_equal(np.argsort(full), np.argsort(e))


def test_dropper_errors_through_dropper_height_errors():
    cat = dataclasses.replace(load_scenario("en50318").catenary, n_spans=1000)  # 9000 droppers
    irr = _irr(dropper_errors={"seed": 5, "std_m": 0.004},
               defects=[{"height_error_m": 0.02, "span": 0, "dropper": 0}])
    err = dropper_height_errors(cat, irr)
    plain = random_dropper_errors(irr.dropper_errors, 9000)
    assert err.shape == (9000,)
    assert err[0] == pytest.approx(plain[0] + 0.02) and np.array_equal(err[1:], plain[1:])
    assert abs(plain.mean()) < 4 * 0.004 / math.sqrt(9000)
    assert plain.std() == pytest.approx(0.004, rel=0.05)
    # reproducible, seed dependent, and the errors of the first droppers do not depend on the line length
    assert np.array_equal(dropper_height_errors(cat, irr), err)
    other = dropper_height_errors(cat, dataclasses.replace(irr, dropper_errors=DropperLengthErrors(6, 0.004)))
    assert not np.allclose(other, err)
    short = dataclasses.replace(cat, n_spans=10)
    assert np.array_equal(dropper_height_errors(short, irr), err[:90])
    assert not random_dropper_errors(DropperLengthErrors(seed=1, std_m=0.0), 10).any()


# --------------------------------------------------------------------------- reproducible across processes
def _digests() -> tuple[str, str]:
    h, _ = random_profile_samples(_rp(seed=42))
    e = random_dropper_errors(DropperLengthErrors(seed=42, std_m=0.003, max_abs_m=0.005), 500)
    return hashlib.sha256(h.tobytes()).hexdigest(), hashlib.sha256(e.tobytes()).hexdigest()


def test_bit_identical_in_another_process():
    code = "import tests.test_irregularity as t; print(*t._digests())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=str(Path(__file__).resolve().parents[1]))
    assert out.stdout.split() == list(_digests())


# --------------------------------------------------------------------------- configuration
def _scenario_with(irregularity: dict):
    return load_scenario("en50318", [*QUICK, f"irregularity={json.dumps(irregularity)}"])  # YAML flow


def _expect(irregularity: dict, path: str, *allowed: str):
    with pytest.raises(ConfigError) as err:
        _scenario_with(irregularity)
    assert err.value.path == path, str(err.value)
    for text in allowed:
        assert text in err.value.allowed, str(err.value)


GOOD_RP = {"seed": 1, "wavelength_m": [1.0, 50.0], "rms_m": 0.003}


@pytest.mark.parametrize(
    "irregularity, path, allowed",
    [
        ({"random_profile": dict(GOOD_RP, wavelength_m=[50.0, 1.0])},
         "irregularity.random_profile.wavelength_m", ["min < max"]),
        ({"random_profile": dict(GOOD_RP, wavelength_m=[5.0, 5.0])},
         "irregularity.random_profile.wavelength_m", ["min < max"]),
        ({"random_profile": dict(GOOD_RP, wavelength_m=[0.05, 50.0])},
         "irregularity.random_profile.wavelength_m", ["twice step_m", ">= 0.1 m"]),
        ({"random_profile": dict(GOOD_RP, wavelength_m=[0.0, 50.0])},
         "irregularity.random_profile.wavelength_m", ["greater than 0.0 m"]),
        ({"random_profile": dict(GOOD_RP, wavelength_m=[1.0])},
         "irregularity.random_profile.wavelength_m", ["exactly 2 items"]),
        ({"random_profile": dict(GOOD_RP, step_m=-0.1)},
         "irregularity.random_profile.step_m", ["greater than 0.0 m"]),
        ({"random_profile": dict(GOOD_RP, step_m=1e-4)},
         "irregularity.random_profile.step_m", ["samples"]),
        ({"random_profile": dict(GOOD_RP, length_m=100.0)},
         "irregularity.random_profile.length_m", [">= 200 m"]),
        ({"random_profile": dict(GOOD_RP, psd_m3=1e-7)}, "irregularity.random_profile", ["exactly one of"]),
        ({"random_profile": {"seed": 1, "wavelength_m": [1.0, 50.0]}}, "irregularity.random_profile",
         ["exactly one of"]),
        ({"random_profile": dict(GOOD_RP, wavelength_m=[21.0, 24.0], length_m=100.0)},
         "irregularity.random_profile.wavelength_m", ["no harmonic"]),
        ({"random_profile": dict(GOOD_RP, rms_m=-0.001)}, "irregularity.random_profile.rms_m",
         ["greater than 0.0 m"]),
        ({"random_profile": dict(GOOD_RP, seed=-1)}, "irregularity.random_profile.seed", ["at least 0"]),
        ({"random_profile": dict(GOOD_RP, psd="white")}, "irregularity.random_profile.psd", ["power_law"]),
        ({"random_profile": dict(GOOD_RP, exponent=7.0)}, "irregularity.random_profile.exponent", ["at most 6"]),
        ({"random_profile": {"wavelength_m": [1.0, 50.0], "rms_m": 0.003}}, "irregularity.random_profile.seed",
         ["missing required key"]),
        ({"random_profile": dict(GOOD_RP, sead=3)}, "irregularity.random_profile.sead", ["unknown key"]),
        ({"dropper_errors": {"seed": 1, "std_m": -0.001}}, "irregularity.dropper_errors.std_m",
         ["at least 0.0 m"]),
        ({"dropper_errors": {"seed": 1, "std_m": 0.2}}, "irregularity.dropper_errors.std_m", ["at most 0.1 m"]),
        ({"dropper_errors": {"seed": 1, "std_m": 0.001, "distribution": "gauss"}},
         "irregularity.dropper_errors.distribution", ["normal", "uniform"]),
        ({"dropper_errors": {"seed": 1, "std_m": 0.001, "max_abs_m": 0.0}},
         "irregularity.dropper_errors.max_abs_m", ["greater than 0.0 m"]),
        ({"dropper_errors": {"seed": 1.5, "std_m": 0.001}}, "irregularity.dropper_errors.seed", ["integer"]),
        ({"dropper_errors": {"std_m": 0.001}}, "irregularity.dropper_errors.seed", ["missing required key"]),
        ({"dropper_errors": [1, 2]}, "irregularity.dropper_errors", ["mapping of DropperLengthErrors"]),
    ],
)
def test_bad_irregularity_config(irregularity, path, allowed):
    _expect(irregularity, path, *allowed)


def test_defaults_are_off():
    s = load_scenario("en50318")
    assert s.irregularity.random_profile is None and s.irregularity.dropper_errors is None
    s = _scenario_with({"random_profile": None, "dropper_errors": None})
    assert s.irregularity == IrregularityParams()


def test_end_to_end_en50318():
    """The new fields go from a scenario override into the statics and the running surface."""
    from pcenv.solver.build import build_system

    s = _scenario_with({"random_profile": dict(GOOD_RP, step_m=0.1),
                        "dropper_errors": {"seed": 2, "std_m": 0.003, "max_abs_m": 0.008}})
    assert s.irregularity.random_profile == RandomProfile(seed=1, wavelength_m=(1.0, 50.0), rms_m=0.003, step_m=0.1)
    err = dropper_height_errors(s.catenary, s.irregularity)
    assert err.shape == (90,) and np.abs(err).max() <= 0.008 and err.std() > 0.001
    p = surface_profile(s.irregularity, s.catenary.length_m)
    xs = np.linspace(s.start_m, s.end_m, 2001)
    assert 0.001 < np.std(p(xs)) < 0.01

    system = build_system(s)
    assert system.profile is not None
    for x in (100.0, 250.3, 411.7):
        assert system.wire_height_m(x) - system.catenary.wire_point(x).height_m == pytest.approx(p(x), abs=1e-15)
    # the dropper errors entered the statics: the static wire sits at design height + error there
    xd = np.array([span * 60.0 + x for span in range(10) for x in s.catenary.droppers_m])
    design = system.catenary.geo.design_height_m(xd)
    static = np.array([system.catenary.wire_point(x).height_m for x in xd])
    assert np.allclose(static - design, err, atol=1e-9)

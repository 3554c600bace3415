"""The seed paper's findings on the quick reproduction (``pcenv reproduce --quick``), run once per module.

Margins are those of the brief; nothing is tuned to meet them. A finding that does not hold keeps its test
with the full margin, marked ``xfail(strict=True)`` with the numbers measured and the reason, so a change
that makes it hold shows up as XPASS. Measured on the quick settings (mesh 1 m, dt 1 ms) with the modal solver
(its default closed-form stepping); the cases use the scenarios' solver.kind.
Set ``PCENV_REPRODUCE_OUT=DIR`` to keep the runs in DIR and resume from them on the next session.
"""

import json
import os

import pytest

from pcenv.reproduce import findings as F
from pcenv.reproduce.figures import FIGURES
from pcenv.reproduce.runner import reproduce

CONTACT = ("with the 50 kN/m penalty contact the strips' modes (>= 60 Hz) are filtered by the contact spring "
           "(19 Hz on the strip mass): hybrid and rigid give nearly the same vertical dynamics (docs/pantographs.md)")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = os.environ.get("PCENV_REPRODUCE_OUT") or tmp_path_factory.mktemp("reproduce")
    outcome = reproduce(out, quick=True, progress=False)
    assert outcome.failures == []
    return outcome


@pytest.fixture(scope="module")
def found(run):
    return {f.number: f for f in run.findings}


@pytest.mark.xfail(strict=True, reason="measured unfiltered std 73.4 N hybrid vs 77.0 N rigid (ratio 0.95 < 1.1; "
                   "0-20 Hz 0.95, 20-200 Hz 1.02); " + CONTACT)
def test_1_hybrid_contact_force_fluctuates_more(found):
    v = found[1].values["raw"]
    assert v["std_hybrid_N"] >= F.STD_RATIO_MIN * v["std_rigid_N"], found[1].ours


@pytest.mark.xfail(strict=True, reason="measured peak a_y 5.6 g hybrid vs 6.5 g rigid (ratio 0.86 < 3); " + CONTACT)
def test_2_hybrid_vertical_acceleration_much_larger(found):
    v = found[2].values
    assert v["peak_hybrid_g"] >= F.ACCEL_RATIO_MIN * v["peak_rigid_g"], found[2].ours


def test_3a_hybrid_spectrum_peak_lies_in_100_130_hz(found):
    v = found[3].values
    lo, hi = F.PEAK_BAND_HZ
    assert lo <= v["peak_hz"] <= hi, found[3].ours


def test_3b_peak_moves_with_the_strips_second_mode(found):
    """(A strict xfail until the pantographs were stepped in closed form: by HHT-alpha at 1 ms the
    peak sat at 107.1 Hz and moved by 0.926 against the mode's 0.895.)"""
    v = found[3].values
    assert abs(v["ratio"] / v["expected_ratio"] - 1.0) <= F.SHIFT_TOL, found[3].ours
    assert found[3].holds


@pytest.mark.xfail(strict=True, reason="measured: both models first lose total contact at 350 km/h (0.03 % hybrid, "
                   "0.19 % rigid), the hybrid less at every speed (400 km/h: 0.52 against 1.74 %); " + CONTACT)
def test_4_contact_loss_starts_at_lower_speed_for_hybrid(found):
    v = found[4].values
    assert v["onset_hybrid_kmh"] is not None, found[4].ours
    assert v["onset_rigid_kmh"] is None or v["onset_hybrid_kmh"] < v["onset_rigid_kmh"], found[4].ours


@pytest.mark.xfail(strict=True, reason="measured hybrid peak a_y within 10 m of 371 m over the peak elsewhere: "
                   "0.75 for the dropper error (rigid 0.54), 0.72 for the 1 m bump (rigid 0.63), both < 2: the "
                   "dropper-length error is a 16 m wide, 20 mm bump (linear ramps to the neighbouring droppers), a "
                   "low-frequency excitation; the raised 1 m bump opens a gap (contact loss) rather than an impact")
@pytest.mark.parametrize("shape", F.IRREG_SHAPES)
def test_5_irregularity_shows_in_hybrid_not_rigid(found, shape):
    h, r = found[5].values[shape]["hybrid"], found[5].values[shape]["rigid"]
    assert h["ratio"] >= F.IRREG_RATIO_MIN, found[5].ours
    assert r["ratio"] <= F.IRREG_RIGID_FRACTION * h["ratio"], found[5].ours


@pytest.mark.xfail(strict=True, reason="measured hybrid rear std 64.2 N vs front 57.1 N (ratio 1.12: the hybrid clause "
                   "holds); rigid 63.3 vs 60.2 N (1.0505 > 1.05): the rear fluctuates more in both models, so the "
                   "rigid clause misses, by a hair on these quick settings (1.11 at the full ones)")
def test_6_rear_pantograph_varies_more_hybrid(found):
    v = found[6].values
    assert v["std_rear_N"] >= F.REAR_RATIO_MIN * v["std_front_N"], found[6].ours
    assert v["rigid_ratio"] <= F.REAR_CLOSE_MAX, found[6].ours


@pytest.mark.xfail(strict=True, reason="measured X std 14.72 N hybrid vs 15.44 N rigid (ratio 0.95 < 1), "
                   "correlation 0.99; Z std 11.07 vs 11.53 N (0.96 < 1), correlation 1.00: X is friction in both "
                   "models and Z comes mostly from the strips' roll on their mounts, common to both")
def test_7_x_and_z_forces_same_trend_hybrid_slightly_larger(found):
    assert found[7].holds, found[7].ours


def test_table3_mean_follows_the_uplift_law(run):
    """Stated, not tuned: the mean is set by the published uplift (186.8 N at 350 km/h)."""
    t3 = json.loads((run.out / "findings.json").read_text())["table3"]
    for model in ("hybrid", "rigid"):
        assert abs(t3["ours"][model]["mean"] - 186.8) < 5.0


def test_report_and_figures(run, found):
    text = run.report.read_text()
    for name, _, _ in FIGURES:
        assert (run.out / "figures" / name).stat().st_size > 10_000
        assert f"](figures/{name})" in text
    data = json.loads((run.out / "findings.json").read_text())
    assert [f["holds"] for f in data["findings"]] == [found[k].holds for k in range(1, 8)]
    n_hold = sum(1 for f in found.values() if f.holds)
    assert f"{n_hold} of 7 hold." in text and "## Table 3" in text and "## Table 2" in text
    assert run.n_cases == 18  # sweep 5 speeds x 2 models under --quick, irregularity 2 shapes x 2, double 2, strip 2

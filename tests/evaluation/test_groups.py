"""Groups of controllers (training seeds) summarised over their members."""

import json
import subprocess
import sys

import numpy as np
import pytest

from pcenv.evaluation.groups import format_groups, format_groups_markdown, group_rows, parse_groups
from pcenv.notice import strip_notices

LITE = "pcenv/PantographLite-v0"


def _result():
    """Three members and passive at two speeds, figures chosen so the statistics are known."""
    red = {"a": (10.0, 40.0), "b": (20.0, 50.0), "c": (60.0, 30.0)}
    rows = []
    for v_i, v in enumerate((300.0, 350.0)):
        rows.append({"controller": "passive", "speed_kmh": v, "pantograph": 0, "std_N": 50.0, "std_reduction_pct": 0.0,
                     "mean_N": 150.0, "loss_pct": 1.0, "actuator_rms_N": 0.0})
        for m, (r300, r350) in red.items():
            r = (r300, r350)[v_i]
            rows.append({"controller": m, "speed_kmh": v, "pantograph": 0, "std_N": 50.0 * (1 - r / 100),
                         "std_reduction_pct": r, "mean_N": 150.0 + r / 10, "loss_pct": 0.1 * (m == "c"),
                         "actuator_rms_N": 50.0})
    return {"speeds_kmh": [300.0, 350.0], "results": rows}


def test_group_statistics_are_the_members_mean_spread_and_range():
    rows = group_rows(_result(), {"seeds": ["a", "b", "c"]})
    by = {r["speed_kmh"]: r for r in rows}
    assert set(by) == {300.0, 350.0, "mean"}
    r = by[300.0]
    assert r["std_reduction_pct_mean"] == pytest.approx(30.0)
    assert r["std_reduction_pct_spread"] == pytest.approx(np.std([10.0, 20.0, 60.0]))
    assert (r["std_reduction_pct_min"], r["std_reduction_pct_max"]) == (10.0, 60.0)
    assert r["loss_pct_max"] == pytest.approx(0.1) and r["mean_N_mean"] == pytest.approx(153.0)
    # over the speeds: each member averaged first (25, 35, 45), then over the members
    m = by["mean"]
    assert m["std_reduction_pct_mean"] == pytest.approx(35.0)
    assert m["std_reduction_pct_spread"] == pytest.approx(np.std([25.0, 35.0, 45.0]))
    assert (m["std_reduction_pct_min"], m["std_reduction_pct_max"]) == (25.0, 45.0)
    text = format_groups(rows)
    assert "seeds" in text and "30.0" in text and "35.0" in text
    md = format_groups_markdown(rows)
    assert "| seeds (3) | +30.0 ± 21.6 [+10.0, +60.0] | +40.0 ± 8.2 [+30.0, +50.0] | +35.0 ± 8.2 [+25.0, +45.0] |" in md


@pytest.mark.parametrize("items, message", [
    (["seeds"], "must be LABEL="),
    (["seeds="], "must be LABEL="),
    (["seeds=a,x"], "'x' is not a --controller"),
    (["seeds=a,a"], "named twice"),
    (["s=a", "s=b"], "already used"),
    (["a=b,c"], "already used"),
])
def test_bad_groups_are_refused(items, message):
    with pytest.raises(ValueError, match=message):
        parse_groups(items, ["a", "b", "c"])


def test_cli_refuses_a_bad_group_before_running():
    out = subprocess.run([sys.executable, "-m", "pcenv.cli", "evaluate", "--env", LITE, "--controller", "pid",
                          "--group", "g=pid,lqg", "--quiet"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    lines = strip_notices(out.stderr).strip().splitlines()
    assert len(lines) == 1 and "'lqg' is not a --controller" in lines[0], out.stderr


def test_cli_writes_the_groups(tmp_path):
    kw = ["--env-kwarg", "start_m=40.0", "--env-kwarg", "section_m=[50.0, 60.0]"]
    out = subprocess.run([sys.executable, "-m", "pcenv.cli", "evaluate", "--env", LITE, "--controller", "pid",
                          "--controller", "skyhook", "--group", "fb=pid,skyhook", "--speeds", "250", "--episodes", "1",
                          "--json", str(tmp_path / "r.json"), "--markdown", str(tmp_path / "r.md"), "--quiet", *kw], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    data = json.loads((tmp_path / "r.json").read_text())
    red = {r["controller"]: r["std_reduction_pct"] for r in data["results"]}
    g = [r for r in data["groups"] if r["speed_kmh"] == 250.0][0]
    assert g["members"] == ["pid", "skyhook"]
    assert g["std_reduction_pct_mean"] == pytest.approx((red["pid"] + red["skyhook"]) / 2)
    assert "over the members of each group" in out.stdout
    md = (tmp_path / "r.md").read_text()
    assert "| pid |" in md and "| fb (2) |" in md and f"{g['std_reduction_pct_mean']:+.1f} ±" in md


def test_figure_labels_keep_seeds_of_one_run_name_apart():
    from pcenv.evaluation.plots import _label
    from pcenv.evaluation.protocol import short_name

    assert _label("agents/policies/x/seed0/final_model.zip") == "seed0/final_model"
    assert _label("final_model.zip") == "final_model" and _label("repetitive") == "repetitive"
    assert short_name("a/seed1/final_model.zip") == "seed1/final_model.zip"

"""The command line: files other tools read, and one-line errors."""

import json
import subprocess
import sys

import pandas as pd
import pytest

from pcenv.cli import main
from pcenv.notice import strip_notices
from tests.conftest import QUICK

SUMMARY_STATS = {"mean_N", "std_N", "stat_max_N", "stat_min_N", "max_N", "min_N", "loss_pct"}


def test_simulate_writes_stable_files(tmp_path, capsys):
    args = ["simulate", "en50318", "--quiet", "--out", str(tmp_path)]
    for o in QUICK + ["end_m=400", "section_m=[240, 360]"]:
        args += ["--set", o]
    assert main(args) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["scenario"] == "en50318" and summary["speed_kmh"] == 250.0
    assert summary["band_hz"] == [0.0, 20.0] and summary["section_m"] == [240.0, 360.0]
    p = summary["pantographs"][0]
    assert set(p["total"]) == SUMMARY_STATS
    assert p["collectors"] == [] and p["force_x"] is None and p["force_z"] is None
    assert 100 < p["total"]["mean_N"] < 140 and 0 < summary["uplift_max_mm"] < 100
    df = pd.read_csv(tmp_path / "timeseries.csv")
    for col in ["t_s", "p0_x_m", "p0_fy_N", "p0_fx_N", "p0_fz_N", "p0_c0_fy_N", "p0_c0_ax_ms2",
                "p0_c0_ay_ms2", "p0_c0_az_ms2"]:
        assert col in df.columns
    assert df["t_s"].diff().iloc[1:].max() <= 1 / 2000 * 2 + 1e-12  # at least 1 kHz here (quick dt)
    assert not df.isna().any().any()
    out = capsys.readouterr().out
    assert "standard deviation (N)" in out


@pytest.mark.parametrize("argv, needle", [
    (["simulate", "no-such-scenario"], "unknown scenario"),
    (["simulate", "en50318", "--set", "speed_kmh=fast"], "speed_kmh"),
    (["simulate", "en50318", "--set", "catenary.contact_wire.tenson_N=1"], "tenson_N"),
    (["simulate", "missing.yaml"], "no such file"),
    (["elasticity", "nowhere"], "unknown catenary"),
    (["sweep", "en50318", "--grid", "speed_kmh=300:250:50"], "range is empty"),
    (["sweep", "en50318", "--grid", "pantograph.stifness=1,2"], "stifness"),
    (["sweep", "en50318", "--grid", "speed_kmh=250", "--backend", "slurm"], "--backend"),
])
def test_bad_input_is_one_line_and_exit_2(argv, needle):
    proc = subprocess.run([sys.executable, "-m", "pcenv.cli", *argv], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = strip_notices(proc.stderr).strip().splitlines()
    assert len(lines) == 1 and needle in lines[0]


def test_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    proc = subprocess.run([sys.executable, "-m", "pcenv.cli", "simulate", "en50318", "--out", str(blocker / "sub")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "--out" in proc.stderr and "Traceback" not in proc.stderr


def test_modes_json_lowest_first(tmp_path):
    path = tmp_path / "m.json"
    assert main(["modes", "en50318", "-n", "5", "--set", "mesh.element_length_m=1.0", "--json", str(path)]) == 0
    f = json.loads(path.read_text())["frequencies_hz"]
    assert len(f) == 5 and f == sorted(f) and 0.5 < f[0] < 1.5


def test_statics_reports_balance(capsys):
    assert main(["statics", "en50318", "--set", "mesh.element_length_m=1.0"]) == 0
    out = capsys.readouterr().out
    assert "weight carried 14244.12 N" in out and "sum of holding forces 14244.12 N" in out


def test_python_m_pcenv_is_the_pcenv_command():
    """``python -m pcenv`` parses and fails as ``pcenv`` does (its usage line, exit 2 on bad input)."""
    ok = subprocess.run([sys.executable, "-m", "pcenv", "--help"], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0 and ok.stdout.startswith("usage: pcenv "), ok.stderr
    bad = subprocess.run([sys.executable, "-m", "pcenv", "simulate", "no-such-scenario", "--quiet"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    lines = strip_notices(bad.stderr).strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pcenv simulate: error:") and "no-such-scenario" in lines[0]

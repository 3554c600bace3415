"""``pcenv reproduce`` on the command line: bad input is one line and exit 2."""

import subprocess
import sys

import pytest

from pcenv.cli import build_parser
from pcenv.notice import strip_notices


@pytest.mark.parametrize("argv, needle", [
    (["reproduce", "--study", "no-such-study"], "unknown study"),
    (["reproduce", "--jobs", "0"], "--jobs"),
    (["reproduce", "--set", "solver.kind=fast"], "solver.kind"),
    (["reproduce", "--set", "catenary.mesh.element_lenght_m=1"], "element_lenght_m"),
    (["reproduce", "--study", "missing.yaml"], "no such file"),
])
def test_bad_input_is_one_line_and_exit_2(argv, needle, tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pcenv.cli", *argv, "--out", str(tmp_path), "--quiet"],
                          capture_output=True, text=True)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = strip_notices(proc.stderr).strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pcenv reproduce: error:") and needle in lines[0]


def test_parser_defaults():
    a = build_parser().parse_args(["reproduce"])
    assert (a.out, a.quick, a.jobs, a.set, a.study, a.format) == ("runs/reproduce", False, None, [], [], "npz")
    a = build_parser().parse_args(["reproduce", "--quick", "--jobs", "1", "--set", "solver.kind=modal"])
    assert a.quick and a.jobs == 1 and a.set == ["solver.kind=modal"]


def test_bad_study_file_names_file_and_key(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("study: sweep\nbases: [seed-350-rigid]\nspeeds_kmh: [300, 250]\n")
    proc = subprocess.run([sys.executable, "-m", "pcenv.cli", "reproduce", "--study", str(p), "--out",
                           str(tmp_path / "o"), "--quiet"], capture_output=True, text=True)
    assert proc.returncode == 2 and "bad: speeds_kmh" in proc.stderr and "strictly increasing" in proc.stderr

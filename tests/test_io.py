"""Results are written atomically and reproducibly."""

import hashlib
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pcenv.io import atomic_write_text
from tests.conftest import QUICK

ARGS = ["simulate", "en50318", "--quiet"] + sum((["--set", o] for o in QUICK + ["end_m=380", "section_m=[240, 300]"]), [])


def _run(out: Path, **kw):
    return subprocess.Popen([sys.executable, "-m", "pcenv.cli", *ARGS, "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, **kw)


def _digest(folder: Path) -> dict:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def test_atomic_write_replaces_whole_file(tmp_path):
    path = tmp_path / "a.json"
    atomic_write_text(path, "old")
    atomic_write_text(path, "new" * 1000)
    assert path.read_text() == "new" * 1000
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]  # no temporary file left


def test_same_run_in_two_processes_is_bit_identical(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for out in (a, b):
        assert _run(out).wait(timeout=300) == 0
    da, db = _digest(a), _digest(b)
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    sa.pop("wall_s"), sb.pop("wall_s")
    assert sa == sb
    assert da["timeseries.csv"] == db["timeseries.csv"] and da["scenario.json"] == db["scenario.json"]


@pytest.mark.parametrize("delay_s", [1.0, 3.0])
def test_sigterm_leaves_previous_complete_files(tmp_path, delay_s):
    out = tmp_path / "run"
    assert _run(out).wait(timeout=300) == 0
    before = _digest(out)
    proc = _run(out)
    time.sleep(delay_s)
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=120)
    after = _digest(out)
    names = set(after)
    assert names == set(before), f"stray or missing files: {names ^ set(before)}"
    for name, digest in after.items():
        # each file is the previous complete version or a new complete one
        if digest != before[name]:
            text = (out / name).read_text()
            if name.endswith(".json"):
                json.loads(text)
            else:
                assert text.endswith("\n") and len(text.splitlines()) > 100
    assert proc.returncode != 0 or after != before


def test_atomic_writes_get_the_mode_of_an_ordinary_file(tmp_path):
    import os

    from pcenv.io import atomic_write_text

    mask = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "r.json", "{}")
    finally:
        os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o644  # not mkstemp's 0600


def test_atomic_writes_leave_the_umask_alone(tmp_path, monkeypatch):
    """The umask is read once at import: a write never sets it (another thread could create files
    with mode 0666 while it were 0)."""
    import os

    import pcenv.io

    mask = os.umask(0o022)
    os.umask(mask)
    assert pcenv.io.UMASK == mask

    def no_umask(_mask):
        raise AssertionError("os.umask called during an atomic write")

    monkeypatch.setattr(os, "umask", no_umask)
    path = pcenv.io.atomic_write_bytes(tmp_path / "r.bin", b"x")
    assert path.read_bytes() == b"x" and path.stat().st_mode & 0o777 == 0o666 & ~pcenv.io.UMASK

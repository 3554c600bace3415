"""The package as a user gets it: a wheel built from this tree, installed into a fresh virtual
environment, finds its bundled configurations and runs the simulator and the validation there.

The fresh environment has no pip and no site packages of its own; the dependencies (numpy, scipy,
numba, ...) come from the test's interpreter through a ``.pth`` line, which adds that folder to
the path without running its ``.pth`` files, so the editable install of this checkout stays out.
The commands run from an empty folder, so nothing of the checkout is on the path.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"  # a copy: the build writes build/ and *.egg-info into its source tree
    shutil.copytree(ROOT, src, symlinks=True, ignore=shutil.ignore_patterns(
        ".git", ".venv", "runs", "build", "*.egg-info", "__pycache__", ".pytest_cache", ".hypothesis", "policies"))
    out = base / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
                    "-w", str(out), str(src)], check=True, capture_output=True, text=True)
    wheels = list(out.glob("pcenv-*.whl"))
    assert len(wheels) == 1
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    purelib = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             check=True, capture_output=True, text=True).stdout.strip()
    Path(purelib, "test-dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q", "--no-deps", str(wheels[0])],
                   check=True, capture_output=True, text=True)
    work = base / "work"
    work.mkdir()
    return wheels[0], venv, work


def _run(venv: Path, work: Path, *args: str, timeout: float = 900) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "PCENV_QUIET")}
    env["PCENV_CACHE_DIR"] = str(work / "cache")  # a cold modal cache, and the user's left alone
    return subprocess.run([str(venv / "bin" / args[0]), *args[1:]], cwd=work, env=env, capture_output=True,
                          text=True, timeout=timeout)


def test_the_wheel_carries_every_bundled_configuration(installed):
    wheel, _, _ = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    bundled = {str(p.relative_to(ROOT)) for p in (ROOT / "pcenv" / "configs").rglob("*.yaml")}
    assert len(bundled) >= 15
    assert bundled <= names
    assert "pcenv/controllers/tuned.yaml" in names and "agents/hyperparams/sac.yml" in names


def test_the_installed_package_is_the_wheel_not_the_checkout(installed):
    _, venv, work = installed
    r = _run(venv, work, "python", "-c", "import pcenv, pcenv.config.bundled as b; print(pcenv.__file__); "
             "print(b.available('scenario')); print(b.available('study'))")
    assert r.returncode == 0, r.stderr
    file, scenarios, studies = r.stdout.splitlines()
    assert Path(file).is_relative_to(venv)
    assert "en50318" in scenarios and "seed-350-hybrid" in scenarios
    assert "seed-sweep" in studies and "seed-sweep" not in scenarios


def test_simulate_and_validate_run_from_the_installed_wheel(installed):
    _, venv, work = installed
    r = _run(venv, work, "pcenv", "simulate", "en50318", "--quiet")
    assert r.returncode == 0, r.stderr[-2000:]
    assert (work / "runs" / "en50318" / "summary.json").is_file()
    assert list((work / "cache" / "modal").glob("*.npz"))  # the basis was built and cached from the wheel
    r = _run(venv, work, "pcenv", "validate")
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "std_N" in r.stdout
    r = _run(venv, work, "python", "-m", "pcenv", "--help")
    assert r.returncode == 0 and "simulate" in r.stdout

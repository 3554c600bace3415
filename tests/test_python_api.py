"""The public Python API: lazy names, and docs/python-api.md's examples run as doctests."""

from __future__ import annotations

import doctest
import subprocess
import sys
from pathlib import Path

import pcenv

DOC = Path(__file__).resolve().parents[1] / "docs" / "python-api.md"


def test_python_api_doc_examples_hold():
    failures, tried = doctest.testfile(str(DOC), module_relative=False, optionflags=doctest.ELLIPSIS,
                                       raise_on_error=False, verbose=False)
    assert tried >= 30  # the examples ran (a fence typo would silently skip them)
    assert failures == 0


def test_every_public_name_resolves_to_its_module():
    for name, module in pcenv._LAZY.items():
        obj = getattr(pcenv, name)
        assert obj is getattr(sys.modules[module], name)
    assert set(pcenv._LAZY) <= set(pcenv.__all__) and set(pcenv.__all__) <= set(dir(pcenv))


def test_unknown_attribute_is_an_attribute_error():
    try:
        pcenv.simulatee
    except AttributeError as exc:
        assert "simulatee" in str(exc)
    else:
        raise AssertionError("no AttributeError")


def test_import_pcenv_stays_light():
    code = ("import sys, pcenv; heavy = [m for m in ('numba', 'scipy', 'pcenv.solver', 'pcenv.simulation', "
            "'matplotlib', 'torch') if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"

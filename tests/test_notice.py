"""First-run notices: the modal basis build and the kernel compilation say what they do and where
the result is cached; a warm start and ``--quiet`` say nothing; configured logging takes them."""

from __future__ import annotations

import logging
import os
import subprocess
import sys
import types

import pytest

from pcenv import notice as nt

# a short run on a small line: its modal basis builds in a few seconds
SMALL = ["simulate", "en50318", "--set", "catenary.n_spans=4", "--set", "start_m=30", "--set", "end_m=150",
         "--set", "section_m=[60, 120]", "--out"]


def _simulate(tmp_path, cache, *extra):
    env = dict(os.environ, PCENV_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, "-m", "pcenv", *SMALL, str(tmp_path / "out"), *extra], env=env,
                          capture_output=True, text=True, timeout=600)


def test_a_cold_cache_announces_the_modal_basis_and_a_warm_one_is_silent(tmp_path):
    cache = tmp_path / "cache"
    cold = _simulate(tmp_path, cache, "--quiet")
    assert cold.returncode == 0, cold.stderr
    assert cold.stderr.strip() == ""  # --quiet: no notice either
    cache2 = tmp_path / "cache2"
    first = _simulate(tmp_path, cache2)
    assert first.returncode == 0, first.stderr
    notes = [line for line in first.stderr.splitlines() if line.startswith(nt.PREFIX) and "modal basis" in line]
    assert len(notes) == 1, first.stderr  # (a kernel-compilation notice may come too, where numba cannot cache)
    assert "building the modal basis of the en50318 catenary (4 spans" in notes[0]
    assert str(cache2 / "modal") in notes[0] and "once" in notes[0]
    again = _simulate(tmp_path, cache2)
    assert again.returncode == 0, again.stderr
    assert not [line for line in again.stderr.splitlines() if line.startswith(nt.PREFIX)], again.stderr


def test_a_notice_goes_to_stderr_only_while_logging_is_unconfigured(capsys, monkeypatch):
    root = logging.getLogger()
    monkeypatch.setattr(root, "handlers", [])
    nt.notice("doing slow work")
    assert capsys.readouterr().err == nt.PREFIX + "doing slow work\n"
    records = []

    class Keep(logging.Handler):
        def emit(self, record):
            records.append(record.getMessage())

    monkeypatch.setattr(root, "handlers", [Keep()])
    nt.notice("more slow work")
    assert capsys.readouterr().err == ""  # not written twice
    assert records == ["more slow work"]


def test_quiet_silences_and_restores(capsys, monkeypatch):
    monkeypatch.setattr(logging.getLogger(), "handlers", [])
    nt.quiet()
    try:
        nt.notice("hidden")
        assert capsys.readouterr().err == ""
    finally:
        nt.quiet(False)
    nt.notice("shown")
    assert capsys.readouterr().err == nt.PREFIX + "shown\n"


def test_the_environment_variable_silences_worker_processes(capsys, monkeypatch):
    monkeypatch.setattr(logging.getLogger(), "handlers", [])
    monkeypatch.setenv("PCENV_QUIET", "1")
    nt.notice("hidden")
    assert capsys.readouterr().err == ""
    monkeypatch.setenv("PCENV_QUIET", "0")
    nt.notice("shown")
    assert capsys.readouterr().err == nt.PREFIX + "shown\n"


def test_quiet_on_the_command_line_reaches_child_processes(monkeypatch):
    from pcenv.cli import main

    monkeypatch.delenv("PCENV_QUIET", raising=False)
    seen = {}

    def probe(args):
        seen["env"] = os.environ.get("PCENV_QUIET")
        return 0

    import pcenv.cli as cli

    parser = cli.build_parser()
    monkeypatch.setattr(cli, "build_parser", lambda: parser)
    for action in parser._subparsers._group_actions[0].choices.values():
        action.set_defaults(func=probe)
    assert main(["simulate", "en50318", "--quiet"]) == 0
    assert seen["env"] == "1" and "PCENV_QUIET" not in os.environ  # set for the command, restored after
    assert main(["simulate", "en50318"]) == 0 and seen["env"] is None


def test_strip_notices_keeps_every_other_line():
    text = f"{nt.PREFIX}building\npcenv simulate: error: x = 1: bad\n{nt.PREFIX}compiling\n"
    assert nt.strip_notices(text) == "pcenv simulate: error: x = 1: bad"


@pytest.mark.parametrize("index, announced", [({}, True), ({"sig": "entry"}, False)])
def test_the_kernel_compilation_is_announced_only_without_a_usable_disk_cache(monkeypatch, capsys, index,
                                                                             announced):
    from pcenv.solver.modal import stepper as modal

    fake_file = types.SimpleNamespace(_load_index=lambda: index)
    fake = types.SimpleNamespace(signatures=[], _cache=types.SimpleNamespace(_cache_file=fake_file,
                                                                              _cache_path="/some/cache"))
    monkeypatch.setattr(modal.kern, "run_steps", fake)
    monkeypatch.setattr(logging.getLogger(), "handlers", [])
    modal._announce_compilation()
    err = capsys.readouterr().err
    if announced:
        assert err.startswith(nt.PREFIX + "compiling the modal solver's kernel") and "/some/cache" in err
    else:
        assert err == ""

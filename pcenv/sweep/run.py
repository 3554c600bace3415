"""``pcenv sweep``: every combination of a grid over a scenario, run in parallel and resumable, into
one results table (CSV and Parquet) and plots.

Each case is the scenario with ``--set`` overrides, then the combination's ``key=value``
overrides, then, with ``--repeats N``, repeat r's seeds of the scenario's random irregularities
(random profile and dropper errors: their seeds plus r). Cases are stored and resumed as ``pcenv
reproduce`` stores them (:mod:`pcenv.reproduce.jobs`: one record per case, keyed by the resolved
scenario's hash; the same planner and worker pool, :mod:`pcenv.reproduce.runner`): a re-run with
the same ``--out`` skips the finished cases, a case whose solver fails is recorded with its error
in the table (and run again next time), and an interrupt leaves the table of the finished cases.
Backend ``local`` is a pool of worker processes, one core each; ``ray`` runs each case as a Ray
task (:mod:`pcenv.sweep.ray_backend`: a local Ray of ``jobs`` CPUs, or the cluster at ``address``).
"""

from __future__ import annotations

import hashlib
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from pcenv.config.bundled import load_scenario
from pcenv.errors import ConfigError
from pcenv.io import ensure_writable_dir
from pcenv.reproduce import jobs as J
from pcenv.reproduce.runner import default_jobs, plan, run_cases
from pcenv.reproduce.studies import Case
from pcenv.sweep.grid import Axis, combinations, parse_grid
from pcenv.sweep.table import FAILED_DIR, TABLE_CSV, plot_table, results_table, write_table

BACKENDS = ("local", "ray")


@dataclass(frozen=True)
class SweepCase:
    """One case of a sweep: its grid values (override texts by key), its repeat and the case run."""

    values: dict
    repeat: int
    case: Case


def _case_id(values: dict, repeat: int, repeats: int) -> str:
    """A file-name safe id from the grid values (a hash suffix where it would be long)."""
    text = "__".join(f"{k}={v}" for k, v in values.items()) + (f"__rep{repeat}" if repeats > 1 else "")
    safe = re.sub(r"[^A-Za-z0-9._=+-]", "_", text)
    if len(safe) > 120:
        safe = safe[:100] + "__" + hashlib.sha256(text.encode()).hexdigest()[:12]
    return safe


def _seed_overrides(scenario, repeat: int) -> list[str]:
    """Repeat r: the random irregularities' seeds plus r."""
    irr = scenario.irregularity
    out = []
    if irr.random_profile is not None:
        out.append(f"irregularity.random_profile.seed={irr.random_profile.seed + repeat}")
    if irr.dropper_errors is not None:
        out.append(f"irregularity.dropper_errors.seed={irr.dropper_errors.seed + repeat}")
    return out


def build_cases(scenario: str, axes: tuple[Axis, ...], overrides: Iterable[str] = (),
                repeats: int = 1) -> list[SweepCase]:
    """Every case of the sweep, each scenario resolved and validated (a bad key or value raises a
    ConfigError naming the grid key and the value, before anything runs)."""
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ConfigError("--repeats", repeats, "must be an integer >= 1")
    base_over = tuple(overrides)
    base = load_scenario(scenario, base_over)
    if repeats > 1 and not _seed_overrides(base, 1):
        raise ConfigError("--repeats", repeats, "repeats need a random irregularity (irregularity.random_profile "
                          "or irregularity.dropper_errors) whose seed they vary; this scenario has none, so its "
                          "repeats would be the same case")
    out = []
    for combo in combinations(axes):
        values = {a.key: v for a, v in zip(axes, combo)}
        grid_over = tuple(f"{k}={v}" for k, v in values.items())
        try:
            sc = load_scenario(scenario, base_over + grid_over)
        except ConfigError as exc:
            raise ConfigError("--grid", ", ".join(grid_over), f"does not make a valid scenario: {exc}") from None
        for r in range(repeats):
            over = base_over + grid_over + tuple(_seed_overrides(sc, r))
            sc_r = load_scenario(scenario, over) if r else sc
            cid = _case_id(values, r, repeats)
            case = Case(cid, "sweep", "sweep", str(scenario), float(sc_r.speed_kmh), ";".join(grid_over), over, (),
                        sc_r)
            out.append(SweepCase(values, r, case))
    return out


@dataclass
class SweepOutcome:
    out: Path
    table: "object"  # pandas.DataFrame
    n_cases: int
    n_run: int
    n_skipped: int
    failures: list[tuple[str, str]]
    plots: list[Path]
    wall_s: float
    interrupted: bool = False


def sweep(scenario: str, grid: Iterable[str], out: str | Path = "runs/sweep", overrides: Iterable[str] = (),
          repeats: int = 1, backend: str = "local", jobs: int | None = None, progress: bool = True,
          log: Callable[[str], None] | None = None, plots: bool = True, address: str | None = None) -> SweepOutcome:
    """Run (or resume) the sweep into ``out``; write ``results.csv``, ``results.parquet`` and
    ``plots/`` (also after an interrupt, with the cases finished by then)."""
    t0 = time.perf_counter()
    if backend not in BACKENDS:
        raise ConfigError("--backend", backend, f"must be one of {list(BACKENDS)}")
    if address is not None and backend != "ray":
        raise ConfigError("--address", address, "is the Ray cluster to join: give it with --backend ray")
    if backend == "ray":
        from pcenv.sweep.ray_backend import _import_ray

        _import_ray()  # (says how to install Ray before anything is checked or run)
    jobs = default_jobs() if jobs is None else jobs
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ConfigError("--jobs", jobs, "must be an integer >= 1")
    axes = parse_grid(grid)
    cases = build_cases(scenario, axes, overrides, repeats)
    out = ensure_writable_dir(out, "--out")
    (out / "cases").mkdir(parents=True, exist_ok=True)
    J.clean_stale_temp(out)
    p = plan(out, [c.case for c in cases])
    n_run = sum(1 + len(a) for _, a in p.groups)
    if log:
        where = f"{jobs} process(es)" if backend == "local" else (f"Ray at {address}" if address else
                                                                  f"a local Ray of {jobs} CPUs")
        log(f"{len(cases)} cases: {len(p.done)} stored, {len(p.copies)} copied, {n_run} to run "
            f"in {len(p.groups)} runs on {where}")
    failures: list[tuple[str, str]] = []
    interrupted = False
    try:
        if backend == "ray":
            from pcenv.sweep.ray_backend import run_cases_ray

            failures = run_cases_ray(out, p, jobs, address, progress, log)
        else:
            failures = run_cases(out, p, jobs, "npz", progress, log, desc="sweep")
    except KeyboardInterrupt:
        interrupted = True
    _store_failures(out, failures, p.hashes)
    table = results_table(out, cases, [a.key for a in axes], p.hashes)
    write_table(out, table)
    figs = plot_table(out / "plots", table, [a.key for a in axes]) if plots and not interrupted else []
    outcome = SweepOutcome(out, table, len(cases), n_run, len(p.done), failures, figs,
                           time.perf_counter() - t0, interrupted)
    if interrupted:
        raise SweepInterrupted(outcome)
    return outcome


class SweepInterrupted(KeyboardInterrupt):
    """An interrupt during the sweep, after the table of the finished cases was written."""

    def __init__(self, outcome: SweepOutcome):
        super().__init__(f"interrupted: {outcome.out / TABLE_CSV} holds the cases finished so far")
        self.outcome = outcome


def _store_failures(out: Path, failures: list[tuple[str, str]], hashes: dict) -> None:
    """One small record per failed case (its error and config hash), read by the table; a failed
    case is not stored as done, so a re-run tries it again."""
    import json

    from pcenv.io import atomic_write_text

    folder = out / FAILED_DIR
    for cid, msg in failures:
        folder.mkdir(parents=True, exist_ok=True)
        atomic_write_text(folder / f"{cid}.json", json.dumps({"case": cid, "hash": hashes[cid], "error": msg}))

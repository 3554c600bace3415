"""``pcenv reproduce``: run every case of every study (in parallel, resumable), then figures and report.

The solver of each case is the one its scenario names (``solver.kind``), so ``--set solver.kind=modal``
runs the whole reproduction on the fast solver. ``--quick`` applies :data:`QUICK_SET` before the
user's ``--set`` (which can override it) and the studies' ``quick_speeds_kmh``.
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

from pcenv.errors import ConfigError, SimulationError
from pcenv.reproduce import jobs as J
from pcenv.reproduce.studies import Case, available_studies, expand_all, load_study

QUICK_SET = ("catenary.mesh.element_length_m=1.0", "solver.dt_s=0.001")
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")


def describe_settings(cases: list[Case]) -> str:
    """Mesh and time step of the cases, e.g. 'mesh 1 m, time step 1 ms'."""
    mesh = sorted({c.scenario.catenary.mesh.element_length_m for c in cases})
    dt = sorted({c.scenario.solver.dt_s * 1e3 for c in cases})
    return (f"mesh {', '.join(f'{m:g}' for m in mesh)} m, time step {', '.join(f'{d:g}' for d in dt)} ms")


def default_jobs() -> int:
    return max(1, min(2, os.cpu_count() or 1))


@dataclass
class Plan:
    cases: list[Case]
    hashes: dict[str, str]  # case id -> config hash
    done: list[str]  # stored with a matching hash: skipped
    groups: list[tuple[Case, list[Case]]]  # to run: one case per distinct hash, plus its aliases
    copies: list[tuple[Case, str]] = field(default_factory=list)  # to copy from a stored case of the same hash


def _cost(case: Case) -> float:
    """Rough relative cost (steps x model weight x pantographs x line length), to start long runs first."""
    s = case.scenario
    weight = {"hybrid": 2.3, "rigid": 1.0, "lumped": 0.8}.get(s.pantograph.kind, 1.0)
    steps = s.duration_s / s.solver.dt_s
    return steps * weight * len(s.pantograph_offsets_m) * (0.5 + 0.5 * s.catenary.length_m / 500.0)


def plan(out: Path, cases: list[Case]) -> Plan:
    """Which cases are stored already (same hash), which to copy, which to run (grouped by hash)."""
    hashes = {c.id: J.config_hash(c.scenario) for c in cases}
    done = [c.id for c in cases if J.is_done(out, c.id, hashes[c.id])]
    done_by_hash = {hashes[cid]: cid for cid in done}
    by_hash: dict[str, list[Case]] = {}
    copies = []
    for c in cases:
        if c.id in done:
            continue
        h = hashes[c.id]
        if h in done_by_hash:
            copies.append((c, done_by_hash[h]))
        else:
            by_hash.setdefault(h, []).append(c)
    groups = sorted(((g[0], g[1:]) for g in by_hash.values()), key=lambda g: -_cost(g[0]))
    return Plan(cases, hashes, done, groups, copies)


def _with_single_threads():
    """Worker processes each take one core: keep BLAS/numba from starting threads of their own."""
    saved = {k: os.environ.get(k) for k in THREAD_VARS}
    for k in THREAD_VARS:
        os.environ.setdefault(k, "1")
    return saved


def _restore(saved: dict):
    for k, v in saved.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v


def store_copies(out: Path, p: Plan) -> None:
    """The plan's cases whose config is stored under another id: copied, not run."""
    for c, src in p.copies:
        J.copy_case(Path(out), src, J.case_meta(c, p.hashes[c.id]))


def run_cases(out: Path, p: Plan, jobs: int, fmt: str = "npz", progress: bool = True,
              log: Callable[[str], None] | None = None, desc: str = "reproduce") -> list[tuple[str, str]]:
    """Run the plan's groups with ``jobs`` processes; returns the failures as (case, message)."""
    out = Path(out)
    store_copies(out, p)
    if not p.groups:
        return []
    bar = None
    total = sum(int(round(g[0].scenario.duration_s / g[0].scenario.solver.dt_s)) for g in p.groups)
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total, desc=f"{desc}: {len(p.groups)} runs", unit="step", mininterval=1.0,
                   file=sys.stderr)
    failures: list[tuple[str, str]] = []

    def finished(case: Case, result: dict | None, error: BaseException | None):
        if bar is not None:
            bar.update(int(round(case.scenario.duration_s / case.scenario.solver.dt_s)))
            bar.set_postfix_str(case.id, refresh=False)
        say = bar.write if bar is not None else log  # keep log lines clear of the bar
        if error is not None:
            failures.append((case.id, str(error)))
            if log:
                say(f"{case.id}: failed: {error}")
        elif log:
            aliases = f" (also stored as {', '.join(result['aliases'])})" if result.get("aliases") else ""
            say(f"{case.id}: {result['wall_s']:.1f} s{aliases}")

    try:
        if jobs <= 1 or len(p.groups) == 1:
            for case, aliases in p.groups:
                try:
                    res = J.run_case(str(out), case, p.hashes[case.id], fmt, tuple(aliases))
                    finished(case, res, None)
                except SimulationError as exc:
                    finished(case, None, exc)
        else:
            import multiprocessing as mp

            saved = _with_single_threads()
            try:
                pool = ProcessPoolExecutor(max_workers=min(jobs, len(p.groups)), mp_context=mp.get_context("spawn"))
            finally:
                _restore(saved)
            try:
                pending = {pool.submit(J.run_case, str(out), case, p.hashes[case.id], fmt, tuple(aliases)): case
                           for case, aliases in p.groups}
                while pending:
                    ready, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in ready:
                        case = pending.pop(fut)
                        exc = fut.exception()
                        if exc is not None and not isinstance(exc, SimulationError):
                            raise exc
                        finished(case, fut.result() if exc is None else None, exc)
            except BaseException:
                pool.shutdown(wait=True, cancel_futures=True)  # workers unwind their temp files
                raise
            pool.shutdown(wait=True)
    finally:
        if bar is not None:
            bar.close()
    return failures


@dataclass
class Outcome:
    out: Path
    report: Path
    findings: list
    n_cases: int
    n_run: int
    n_skipped: int
    failures: list[tuple[str, str]]
    wall_s: float


def reproduce(out: str | Path = "runs/reproduce", quick: bool = False, jobs: int | None = None,
              overrides: Iterable[str] = (), studies: Iterable[str] | None = None, fmt: str = "npz",
              progress: bool = True, log: Callable[[str], None] | None = None,
              command: str | None = None) -> Outcome:
    """Run (or resume) the reproduction into ``out`` and write ``figures/``, ``report.md``, ``findings.json``."""
    from pcenv.reproduce import figures as FIG
    from pcenv.reproduce import findings as FND
    from pcenv.reproduce import report as REP

    t0 = time.perf_counter()
    jobs = default_jobs() if jobs is None else jobs
    if jobs < 1:
        raise ConfigError("--jobs", jobs, "must be at least 1")
    if fmt not in J.SERIES_FORMATS:
        raise ConfigError("--format", fmt, f"must be one of {list(J.SERIES_FORMATS)}")
    user = tuple(overrides)
    run_over = (QUICK_SET if quick else ()) + user
    names = list(studies) if studies is not None else available_studies()
    if not names:
        raise ConfigError("studies", names, "no study to run")
    cases = expand_all([load_study(n) for n in names], quick, run_over)
    out = Path(out)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    J.clean_stale_temp(out)
    p = plan(out, cases)
    if log:
        log(f"{len(cases)} cases: {len(p.done)} stored, {len(p.copies)} copied, "
            f"{sum(1 + len(a) for _, a in p.groups)} to run in {len(p.groups)} runs on {jobs} process(es)")
    failures = run_cases(out, p, jobs, fmt, progress, log)
    failed = {cid for cid, _ in failures}
    stored = [J.load_case(out, c.id) for c in cases if c.id not in failed and J.read_record(out, c.id) is not None]
    cs = FND.CaseSet(stored)
    findings = FND.all_findings(cs)
    t2 = FND.table2(cs)
    t3 = FND.table3(cs)
    figs = FIG.make_figures(cs, out / "figures")
    solvers = sorted({c.scenario.solver.kind for c in cases})
    wall = time.perf_counter() - t0
    notes = REP.notes_for(findings)
    if failures:
        notes += [f"case `{cid}` failed: {msg}" for cid, msg in failures]
    settings = describe_settings(cases)
    if user:
        settings += "; overrides " + ", ".join(f"`{o}`" for o in user)
    info = {"command": command or ("pcenv reproduce" + (" --quick" if quick else "")),
            "mode": "quick" if quick else "full", "settings": settings, "solver": ", ".join(solvers),
            "wall_s": wall, "n_cases": len(cases), "notes": notes}
    text = REP.render_report(findings, t2, t3, figs, REP.case_rows(c.record for c in stored), info)
    report = REP.write_report(out, text, REP.findings_json(findings, t2, t3))
    return Outcome(out, report, findings, len(cases), len(p.groups), len(p.done), failures, wall)

"""The sweep's Ray backend: each case a Ray task (one CPU), on a local Ray instance started for the
sweep (``jobs`` CPUs) or on the cluster at ``address``.

A task simulates its case and returns the record and the time series to the driver, which stores
them in ``out`` exactly as the local backend's workers do (:func:`pcenv.reproduce.jobs.store_case`),
so ``out`` needs to be on the driver's disk only, and the same inputs give the same table whichever
backend ran them. Ray is imported here only; without it the backend says how to install it.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Callable

from pcenv.errors import ConfigError, SimulationError
from pcenv.reproduce import jobs as J
from pcenv.reproduce.runner import THREAD_VARS, store_copies

INSTALL = "needs Ray, an optional extra: pip install 'pcenv[ray]'"


def _import_ray():
    try:
        import ray
    except ImportError:
        raise ConfigError("--backend", "ray", INSTALL) from None
    return ray


def _task(case, hash_: str):
    """What a Ray worker runs: the case's simulation, nothing written."""
    return J.simulate_case(case, hash_)


@contextmanager
def ray_session(num_cpus: int | None = None, address: str | None = None, one_core_tasks: bool = False):
    """Ray for one command: started here (a local instance of ``num_cpus`` CPUs, or the cluster at
    ``address``) unless it runs already, and shut down at the end if it was started here.
    ``one_core_tasks``: the tasks' BLAS and numba keep to one thread, as the local workers."""
    ray = _import_ray()
    started = not ray.is_initialized()
    if started:
        kwargs = dict(include_dashboard=False, log_to_driver=False, logging_level="ERROR")
        if one_core_tasks:
            kwargs["runtime_env"] = {"env_vars": {k: "1" for k in THREAD_VARS}}
        if address is None:
            ray.init(num_cpus=num_cpus, **kwargs)
        else:
            ray.init(address=address, **kwargs)
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()


def run_cases_ray(out: Path, p, jobs: int, address: str | None = None, progress: bool = True,
                  log: Callable[[str], None] | None = None) -> list[tuple[str, str]]:
    """The plan's groups as Ray tasks; returns the failures (case, message) as the local backend does."""
    out = Path(out)
    store_copies(out, p)
    if not p.groups:
        return []
    bar = None
    failures: list[tuple[str, str]] = []
    pending: dict = {}
    with ray_session(jobs, address, one_core_tasks=True) as ray:
        try:
            remote = ray.remote(num_cpus=1, max_retries=0)(_task)
            pending = {remote.remote(case, p.hashes[case.id]): (case, aliases) for case, aliases in p.groups}
            if progress:
                from tqdm import tqdm

                bar = tqdm(total=len(pending), desc=f"sweep on Ray: {len(pending)} runs", unit="case",
                           file=sys.stderr)
            say = bar.write if bar is not None else log
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    case, aliases = pending.pop(ref)
                    try:
                        meta, columns = ray.get(ref)
                    except ray.exceptions.RayTaskError as exc:
                        cause = getattr(exc, "cause", None)
                        if not isinstance(cause, SimulationError):
                            raise
                        failures.append((case.id, str(cause)))
                        if say:
                            say(f"{case.id}: failed: {cause}")
                    else:
                        res = J.store_case(out, case, p.hashes[case.id], meta, columns, "npz", tuple(aliases))
                        if say:
                            say(f"{case.id}: {res['wall_s']:.1f} s")
                    if bar is not None:
                        bar.update(1)
        except BaseException:
            for ref in pending:  # (an interrupt: the tasks not finished are cancelled)
                try:
                    ray.cancel(ref, force=True)
                except Exception:  # (already finished)
                    pass
            raise
        finally:
            if bar is not None:
                bar.close()
    return failures

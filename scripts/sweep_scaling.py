"""Cases per hour of `pcenv sweep` against workers and backend on this machine, and the fixed cost
of a Ray task beside a case's own cost (docs/scaling.md).

Usage: .venv/bin/python scripts/sweep_scaling.py [--cases N] [--scenario NAME] [--json FILE]
A sweep of N cases (default 12: the seed paper's case, `seed-350-hybrid`, on the modal solver at
its bundled settings, over speeds 250, 260, ... km/h; about 2 s of simulation each here) is run from an empty folder with the local
backend on 1 and 2 workers and with Ray on a local instance of 2 CPUs (its start included, and
apart), each after one untimed warm-up case in a folder of its own so that the numba and modal
caches are warm. Then 200 empty Ray tasks are timed one after another (round trip) and 200 at once.
"""
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from pcenv.sweep import sweep



def nothing():
    return 0


def main():
    args = sys.argv[1:]
    n = int(args[args.index("--cases") + 1]) if "--cases" in args else 12
    scenario = args[args.index("--scenario") + 1] if "--scenario" in args else "seed-350-hybrid"
    out_json = args[args.index("--json") + 1] if "--json" in args else None
    SHORT = ["solver.kind=modal"]
    speeds = ",".join(str(250 + 10 * i) for i in range(n))
    tmp = Path(tempfile.mkdtemp(prefix="sweep-scaling-"))
    sweep(scenario, ["speed_kmh=240"], tmp / "warm", SHORT, jobs=1, progress=False, plots=False)
    rows = []
    for backend, jobs in (("local", 1), ("local", 2), ("ray", 2)):
        folder = tmp / f"{backend}-{jobs}"
        t0 = time.perf_counter()
        o = sweep(scenario, [f"speed_kmh={speeds}"], folder, SHORT, backend=backend, jobs=jobs, progress=False,
                  plots=False)
        wall = time.perf_counter() - t0
        case_s = float(np.median(o.table["wall_s"]))
        rows.append({"scenario": scenario, "backend": backend, "workers": jobs, "cases": n, "wall_s": wall, "cases_per_hour": 3600 * n / wall,
                     "median_case_simulation_s": case_s})
        print(f"{backend:5s} {jobs} workers: {n} cases in {wall:.1f} s = {3600 * n / wall:,.0f} cases/h "
              f"(median case simulation {case_s:.2f} s)", flush=True)
    import ray

    t0 = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    init_s = time.perf_counter() - t0


    remote = ray.remote(num_cpus=1)(nothing)
    ray.get(remote.remote())
    t0 = time.perf_counter()
    for _ in range(200):
        ray.get(remote.remote())
    serial_ms = (time.perf_counter() - t0) / 200 * 1e3
    t0 = time.perf_counter()
    ray.get([remote.remote() for _ in range(200)])
    batch_ms = (time.perf_counter() - t0) / 200 * 1e3
    ray.shutdown()
    print(f"Ray: start {init_s:.1f} s; an empty task {serial_ms:.2f} ms one after another, {batch_ms:.2f} ms each "
          f"when 200 are submitted at once")
    shutil.rmtree(tmp, ignore_errors=True)
    if out_json:
        Path(out_json).write_text(json.dumps({"sweeps": rows, "ray_init_s": init_s, "ray_task_serial_ms": serial_ms,
                                              "ray_task_batch_ms": batch_ms}, indent=1))


if __name__ == "__main__":
    main()

"""The batched kernel alone on one thread and on two with three smallest hand-outs (the guided
chunks' MIN_CHUNK of pcenv/solver/modal/batch.py: 4, the default, 16 and 32 copies), four vector
environments stepped interleaved one control step at a time (order rotated), after the benchmark's
warm-up. Prints the median time per step of each and the two-thread rates over the one-thread one.

Usage: .venv/bin/python scripts/chunk_size_ab.py ID [STEPS]   (N = 64 copies; default 300 steps)
"""
import sys
import time

import numpy as np

from pcenv.envs.vector_benchmark import make_venv, warm_up
from pcenv.solver.modal import batch as MB


def main():
    env_id = sys.argv[1]
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 300
    N = 64
    sizes = {"1t": None, "2t-mc4": 4, "2t-mc16": 16, "2t-mc32": 32}
    envs = {k: make_venv(env_id, N, 1 if v is None else 2) for k, v in sizes.items()}
    a = np.zeros(envs["1t"].action_space.shape, dtype=np.float32)
    for v in envs.values():
        warm_up(v, a)
    rows = np.arange(N)
    times = {k: [] for k in envs}
    keys = list(envs)
    default = MB.MIN_CHUNK
    try:
        for i in range(steps):
            for k in keys[i % 4:] + keys[:i % 4]:
                MB.MIN_CHUNK = sizes[k] or default
                t = time.perf_counter_ns()
                envs[k].unwrapped._batch.run(rows)
                times[k].append(time.perf_counter_ns() - t)
    finally:
        MB.MIN_CHUNK = default
    med = {k: float(np.median(x)) / 1e3 for k, x in times.items()}
    print(f"{env_id}, N={N}, kernel alone, median us per step: " + ", ".join(f"{k} {v:.0f}" for k, v in med.items()))
    print("  two threads / one: " + ", ".join(f"{k} {med['1t'] / v:.3f}" for k, v in med.items() if k != "1t"))
    for v in envs.values():
        v.close()


if __name__ == "__main__":
    main()

"""Where two threads lose against two processes in the batched kernel: per control step of N copies
on two threads, each thread's busy time (the sum of its chunks' calls), the step's wall time, and
so the time a thread waits at the step's end (wall minus its busy time), beside the same copies'
kernel time on one thread. Kernel alone (batch.run with zero forces), after the benchmark's warm-up.

Usage: .venv/bin/python scripts/two_thread_loss.py [ID] [N] [STEPS]   (default PantographLite-v0 64 200)
Prints medians over the steps: one-thread step, two-thread step, each thread's busy time, their
sum over the one-thread step (above 1: the copies cost more when two threads run them at once),
and the wait of the thread that finished first.
"""
import sys
import threading
import time

import numpy as np

from pcenv.envs.vector_benchmark import make_venv, warm_up
from pcenv.solver.modal import batch as MB


def main():
    env_id = sys.argv[1] if len(sys.argv) > 1 else "pcenv/PantographLite-v0"
    N = int(sys.argv[2]) if len(sys.argv) > 2 else 64
    steps = int(sys.argv[3]) if len(sys.argv) > 3 else 200
    one, two = make_venv(env_id, N, 1), make_venv(env_id, N, 2)
    a = np.zeros(one.action_space.shape, dtype=np.float32)
    warm_up(one, a)
    warm_up(two, a)
    busy = {}
    real_bound = MB._RUN_BATCH.bound

    def timed_bound(args):
        entry = real_bound(args)

        def timed(*call_args):
            t = time.perf_counter_ns()
            try:
                return entry(*call_args)
            finally:
                k = threading.get_ident()
                busy[k] = busy.get(k, 0) + time.perf_counter_ns() - t
        return timed

    MB._RUN_BATCH.bound = timed_bound
    rows = np.arange(N)
    t1, t2, b_fast, b_slow = [], [], [], []
    for i in range(steps):
        t = time.perf_counter_ns()
        one.unwrapped._batch.run(rows)
        t1.append(time.perf_counter_ns() - t)
        busy.clear()
        t = time.perf_counter_ns()
        two.unwrapped._batch.run(rows)
        t2.append(time.perf_counter_ns() - t)
        vals = sorted(busy.values())
        if len(vals) == 2:
            b_fast.append(vals[0])
            b_slow.append(vals[1])
    med = lambda x: float(np.median(x)) / 1e3  # noqa: E731
    m1, m2 = med(t1), med(t2)
    fast, slow = med(b_fast), med(b_slow)
    print(f"{env_id}, N={N}, {steps} steps (kernel alone), medians in us:")
    print(f"  one thread: {m1:.0f}; two threads: {m2:.0f} (two / one rate {m1 / m2:.3f})")
    print(f"  two threads' busy time: {fast:.0f} and {slow:.0f}; their sum / one thread's step "
          f"{(fast + slow) / m1:.3f}; the first to finish waits {m2 - fast:.0f}, the step beyond the "
          f"slower one's busy time {m2 - slow:.0f}")
    print(f"  steps where both threads ran chunks: {len(b_fast)} of {steps}")
    one.close()
    two.close()


if __name__ == "__main__":
    main()

"""The cost of one call of the batched kernel with no copy (the fixed cost of each chunk handed
to a thread in a two-thread step): through FastCall's per-call fingerprint against the entry point
bound once per step (FastCall.bound). Usage: .venv/bin/python scripts/chunk_dispatch_cost.py"""
import time, numpy as np, gymnasium as gym, pcenv  # noqa
from pcenv.solver.modal import batch as MB
for env_id in ("pcenv/Pantograph-v0", "pcenv/PantographLite-v0"):
    v = gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point", threads=1)
    v.reset(seed=0)
    m = next(iter(v.unwrapped._batch.batches.values()))
    args = m._args(); e = np.zeros(0, dtype=np.int64)
    MB._RUN_BATCH(e, *args); entry = MB._RUN_BATCH.bound(args)
    for name, f in (("FastCall per call", lambda: MB._RUN_BATCH(e, *args)), ("bound entry", lambda: entry(e, *args))):
        ts = []
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(2000):
                f()
            ts.append((time.perf_counter() - t0) / 2000)
        print(env_id, name, f"{1e6 * min(ts):.1f} us per call (best of 5 x 2000)")

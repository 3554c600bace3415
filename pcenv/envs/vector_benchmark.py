"""Steps per second of the native vector environments against the number of copies and threads,
beside the compiled physics alone on the same batch (``pcenv benchmark --batched``).

For each id, number of copies N and threads: the vector environment is reset (seed 0), stepped 20
control steps with zero actions, then timed over 100 more (``env`` rate: copy-steps per second, N
times the vector steps); then reset and stepped the same 20 steps again, and the same batch's kernel
alone is called 100 times with the same (zero) forces (``kernel`` rate). Three such rounds
alternate and the best of each is kept. Every N is timed over the same part of the episode. ``env / kernel`` is the share of a step the physics takes (1: the Python and numpy
around it cost nothing), from timings seconds apart; ``kernel share`` measures the same share inside
the environment's own steps (the kernel call timed within each step; the median over the rounds),
which a machine whose speed drifts between the two timings does not move. Memory per copy: the
batch's arrays and the episode records.
"""

from __future__ import annotations

import time

import numpy as np

SIZES = (1, 4, 16, 64, 256)
IDS = ("pcenv/Pantograph-v0", "pcenv/DoublePantograph-v0", "pcenv/PantographLite-v0")


WARMUP_STEPS = 20  # control steps before the timed window: every N is timed over the same part of
TIMED_STEPS = 100  # an episode (its first steps are cheaper: modes at rest are skipped)


def measure_batch(env_id: str, n_copies: int, threads: int, quick: bool = False, rounds: int = 3) -> dict:
    """One row: env and kernel-only copy-steps per second over control steps 20-120 of an episode
    (the best of ``rounds`` alternating rounds, each from a fresh reset), their ratio, bytes per copy."""
    import gymnasium as gym

    import pcenv  # noqa: F401  (registers the ids)

    venv = gym.make_vec(env_id, num_envs=n_copies, vectorization_mode="vector_entry_point", threads=threads)
    u = venv.unwrapped
    n_calls = 20 if quick else TIMED_STEPS
    a = np.zeros(venv.action_space.shape, dtype=np.float32)
    batch, rows = u._batch, np.arange(n_copies)
    run = batch.run
    inside = [0.0]

    def timed_run(r):  # the kernel's own time inside the environment's steps
        t = time.perf_counter()
        try:
            return run(r)
        finally:
            inside[0] += time.perf_counter() - t

    env_s = kernel_s = float("inf")
    shares = []
    for _ in range(1 if quick else rounds):
        for timed in ("env", "kernel"):
            venv.reset(seed=0)
            for _ in range(WARMUP_STEPS):
                venv.step(a)
            batch.f_extra[:] = 0.0  # (action 0: the actuator's force is 0)
            if timed == "env":
                inside[0] = 0.0
                batch.run = timed_run
                try:
                    t0 = time.perf_counter()
                    for _ in range(n_calls):
                        venv.step(a)
                    dt = time.perf_counter() - t0
                finally:
                    del batch.run
                env_s = min(env_s, dt)
                shares.append(inside[0] / dt)
            else:
                t0 = time.perf_counter()
                for _ in range(n_calls):
                    batch.run(rows)
                kernel_s = min(kernel_s, time.perf_counter() - t0)
    row = {"id": env_id, "n_envs": n_copies, "threads": threads, "calls": n_calls,
           "env_steps_per_s": n_copies * n_calls / env_s, "kernel_steps_per_s": n_copies * n_calls / kernel_s,
           "kernel_share": float(np.median(shares)), "bytes_per_copy": u.nbytes / n_copies}
    row["env_over_kernel"] = row["env_steps_per_s"] / row["kernel_steps_per_s"]
    venv.close()
    return row


def batched_rates(ids=IDS, sizes=SIZES, threads=(1, 2), quick: bool = False, progress=None) -> list[dict]:
    """Rows of :func:`measure_batch` over ids, sizes and threads (threads > sizes skipped)."""
    out = []
    for env_id in ids:
        for n in sizes:
            for th in threads:
                if th > n:
                    continue
                row = measure_batch(env_id, n, th, quick)
                out.append(row)
                if progress:
                    progress(row)
    return out


def format_batched(rows: list[dict], single: dict | None = None) -> str:
    """Markdown table; ``single``: {id: steps/s of the single environment} for the last column."""
    lines = ["| id | copies | threads | env steps/s | kernel steps/s | env / kernel | kernel share of a step | "
             "vs single env | MB per copy |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        vs = f"{r['env_steps_per_s'] / single[r['id']]:.2f}x" if single and r["id"] in single else ""
        lines.append(f"| {r['id']} | {r['n_envs']} | {r['threads']} | {r['env_steps_per_s']:,.0f} | "
                     f"{r['kernel_steps_per_s']:,.0f} | {r['env_over_kernel']:.3f} | {r['kernel_share']:.3f} | {vs} | "
                     f"{r['bytes_per_copy'] / 1e6:.2f} |")
    return "\n".join(lines)

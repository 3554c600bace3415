"""Steps per second of the native vector environments against the number of copies and threads,
beside the compiled physics alone on the same batch (``pcenv benchmark --batched``).

For each id, number of copies N and threads: the vector environment is reset (seed 0), stepped 20
control steps with zero actions, then timed over 100 more (``env`` rate: copy-steps per second, N
times the vector steps); then reset and stepped the same 20 steps again, and the same batch's kernel
alone is called 100 times with the same (zero) forces (``kernel`` rate). Three such rounds
alternate and the best of each is kept. Every N is timed over the same part of the episode. ``env / kernel`` is the share of a step the physics takes (1: the Python and numpy
around it cost nothing), from timings seconds apart; ``kernel share`` measures the share of the
compiled call inside the environment's own steps (timed within each step; the median over the
rounds), which a machine whose speed drifts between the two timings does not move. Since session 19
that call is the fused step (:mod:`pcenv.envs.fused_step`: actuator, kernel and the compiled end of
the step together), so the share is the compiled call's, the kernel's alone no longer. Memory per copy: the
batch's arrays and the episode records.

The issue's two targets (one core, N = 64: env at least 0.9 x kernel; two cores at least 1.7 x one
core) are judged by :func:`target_ratios` (``pcenv benchmark --batched --targets``), which steps the
four configurations (env and kernel, one thread and two) interleaved one control step at a time and
judges each ratio by its median over the rounds: ratios of rates timed in separate windows, even a
second apart, swung by 10-40 % on this project's virtual machines (sessions 15-18).
"""

from __future__ import annotations

import time

import numpy as np

SIZES = (1, 4, 16, 64, 256)
IDS = ("pcenv/Pantograph-v0", "pcenv/DoublePantograph-v0", "pcenv/PantographLite-v0")


WARMUP_STEPS = 20  # control steps before the timed window: every N is timed over the same part of
TIMED_STEPS = 100  # an episode (its first steps are cheaper: modes at rest are skipped)


def make_venv(env_id: str, n_copies: int, threads: int):
    """The native vector environment of ``env_id`` timed here."""
    import gymnasium as gym

    import pcenv  # noqa: F401  (registers the ids)

    return gym.make_vec(env_id, num_envs=n_copies, vectorization_mode="vector_entry_point", threads=threads)


def warm_up(venv, action: np.ndarray) -> None:
    """The start of every timed window: reset with seed 0, ``WARMUP_STEPS`` control steps of
    ``action`` (0), then the batch's extra forces zeroed (action 0: the actuator's force is 0) for
    kernel-only calls, and the kernel's own entry point resolved."""
    venv.reset(seed=0)
    for _ in range(WARMUP_STEPS):
        venv.step(action)
    grouped = venv.unwrapped._batch
    grouped.f_extra[:] = 0.0
    # the kernel alone has its own entry point (the steps above ran the fused one): compiled or
    # loaded from the disk cache here, not inside a timed call
    from pcenv.solver.modal.batch import _RUN_BATCH

    for batch in grouped.batches.values():
        _RUN_BATCH(np.zeros(0, dtype=np.int64), *batch._args())


def measure_batch(env_id: str, n_copies: int, threads: int, quick: bool = False, rounds: int = 3) -> dict:
    """One row: env and kernel-only copy-steps per second over control steps 20-120 of an episode
    (the best of ``rounds`` alternating rounds, each from a fresh reset), their ratio, bytes per copy."""
    venv = make_venv(env_id, n_copies, threads)
    u = venv.unwrapped
    n_calls = 20 if quick else TIMED_STEPS
    a = np.zeros(venv.action_space.shape, dtype=np.float32)
    batch, rows = u._batch, np.arange(n_copies)
    run = batch.run
    inside = [0.0]

    def timed_run(*args, **kwargs):  # the compiled call's time inside the environment's steps
        t = time.perf_counter()
        try:
            return run(*args, **kwargs)
        finally:
            inside[0] += time.perf_counter() - t

    env_s = kernel_s = float("inf")
    shares = []
    for _ in range(1 if quick else rounds):
        for timed in ("env", "kernel"):
            warm_up(venv, a)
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


class _Stepper:
    """A vector environment warmed like :func:`measure_batch`'s windows (reset with seed 0, 20
    control steps of action 0), then stepped one control step at a time, either whole (``env``) or
    its compiled physics alone (``kernel``), each call timed on its own."""

    def __init__(self, env_id: str, n_copies: int, threads: int, what: str):
        self.venv = make_venv(env_id, n_copies, threads)
        self.what = what
        self.a = np.zeros(self.venv.action_space.shape, dtype=np.float32)
        self.batch, self.rows = self.venv.unwrapped._batch, np.arange(n_copies)
        self.total_s = 0.0

    def warm(self) -> None:
        warm_up(self.venv, self.a)
        self.total_s = 0.0

    def one(self) -> None:
        t0 = time.perf_counter()
        if self.what == "env":
            self.venv.step(self.a)
        else:
            self.batch.run(self.rows)
        self.total_s += time.perf_counter() - t0

    def close(self) -> None:
        self.venv.close()


TARGET_COPIES = 64
TARGET_ROUNDS = 7
ENV_OVER_KERNEL_TARGET = 0.9  # one core, N = 64
TWO_OVER_ONE_TARGET = 1.7  # env steps/s, two threads over one, N = 64
_PAIRS = ((1, "env"), (1, "kernel"), (2, "env"), (2, "kernel"))


def target_ratios(env_id: str, n_copies: int = TARGET_COPIES, rounds: int = TARGET_ROUNDS,
                  quick: bool = False) -> dict:
    """The batched-environment issue's two ratios for ``env_id``, judged by their medians over
    ``rounds`` rounds. Four vector environments, built once: one thread stepped whole (env) and one
    thread whose batch's kernel alone is called (kernel), the same two with two threads. A round
    warms all four, then makes 100 control steps of each *interleaved one step at a time* (the
    order of the four rotated every step), each call timed on its own, so a change of the machine's
    speed, which on this project's virtual machines moves single-window rates by up to a quarter
    within seconds, falls on the four alike. Per round: ``env_over_kernel_1t`` (one thread's env
    rate over its kernel rate), ``two_over_one`` (two threads' env rate over one thread's) and
    ``kernel_two_over_one`` (the kernel alone)."""
    n_calls = 20 if quick else TIMED_STEPS
    steppers = {pair: _Stepper(env_id, n_copies, pair[0], pair[1]) for pair in _PAIRS}
    per = []
    try:
        for _ in range(1 if quick else rounds):
            for st in steppers.values():
                st.warm()
            order = list(steppers.values())
            for i in range(n_calls):
                k = i % len(order)
                for st in order[k:] + order[:k]:
                    st.one()
            got = {pair: st.total_s for pair, st in steppers.items()}
            per.append({"env_over_kernel_1t": got[(1, "kernel")] / got[(1, "env")],
                        "two_over_one": got[(1, "env")] / got[(2, "env")],
                        "kernel_two_over_one": got[(1, "kernel")] / got[(2, "kernel")],
                        "env_steps_per_s_1t": n_copies * n_calls / got[(1, "env")],
                        "env_steps_per_s_2t": n_copies * n_calls / got[(2, "env")]})
    finally:
        for st in steppers.values():
            st.close()
    out = {"id": env_id, "n_envs": n_copies, "rounds": len(per), "calls": n_calls}
    for key in per[0]:
        vals = np.array([p[key] for p in per])
        out[key] = float(np.median(vals))
        out[key + "_range"] = [float(vals.min()), float(vals.max())]
    out["env_over_kernel_met"] = out["env_over_kernel_1t"] >= ENV_OVER_KERNEL_TARGET
    out["two_over_one_met"] = out["two_over_one"] >= TWO_OVER_ONE_TARGET
    out["per_round"] = per
    return out


def format_targets(rows: list[dict]) -> str:
    """Markdown table of :func:`target_ratios` rows: medians, [min, max] over the rounds, verdicts."""
    lines = [f"| id | copies | rounds | env / kernel, 1 thread (target {ENV_OVER_KERNEL_TARGET}) | "
             f"2 threads / 1, env (target {TWO_OVER_ONE_TARGET}) | 2 threads / 1, kernel alone | "
             "env steps/s, 1 thread | env steps/s, 2 threads |",
             "|---|---|---|---|---|---|---|---|"]

    def cell(r, key, met=None):
        lo, hi = r[key + "_range"]
        verdict = "" if met is None else (" met" if r[met] else " **missed**")
        return f"{r[key]:.3f} [{lo:.3f}, {hi:.3f}]{verdict}"

    for r in rows:
        lines.append(f"| {r['id']} | {r['n_envs']} | {r['rounds']} | "
                     f"{cell(r, 'env_over_kernel_1t', 'env_over_kernel_met')} | "
                     f"{cell(r, 'two_over_one', 'two_over_one_met')} | {cell(r, 'kernel_two_over_one')} | "
                     f"{r['env_steps_per_s_1t']:,.0f} | {r['env_steps_per_s_2t']:,.0f} |")
    return "\n".join(lines)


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

"""Paired timing of the modal kernel, for A/B runs of two work trees (docs/benchmarks.md).

Each case is set up once, warmed up, then ``ModalStepper.run`` over the whole scenario (nothing
recorded) is timed REPEATS times from a reset; the fastest is printed as milliseconds per run, as
times real time and as microseconds per solver step, with a digest of the final state (the modes,
the pantographs and the contact forces) so that two trees can be checked for the same bits:

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=TREE .venv/bin/python scripts/kernel_timing.py [REPEATS]

Run it for A and B alternately, two or three rounds, on a machine that is otherwise quiet (or with
the same load for both); compare the best of each. Before b6ebfbc the digests also depended on the
BLAS thread count (pcenv/numerics/threads.py), hence the variable above."""

from __future__ import annotations

import hashlib
import sys
import time

CASES = (("en50318", ["speed_kmh=300"]), ("seed-350-hybrid", []), ("seed-350-dsa380", []))


def main(argv: list[str]) -> None:
    from pcenv.config import load_scenario
    from pcenv.solver.build import build_system, make_stepper

    repeats = int(argv[0]) if argv else 15
    for name, overrides in CASES:
        s = load_scenario(name, overrides + ["solver.kind=modal"])
        st = make_stepper(build_system(s), s.solver)
        st.run(20)
        n = int(round(s.duration_s / s.solver.dt_s))
        best = float("inf")
        for _ in range(repeats):
            st.reset()
            t0 = time.perf_counter()
            st.run(n)
            best = min(best, time.perf_counter() - t0)
        digest = hashlib.sha256(st._st.q.tobytes() + st._st.p.tobytes() + st.lam_c.tobytes()).hexdigest()[:12]
        print(f"{name:18s} {best * 1e3:8.1f} ms  {n * s.solver.dt_s / best:6.1f}x real time  "
              f"{best / n * 1e6:6.1f} us/step  {digest}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])

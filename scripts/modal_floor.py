"""The least a modal step can cost on this machine: one fused pass over the modes that projects the
next contact vector (four mode-shape rows), applies this step's contact force, predicts the next
state in closed form and sums what the contact solve needs, for one collector and no dropper.
The solver does more (separate passes, droppers, geometry, the pantograph); this bounds from below
what any rearrangement of its passes can reach (docs/benchmarks.md, "Against the targets").

    .venv/bin/python scripts/modal_floor.py [n_modes ...]     (default: 3617, en50318's count)
"""

from __future__ import annotations

import sys
import time

import numpy as np
from numba import njit

from pcenv.solver.modal.ops import FM


@njit(fastmath=FM)
def fused_pass(C, q, v, ph, r0, r1, r2, r3, w, lam, reps):
    total = 0.0
    for _ in range(reps):
        s, g = 0.0, 0.0
        for k in range(q.size):
            rk = lam * ph[k]
            q1 = q[k] - C[3, k] * rk
            v1 = v[k] - C[7, k] * rk
            pn = w[0] * r0[k] + w[1] * r1[k] + w[2] * r2[k] + w[3] * r3[k]
            qp = C[0, k] * q1 + C[1, k] * v1 - C[2, k] * rk
            vp = C[4, k] * q1 + C[5, k] * v1 - C[6, k] * rk
            q[k], v[k], ph[k] = qp, vp, pn
            s += pn * qp
            g += pn * pn * C[3, k]
        total += s + g
    return total


def main(argv: list[str]) -> None:
    rng = np.random.default_rng(0)
    for nm in [int(a) for a in argv] or [3617]:
        C = rng.random((8, nm)) * 0.1
        q, v, ph = rng.random(nm), rng.random(nm), rng.random(nm)
        rows = [rng.random(nm) for _ in range(4)]
        w = np.array([0.1, 0.2, 0.3, 0.4])
        fused_pass(C, q, v, ph, *rows, w, 1e-3, 10)
        reps = max(1, 70_000_000 // nm)
        t0 = time.perf_counter()
        fused_pass(C, q, v, ph, *rows, w, 1e-3, reps)
        dt = (time.perf_counter() - t0) / reps
        print(f"{nm} modes: {dt * 1e6:.2f} us per step ({dt / nm * 1e9:.2f} ns per mode)")


if __name__ == "__main__":
    main(sys.argv[1:])

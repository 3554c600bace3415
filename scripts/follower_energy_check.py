"""The reference solver's follower contact: energy drift against the step, and the gap's gradient
against the contact row (docs/pantographs.md, "Energy").

The case is the energy test's (tests/solver/test_follower_contact.py: en50318 made 3D, standing,
undamped, frictionless, the pantograph kicked with 4.45 mJ). Prints the largest |E(t) - E(0)| over
0.2 s, as a share of the kick, at 1, 0.5 and 0.25 ms with the deformed normal and at 1 ms with the
undeformed one; then, at four perturbed states (the pantograph's DOFs moved by 1 mm rms), the
central-difference derivative of the gap b(u) . u + offset(u) along a random direction of the
pantograph's DOFs and of the wire's DOFs under the contact, at steps of 1e-4, 1e-5 and 1e-6 m,
beside b . direction. A force that is the potential's gradient gives the same figure at every step.

    .venv/bin/python scripts/follower_energy_check.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "solver"))
from test_follower_contact import CONSERVATIVE, _energy_drift, _system  # noqa: E402


def gradient_rows() -> list[str]:
    sy = _system("hybrid", "deformed", CONSERVATIVE)
    sy.set_speed(0.0)
    u0, n_cat = sy.initial_state(), sy.catenary.n_dof
    rng = np.random.default_rng(1)
    x = sy.collector_x(sy.collectors[0], 0.0)

    def gap(u):
        d, w, off = sy.contact_vector(0, x, u)
        return w @ u[d] + off, d, w

    out = ["| state | direction | step (m) | finite difference | b . direction | relative difference |",
           "|---|---|---|---|---|---|"]
    for trial in range(4):
        u = u0.copy()
        u[n_cat:] += 1e-3 * rng.normal(size=sy.n_dof - n_cat)
        _, d, w = gap(u)
        row = np.zeros(sy.n_dof)
        row[d] = w
        for kind in ("pantograph", "wire"):
            e = np.zeros(sy.n_dof)
            if kind == "pantograph":
                e[n_cat:] = rng.normal(size=sy.n_dof - n_cat)
            else:
                e[d[d < n_cat]] = rng.normal(size=int((d < n_cat).sum()))
            e /= np.linalg.norm(e)
            for h in (1e-4, 1e-5, 1e-6):
                fd = (gap(u + h * e)[0] - gap(u - h * e)[0]) / (2 * h)
                out.append(f"| {trial} | {kind} | {h:g} | {fd:+.8e} | {row @ e:+.8e} | {(fd - row @ e) / abs(row @ e):+.1e} |")
    return out


def main() -> int:
    print("| normal | dt (ms) | max abs(E - E0) / kick |")
    print("|---|---|---|")
    for normal, dt in (("deformed", 1e-3), ("deformed", 5e-4), ("deformed", 2.5e-4), ("undeformed", 1e-3)):
        drift, kick = _energy_drift(normal, dt)
        print(f"| {normal} | {dt * 1e3:g} | {drift / kick:.2e} |", flush=True)
    print()
    print("\n".join(gradient_rows()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Is the deformed-normal (follower) contact force stable as physics, before any time step?

The hybrid pantograph alone, its strips pressed by the static contact force F0 through the penalty
spring k_c to a fixed wire (an equivalent-stiffness model of the line at the contact point), is
linearised about that static state (pcenv.pantograph.follower): the follower force's geometric
stiffness, as its force-direction half and as the penalty potential's whole, symmetric tangent. The
eigenvalues of the first-order system with and without it show whether the follower force
destabilises the model itself (a positive real part: flutter or divergence, a physical instability
that no implicit step can remove); one HHT-alpha step's spectral radius shows what the explicit,
one-step-late coupling that was tried does, and what an implicit one does. Both for the model's
in-plane normal (a wire along X pushes normal to its axis: only the normal's turn in the Y-Z plane
counts) and for the whole 3D turn, the strip's pitch included, as was first tried.

    .venv/bin/python scripts/follower_stability.py [--pantograph hybrid] [--force-N 93] [--kc 5e4,1e8]
"""

from __future__ import annotations

import argparse

import numpy as np

from pcenv.config import load_pantograph
from pcenv.pantograph import build_pantograph
from pcenv.pantograph.follower import matrices, spectrum, step_radius


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pantograph", default="hybrid")
    ap.add_argument("--force-N", type=float, default=93.4, help="static force per strip (186.8 N / 2 at 350 km/h)")
    ap.add_argument("--kc", default="5e4,5e6,1e8")
    ap.add_argument("--lateral", default="0,0.2,0.3")
    ap.add_argument("--dt-ms", default="1,0.5")
    ap.add_argument("--alpha", type=float, default=-0.05)
    args = ap.parse_args(argv)
    pg = build_pantograph(load_pantograph(args.pantograph))
    print(f"{args.pantograph}: {pg.n_dof} DOFs, F0 = {args.force_N:g} N per strip")
    print("| normal | k_c (N/m) | wire at z (m) | max Re, no follower (1/s) | max Re, direction half (1/s) | "
          "max Re, consistent tangent (1/s) | unstable modes (Hz) |")
    print("|---|---|---|---|---|---|---|")
    forms = (("in-plane", True), ("3D", False))
    for label, in_plane in forms:
        for kc in (float(v) for v in args.kc.split(",")):
            for z in (float(v) for v in args.lateral.split(",")):
                e0 = spectrum(pg, z, args.force_N, kc, False)
                e1 = spectrum(pg, z, args.force_N, kc, True, in_plane=in_plane)
                e2 = spectrum(pg, z, args.force_N, kc, True, consistent=True, in_plane=in_plane)
                bad = sorted({round(abs(v.imag) / (2 * np.pi), 1) for v in np.concatenate([e1, e2]) if v.real > 1e-6})
                print(f"| {label} | {kc:.0e} | {z:g} | {e0.real.max():.3g} | {e1.real.max():.3g} | {e2.real.max():.3g} | "
                      f"{', '.join(f'{b:g}' for b in bad) or 'none'} |")
    print()
    print(f"one HHT-alpha step (alpha = {args.alpha:g}): spectral radius with the follower term explicit (one step "
          "late) or implicit (in the step's matrix)")
    print("| normal | k_c (N/m) | wire at z (m) | dt (ms) | direction half, explicit | implicit | consistent, explicit | "
          "implicit |")
    print("|---|---|---|---|---|---|---|---|")
    for label, in_plane in forms:
        for kc in (float(v) for v in args.kc.split(",")):
            for z in (float(v) for v in args.lateral.split(",")):
                mats = [matrices(pg, z, args.force_N, kc, c, in_plane=in_plane) for c in (False, True)]
                for dt in (float(v) * 1e-3 for v in args.dt_ms.split(",")):
                    cells = [step_radius(*m, dt, args.alpha, implicit=imp) for m in mats for imp in (False, True)]
                    print(f"| {label} | {kc:.0e} | {z:g} | {1e3 * dt:g} | " + " | ".join(f"{c:.6f}" for c in cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

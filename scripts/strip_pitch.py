"""How far the hybrid's front strip pitches (twists about Z) under the wire on `seed-350-hybrid`, and
how often a strip of finite width would touch the wire at an edge (docs/pantographs.md, the
hybrid's X acceleration).

Steps the bundled scenario with the modal solver and, in the section, takes the strip's section
rotation about Z at the contact point (the surface rows' ``twist`` on the strip's coordinates) and
the penetration (the strip's contact forces over k_c: with contacts across the width, their mean
penetration). A straight wire across a strip of width w pitched by phi touches it over
its whole width only while (w / 2) |phi| < penetration; otherwise at one edge. Prints the pitch's
rms and largest value, the penetration, the share of samples past that bound for w = 40 mm (the
carbon's width, configs/strips/seed-strip.yaml), and the pitch stiffness a uniform penalty over the
width would add in full contact, k_c w^2 / 12.

    .venv/bin/python scripts/strip_pitch.py [--set key=value ...]
"""

from __future__ import annotations

import argparse

import numpy as np

from pcenv.config import load_scenario
from pcenv.simulation import build_system
from pcenv.solver.modal import ModalStepper


def front_strip_pitch(s) -> tuple[np.ndarray, np.ndarray]:
    """(pitch, penetration) of scenario s's front strip under the wire, every step in the section: its
    section rotation about Z there (rad) and its contacts' forces over k_c (m; with contacts across the
    width, their mean penetration)."""
    sy = build_system(s)
    st = ModalStepper(sy, s.solver.dt_s)
    pg, c0 = sy.pantographs[0], sy.collectors[0]
    m, k_c, n_w = pg._m, pg.params.contact_stiffness_N_m, pg.params.contact_width_points
    x0, x1 = s.section_m
    pitch, pen = [], []
    while True:
        st.step()
        x = sy.collector_x(c0, st.t_s)
        if x > x1:
            break
        if x < x0:
            continue
        q = st.u[c0.dof_offset:c0.dof_offset + c0.n_dof]
        lateral = float(sy.catenary.geo.stagger_m(x))
        pitch.append(float(pg._surface_at(lateral).twist @ q[:m]))
        pen.append(float(st.lam_c[:n_w].sum()) / k_c)  # the front strip's contacts across its width
    return np.array(pitch), np.array(pen)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    args = ap.parse_args(argv)
    s = load_scenario("seed-350-hybrid", args.overrides)
    pitch, pen = front_strip_pitch(s)
    p = s.pantograph
    k_c, w = p.contact_stiffness_N_m, p.contact_width_m  # the carbon's width (the bundled file's 40 mm)
    edge = np.mean(0.5 * w * np.abs(pitch) > pen)
    print(f"front strip pitch at the contact: rms {np.sqrt(np.mean(pitch**2)):.3f} rad, largest {np.abs(pitch).max():.3f} rad")
    print(f"penetration lam / k_c: mean {1e3 * pen.mean():.2f} mm")
    print(f"samples where a {1e3 * w:.0f} mm wide strip would touch at an edge: {100 * edge:.1f} %")
    print(f"pitch stiffness of a uniform penalty over the width, k_c w^2 / 12: {k_c * w**2 / 12:.2f} N m/rad "
          f"(the mounts' restraint: {p.strip.mount.rot_z_stiffness_Nm_rad:g} N m/rad)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

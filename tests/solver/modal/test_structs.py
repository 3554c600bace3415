"""The modal kernel's named structures (pcenv/solver/modal/structs.py): the stepper builds them
positionally, so a field out of place would carry another array; every field must have the shape
its comment gives, for one and for two pantographs."""

from __future__ import annotations

import numpy as np
import pytest

from pcenv.config.bundled import load_scenario
from pcenv.simulation import build_system
from pcenv.solver.modal import ModalStepper
from pcenv.solver.modal import structs

SEED_QUICK = ["catenary.mesh.element_length_m=0.5", "end_m=260", "section_m=[100, 250]"]
DOUBLE_QUICK = ["catenary.mesh.element_length_m=0.5", "pantograph_offsets_m=[0, 60]", "start_m=85", "end_m=260",
                "section_m=[100, 195]"]  # the line of SEED_QUICK: the same modal basis


def _shapes(st: ModalStepper) -> dict:
    """Each field's expected shape from the system and the modal model (independent of the builder)."""
    sy, md = st.system, st.model
    nm, nc, nd = md.n_modes, len(sy.collectors), md.phid.shape[0]
    npan = sy.n_dof - sy.catenary.n_dof
    ni, nl, nn = 3 * nc + nd, max(c.n_dof for c in sy.collectors), len(sy.catenary.geo.x_m)
    follow = sy.has_follower
    friction = any(sy.pantographs[c.pantograph].friction_coefficient > 0.0 for c in sy.collectors)
    nz = int(st._col.tab_nz.max())
    n_b = st._mod.blk.shape[0]
    return {
        "Line": dict(x_m=(nn,), node_dof=(nn, 5), profile_m=(0,)),
        "Modes": dict(type_m0=(5,), type_width=(5,), type_ptr=(5,), coef=(8, nm), phid=(nd, nm), phid_m0=(nd,),
                      phid_m1=(nd,), Gdd=(nd, nd), HR=(nd, nn, 5), R_dr=(nd, nn, 5), drop_x=(nd,), drop_k=(nd,),
                      drop_off=(nd,), blk=(n_b, 2), type_blk=(5,)),
        "Pantographs": dict(Ap_inv=(npan, npan), Rup=(npan, npan), Rvp=(npan, npan), Rap=(npan, npan),
                            Apt=(npan, npan), f_const=(npan,), Phi=(2 * npan, 2 * npan), G0=(2 * npan, npan),
                            G1=(2 * npan, npan), MinvK=(npan, npan), MinvC=(npan, npan), Minv=(npan, npan),
                            blk=(npan, 2)),
        "Collectors": dict(x0_m=(nc,), dof_off=(nc,), n_dof=(nc,), k_c=(nc,), y_ref=(nc,), mu=(nc,), tab_z0=(nc,),
                           tab_dz=(nc,), tab_nz=(nc,), tab_rows=(nc, nz, 3, nl), tab_n0=(nc, nz, 3), tab_h=(nc, nz),
                           sensor=(nc, 3, nl), follow=(nc,), tab_dN=(nc, nz if follow else 1, 3, nl)),
        "State": dict(q=(nm,), qd=(nm,), qdd=(nm,), p=(npan,), pd=(npan,), pdd=(npan,), fnl_m=(nm,), fnl_p=(npan,),
                      fex_p_prev=(npan,), lam_c=(nc,), lam_d=(nd,), act_d=(nd,), last_d=(nd,),
                      counters=(3,), normal=(nc, 3), rate_d=(nd,), next_d=(nd,), live=(n_b,)),
        "Work": dict(phic=(nc, nm), prow_all=(nc, nl), n_ent=(nc,), offs=(nc,), rows=(3, nl), normal=(3,),
                     q_pred=(nm,), p_pred=(npan,), rhs_m=(nm,), rhs_p=(npan,), fex_p=(npan,),
                     cand=(ni,), alist=(ni,), s_pred=(ni,), s_cur=(ni,), G=(ni, ni), kap=(ni,), sig=(ni,),
                     o_all=(ni,), act=(ni,), act_new=(ni,), seen=(st.max_iter + 1, ni), lam=(ni,), lhs=(ni, ni),
                     bvec=(ni,), x_all=(nc,), v_pred=(nm,), sm=(nc,), gm=(nc, nc), lat_c=(nc, 5), ypan=(nc, npan),
                     yvel=(nc, npan), pv_pred=(npan,), f_n=(npan,), f_k=(npan,), look=(nd,), look_s=(nd,),
                     look_sd=(nd,), u_src=(max(ni, 4),), u_w=(max(ni, 4),), dn=(3, nl), f_on=(nc,), f_h=(nc,),
                     fv_node=(nc, 10), fv_type=(nc, 10), fv_w=(nc, 10), fv_n=(nc,), vrow=(nc, 2, nl),
                     phiv=(nc if follow else 0, nm), yv=(nc, 2, npan), yvv=(nc, 2, npan), fidx=(ni,),
                     slide=(nc, 3), grow=(nc, nl), frow=(nc, nl), g_node=(nc, 10), g_type=(nc, 10), g_w=(nc, 10),
                     g_n=(nc,), phig=(nc if friction else 0, nm), phif=(nc if friction else 0, nm),
                     g_blk=(nc, n_b)),
    }


@pytest.mark.parametrize("overrides", [SEED_QUICK, DOUBLE_QUICK, SEED_QUICK + ["pantograph.contact_normal=deformed"]],
                         ids=["one", "two", "deformed"])
def test_every_field_has_its_documented_shape(overrides):
    st = ModalStepper(build_system(load_scenario("seed-350-hybrid", overrides)), 1e-3)
    built = {"Line": st._cat, "Modes": st._mod, "Pantographs": st._pan, "Collectors": st._col, "State": st._st,
             "Work": st._wk}
    for name, expected in _shapes(st).items():
        obj = built[name]
        assert type(obj) is getattr(structs, name)
        for field, shape in expected.items():
            assert np.shape(getattr(obj, field)) == shape, (name, field)
    # the scalars: the line's own numbers and flags, the pantographs' scheme
    p = st.system.catenary.params
    assert (st._cat.span_m, st._cat.n_spans, st._cat.stagger_m) == (p.span_length_m, p.n_spans, p.stagger_m)
    assert st._cat.wire_radius_m == p.contact_wire.radius_m
    assert st._pan.exact is True and st._mod.scheme == 1  # SCHEMES.index("exact")
    assert st._settings.max_iter == st.max_iter and st._settings.dropper_window_m == st.dropper_window_m
    # the records' fields are the RawHistory's arrays, row by row
    rec = st.integrate(0.01, 1)
    assert rec.contact_force_N.shape == (11, len(st.system.collectors))
    assert rec.collector_accel_xyz_ms2.shape == (11, len(st.system.collectors), 3)


def test_the_kernel_reads_the_structures_by_name_only():
    """No positional reads of a structure remain in the kernel or the contact geometry, so adding a
    field cannot silently shift another (the named tuples still allow st[3]; the code must not use it)."""
    import inspect
    import re

    from pcenv.solver.modal import contact, kernel

    names = r"\b(line|modes|pans|cols|state|work|rec|hht|cfg)\[\d"
    for mod in (kernel, contact):
        assert not re.search(names, inspect.getsource(mod)), mod.__name__

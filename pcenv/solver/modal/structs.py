"""The modal kernel's data, as named tuples of arrays and numbers (numba takes them as they are).

:class:`pcenv.solver.modal.ModalStepper` builds them once (``Line``, ``Modes``, ``Pantographs``,
``Collectors``, ``Work``), at every reset (``State``) and per run (``Records``); the kernel
(:mod:`pcenv.solver.modal.kernel`) reads every field by name. Shapes use ``nm`` modes, ``nc``
collectors (all pantographs), ``nd`` droppers, ``np_`` pantograph DOFs, ``ni = 3 nc + nd``
interfaces (the follower contact's two rows per collector among them), ``nl`` the most DOFs of one collector, ``nn`` line nodes; DOF types
0..4 are v, theta_v, w (lateral), theta_w, u (axial).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Hht(NamedTuple):
    """HHT-alpha's alpha, 1 + alpha and the Newmark constants c0..c5 of the time step."""

    alpha: float
    scale: float
    c0: float
    c1: float
    c2: float
    c3: float
    c4: float
    c5: float


class Settings(NamedTuple):
    """How droppers are watched and the active set is iterated (see :mod:`pcenv.solver.modal.stepper`)."""

    dropper_window_m: float  # watched behind the last collector
    dropper_ahead_m: float  # watched ahead of the first
    check_every: int  # steps between checks of a dropper outside the window (0: never)
    max_skip: int  # most checks a dropper far from slack may skip
    wake_m: float  # behind the collectors, within this distance, ...
    wake_skip: int  # ... at most this many
    max_iter: int  # active-set iterations before giving up


class Line(NamedTuple):
    """Contact-wire geometry the contact search reads."""

    x_m: np.ndarray  # (nn,) node positions along the line
    node_dof: np.ndarray  # (nn, 5) free DOF of each node and type (-1: none)
    nodal: np.ndarray  # (nn - 1, 4) Hermite nodal values of the static wire height per element
    span_m: float
    n_spans: float
    stagger_m: float
    profile_x0_m: float  # first point of the running-surface table
    profile_dx_m: float  # its step
    profile_m: np.ndarray  # its heights (empty: no profile)
    wire_radius_m: float
    has_lateral: bool  # the model has lateral (w) DOFs
    has_axial: bool  # the model has axial (u) DOFs: friction forces them


class Modes(NamedTuple):
    """The catenary's modal model at this time step."""

    type_m0: np.ndarray  # (5,) first mode of each DOF type's block
    type_width: np.ndarray  # (5,) modes in it
    type_ptr: np.ndarray  # (5,) where its rows start in phi_rows
    phi_rows: np.ndarray  # the mode shapes' rows at the wire's nodes, type by type
    coef: np.ndarray  # (8, nm) per-mode step coefficients (pcenv.solver.modal.propagator); coef[3]: the gain
    scheme: int  # index in SCHEMES (0: hht, 1: exact)
    reach: int  # nodes the residual flexibility reaches either side
    R_node: np.ndarray  # (nn, 2 reach + 1, 5, 5) residual flexibility between nearby nodes
    phid: np.ndarray  # (nd, nm) droppers' elongation rows
    phid_m0: np.ndarray  # (nd,) first mode each row reaches
    phid_m1: np.ndarray  # (nd,) one past the last
    Gdd: np.ndarray  # (nd, nd) dropper-to-dropper flexibility over a step
    HR: np.ndarray  # (nd, nn, 5) dropper elongation per unit force at a node over a step
    R_dr: np.ndarray  # (nd, nn, 5) its residual part
    drop_x: np.ndarray  # (nd,) dropper positions
    drop_k: np.ndarray  # (nd,) dropper stiffnesses
    drop_off: np.ndarray  # (nd,) dropper elongation offsets (static force / k)
    blk: np.ndarray  # (n_b, 2) mode ranges forced together (first, one past last)
    type_blk: np.ndarray  # (5,) the block of each DOF type


class Pantographs(NamedTuple):
    """The pantographs' physical DOFs: HHT-alpha matrices, or with ``exact`` the closed-form step
    of x = [p, v]: x1 = Phi x + G0 F_n + G1 F_{n+1}."""

    exact: bool
    Ap_inv: np.ndarray  # (np_, np_) HHT-alpha's effective matrix, inverted
    Rup: np.ndarray  # HHT-alpha's right-hand side on p, v, a
    Rvp: np.ndarray
    Rap: np.ndarray
    Apt: np.ndarray  # Ap_inv transposed: its rows are what a contact force excites
    f_const: np.ndarray  # (np_,) constant forces (static uplift), set by reset()
    Phi: np.ndarray  # (2 np_, 2 np_) closed-form step
    G0: np.ndarray  # (2 np_, np_) response to the start-of-step force
    G1: np.ndarray  # (2 np_, np_) ... and the end-of-step force
    MinvK: np.ndarray  # M^-1 K, M^-1 C, M^-1: accelerations from the equations of motion
    MinvC: np.ndarray
    Minv: np.ndarray
    blk: np.ndarray  # (np_, 2) each DOF's pantograph block (first, one past last)


class Collectors(NamedTuple):
    """Collector strips: positions, contact law and surface tables."""

    x0_m: np.ndarray  # (nc,) positions at t = 0
    dof_off: np.ndarray  # (nc,) first DOF, counted from the first pantograph DOF
    n_dof: np.ndarray  # (nc,) DOFs of each
    k_c: np.ndarray  # (nc,) contact stiffness (N/m)
    y_ref: np.ndarray  # (nc,) gap reference that carries the static force at t = 0 (set by reset)
    mu: np.ndarray  # (nc,) friction coefficient
    tab_z0: np.ndarray  # (nc,) surface table: first lateral position (m)
    tab_dz: np.ndarray  # (nc,) its step
    tab_nz: np.ndarray  # (nc,) its points
    tab_rows: np.ndarray  # (nc, nz, 3, nl) the surface point's x, y, z rows in the collector's DOFs
    tab_n0: np.ndarray  # (nc, nz, 3) the undeformed normal
    tab_h: np.ndarray  # (nc, nz) the undeformed height
    sensor: np.ndarray  # (nc, 3, nl) accelerometer rows
    follow: np.ndarray  # (nc,) bool: the contact follows the deformed surface's normal
    tab_dN: np.ndarray  # (nc, nz, 3, nl) the normal's change per collector DOF (followers; else (nc, 0, 3, nl))


class State(NamedTuple):
    """What a step changes (in place); ``reset`` builds it."""

    q: np.ndarray  # (nm,) modal displacements, velocities, accelerations
    qd: np.ndarray
    qdd: np.ndarray
    p: np.ndarray  # (np_,) pantograph displacements, velocities, accelerations
    pd: np.ndarray
    pdd: np.ndarray
    fnl_m: np.ndarray  # (nm,) the interface forces' modal force of the last step
    fnl_p: np.ndarray  # (np_,) ... on the pantographs
    fex_p_prev: np.ndarray  # (np_,) known pantograph force of the last step
    lam_c: np.ndarray  # (nc,) contact forces (normal)
    lam_d: np.ndarray  # (nd,) slack droppers' corrections
    act_d: np.ndarray  # (nd,) droppers slack
    last_d: np.ndarray  # (nd,) step of each dropper's last look
    counters: np.ndarray  # (3,) active-set iterations in all, droppers found slack after skipping, last iterations
    normal: np.ndarray  # (nc, 3) contact normal at the end of the last step
    rate_d: np.ndarray  # (nd,) elongation rate at the last check (NaN: none)
    next_d: np.ndarray  # (nd,) step of the next check
    live: np.ndarray  # (n_b,) blocks that have been forced (the others are at rest and skipped)


class Work(NamedTuple):
    """Work arrays of one step. Kept between steps: ``lat_c`` (the lateral cache) and ``q_pred``,
    ``v_pred`` in the blocks at rest, which the kernel skips and which must stay zero (reset zeroes them)."""

    phic: np.ndarray  # (nc, nm) modal contact vectors
    prow_all: np.ndarray  # (nc, nl) contact rows in the collectors' DOFs
    ent_node: np.ndarray  # (nc, 10) wire entries of each contact vector: node, DOF type, weight
    ent_type: np.ndarray
    ent_w: np.ndarray
    n_ent: np.ndarray  # (nc,)
    offs: np.ndarray  # (nc,) gap offsets
    rows: np.ndarray  # (3, nl) surface rows of the point in contact
    normal: np.ndarray  # (3,)
    q_pred: np.ndarray  # (nm,) predicted modes (no interface force of this step)
    p_pred: np.ndarray  # (np_,) predicted pantograph DOFs
    rhs_m: np.ndarray  # (nm,) modal interface force, when more than four rows
    rhs_p: np.ndarray  # (np_,)
    fex_p: np.ndarray  # (np_,) known pantograph force of this step
    cand: np.ndarray  # (ni,) interfaces: the dropper of each candidate
    alist: np.ndarray  # (ni,) active ones
    s_pred: np.ndarray  # (ni,) predicted gap or elongation
    s_cur: np.ndarray  # (ni,) ... with the interface forces
    G: np.ndarray  # (ni, ni) interface flexibility
    kap: np.ndarray  # (ni,) penalty stiffness (contacts) or -k (droppers)
    sig: np.ndarray  # (ni,) +1 contact, -1 dropper
    o_all: np.ndarray  # (ni,) offsets
    act: np.ndarray  # (ni,) active set
    act_new: np.ndarray
    seen: np.ndarray  # (max_iter + 1, ni) sets tried
    lam: np.ndarray  # (ni,) interface forces
    lhs: np.ndarray  # (ni, ni) the active set's system
    bvec: np.ndarray
    x_all: np.ndarray  # (nc,) collector positions
    v_pred: np.ndarray  # (nm,) predicted modal velocities
    sm: np.ndarray  # (nc,) predicted gaps, modal part
    gm: np.ndarray  # (nc, nc) contact flexibility, modal part
    lat_c: np.ndarray  # (nc, 5) lateral rows cached per collector (lat_c[j, 0]: element, -1 none, -2 at rest)
    ypan: np.ndarray  # (nc, np_) pantographs' response to a unit contact force
    yvel: np.ndarray  # (nc, np_) ... its velocity (closed form)
    pv_pred: np.ndarray  # (np_,) predicted pantograph velocities (closed form)
    f_n: np.ndarray  # (np_,) forces at the start of the step (closed form)
    f_k: np.ndarray  # (np_,) known forces at its end
    look: np.ndarray  # (nd,) droppers looked at
    look_s: np.ndarray  # (nd,) their elongation
    look_sd: np.ndarray  # (nd,) and rate
    u_src: np.ndarray  # (max(ni, 4),) rows of the update: collector j, nc + dropper, or nc + nd + collector (V0)
    u_w: np.ndarray  # their forces
    # the follower contact (deformed normal): two more interface rows per collector pressed at the
    # step's start, V0 = t . (dW - dP) and V1 = t . dN q (t the surface's tangent in the Y-Z plane)
    dn: np.ndarray  # (3, nl) the normal's change per collector DOF at the contact point
    f_on: np.ndarray  # (nc,) bool: collector j's follower rows are in this step
    f_h: np.ndarray  # (nc,) the distance from its contact point to the wire's centre
    fv_node: np.ndarray  # (nc, 10) V0's wire entries: node, DOF type, weight
    fv_type: np.ndarray
    fv_w: np.ndarray
    fv_n: np.ndarray  # (nc,)
    vrow: np.ndarray  # (nc, 2, nl) V0 and V1 on the collector's DOFs
    phiv: np.ndarray  # (nc, nm) V0's modal row ((0, nm) without followers)
    yv: np.ndarray  # (nc, 2, np_) the pantographs' response to a unit force along V0, V1
    yvv: np.ndarray  # (nc, 2, np_) ... its velocity (closed form)
    fidx: np.ndarray  # (ni,) 2 j + r for the follower rows among the interfaces, -1 for the others
    # friction in the step (collectors with a coefficient mu > 0): the force row of a contact is
    # b + mu g, g the friction row along the sliding direction at the step's start
    slide: np.ndarray  # (nc, 3) the sliding direction (at the step's start; at its end after a record)
    grow: np.ndarray  # (nc, nl) g on the collector's DOFs
    frow: np.ndarray  # (nc, nl) b + mu g on them
    g_node: np.ndarray  # (nc, 10) g's wire entries: node, DOF type, weight
    g_type: np.ndarray
    g_w: np.ndarray
    g_n: np.ndarray  # (nc,)
    phig: np.ndarray  # (nc, nm) g's modal row ((0, nm) without friction)
    phif: np.ndarray  # (nc, nm) b + mu g's modal row ((0, nm) without friction)
    g_blk: np.ndarray  # (nc, n_b) bool: the blocks of modes g reaches (phig, phif written there only)


class Records(NamedTuple):
    """Rows written every ``record_every`` steps (:class:`pcenv.solver.result.RawHistory`)."""

    t_s: np.ndarray  # (n,)
    collector_x_m: np.ndarray  # (n, nc)
    contact_force_N: np.ndarray  # (n, nc) vertical
    contact_force_xyz_N: np.ndarray  # (n, nc, 3) normal force plus friction
    collector_disp_m: np.ndarray  # (n, nc)
    collector_accel_xyz_ms2: np.ndarray  # (n, nc, 3)
    support_uplift_m: np.ndarray  # (n, n_sup): NaN where skipped
    slack_droppers: np.ndarray  # (n,)
    active_set_iterations: np.ndarray  # (n,)
    sup_nodes: np.ndarray  # (n_sup,) line node of each support
    sup_x: np.ndarray  # (n_sup,) its position
    sup_every: np.ndarray  # (1,) steps between the uplifts of supports away from the collectors

"""Contact geometry of the modal solver's compiled step (numba): where each collector touches the
wire, its contact vector (wire entries, pantograph row, normal) and the gap offset, and the
residual flexibility's band lookup."""

from __future__ import annotations

import numpy as np
from numba import njit

from pcenv.solver.modal.ops import FM, dot, row_dot
from pcenv.solver.system import SLIP_REG_M_S

ERR_OFF_STRIP, ERR_OFF_LINE = 4, 5


@njit(cache=True, fastmath=FM)
def locate(xn, x):
    n = xn.size
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xn[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True, fastmath=FM)
def stagger(x, span, n_spans, s):
    pos = x / span
    k = min(max(float(int(pos)), 0.0), n_spans - 1.0)
    sign = 1.0 if int(k) % 2 == 0 else -1.0
    return sign * s * (1.0 - 2.0 * (pos - k))


@njit(cache=True, fastmath=FM)
def surface(j, z, tab_z0, tab_dz, tab_nz, tab_rows, tab_n0, tab_h, rows, n0):
    """Linear interpolation of collector j's surface table at lateral z; returns (height, ok)."""
    nz = tab_nz[j]
    nl = rows.shape[1]
    if nz == 1:
        for r in range(3):
            n0[r] = tab_n0[j, 0, r]
            for i in range(nl):
                rows[r, i] = tab_rows[j, 0, r, i]
        return tab_h[j, 0], True
    f = (z - tab_z0[j]) / tab_dz[j]
    if not (f >= 0.0 and f <= nz - 1):
        return 0.0, False
    k = min(int(f), nz - 2)
    t = f - k
    for r in range(3):
        n0[r] = (1 - t) * tab_n0[j, k, r] + t * tab_n0[j, k + 1, r]
        for i in range(nl):
            rows[r, i] = (1 - t) * tab_rows[j, k, r, i] + t * tab_rows[j, k + 1, r, i]
    nn = np.sqrt(n0[0] ** 2 + n0[1] ** 2 + n0[2] ** 2)
    for r in range(3):
        n0[r] /= nn
    return (1 - t) * tab_h[j, k] + t * tab_h[j, k + 1], True


@njit(cache=True, fastmath=FM)
def surface_dn(j, z, tab_z0, tab_dz, tab_nz, tab_dN, dn):
    """Collector j's normal change per DOF at lateral z (linear in its table), into dn (3, nl)."""
    nz = tab_nz[j]
    nl = dn.shape[1]
    if nz == 1:
        for r in range(3):
            for i in range(nl):
                dn[r, i] = tab_dN[j, 0, r, i]
        return
    f = min(max((z - tab_z0[j]) / tab_dz[j], 0.0), nz - 1.0)
    k = min(int(f), nz - 2)
    t = f - k
    for r in range(3):
        for i in range(nl):
            dn[r, i] = (1 - t) * tab_dN[j, k, r, i] + t * tab_dN[j, k + 1, r, i]


@njit(cache=True, fastmath=FM)
def deform_normal(normal, dn, p_j):
    """The normal turned by the collector's deformation p_j (n0 + dN p), in the Y-Z plane only
    (the force of a wire along X is normal to its axis), renormalised."""
    ny = normal[1] + dot(dn[1], p_j)
    nz = normal[2] + dot(dn[2], p_j)
    nn = np.sqrt(ny * ny + nz * nz)
    normal[0] = 0.0
    normal[1] = ny / nn
    normal[2] = nz / nn


@njit(cache=True, fastmath=FM, _nrt=False)
def closest_point(j, lateral, lam_j, h, p_j, radius, cols, rows, normal, dn):
    """A follower's contact: the deformed normal in the Y-Z plane at the wire's lateral position,
    then the closest point, -h_c n_z beside it (h_c = radius - lam_j / k_c, radius out of contact),
    with its surface (rows, normal, dn). Returns (height, dz, h_c, ok). (Not inlined: the
    undeformed geometry keeps its own code.)"""
    tab_z0, tab_dz, tab_nz, tab_rows, tab_n0, tab_h, tab_dN = (cols.tab_z0, cols.tab_dz, cols.tab_nz, cols.tab_rows,
                                                               cols.tab_n0, cols.tab_h, cols.tab_dN)
    surface_dn(j, lateral, tab_z0, tab_dz, tab_nz, tab_dN, dn)
    deform_normal(normal, dn, p_j)
    h_c = radius - lam_j / cols.k_c[j] if lam_j > 0.0 else radius
    dz = -h_c * normal[2]
    if dz != 0.0:
        h, ok = surface(j, lateral + dz, tab_z0, tab_dz, tab_nz, tab_rows, tab_n0, tab_h, rows, normal)
        if not ok:
            return h, dz, h_c, False
        surface_dn(j, lateral + dz, tab_z0, tab_dz, tab_nz, tab_dN, dn)
        deform_normal(normal, dn, p_j)
    return h, dz, h_c, True


@njit(cache=True, fastmath=FM, inline="always")
def hermite_shapes(xi, L):
    """The cubic-Hermite shape functions of an element of length L at xi in [0, 1] (as
    pcenv.numerics.beam's): displacement and rotation at the first node, then at the second."""
    x2 = xi * xi
    x3 = x2 * xi
    return 1 - 3 * x2 + 2 * x3, L * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, L * (x3 - x2)


@njit(cache=True, fastmath=FM)
def hermite_entries(e, a0, scale, N0, N1, N2, N3, node_dof, ent_node, ent_type, ent_w, n_ent):
    """Append the cubic-Hermite entries of element e for DOF types a0 (displacement) and a0 + 1
    (rotation), weights ``scale * N``; fixed DOFs are left out. Returns the new entry count."""
    Nv = (N0, N1, N2, N3)
    for i in range(4):
        node = e + i // 2
        a = a0 + i % 2
        if node_dof[node, a] >= 0:
            ent_node[n_ent] = node
            ent_type[n_ent] = a
            ent_w[n_ent] = scale * Nv[i]
            n_ent += 1
    return n_ent


@njit(cache=True, fastmath=FM, inline="always")
def geometry(j, x, q, p, use_state, lam_j, line, modes, cols, ent_node, ent_type, ent_w, prow, rows, normal, dn,
             lat):
    """Contact vector of collector j at wire position x (state q, p and contact force lam_j if use_state).

    Fills the wire entries (node, DOF type, weight), the pantograph row ``prow`` (local DOFs),
    the surface rows and the normal (and, for a follower, ``dn``: the normal's change per DOF);
    returns (n_entries, gap offset, element, xi, h, ok_code), h the distance from the contact
    point to the wire's centre (the radius less the penetration lam_j / k_c; followers only).
    ``lat`` caches the lateral displacement and rotation of element ``lat[0]``'s nodes in the
    state q (``lat[0] = -1``: none; the caller resets it when q changes; ``-2``: the lateral
    modes are at rest, nothing to read).

    With the deformed normal (``cols.follow``, as :meth:`pcenv.solver.system.CoupledSystem.contact`)
    the normal is the deformed strip's in the Y-Z plane, and the contact point is the closest
    point, -h n_z from the point under the wire. Where the normal has a lateral part, the gap
    offset takes back the relative lateral displacement of strip and wire that the point already
    follows (the gap row counts it too)."""
    xn, node_dof, nodal = line.x_m, line.node_dof, line.nodal
    span, n_spans, stag = line.span_m, line.n_spans, line.stagger_m
    px0, pdx, pvals, radius = line.profile_x0_m, line.profile_dx_m, line.profile_m, line.wire_radius_m
    has_w, has_u = line.has_lateral, line.has_axial
    type_m0, type_width, type_ptr, phi_rows = modes.type_m0, modes.type_width, modes.type_ptr, modes.phi_rows
    col_off, col_n, y_ref, follow = cols.dof_off, cols.n_dof, cols.y_ref, cols.follow
    tab_z0, tab_dz, tab_nz, tab_rows, tab_n0, tab_h = (cols.tab_z0, cols.tab_dz, cols.tab_nz, cols.tab_rows,
                                                       cols.tab_n0, cols.tab_h)
    if not (x >= xn[0] and x <= xn[xn.size - 1]):
        return 0, 0.0, 0, 0.0, 0.0, ERR_OFF_LINE
    e = locate(xn, x)
    if e > xn.size - 2:
        e = xn.size - 2
    L = xn[e + 1] - xn[e]
    xi = (x - xn[e]) / L
    N0, N1, N2, N3 = hermite_shapes(xi, L)
    off, nl = col_off[j], col_n[j]
    lateral = stagger(x, span, n_spans, stag)
    wire_w = 0.0  # the wire's lateral displacement there (its modes)
    if use_state and has_w and lat[0] != -2.0:
        if lat[0] != e:
            lat[1] = row_dot(e, 2, q, type_m0, type_width, type_ptr, phi_rows)
            lat[2] = row_dot(e, 3, q, type_m0, type_width, type_ptr, phi_rows)
            lat[3] = row_dot(e + 1, 2, q, type_m0, type_width, type_ptr, phi_rows)
            lat[4] = row_dot(e + 1, 3, q, type_m0, type_width, type_ptr, phi_rows)
            lat[0] = e
        wire_w = N0 * lat[1] + N1 * lat[2] + N2 * lat[3] + N3 * lat[4]
        lateral += wire_w
    h, ok = surface(j, lateral, tab_z0, tab_dz, tab_nz, tab_rows, tab_n0, tab_h, rows, normal)
    if not ok:
        return 0, 0.0, e, xi, 0.0, ERR_OFF_STRIP
    if use_state:
        shift = dot(rows[2], p[off:off + nl])
        if shift != 0.0:
            lateral -= shift
            h, ok = surface(j, lateral, tab_z0, tab_dz, tab_nz, tab_rows, tab_n0, tab_h, rows, normal)
            if not ok:
                return 0, 0.0, e, xi, 0.0, ERR_OFF_STRIP
    dz = 0.0
    h_c = 0.0
    if use_state and follow[j]:
        h, dz, h_c, ok = closest_point(j, lateral, lam_j, h, p[off:off + nl], radius, cols, rows, normal, dn)
        if not ok:
            return 0, 0.0, e, xi, 0.0, ERR_OFF_STRIP
    n_ent = hermite_entries(e, 0, -normal[1], N0, N1, N2, N3, node_dof, ent_node, ent_type, ent_w, 0)
    if has_w and normal[2] != 0.0:
        n_ent = hermite_entries(e, 2, -normal[2], N0, N1, N2, N3, node_dof, ent_node, ent_type, ent_w, n_ent)
    if has_u and normal[0] != 0.0:
        for i in range(2):
            node = e + i
            if node_dof[node, 4] >= 0:
                ent_node[n_ent] = node
                ent_type[n_ent] = 4
                ent_w[n_ent] = -normal[0] * ((1.0 - xi) if i == 0 else xi)
                n_ent += 1
    for i in range(nl):
        prow[i] = normal[0] * rows[0, i] + normal[1] * rows[1, i] + normal[2] * rows[2, i]
    height = N0 * nodal[e, 0] + N1 * nodal[e, 1] + N2 * nodal[e, 2] + N3 * nodal[e, 3]
    if pvals.size:
        f = (x - px0) / pdx
        k = min(max(int(f), 0), pvals.size - 2)
        t = min(max(f - k, 0.0), 1.0)
        height += (1 - t) * pvals[k] + t * pvals[k + 1]
    offset = normal[1] * (y_ref[j] + h - height) + radius
    if use_state and normal[2] != 0.0:
        offset += normal[2] * (dz - (dot(rows[2], p[off:off + nl]) - wire_w))
    return n_ent, offset, e, xi, h_c, 0


@njit(cache=True, fastmath=FM)
def wire_rate(e, a0, N0, N1, N2, N3, qd, type_m0, type_width, type_ptr, phi_rows):
    """The wire's velocity along DOF type a0 (0: vertical, 2: lateral) at a point of element e
    (Hermite shapes N), from its modes (the quasi-static residual has none)."""
    return (N0 * row_dot(e, a0, qd, type_m0, type_width, type_ptr, phi_rows)
            + N1 * row_dot(e, a0 + 1, qd, type_m0, type_width, type_ptr, phi_rows)
            + N2 * row_dot(e + 1, a0, qd, type_m0, type_width, type_ptr, phi_rows)
            + N3 * row_dot(e + 1, a0 + 1, qd, type_m0, type_width, type_ptr, phi_rows))


@njit(cache=True, fastmath=FM, _nrt=False)
def sliding_direction(j, e, xi, speed, qd, pd, live, line, modes, cols, rows, normal, out):
    """Collector j's friction direction (pcenv.solver.system.CoupledSystem.sliding_direction)
    into out (3,): the relative velocity of the strip's material point at the contact (train
    speed along X plus its rows times the collectors' velocity pd) and the wire's point (element e
    at xi, its modal velocity qd; ``live``: the blocks of modes not at rest, the others have
    none), in the contact's tangent plane, over sqrt(|v_t|^2 + reg^2)."""
    off, nl = cols.dof_off[j], cols.n_dof[j]
    r0 = dot(rows[0, :nl], pd[off:off + nl]) + speed
    r1 = dot(rows[1, :nl], pd[off:off + nl])
    r2 = dot(rows[2, :nl], pd[off:off + nl])
    type_m0, type_width, type_ptr, phi_rows = modes.type_m0, modes.type_width, modes.type_ptr, modes.phi_rows
    N0, N1, N2, N3 = hermite_shapes(xi, line.x_m[e + 1] - line.x_m[e])
    type_blk = modes.type_blk
    if (normal[0] != 0.0 or normal[2] != 0.0) and live[type_blk[0]]:  # (a vertical normal takes it out anyway)
        r1 -= wire_rate(e, 0, N0, N1, N2, N3, qd, type_m0, type_width, type_ptr, phi_rows)
    if line.has_lateral and live[type_blk[2]]:
        r2 -= wire_rate(e, 2, N0, N1, N2, N3, qd, type_m0, type_width, type_ptr, phi_rows)
    if line.has_axial and live[type_blk[4]]:
        r0 -= ((1.0 - xi) * row_dot(e, 4, qd, type_m0, type_width, type_ptr, phi_rows)
               + xi * row_dot(e + 1, 4, qd, type_m0, type_width, type_ptr, phi_rows))
    rn = normal[0] * r0 + normal[1] * r1 + normal[2] * r2
    r0 -= rn * normal[0]
    r1 -= rn * normal[1]
    r2 -= rn * normal[2]
    scale = 1.0 / np.sqrt(r0 * r0 + r1 * r1 + r2 * r2 + SLIP_REG_M_S * SLIP_REG_M_S)
    out[0] = r0 * scale
    out[1] = r1 * scale
    out[2] = r2 * scale


@njit(cache=True, fastmath=FM, _nrt=False)
def friction_row(j, e, xi, slide, line, cols, rows, grow, g_node, g_type, g_w, transverse_v, transverse_w):
    """Collector j's friction row g (pcenv.solver.system.CoupledSystem.sliding_vector) along the
    direction ``slide``: e . rows on the strip's DOFs (``grow``), -e on the wire's point: its
    axial entries, and its vertical and lateral ones where e has a part and ``transverse_v``,
    ``transverse_w`` allow them. Returns the number of wire entries."""
    for i in range(cols.n_dof[j]):
        grow[i] = slide[0] * rows[0, i] + slide[1] * rows[1, i] + slide[2] * rows[2, i]
    node_dof = line.node_dof
    N0, N1, N2, N3 = hermite_shapes(xi, line.x_m[e + 1] - line.x_m[e])
    n = 0
    if line.has_axial and slide[0] != 0.0:
        for i in range(2):
            if node_dof[e + i, 4] >= 0:
                g_node[n] = e + i
                g_type[n] = 4
                g_w[n] = -slide[0] * ((1.0 - xi) if i == 0 else xi)
                n += 1
    if transverse_v and slide[1] != 0.0:
        n = hermite_entries(e, 0, -slide[1], N0, N1, N2, N3, node_dof, g_node, g_type, g_w, n)
    if transverse_w and line.has_lateral and slide[2] != 0.0:
        n = hermite_entries(e, 2, -slide[2], N0, N1, N2, N3, node_dof, g_node, g_type, g_w, n)
    return n


@njit(cache=True, fastmath=FM)
def residual_entry(node_i, a, node_j, b, R_node, reach):
    d = node_j - node_i
    if d < -reach or d > reach:
        return 0.0
    return R_node[node_i, d + reach, a, b]

"""Finite-element model of one pantograph collector strip (carbon strip, carrier and horns).

The seed paper's rigid-flexible pantograph treats each collector strip as a flexible body
(Table 2: 60.57, 111.68, 141.90, 150.07, 240.59 Hz). Here one strip is a straight 3D
Euler-Bernoulli beam along Z (the shear-centre line), centred at z = 0, with 6 DOF per node
(see :mod:`pcenv.pantograph.strip_fe`): vertical (Y) and longitudinal (X) bending, torsion
about Z and axial stretch, a consistent mass and section properties element by element
(a central carbon-strip/carrier section and a horn section). The top (contact) surface lies
at ``y_top(z)`` above the axis: flat over the working length, dropping over the horns; a
surface point moves with the axis point plus ``rot x offset``.

The strip hangs on its suspension: two mounts at ``z = -d`` (mount A) and ``z = +d``
(mount B), each with translational springs in X, Y and Z and optional rotational springs,
to the pan-head frame. A Craig-Bampton reduction keeps the mount translations and the mount
twists (``rot_z``; two points on the axis cannot hold the strip's twist) as interface
coordinates plus ``n_modes`` fixed-interface modes.

Sign conventions: X along the track (travel), Y up, Z lateral; rotations by the right-hand
rule, so ``du_y/dz = -rot_x`` (a positive ``rot_x`` lowers the +Z end) and ``du_x/dz = rot_y``.

Public API: :class:`StripParams` (and its parts), :func:`load_strip`, :class:`StripModel`
(full FE model), :class:`ReducedStrip` (Craig-Bampton), :class:`SurfaceRows`,
:func:`strip_modes`, :func:`plot_strip_modes`; calibration lives in
:mod:`pcenv.pantograph.strip_calibration`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from pcenv.config.bundled import load_strip  # noqa: F401 (part of this module's API)
from pcenv.config.strip import (  # noqa: F401 (the strip's parameters, re-exported)
    StripGeometry,
    StripMaterial,
    StripMesh,
    StripMount,
    StripParams,
    StripSection,
)
from pcenv.pantograph import strip_fe as fe
from pcenv.pantograph.strip_fe import DOF_PER_NODE, RX, RY, RZ, UX, UY

# Table 2 of the seed paper: natural frequencies of the flexible collector (Hz)
TABLE2_HZ = (60.57, 111.68, 141.90, 150.07, 240.59)

_COMPONENTS = ("x", "y", "z", "rx", "ry", "rz")


# --------------------------------------------------------------------------------------------
# full FE model
# --------------------------------------------------------------------------------------------


def _ordinal(n: int) -> str:
    return {1: "1st", 2: "2nd", 3: "3rd"}.get(n, f"{n}th")


@dataclass(frozen=True)
class Mode:
    """One natural mode of the strip on its suspension (frame fixed)."""

    frequency_hz: float
    shape: np.ndarray  # full nodal DOF vector, mass-normalised
    energy: dict  # strain-energy shares: vertical, longitudinal, torsion, axial, suspension
    symmetry: float  # +1 symmetric about z = 0, -1 antisymmetric
    horn_kinetic_share: float  # share of the modal kinetic energy in the horns
    family: str  # 'suspension', 'vertical', 'longitudinal', 'torsion', 'axial'
    description: str = ""
    rigid_share: float = 0.0  # share of the kinetic energy in rigid-body motion of the strip

    @property
    def flexible(self) -> bool:
        return self.family != "suspension"


class StripModel:
    """The full finite-element model of one strip (frame held fixed for :meth:`modes`)."""

    def __init__(self, params: StripParams):
        self.params = p = params
        g = p.geometry
        self.nodes_z = _mesh_nodes(p)
        self.n_nodes = len(self.nodes_z)
        self.n_elements = self.n_nodes - 1
        self.n_dof = DOF_PER_NODE * self.n_nodes
        zc = 0.5 * (self.nodes_z[:-1] + self.nodes_z[1:])
        self.element_is_horn = np.abs(zc) > 0.5 * g.flat_length_m
        central, horn = p.central.props(), p.horn.props()
        self.element_props = [horn if h else central for h in self.element_is_horn]
        self.element_lengths = np.diff(self.nodes_z)
        self.mount_nodes = (self.node_at(-p.mount.half_spacing_m), self.node_at(p.mount.half_spacing_m))
        K = np.zeros((self.n_dof, self.n_dof))
        M = np.zeros((self.n_dof, self.n_dof))
        self._parts = {k: np.zeros((self.n_dof, self.n_dof)) for k in ("vertical", "longitudinal", "axial", "torsion")}
        for e, (sp, L) in enumerate(zip(self.element_props, self.element_lengths)):
            idx = np.arange(DOF_PER_NODE * e, DOF_PER_NODE * e + 12)
            K[np.ix_(idx, idx)] += fe.element_stiffness(sp, L)
            M[np.ix_(idx, idx)] += fe.element_mass(sp, L)
            for k, part in fe.element_strain_parts(sp, L).items():
                self._parts[k][np.ix_(idx, idx)] += part
        self.K = K  # the free strip
        self.M = M
        Ks = np.zeros_like(K)
        for node in self.mount_nodes:
            for comp, k in p.mount.per_mount().items():
                i = self.dof(node, comp)
                Ks[i, i] += k
        self.K_suspension = Ks  # springs to a fixed frame
        self._horn_dofs = np.zeros(self.n_dof, dtype=bool)
        for e in np.flatnonzero(self.element_is_horn):
            self._horn_dofs[DOF_PER_NODE * e: DOF_PER_NODE * e + 12] = True
        self._mirror = _mirror(self.nodes_z)
        self._sparse = {k: sps.csr_matrix(v) for k, v in self._parts.items()}
        self._sparse["suspension"] = sps.csr_matrix(Ks)
        self._sparse["K"] = sps.csr_matrix(K + Ks)
        self._sparse["M"] = sps.csr_matrix(M)
        self._rigid = _rigid_basis(self.nodes_z)

    # ---- indexing and interpolation

    def node_at(self, z: float) -> int:
        i = int(np.argmin(np.abs(self.nodes_z - z)))
        if abs(self.nodes_z[i] - z) > 1e-9:
            raise ValueError(f"no node at z = {z}")
        return i

    @staticmethod
    def dof(node: int, comp: str) -> int:
        return DOF_PER_NODE * node + _COMPONENTS.index(comp)

    def _element_at(self, z: float) -> tuple[int, float]:
        z0, z1 = self.nodes_z[0], self.nodes_z[-1]
        if not (z0 - 1e-12 <= z <= z1 + 1e-12):
            raise ValueError(f"z = {z} m lies outside the strip [{z0:g}, {z1:g}] m")
        e = int(np.clip(np.searchsorted(self.nodes_z, z, side="right") - 1, 0, self.n_elements - 1))
        L = self.element_lengths[e]
        return e, float(np.clip((z - self.nodes_z[e]) / L, 0.0, 1.0))

    def axis_rows(self, z: float) -> dict[str, np.ndarray]:
        """Full-DOF rows for the axis point at z: ux, uy, uz, rx, ry, rz and d/dz of each (dux ...)."""
        e, xi = self._element_at(z)
        local = fe.interpolation(xi, self.element_lengths[e])
        out = {}
        for k, row in local.items():
            full = np.zeros(self.n_dof)
            full[DOF_PER_NODE * e: DOF_PER_NODE * e + 12] = row
            out[k] = full
        return out

    def surface_rows(self, z: float, x_offset_m: float = 0.0) -> "SurfaceRows":
        """Surface rows in full nodal coordinates (see :class:`SurfaceRows`)."""
        return _surface_rows(self.params.geometry, self.axis_rows(z), z, x_offset_m)

    # ---- analyses

    @property
    def mass_kg(self) -> float:
        ones = np.zeros(self.n_dof)
        ones[UY::DOF_PER_NODE] = 1.0
        return float(ones @ self.M @ ones)

    def static_deflection(self, force: np.ndarray, *, supports: str = "springs") -> np.ndarray:
        """Static displacement under nodal ``force`` (n_dof). ``supports``: ``springs`` (the mount
        springs, frame fixed) or ``pinned`` (mount translations and twist held, no springs)."""
        if supports == "springs":
            return np.linalg.solve(self.K + self.K_suspension, force)
        if supports != "pinned":
            raise ValueError("supports must be 'springs' or 'pinned'")
        b = _boundary_dofs(self)
        free = np.setdiff1d(np.arange(self.n_dof), b)
        u = np.zeros(self.n_dof)
        u[free] = np.linalg.solve(self.K[np.ix_(free, free)], force[free])
        return u

    def modes(self, n: int | None = None) -> list[Mode]:
        """Natural modes on the suspension with the pan-head frame fixed, all families, by frequency."""
        w2, phi = lowest_modes(self._sparse["K"], self._sparse["M"], n)
        return _describe(self, w2, phi)

    def flexible_modes(self, n: int = 5) -> list[Mode]:
        """The first ``n`` flexible modes (suspension modes left out)."""
        out = [m for m in self.modes(min(self.n_dof, 6 + 3 * n + 12)) if m.flexible]
        return out[:n]

    def energy_shares(self, phi: np.ndarray) -> dict[str, float]:
        """Shares of the strain energy of displacement ``phi`` by action and in the mount springs."""
        return {k: float(v[0]) for k, v in _energy_shares(self, phi[:, None]).items()}


def lowest_modes(K, M, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The ``n`` lowest eigenpairs of ``K phi = w^2 M phi`` (all if None), sorted, M-normalised.

    Small or complete problems go to LAPACK; otherwise sparse shift-invert Lanczos about a small
    negative shift (works with a singular K, e.g. a free strip).
    """
    size = K.shape[0]
    if n is None or size <= 150 or n > size // 3:
        Kd = K.toarray() if sps.issparse(K) else K
        Md = M.toarray() if sps.issparse(M) else M
        idx = None if n is None or n >= size else [0, n - 1]
        w2, phi = sla.eigh(Kd, Md, subset_by_index=idx)
    else:
        Ks, Ms = sps.csc_matrix(K), sps.csc_matrix(M)
        scale = abs(Ks.diagonal()).max() / abs(Ms.diagonal()).max()
        # a fixed start vector: ARPACK's own random one changes from call to call within a
        # process, and with it the modes' signs and last digits (models built twice differed)
        v0 = np.random.default_rng(20111212).standard_normal(size)
        w2, phi = spla.eigsh(Ks, k=n, M=Ms, sigma=-1e-6 * scale, which="LM", v0=v0)
        order = np.argsort(w2)
        w2, phi = w2[order], phi[:, order]
        phi = phi / np.sqrt(np.einsum("ij,ij->j", phi, Ms @ phi))
    # one sign per mode: its largest component positive
    big = np.argmax(np.abs(phi), axis=0)
    phi = phi * np.where(phi[big, np.arange(phi.shape[1])] < 0, -1.0, 1.0)
    return np.clip(w2, 0.0, None), phi


def _energy_shares(model: "StripModel", phi: np.ndarray) -> dict[str, np.ndarray]:
    sp_ = model._sparse
    total = np.einsum("ij,ij->j", phi, sp_["K"] @ phi)
    total = np.where(total > 0, total, 1.0)
    return {k: np.einsum("ij,ij->j", phi, sp_[k] @ phi) / total
            for k in ("vertical", "longitudinal", "axial", "torsion", "suspension")}


def _rigid_basis(nodes_z: np.ndarray) -> np.ndarray:
    """The six rigid-body motions of the strip (translations, then rotations about the centre)."""
    n = len(nodes_z)
    R = np.zeros((n, DOF_PER_NODE, 6))
    for c in range(3):
        R[:, c, c] = 1.0
    R[:, UY, 3], R[:, RX, 3] = -nodes_z, 1.0  # about X: u_y = -theta z
    R[:, UX, 4], R[:, RY, 4] = nodes_z, 1.0  # about Y: u_x = theta z
    R[:, RZ, 5] = 1.0
    return R.reshape(n * DOF_PER_NODE, 6)


def _mesh_nodes(p: StripParams) -> np.ndarray:
    g = p.geometry
    L = g.total_length_m
    half = [0.0, p.mount.half_spacing_m, 0.5 * g.flat_length_m, 0.5 * L]
    n_half = max(3, int(round(p.mesh.n_elements / 2)))
    segs = []
    for a, b in zip(half[:-1], half[1:]):
        k = max(1, int(round(n_half * (b - a) / (0.5 * L))))
        segs.append(np.linspace(a, b, k + 1)[1:])
    right = np.concatenate(segs)
    return np.concatenate([-right[::-1], [0.0], right])


def _mirror(nodes_z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(perm, sign) with (P u) = sign * u[perm] the mirror image of u about z = 0 (symmetric: P u = u)."""
    n = len(nodes_z)
    if not np.allclose(nodes_z, -nodes_z[::-1], atol=1e-12):
        raise ValueError("the mesh must be mirror-symmetric about z = 0")
    sign = np.tile([1.0, 1.0, -1.0, -1.0, -1.0, 1.0], n)  # ux, uy, uz, rx, ry, rz under z -> -z
    perm = (DOF_PER_NODE * (n - 1 - np.arange(n))[:, None] + np.arange(DOF_PER_NODE)).ravel()
    return perm, sign


def _describe(model: StripModel, w2: np.ndarray, phi: np.ndarray) -> list[Mode]:
    """Classify modes: a mode is a suspension mode when most of its kinetic energy is in a rigid-body
    motion of the strip (it bounces, rolls, sways or pitches on its springs); otherwise its family is
    the action that holds most of its strain energy, and its symmetry about z = 0 is given."""
    M = model._sparse["M"]
    mphi = M @ phi
    mm = np.einsum("ij,ij->j", phi, mphi)
    perm, sign = model._mirror
    sym = np.einsum("ij,ij->j", sign[:, None] * phi[perm], mphi) / mm
    shares = _energy_shares(model, phi)
    R = model._rigid
    RtMR = R.T @ (M @ R)
    c = R.T @ mphi
    rigid = np.einsum("ij,ij->j", c, np.linalg.solve(RtMR, c)) / mm
    hd = model._horn_dofs
    horn = np.einsum("ij,ij->j", phi[hd], mphi[hd]) / mm
    modes = []
    counts: dict[str, int] = {}
    for k in range(phi.shape[1]):
        e = {key: float(v[k]) for key, v in shares.items()}
        v = phi[:, k] / math.sqrt(mm[k])
        if rigid[k] > 0.5:
            family = "suspension"
            desc = f"suspension mode: {_dominant_motion(model, v)} on the mount springs"
        else:
            family = max(("vertical", "longitudinal", "torsion", "axial"), key=lambda f: e[f])
            counts[family] = counts.get(family, 0) + 1
            kind = {"vertical": "vertical bending", "longitudinal": "longitudinal bending",
                    "torsion": "torsion", "axial": "axial"}[family]
            sy = "symmetric" if sym[k] > 0.5 else "antisymmetric" if sym[k] < -0.5 else "unsymmetric"
            desc = f"{_ordinal(counts[family])} {kind} ({sy})"
            if horn[k] > 0.75:
                desc += ", horn-dominated"
        modes.append(Mode(float(np.sqrt(w2[k]) / (2 * np.pi)), v, e, float(sym[k]), float(horn[k]),
                          family, desc, float(rigid[k])))
    return modes


def _dominant_motion(model: StripModel, v: np.ndarray) -> str:
    """Name of the rigid-like motion a suspension mode mostly is."""
    z = model.nodes_z
    dm = np.diag(model.M)
    names = []
    motions = (("y", "bounce", "roll"), ("x", "longitudinal sway", "yaw"), ("z", "lateral sway", None))
    for comp, label_t, label_r in motions:
        c = _COMPONENTS.index(comp)
        u = v[c::DOF_PER_NODE]
        w = dm[c::DOF_PER_NODE]
        t = np.sum(w * u) / np.sum(w)
        r = np.sum(w * u * z) / np.sum(w * z * z) if label_r else 0.0
        names.append((np.sum(w * t * t), label_t))
        if label_r:
            names.append((np.sum(w * (r * z) ** 2), label_r))
    u = v[RZ::DOF_PER_NODE]
    w = dm[RZ::DOF_PER_NODE]
    names.append((np.sum(w * u * u), "pitch (twist about Z)"))
    # each entry is (lumped) kinetic energy of one rigid motion: the largest names the mode
    return max(names)[1]


# --------------------------------------------------------------------------------------------
# surface kinematics
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SurfaceRows:
    """How a top-surface point at lateral position ``z`` moves, as rows on the coordinates q.

    With ``h = y_top(z)`` and the section point at ``(x_offset, h)`` relative to the axis:

    * ``x @ q``, ``y @ q``, ``z @ q``: displacement of the surface point
      (``u + rot x r``: ``u_x - h rot_z``, ``u_y + x_off rot_z``, ``u_z + h rot_x - x_off rot_y``);
    * ``slope @ q``: change of the surface's slope ``dy/dz`` by the deformation
      (``d(u_y)/dz - s d(u_z^surf)/dz`` with ``s = dy_top_dz``; total slope ``dy_top_dz + slope @ q``);
    * ``twist @ q``: rotation of the section about Z (tilts the surface normal in X);
    * ``normal0`` and ``normal``: the unit outward (upward) surface normal is, to first order,
      ``normal0 + normal @ q`` (``normal`` is 3 x n); :meth:`normal_at` evaluates it exactly
      from the deformed tangent and section orientation.
    """

    z_m: float
    y_top_m: float
    dy_top_dz: float
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    slope: np.ndarray
    twist: np.ndarray
    rot_y: np.ndarray
    d_dx: np.ndarray  # d(surface x displacement)/dz
    d_dz: np.ndarray  # d(surface z displacement)/dz
    normal0: np.ndarray
    normal: np.ndarray

    def displacement(self, q: np.ndarray) -> np.ndarray:
        """(dx, dy, dz) of the surface point for coordinates q."""
        return np.array([self.x @ q, self.y @ q, self.z @ q])

    def position(self, q: np.ndarray | None = None) -> np.ndarray:
        """Deformed position (x, y, z) of the surface point relative to the undeformed axis at z = 0."""
        p0 = np.array([0.0, self.y_top_m, self.z_m])
        return p0 if q is None else p0 + self.displacement(q)

    def normal_at(self, q: np.ndarray) -> np.ndarray:
        """Unit upward normal of the deformed surface at this point (exact for the given rows)."""
        s = self.dy_top_dz
        t = np.array([self.d_dx @ q, s + _slope_raw(self) @ q, 1.0 + self.d_dz @ q])
        rz, ry = self.twist @ q, self.rot_y @ q
        a = np.array([1.0, rz, -ry])  # the section's X direction after the rotation
        n = np.cross(t, a)
        return n / np.linalg.norm(n)


def _slope_raw(rows: SurfaceRows) -> np.ndarray:
    # d(u_y surface)/dz, recovered from slope = duy - s d_dz
    return rows.slope + rows.dy_top_dz * rows.d_dz


def _surface_rows(g: StripGeometry, ax: dict[str, np.ndarray], z: float, x_off: float) -> SurfaceRows:
    h = float(g.y_top(z))
    s = float(g.dy_top_dz(z))
    # derivative of h along z is s; the surface point's displacement derivatives
    x = ax["ux"] - h * ax["rz"]
    y = ax["uy"] + x_off * ax["rz"]
    zz = ax["uz"] + h * ax["rx"] - x_off * ax["ry"]
    dx = ax["dux"] - h * ax["drz"] - s * ax["rz"]
    dy = ax["duy"] + x_off * ax["drz"]
    dz = ax["duz"] + h * ax["drx"] + s * ax["rx"] - x_off * ax["dry"]
    slope = dy - s * dz
    # linearised normal: n ~ t x a with t = (dx, s + dy, 1 + dz), a = (1, rz, -ry)
    c = 1.0 / math.sqrt(1.0 + s * s)
    n0 = c * np.array([0.0, 1.0, -s])
    raw = np.stack([-s * ax["ry"] - ax["rz"], dz, -dy])  # first-order part of t x a (unnormalised)
    # normalisation: d(n/|n|) = (I - n0 n0^T) d(n) / |n0_raw|
    proj = np.eye(3) - np.outer(n0, n0)
    normal = c * proj @ raw
    return SurfaceRows(z, h, s, x, y, zz, slope, ax["rz"].copy(), ax["ry"].copy(), dx, dz, n0, normal)


# --------------------------------------------------------------------------------------------
# Craig-Bampton reduction
# --------------------------------------------------------------------------------------------


def _boundary_dofs(model: StripModel) -> np.ndarray:
    a, b = model.mount_nodes
    return np.array([model.dof(n, c) for n in (a, b) for c in ("x", "y", "z", "rz")])


@dataclass(frozen=True)
class MountSpring:
    """One suspension spring: ``stiffness * (row @ q - frame motion)`` is its force (or moment)."""

    mount: int  # 0: A at z = -d, 1: B at z = +d
    component: str  # x, y, z, rx, ry, rz
    stiffness: float
    row: np.ndarray


class ReducedStrip:
    """Craig-Bampton model of a strip: interface coordinates, then fixed-interface modal ones.

    ``q = [A_x, A_y, A_z, A_rz, B_x, B_y, B_z, B_rz, eta_1 ... eta_n]``: the translations and the
    twist (rot_z) of mount A (z = -d) and mount B (z = +d), then the modal amplitudes of the
    strip's fixed-interface modes (mass-normalised). ``mass``/``stiffness`` are the free strip's;
    the suspension springs to the pan-head are in :attr:`mount_springs` and, with the frame held
    fixed, in :attr:`suspension_stiffness`.
    """

    def __init__(self, params: StripParams | StripModel, n_modes: int | None = None):
        model = params if isinstance(params, StripModel) else StripModel(params)
        self.model = model
        self.params = model.params
        n_modes = model.params.n_modes if n_modes is None else n_modes
        b = _boundary_dofs(model)
        i = np.setdiff1d(np.arange(model.n_dof), b)
        K, M = model.K, model.M
        Kii = K[np.ix_(i, i)]
        psi = -np.linalg.solve(Kii, K[np.ix_(i, b)])
        n_modes = min(n_modes, len(i))
        if n_modes:
            w2, phi = lowest_modes(sps.csc_matrix(Kii), sps.csc_matrix(M[np.ix_(i, i)]), n_modes)
        else:
            w2, phi = np.zeros(0), np.zeros((len(i), 0))
        nb = len(b)
        T = np.zeros((model.n_dof, nb + n_modes))
        T[b, :nb] = np.eye(nb)
        T[np.ix_(i, np.arange(nb))] = psi
        T[np.ix_(i, np.arange(nb, nb + n_modes))] = phi
        self.T = T
        self.n_interface = nb
        self.n_modes = n_modes
        self.fixed_interface_hz = np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi)
        self.labels = [f"{m}_{c}" for m in ("A", "B") for c in ("x", "y", "z", "rz")] + [
            f"eta_{k + 1}" for k in range(n_modes)]
        self.mass = _sym(T.T @ M @ T)
        self.stiffness = _sym(T.T @ K @ T)
        self.suspension_stiffness = _sym(T.T @ model.K_suspension @ T)
        self.mount_springs = []
        for j, node in enumerate(model.mount_nodes):
            for comp, k in self.params.mount.per_mount().items():
                if k > 0:
                    self.mount_springs.append(MountSpring(j, comp, k, T[model.dof(node, comp)].copy()))

    @property
    def n_dof(self) -> int:
        return self.T.shape[1]

    def interface_index(self, mount: int, component: str) -> int:
        """Index in q of an interface coordinate (mount 0 = A at -d, 1 = B at +d; x, y, z or rz)."""
        return self.labels.index(f"{'AB'[mount]}_{component}")

    def surface(self, z: float, x_offset_m: float = 0.0) -> SurfaceRows:
        """Rows on q for the top-surface point at lateral position z (see :class:`SurfaceRows`)."""
        ax = {k: r @ self.T for k, r in self.model.axis_rows(z).items()}
        return _surface_rows(self.params.geometry, ax, z, x_offset_m)

    def vertical_row(self, z: float) -> np.ndarray:
        """Vertical displacement of the top surface at z, as a row on q."""
        return self.surface(z).y

    def expand(self, q: np.ndarray) -> np.ndarray:
        """Full nodal displacement for reduced coordinates q."""
        return self.T @ q

    def mounted(self) -> tuple[np.ndarray, np.ndarray]:
        """(mass, stiffness) of the strip on its springs with the pan-head frame held fixed."""
        return self.mass, self.stiffness + self.suspension_stiffness

    def weight(self, g_m_s2: float = 9.81) -> np.ndarray:
        """Generalised force of the strip's own weight (-Y) on q."""
        ey = np.zeros(self.model.n_dof)
        ey[UY::DOF_PER_NODE] = 1.0
        return -g_m_s2 * (self.T.T @ (self.model.M @ ey))

    @property
    def mass_kg(self) -> float:
        return self.model.mass_kg

    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies on the suspension (frame fixed), all modes of the reduced model."""
        w2 = sla.eigh(self.stiffness + self.suspension_stiffness, self.mass, eigvals_only=True)
        return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)

    def modes(self) -> list[Mode]:
        """Natural modes of the reduced model, described as the full model's (expanded)."""
        w2, v = sla.eigh(self.stiffness + self.suspension_stiffness, self.mass)
        return _describe(self.model, np.clip(w2, 0.0, None), self.T @ v)

    def flexible_frequencies_hz(self, n: int = 5) -> np.ndarray:
        return np.array([m.frequency_hz for m in self.modes() if m.flexible][:n])


def _sym(a: np.ndarray) -> np.ndarray:
    return 0.5 * (a + a.T)


# --------------------------------------------------------------------------------------------
# modes for the CLI
# --------------------------------------------------------------------------------------------


def strip_modes(params: StripParams | str = "seed-strip", n: int = 5):
    """First ``n`` flexible modes on the suspension (frame fixed), the suspension modes left out.

    Returns ``(frequencies_hz, shapes, descriptions)``: frequencies (n,), shapes as a dict with
    ``z_m`` (node positions) and ``x``, ``y`` (n, n_nodes) longitudinal and vertical top-surface
    displacements (each mode scaled to a peak of 1 over both), ``twist`` (n, n_nodes), and the
    descriptions (list of str).
    """
    if isinstance(params, str):
        params = load_strip(params)
    model = StripModel(params)
    modes = model.flexible_modes(n)
    z = model.nodes_z
    xs, ys, tw = [], [], []
    rows = [model.surface_rows(float(zi)) for zi in z]
    for m in modes:
        x = np.array([r.x @ m.shape for r in rows])
        y = np.array([r.y @ m.shape for r in rows])
        t = m.shape[RZ::DOF_PER_NODE]
        peak = max(np.max(np.abs(x)), np.max(np.abs(y)))
        sign = 1.0 if (y[len(y) // 2] if abs(y[len(y) // 2]) > 1e-9 * peak else (y + x)[-1]) >= 0 else -1.0
        xs.append(sign * x / peak)
        ys.append(sign * y / peak)
        tw.append(sign * t / peak)
    shapes = {"z_m": z.copy(), "x": np.array(xs), "y": np.array(ys), "twist": np.array(tw)}
    return np.array([m.frequency_hz for m in modes]), shapes, [m.description for m in modes]


def suspension_modes(params: StripParams | str = "seed-strip") -> list[Mode]:
    """The rigid-like suspension modes (strip bouncing, rolling, swaying, pitching on its mounts)."""
    if isinstance(params, str):
        params = load_strip(params)
    return [m for m in StripModel(params).modes(12) if not m.flexible]


def plot_strip_modes(params: StripParams | str, path: str | Path, n: int = 5) -> Path:
    """Draw the first ``n`` flexible mode shapes along the strip (vertical and longitudinal surface
    displacement, and the twist) into ``path`` (PNG, matplotlib Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if isinstance(params, str):
        params = load_strip(params)
    f, shapes, desc = strip_modes(params, n)
    z = shapes["z_m"]
    fig, axes = plt.subplots(len(f), 1, figsize=(7.5, 1.9 * len(f) + 0.6), sharex=True, squeeze=False)
    g = params.geometry
    for k, ax in enumerate(axes[:, 0]):
        ax.axhline(0.0, color="0.8", lw=0.8)
        ax.plot(z, shapes["y"][k], label="vertical (y)", color="C0")
        ax.plot(z, shapes["x"][k], label="longitudinal (x)", color="C1", ls="--")
        tw = shapes["twist"][k]
        if np.max(np.abs(tw)) * g.top_height_m > 1e-3:  # a twist worth drawing (shapes peak at 1)
            ax.plot(z, tw / np.max(np.abs(tw)) * 0.5, label="twist rot_z (scaled to 0.5)", color="C2", ls=":")
        for zz in (-params.mount.half_spacing_m, params.mount.half_spacing_m):
            ax.axvline(zz, color="k", lw=0.6, ls="-.")
        for zz in (-0.5 * g.flat_length_m, 0.5 * g.flat_length_m):
            ax.axvline(zz, color="0.6", lw=0.6, ls=":")
        ax.set_ylim(-1.15, 1.15)
        ax.set_ylabel(f"{f[k]:.1f} Hz")
        ax.set_title(f"mode {k + 1}: {desc[k]}", fontsize=9, loc="left")
    handles = {}
    for ax in axes[:, 0]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    axes[0, 0].legend(handles.values(), handles.keys(), fontsize=7, loc="upper center", ncol=3)
    axes[-1, 0].set_xlabel("lateral position z (m); dash-dot: mounts, dotted: horn start")
    fig.suptitle(f"collector strip '{params.name}': flexible modes on its suspension (frame fixed)", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

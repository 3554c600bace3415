"""The catenary in modal form, seen from its interfaces: what the modal solver needs.

Only the contact wire's DOFs (where collectors run), the droppers (which may slacken) and
the supports (recorded) are ever looked at, so only those rows of the mode shapes are
kept, which is what makes the model small enough to cache and fast to step:

* ``omega2`` and the mode shapes at every contact-wire DOF, by DOF type (v, rv, w, rw, u);
* ``phid = B_d Phi``: each dropper's elongation per mode;
* the residual flexibility ``R = K^-1 - Phi Omega^-2 Phi^T`` of the omitted modes (the
  quasi-static response above the cut-off) between contact-wire DOFs within
  ``residual_reach_m`` of each other, between droppers, and between droppers and every
  contact-wire DOF.

Everything here depends only on the catenary's matrices and the cut-off, not on the time
step, so it is cached on disk (:mod:`pcenv.solver.cache`) keyed by a hash of the matrices.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, fields

import numpy as np
import scipy.sparse as sp

from pcenv.catenary.model import CatenaryModel
from pcenv.numerics.linalg import SPDFactor
from pcenv.solver.modal.basis import ModeBlock, compute_modes

DOF_TYPES = ("v", "rv", "w", "rw", "u")
FORMAT_VERSION = 2


@dataclass
class CatenaryModalModel:
    """Arrays of the modal catenary (see the module docstring); all float64/int64."""

    omega2: np.ndarray  # (n_m,), modes grouped by independent block
    type_m0: np.ndarray  # (5,) first mode of each DOF type's block (0 if absent)
    type_width: np.ndarray  # (5,) number of modes of that block (0 if the type is absent)
    type_ptr: np.ndarray  # (5,) offset of the type's rows in phi_rows
    phi_rows: np.ndarray  # flat: for type a and node i, phi_rows[type_ptr[a] + i*width : +width]
    node_dof: np.ndarray  # (n_nodes, 5): free DOF index of each contact-wire node's DOF, or -1
    phid: np.ndarray  # (n_d, n_m)
    phid_m0: np.ndarray  # (n_d,) first non-zero mode column of each dropper
    phid_m1: np.ndarray  # (n_d,) one past the last
    reach_nodes: int
    R_node: np.ndarray  # (n_nodes, 2*reach+1, 5, 5): R between node i type a and node i+k-reach type b
    R_dd: np.ndarray  # (n_d, n_d)
    R_dr: np.ndarray  # (n_d, n_nodes, 5)
    key: str = ""

    @property
    def n_modes(self) -> int:
        return self.omega2.size

    @property
    def cutoff_hz(self) -> float:
        return float(np.sqrt(self.omega2.max()) / (2 * np.pi)) if self.omega2.size else 0.0

    def to_arrays(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "key"}

    @classmethod
    def from_arrays(cls, arrays, key: str) -> "CatenaryModalModel":
        kw = {f.name: np.asarray(arrays[f.name]) for f in fields(cls) if f.name != "key"}
        kw["reach_nodes"] = int(kw["reach_nodes"])
        return cls(**kw, key=key)

    def row(self, node: int, a: int) -> tuple[np.ndarray, int]:
        """(mode-shape values, first mode) of contact-wire node ``node``, DOF type ``a``."""
        w = int(self.type_width[a])
        p = int(self.type_ptr[a]) + node * w
        return self.phi_rows[p:p + w], int(self.type_m0[a])


def model_key(cat: CatenaryModel, cutoff_hz: float, residual_reach_m: float,
              lateral_cutoff_hz: float | None = None) -> str:
    """Hash of everything the modal model depends on: the matrices, the interface rows, the
    cut-offs and the residual reach (and this module's format)."""
    h = hashlib.sha256()
    h.update(f"v{FORMAT_VERSION}|{cutoff_hz!r}|{lateral_cutoff_hz!r}|{residual_reach_m!r}".encode())
    for A in (cat.K, cat.M, cat.dropper_B):
        A = sp.csr_matrix(A)
        A.sort_indices()
        for arr in (A.data, A.indices, A.indptr, np.asarray(A.shape)):
            h.update(np.ascontiguousarray(arr).tobytes())
    h.update(_node_dofs(cat).tobytes())
    h.update(np.ascontiguousarray(cat.geo.x_m).tobytes())
    return h.hexdigest()[:32]


def _node_dofs(cat: CatenaryModel) -> np.ndarray:
    n_nodes = len(cat.geo.x_m)
    return np.array([[cat.free_index(("cw", i), c) for c in DOF_TYPES] for i in range(n_nodes)], dtype=np.int64)


def build_modal_model(cat: CatenaryModel, cutoff_hz: float, residual_reach_m: float = 2.0,
                      residual: bool = True, progress=None,
                      lateral_cutoff_hz: float | None = None) -> CatenaryModalModel:
    """Compute the modal catenary (modes, interface rows, residual flexibility)."""
    K, M = cat.K.tocsr(), cat.M.tocsr()
    n = K.shape[0]
    Bd = sp.csr_matrix(cat.dropper_B)
    nd = Bd.shape[0]
    node_dof = _node_dofs(cat)
    n_nodes = node_dof.shape[0]
    x = cat.geo.x_m
    h_min = float(np.min(np.diff(x)))
    reach = int(np.ceil(residual_reach_m / h_min)) + 1 if residual else 0

    lateral = np.concatenate([node_dof[:, 2], node_dof[:, 3]])
    lateral = lateral[lateral >= 0]
    f_lat = cutoff_hz if lateral_cutoff_hz is None else lateral_cutoff_hz

    def cutoff_of(idx):  # the block of the wires' lateral bending may keep fewer modes
        return f_lat if np.isin(idx, lateral).any() else cutoff_hz

    def keep(b):  # the kept rows and the droppers' elongations; the full shapes are dropped
        local = -np.ones(n, dtype=np.int64)
        local[b.dofs] = np.arange(b.dofs.size)
        rows = {}
        for a in range(5):
            dofs = node_dof[:, a]
            present = (dofs >= 0)
            present[present] &= local[dofs[present]] >= 0
            if present.any():
                rows[a] = (present, b.phi[local[dofs[present]]].copy())
        return ModeBlock(b.dofs, b.lam, None), rows, np.asarray(Bd[:, b.dofs] @ b.phi)

    kept = compute_modes(K, M, cutoff_of, progress=progress, keep=keep)
    blocks = [k[0] for k in kept]
    n_m = sum(b.lam.size for b in blocks)
    omega2 = np.concatenate([b.lam for b in blocks]) if blocks else np.zeros(0)
    m0 = np.cumsum([0] + [b.lam.size for b in blocks])
    block_of_dof = -np.ones(n, dtype=np.int64)
    for ib, b in enumerate(blocks):
        block_of_dof[b.dofs] = ib

    # rows of the mode shapes at the contact-wire DOFs, one dense (n_nodes, width) matrix per type
    type_m0 = np.zeros(5, dtype=np.int64)
    type_width = np.zeros(5, dtype=np.int64)
    type_block = -np.ones(5, dtype=np.int64)
    P = [np.zeros((n_nodes, 0)) for _ in range(5)]
    for ib, (b, rows, _) in enumerate(kept):
        for a, (present, vals) in rows.items():
            if type_block[a] >= 0:
                raise ValueError(f"contact-wire DOF type {DOF_TYPES[a]} spans several independent blocks")
            type_block[a], type_m0[a], type_width[a] = ib, m0[ib], b.lam.size
            P[a] = np.zeros((n_nodes, b.lam.size))
            P[a][present] = vals
    type_ptr = np.cumsum([0] + [P[a].size for a in range(4)]).astype(np.int64)
    phi_rows = np.concatenate([P[a].ravel() for a in range(5)]) if n_m else np.zeros(0)

    # dropper elongations per mode
    phid = np.zeros((nd, n_m))
    for ib, (_, _, pd) in enumerate(kept):
        phid[:, m0[ib]:m0[ib + 1]] = pd
    del kept
    nzc = np.abs(phid) > 0
    phid_m0 = np.where(nzc.any(1), nzc.argmax(1), 0).astype(np.int64)
    phid_m1 = np.where(nzc.any(1), n_m - nzc[:, ::-1].argmax(1), 0).astype(np.int64)

    R_node = np.zeros((n_nodes, 2 * reach + 1, 5, 5))
    R_dd = np.zeros((nd, nd))
    R_dr = np.zeros((nd, n_nodes, 5))
    if residual:
        R_node, R_dd, R_dr = _residual(K, Bd, blocks, node_dof, block_of_dof, type_block, P, phid, m0, reach)
    return CatenaryModalModel(
        omega2=omega2, type_m0=type_m0, type_width=type_width, type_ptr=type_ptr, phi_rows=phi_rows,
        node_dof=node_dof, phid=phid, phid_m0=phid_m0, phid_m1=phid_m1, reach_nodes=reach, R_node=R_node,
        R_dd=R_dd, R_dr=R_dr,
    )


def _residual(K, Bd, blocks, node_dof, block_of_dof, type_block, P, phid, m0, reach):
    """Residual flexibility K^-1 - Phi Omega^-2 Phi^T at the interfaces, block by block."""
    n_nodes = node_dof.shape[0]
    nd = Bd.shape[0]
    R_node = np.zeros((n_nodes, 2 * reach + 1, 5, 5))
    R_dd = np.zeros((nd, nd))
    R_dr = np.zeros((nd, n_nodes, 5))
    n = K.shape[0]
    # every independent block, including those without modes below the cut-off
    labels = block_of_dof.copy()
    from scipy.sparse.csgraph import connected_components

    _, comp = connected_components((abs(K)).tocsr(), directed=False)
    for c in np.unique(comp):
        idx = np.flatnonzero(comp == c)
        types = [a for a in range(5) if np.any(np.isin(node_dof[:, a][node_dof[:, a] >= 0], idx))]
        d_in = np.flatnonzero(np.asarray(abs(Bd[:, idx]).sum(axis=1)).ravel() > 0)
        if not types and d_in.size == 0:
            continue
        local = -np.ones(n, dtype=np.int64)
        local[idx] = np.arange(idx.size)
        fac = SPDFactor(K[idx][:, idx])
        Bl = Bd[:, idx].tocsr()
        ib = int(labels[idx[0]])  # the modal block of these DOFs (-1: none kept)
        if np.unique(labels[idx]).size != 1:
            raise ValueError("stiffness and mass matrices split the catenary into different blocks")
        lam = blocks[ib].lam if ib >= 0 else np.zeros(0)
        sl = slice(m0[ib], m0[ib + 1]) if ib >= 0 else slice(0, 0)
        # K^-1 columns of the contact-wire DOFs of this block, in chunks; keep the band entries
        for a in types:
            nodes_a = np.flatnonzero(node_dof[:, a] >= 0)
            for start in range(0, nodes_a.size, 512):
                chunk = nodes_a[start:start + 512]
                E = np.zeros((idx.size, chunk.size))
                E[local[node_dof[chunk, a]], np.arange(chunk.size)] = 1.0
                X = fac.solve(E)
                for b in types:
                    for k in range(-reach, reach + 1):
                        nb = chunk + k
                        ok = (nb >= 0) & (nb < n_nodes)
                        ok[ok] &= node_dof[nb[ok], b] >= 0
                        cols = np.flatnonzero(ok)
                        # R_node[n, k', b', a'] holds R between node n type b' and node n+k'-reach type a'
                        R_node[nb[cols], reach - k, b, a] = X[local[node_dof[nb[cols], b]], cols]
                if d_in.size:
                    R_dr[:, chunk, a] = Bl @ X  # K^-1 e_r at the droppers: (B_d K^-1)[d, r]
        if d_in.size:
            Y = fac.solve(Bl.T.toarray())
            R_dd += Bl @ Y
        # subtract the modal part of the kept modes
        if ib >= 0 and lam.size:
            inv = 1.0 / lam
            for a in types:
                for b in types:
                    if type_block[a] != ib or type_block[b] != ib:
                        continue
                    Pa, Pb = P[a], P[b] * inv
                    for k in range(-reach, reach + 1):
                        lo, hi = max(0, -k), min(n_nodes, n_nodes - k)
                        R_node[lo:hi, reach + k, a, b] -= np.einsum("ij,ij->i", Pa[lo:hi], Pb[lo + k:hi + k])
            ph = phid[:, sl]
            R_dd -= (ph * inv) @ ph.T
            for a in types:
                if type_block[a] == ib:
                    R_dr[:, :, a] -= (ph * inv) @ P[a].T
    # entries for absent DOFs stay zero; symmetrise the dropper block against round-off
    R_dd = 0.5 * (R_dd + R_dd.T)
    return R_node, R_dd, R_dr

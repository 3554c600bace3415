"""Natural modes of the catenary below a cut-off frequency, for the modal (fast) solver.

``K phi = omega^2 M phi`` with the consistent mass of the finite-element model. The
catenary's matrices split into independent blocks (vertical, lateral, axial motion
share no stiffness or mass terms), each banded with a small bandwidth. Per block:

1. eigenvalues below the cut-off from LAPACK's banded path (split Cholesky of M, band-
   preserving reduction to standard form, tridiagonal reduction, bisection), which costs
   O(n^2 b) and never forms the dense transformation;
2. each eigenvector by inverse iteration with the banded LU of ``K - lambda M``
   (near-coincident eigenvalues are M-orthogonalised against each other), and the
   eigenvalue refined as the Rayleigh quotient.

The full-spectrum dense-Q route (``dsbgvx`` with vectors) is O(n^3) and far too slow for
10,000-DOF blocks; this one costs about one banded factorisation per mode.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np
import scipy.linalg.lapack as lapack
import scipy.sparse as sp
from scipy.linalg import cython_lapack
from scipy.sparse.csgraph import connected_components

from pcenv.errors import SimulationError

_c_int_p = ctypes.POINTER(ctypes.c_int)
_c_dbl_p = ctypes.POINTER(ctypes.c_double)
_c_chr_p = ctypes.c_char_p


def _lapack_fn(name: str, argtypes):
    cap = cython_lapack.__pyx_capi__[name]
    api = ctypes.pythonapi
    api.PyCapsule_GetName.restype = ctypes.c_char_p
    api.PyCapsule_GetName.argtypes = [ctypes.py_object]
    api.PyCapsule_GetPointer.restype = ctypes.c_void_p
    api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
    ptr = api.PyCapsule_GetPointer(cap, api.PyCapsule_GetName(cap))
    return ctypes.CFUNCTYPE(None, *argtypes)(ptr)


_dpbstf = _lapack_fn("dpbstf", [_c_chr_p, _c_int_p, _c_int_p, _c_dbl_p, _c_int_p, _c_int_p])
_dsbgst = _lapack_fn("dsbgst", [_c_chr_p, _c_chr_p, _c_int_p, _c_int_p, _c_int_p, _c_dbl_p, _c_int_p,
                                _c_dbl_p, _c_int_p, _c_dbl_p, _c_int_p, _c_dbl_p, _c_int_p])
_dsbtrd = _lapack_fn("dsbtrd", [_c_chr_p, _c_chr_p, _c_int_p, _c_int_p, _c_dbl_p, _c_int_p, _c_dbl_p,
                                _c_dbl_p, _c_dbl_p, _c_int_p, _c_dbl_p, _c_int_p])


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(_c_dbl_p)


def _i(v: int):
    return ctypes.byref(ctypes.c_int(v))


@dataclass
class ModeBlock:
    """Mass-normalised modes of one independent block of DOFs, ascending in frequency."""

    dofs: np.ndarray  # indices of the block's DOFs in the full matrices
    lam: np.ndarray  # omega^2 (rad^2/s^2)
    phi: np.ndarray  # (len(dofs), n_modes)


def _upper_band(A: sp.spmatrix, kd: int) -> np.ndarray:
    """LAPACK upper band storage (Fortran order): ab[kd + i - j, j] = A[i, j], i <= j."""
    A = sp.triu(A).tocoo()
    ab = np.zeros((kd + 1, A.shape[0]), order="F")
    ab[kd + A.row - A.col, A.col] = A.data
    return ab


def _general_band(A: sp.spmatrix, kl: int) -> np.ndarray:
    """dgbtrf storage with kl extra rows for the fill of partial pivoting."""
    A = A.tocoo()
    ku = kl
    ab = np.zeros((2 * kl + ku + 1, A.shape[0]), order="F")
    ab[kl + ku + A.row - A.col, A.col] = A.data
    return ab


def _bandwidth(A: sp.spmatrix) -> int:
    A = A.tocoo()
    return int(np.max(np.abs(A.row - A.col))) if A.nnz else 0


def eigenvalues_below(K: sp.spmatrix, M: sp.spmatrix, lam_max: float) -> np.ndarray:
    """Eigenvalues lambda = omega^2 of the banded pencil (K, M) in (0, lam_max], ascending."""
    n = K.shape[0]
    kd = max(_bandwidth(K), _bandwidth(M), 1)
    ab, bb = _upper_band(K, kd), _upper_band(M, kd)
    info = ctypes.c_int(0)
    _dpbstf(b"U", _i(n), _i(kd), _ptr(bb), _i(kd + 1), ctypes.byref(info))
    if info.value != 0:
        raise SimulationError(f"mass matrix of the catenary is not positive definite (dpbstf info {info.value})")
    work = np.zeros(2 * n)
    x = np.zeros(1)
    _dsbgst(b"N", b"U", _i(n), _i(kd), _i(kd), _ptr(ab), _i(kd + 1), _ptr(bb), _i(kd + 1), _ptr(x), _i(1),
            _ptr(work), ctypes.byref(info))
    if info.value != 0:
        raise SimulationError(f"reduction of the modal problem failed (dsbgst info {info.value})")
    d, e, q = np.zeros(n), np.zeros(max(n - 1, 1)), np.zeros(1)
    work = np.zeros(n)
    _dsbtrd(b"N", b"U", _i(n), _i(kd), _ptr(ab), _i(kd + 1), _ptr(d), _ptr(e), _ptr(q), _i(1), _ptr(work),
            ctypes.byref(info))
    if info.value != 0:
        raise SimulationError(f"tridiagonal reduction failed (dsbtrd info {info.value})")
    if n == 1:
        return d[d <= lam_max]
    m, w, _iblock, _isplit, info2 = lapack.dstebz(d, e[: n - 1], 1, -1.0, lam_max, 0, 0, 0.0, b"E")
    if info2 != 0:
        raise SimulationError(f"eigenvalue bisection failed (dstebz info {info2})")
    lam = np.sort(w[:m])
    return lam[lam > 0]


def _inverse_iteration(K, M, lam: np.ndarray, rng: np.random.Generator, progress=None) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvectors for the given eigenvalues; clusters are M-orthogonalised."""
    n = K.shape[0]
    kl = max(_bandwidth(K), _bandwidth(M), 1)
    Kb, Mb = _general_band(K, kl), _general_band(M, kl)
    Mc = M.tocsr()
    phi = np.zeros((n, lam.size))
    out_lam = lam.copy()
    scale = np.max(np.abs(lam)) if lam.size else 1.0
    group_start = 0
    for k, lk in enumerate(lam):
        if k > 0 and lk - lam[k - 1] > 1e-7 * max(abs(lk), 1e-12 * scale):
            group_start = k
        ab = Kb - lk * Mb
        lu, piv, info = lapack.dgbtrf(ab, kl, kl)
        if info < 0:
            raise SimulationError(f"banded factorisation failed for mode {k} (dgbtrf info {info})")
        x = rng.standard_normal(n)
        for _ in range(2):  # the shift is the eigenvalue to round-off: two steps converge
            y, info = lapack.dgbtrs(lu, kl, kl, Mc @ x, piv)
            if not np.isfinite(y).all():  # exact singularity: perturb the shift and retry
                lu, piv, info = lapack.dgbtrf(Kb - lk * (1 + 1e-12) * Mb, kl, kl)
                y, info = lapack.dgbtrs(lu, kl, kl, Mc @ x, piv)
            for j in range(group_start, k):  # Gram-Schmidt within a cluster, M inner product
                y -= (phi[:, j] @ (Mc @ y)) * phi[:, j]
            x = y / np.sqrt(y @ (Mc @ y))
        phi[:, k] = x
        out_lam[k] = x @ (K @ x)
        if progress is not None:
            progress(1)
    return out_lam, phi


def compute_modes(K: sp.spmatrix, M: sp.spmatrix, cutoff_hz, seed: int = 0, progress=None,
                  keep=None) -> list[ModeBlock]:
    """Modes of (K, M) up to a cut-off, block by block (blocks without modes are left out).

    ``cutoff_hz`` is a number or a function of a block's DOF indices giving its cut-off (Hz).
    ``keep(block)``, if given, is applied to each block as soon as it is computed and its result
    is kept instead (e.g. to extract the rows needed and drop the full mode shapes).
    ``progress(n)`` is called as modes are finished.
    """
    K, M = sp.csr_matrix(K), sp.csr_matrix(M)
    n_blocks, label = connected_components((abs(K) + abs(M)).tocsr(), directed=False)
    rng = np.random.default_rng(seed)
    out = []
    for b in range(n_blocks):
        idx = np.flatnonzero(label == b)
        f_cut = cutoff_hz(idx) if callable(cutoff_hz) else cutoff_hz
        Kb, Mb = K[idx][:, idx], M[idx][:, idx]
        lam = eigenvalues_below(Kb, Mb, (2 * np.pi * f_cut) ** 2)
        if lam.size == 0:
            continue
        lam, ph = _inverse_iteration(Kb, Mb, lam, rng, progress)
        if np.any(np.diff(lam) < 0):  # Rayleigh quotients of near-equal pairs may swap: reorder
            order = np.argsort(lam, kind="stable")
            lam, ph = lam[order], ph[:, order]
        blk = ModeBlock(idx, lam, ph)
        del ph
        out.append(keep(blk) if keep is not None else blk)
    return out

"""Factorisations of the symmetric positive definite, banded matrices of the model.

DOFs are numbered along the line, so the matrices are banded: LAPACK's banded
Cholesky solves several times faster than a general sparse LU here. A matrix that is
not positive definite falls back to SuperLU.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla


class SPDFactor:
    """Factor once, solve many times: ``solve(b)`` for a vector or a matrix of columns."""

    def __init__(self, A: sp.spmatrix):
        A = sp.csr_matrix(A)
        coo = sp.triu(A).tocoo()
        self.bandwidth = int(np.max(coo.col - coo.row)) if coo.nnz else 0
        n = A.shape[0]
        self.kind = "banded-cholesky"
        if self.bandwidth > 200 or self.bandwidth * n > 5e7:
            self._use_lu(A)
            return
        ab = np.zeros((self.bandwidth + 1, n))
        ab[self.bandwidth + coo.row - coo.col, coo.col] = coo.data
        try:
            self._cb = sla.cholesky_banded(ab, lower=False, check_finite=False)
        except np.linalg.LinAlgError:
            self._use_lu(A)

    def _use_lu(self, A):
        self.kind = "superlu"
        self._lu = spla.splu(sp.csc_matrix(A))

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self.kind == "superlu":
            return self._lu.solve(np.asarray(b, dtype=float))
        return sla.cho_solve_banded((self._cb, False), b, check_finite=False)

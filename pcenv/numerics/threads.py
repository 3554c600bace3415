"""One BLAS thread for pcenv's own dense algebra, so that results do not depend on the machine's
core count.

OpenBLAS splits a matrix product or a factorisation over its threads, and how it splits can change
the order of the sums: on the same inputs, 1 and 2 threads gave other last bits in the modal
solver's pantograph matrices and residual-flexibility tables, and so in every force after them
(docs/benchmarks.md, "Same bits on every core count"). The matrices are small (pantograph blocks,
contact rows, banded factors of the reference solver), so one thread costs nothing measurable.
Functions decorated with :func:`single_blas_thread` run with OpenBLAS (or MKL, BLIS) held to one
thread, and restore the caller's setting on the way out; the numba kernels do not use BLAS."""

from __future__ import annotations

import functools
import threading

from threadpoolctl import ThreadpoolController


def single_blas_thread(fn):
    """Decorator: run ``fn`` with the BLAS libraries limited to one thread (nesting is free)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        if getattr(_LOCAL, "depth", 0):
            return fn(*args, **kwargs)
        _LOCAL.depth = 1
        try:
            with _controller().limit(limits=1, user_api="blas"):
                return fn(*args, **kwargs)
        finally:
            _LOCAL.depth = 0

    return wrapper


def _controller() -> ThreadpoolController:
    """The BLAS libraries loaded at the first call (numpy's and scipy's). Finding them takes about a millisecond, limiting them then about
    20 us, so the search is done once."""
    if _CONTROLLER[0] is None:
        import scipy.linalg  # noqa: F401  (loads scipy's own BLAS, should nothing have yet)

        _CONTROLLER[0] = ThreadpoolController()
    return _CONTROLLER[0]


_CONTROLLER: list = [None]
_LOCAL = threading.local()  # whether this thread is inside a limit already (the limit itself is process-wide)

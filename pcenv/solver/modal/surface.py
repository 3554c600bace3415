"""Tables of each collector's strip surface across the strip, for the modal kernel.

The kernel reads the surface (height, contact rows, normal and its change with the strip's
deformation) at the wire's lateral position by
linear interpolation in a table sampled every ``SURFACE_STEP_M``; a flat surface is one row.
Tables are cached in memory and on disk (:mod:`pcenv.solver.cache`), keyed by the pantograph's
parameters, the grid and the source of the modules that compute the surface.
"""

from __future__ import annotations

import hashlib
import inspect
from functools import lru_cache
from pathlib import Path

import numpy as np

from pcenv.solver.cache import cached_arrays

SURFACE_STEP_M = 1.0e-3


def _surface_key(pg, j: int) -> str | None:
    """Disk-cache key of a collector's surface table: the pantograph's parameters, the grid and the
    source of the pantograph modules that compute the surface (a code change never reuses it)."""
    params = getattr(pg, "params", None)
    if params is None:
        return None
    import pcenv.config.strip as strip_params
    import pcenv.numerics.beam as beam
    import pcenv.pantograph as pkg

    h = hashlib.sha256(f"{type(pg).__name__}|{params!r}|{j}|{SURFACE_STEP_M!r}".encode())
    # the pantograph models, the strip's shape (its parameters' y_top, horns) and the beam sections
    for mod in [*sorted(Path(pkg.__file__).parent.glob("*.py")), Path(strip_params.__file__), Path(beam.__file__)]:
        h.update(mod.read_bytes())
    h.update(inspect.getsource(_surface_table_build).encode())
    return h.hexdigest()[:32]


@lru_cache(maxsize=32)
def _surface_table_cached(pg_key, pg, j: int, n_dof: int):
    key = _surface_key(pg, j)
    if key is None:
        return _surface_table_build(pg, j)
    fields = ("z0", "dz", "nz", "rows", "n0", "h", "dN")
    a, _ = cached_arrays("surface", key, lambda: dict(zip(fields, _surface_table_build(pg, j))))
    return float(a["z0"]), float(a["dz"]), int(a["nz"]), a["rows"], a["n0"], a["h"], a["dN"]


def _surface_table_build(pg, j: int):
    half = float(pg.lateral_range_m)
    rows0, n00, dN0, h0 = pg.table_point(j, 0.0)
    zs = np.arange(-half + 1e-6, half - 1e-6 + 0.5 * SURFACE_STEP_M, SURFACE_STEP_M)
    zs = zs[np.abs(zs) < half]
    data = [pg.table_point(j, float(z)) for z in (zs[0], zs[-1], 0.37 * half)]
    flat = all(np.array_equal(d[0], rows0) and np.array_equal(d[1], n00) and np.array_equal(d[2], dN0)
               and d[3] == h0 for d in data)
    if flat:
        return -0.0, 1.0, 1, rows0[None], n00[None], np.array([h0]), dN0[None]
    pts = [pg.table_point(j, float(z)) for z in zs]
    rows = np.stack([p[0] for p in pts])
    n0 = np.stack([p[1] for p in pts])
    dN = np.stack([p[2] for p in pts])
    h = np.array([p[3] for p in pts])
    return float(zs[0]), float(zs[1] - zs[0]), zs.size, rows, n0, h, dN


def surface_table(pg, j: int):
    """(z0, dz, nz, rows, n0, h, dN): collector j's surface table (in memory and on disk); dN the
    normal's change per DOF (the deformed normal is normalise(n0 + dN q))."""
    key = (type(pg).__name__, repr(getattr(pg, "params", id(pg))))
    return _surface_table_cached(key, pg, j, pg.n_dof)

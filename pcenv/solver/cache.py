"""On-disk cache of reusable solver data (modal models), keyed by a hash of their inputs.

The key is computed from the matrices themselves (see :func:`pcenv.solver.modal.model.model_key`),
so any changed parameter gives a new key and a stale entry is never reused. Entries are
``.npz`` files written atomically; a damaged or unreadable entry is rebuilt. The folder is
``$PCENV_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/pcenv`` or ``~/.cache/pcenv``. It is kept under
``$PCENV_CACHE_MAX_GB`` (default 5 GB): after each new entry the least recently used ones go.
"""

from __future__ import annotations

import io
import os
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np

from pcenv.io import atomic_write_bytes
from pcenv.notice import notice


def cache_dir() -> Path:
    env = os.environ.get("PCENV_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pcenv"


def cached_arrays(kind: str, key: str, build: Callable[[], dict], enabled: bool = True,
                  describe: str | None = None) -> tuple[dict, bool]:
    """Arrays for ``key`` from the cache, or ``build()`` them and store them. Returns (arrays, hit).
    ``describe``: what a build does, reported as a notice (with the cache folder) before it starts."""
    path = cache_dir() / kind / f"{key}.npz"
    if enabled and path.is_file():
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
            try:
                os.utime(path)  # most recently used: the last to be pruned
            except OSError:
                pass
            return arrays, True
        except (OSError, ValueError, zipfile.BadZipFile, EOFError):
            pass  # damaged entry: rebuild it below
    if describe:
        notice(f"{describe} (once: the result is cached in {path.parent})" if enabled
               else f"{describe} (the cache is off: solver.cache=false)")
    arrays = build()
    if enabled:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            buf = io.BytesIO()
            np.savez(buf, **arrays)
            atomic_write_bytes(path, buf.getvalue())
            prune(cache_dir(), keep=path)
        except OSError:
            pass  # an unwritable cache only costs time
    return arrays, False


def max_bytes() -> float:
    try:
        return float(os.environ.get("PCENV_CACHE_MAX_GB", "5")) * 1e9
    except ValueError:
        return 5e9


def prune(root: Path, keep: Path | None = None, limit_bytes: float | None = None) -> list[Path]:
    """Delete the least recently used entries under ``root`` until it holds at most ``limit_bytes``
    (never ``keep``, the entry just written). Returns what was deleted. Reads refresh an entry's
    time (``touch`` on a hit), so entries in use stay."""
    limit = max_bytes() if limit_bytes is None else limit_bytes
    entries = []
    for f in root.glob("*/*.npz"):
        try:
            st = f.stat()
        except OSError:
            continue
        entries.append((st.st_mtime, st.st_size, f))
    total = sum(e[1] for e in entries)
    gone = []
    for _, size, f in sorted(entries, key=lambda e: e[0]):
        if total <= limit:
            break
        if keep is not None and f == keep:
            continue
        try:
            f.unlink()
            total -= size
            gone.append(f)
        except OSError:
            pass
    return gone

"""On-disk cache of reusable solver data (modal models), keyed by a hash of their inputs.

The key is computed from the matrices themselves (see :func:`pcenv.solver.modal.model.model_key`),
so any changed parameter gives a new key and a stale entry is never reused. Entries are
``.npz`` files written atomically; a damaged or unreadable entry is rebuilt. The folder is
``$PCENV_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/pcenv`` or ``~/.cache/pcenv``. It is kept under
``$PCENV_CACHE_MAX_GB`` (default 5 GB): after each new entry the least recently used ones go.

Processes that miss the same entry at once (the workers of a sweep, all on one catenary) build it
once: the first takes a lock file beside the entry (``flock``; where there is none, each builds),
the others wait on it and then read what it wrote.
"""

from __future__ import annotations

import io
import os
import zipfile
from contextlib import contextmanager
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


def _load(path: Path) -> dict | None:
    """The arrays of a cache entry, or None where it is missing or damaged (then rebuilt)."""
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError):
        return None
    try:
        os.utime(path)  # most recently used: the last to be pruned
    except OSError:
        pass
    return arrays


@contextmanager
def builder_lock(path: Path):
    """Hold the lock of the entry ``path`` (an exclusive ``flock`` on ``.<name>.lock`` beside it)
    while building it; no lock where the folder cannot be written or the system has no flock."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(path.parent / f".{path.name}.lock", "a+")
    except OSError:
        yield
        return
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        yield
    finally:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
        finally:
            fh.close()


def cached_arrays(kind: str, key: str, build: Callable[[], dict], enabled: bool = True,
                  describe: str | None = None) -> tuple[dict, bool]:
    """Arrays for ``key`` from the cache, or ``build()`` them and store them. Returns (arrays, hit).
    ``describe``: what a build does, reported as a notice (with the cache folder) before it starts.
    A process that finds another building the entry waits for it and reads its result (a hit)."""
    path = cache_dir() / kind / f"{key}.npz"
    if not enabled:
        if describe:
            notice(f"{describe} (the cache is off: solver.cache=false)")
        return build(), False
    arrays = _load(path)
    if arrays is not None:
        return arrays, True
    with builder_lock(path):
        arrays = _load(path)  # (built by another process while this one waited)
        if arrays is not None:
            return arrays, True
        if describe:
            notice(f"{describe} (once: the result is cached in {path.parent})")
        arrays = build()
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
            continue
        try:
            (f.parent / f".{f.name}.lock").unlink()  # (its builder's lock file, if it had one)
        except OSError:
            pass
    return gone

"""Keeping numba's disk cache of the compiled kernel honest.

numba keys a cached function on the source file that defines it (its time stamp and size) and
not on the files of the functions it compiles in. The modal step (``pcenv.solver.modal.kernel.run_steps``)
compiles in the passes of ``modal.ops`` and the geometry of ``modal.contact``; after an edit to one
of those alone, a cached kernel would go on running the old machine code. ``flush_if_changed``
empties the caches of the given functions whenever a hash of the given files differs from the one
stamped beside the cache at the last flush.

Not covered: a process that imported the old files and compiles only after a newer process has
flushed and stamped would save old code under the new stamp (numba's own key, the kernel file's
time stamp, is unchanged where only a compiled-in file changed). Processes started after an edit
are safe.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


def flush_if_changed(name: str, dispatchers, files) -> bool:
    """Flush the disk caches of ``dispatchers`` (numba functions with ``cache=True``, not yet
    called) if the SHA-256 of ``files`` changed since the stamp ``<name>.parts.sha256``; returns
    whether it flushed. A cache folder that cannot be written is left alone (numba then compiles
    in memory)."""
    # only functions with a disk cache (none under NUMBA_DISABLE_JIT; numba's NullCache without cache=True)
    dispatchers = [d for d in dispatchers if hasattr(getattr(d, "_cache", None), "_cache_path")]
    if not dispatchers:
        return False
    digest = hashlib.sha256(b"".join(Path(f).read_bytes() for f in files)).hexdigest()
    flushed = False
    for folder in sorted({Path(d._cache._cache_path) for d in dispatchers}):
        stamp = folder / f"{name}.parts.sha256"
        try:
            if stamp.exists() and stamp.read_text() == digest:
                continue
            for d in dispatchers:
                if Path(d._cache._cache_path) == folder:
                    d._cache.flush()
            folder.mkdir(parents=True, exist_ok=True)
            tmp = folder / f".{name}.parts.{os.getpid()}.tmp"
            tmp.write_text(digest)
            os.replace(tmp, stamp)
            flushed = True
        except OSError:
            continue
    return flushed

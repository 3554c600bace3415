"""Atomic file writes: a reader sees the old complete file or the new one, never a part."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def _read_umask() -> int:
    """The process umask, read once at import: from /proc where Linux shows it (nothing changes), else
    by setting and restoring it (the only moment the mask is touched)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# Files written here get 0o666 & ~UMASK. Toggling the umask on every write would leave a window in
# which another thread creates files with mode 0666, so it is read once.
UMASK = _read_umask()


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~UMASK)  # mkstemp makes 0600; a written result gets the usual mode
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def atomic_write_text(path: str | Path, text: str) -> Path:
    return atomic_write_bytes(path, text.encode("utf-8"))


def ensure_writable_dir(path, flag: str = "--out") -> Path:
    """Create ``path`` if needed and check that files can be written there (ConfigError naming ``flag``)."""
    from pcenv.errors import ConfigError

    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".pcenv-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise ConfigError(flag, str(path), f"is not a writable folder ({exc.strerror})") from None
    return out

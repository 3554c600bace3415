"""One-line notices of slow first-time work: the modal basis of a catenary, the compiled kernel.

Both are built once and then cached on disk, but the first time they take up to a minute or so
with nothing else to show. A notice says what is being done and where the result is kept. Notices
are INFO records of the ``pcenv`` logger: where logging is configured they go where it says; where
it is not (the common case: a script, a notebook, the command line), they are written to stderr as
lines starting with :data:`PREFIX`. ``pcenv ... --quiet`` (which sets ``PCENV_QUIET=1`` for its
worker processes too), ``PCENV_QUIET=1`` and ``logging.getLogger("pcenv").setLevel(logging.WARNING)``
silence them.
"""

from __future__ import annotations

import logging
import os
import sys

PREFIX = "[pcenv] "
LOGGER = logging.getLogger("pcenv")


class _StderrUnlessConfigured(logging.Handler):
    """Writes to the current sys.stderr, unless the root logger has handlers (the record then
    propagates to them, and is not written twice)."""

    def emit(self, record: logging.LogRecord) -> None:
        if logging.getLogger().handlers:
            return
        try:
            line = PREFIX + self.format(record)
            tqdm = sys.modules.get("tqdm")
            if tqdm is not None and hasattr(tqdm, "tqdm"):  # above any progress bar, not inside it
                tqdm.tqdm.write(line, file=sys.stderr)
            else:
                sys.stderr.write(line + "\n")
            sys.stderr.flush()
        except Exception:  # a closed or odd stream must not stop a simulation
            self.handleError(record)


_HANDLER = _StderrUnlessConfigured()
LOGGER.addHandler(_HANDLER)
if LOGGER.level == logging.NOTSET:
    LOGGER.setLevel(logging.INFO)


def notice(message: str) -> None:
    """Report slow first-time work (one line); nothing where ``PCENV_QUIET`` is set (``--quiet``
    sets it, so worker processes of a quiet command stay quiet too)."""
    if os.environ.get("PCENV_QUIET", "") not in ("", "0"):
        return
    LOGGER.info(message)


def quiet(on: bool = True) -> None:
    """Silence (or restore) the notices, as ``--quiet`` does."""
    LOGGER.setLevel(logging.WARNING if on else logging.INFO)


def strip_notices(text: str) -> str:
    """``text`` without its notice lines (for callers that parse stderr)."""
    return "\n".join(line for line in text.splitlines() if not line.startswith(PREFIX))

"""``python -m pcenv``: the ``pcenv`` command (same arguments, same exit codes)."""

import sys

from pcenv.cli import main

if __name__ == "__main__":
    sys.exit(main())

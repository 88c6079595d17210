"""``python -m poromech``: the same as the ``poromech`` command."""

import sys

from poromech.cli import main

if __name__ == "__main__":
    sys.exit(main())

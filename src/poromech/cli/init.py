"""``poromech init``: write a commented example run file."""

from __future__ import annotations

import argparse
from pathlib import Path

from poromech import config
from poromech._files import write_text

from .output import PROG

_INIT_DESCRIPTION = """Write a commented example run file: every section and key, with its units,
valid range and default. Edit it, then run it with 'poromech run FILE.toml'.

examples:
  poromech init
  poromech init studies/gel.toml
"""


#: What ``poromech --help`` says of the command.
HELP = "write a commented example run file for 'poromech run FILE.toml'"
DESCRIPTION = _INIT_DESCRIPTION
EPILOG = None


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "path",
        nargs="?",
        type=Path,
        default=Path("study.toml"),
        metavar="FILE.toml",
        help="where to write the example run file",
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE.toml if it exists already")


def run(args: argparse.Namespace) -> int:
    path = args.path
    if path.exists() and not args.force:
        raise ValueError(f"{str(path)!r} exists already; give --force to overwrite it")
    try:
        write_text(path, config.template())
    except OSError as exc:
        raise ValueError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
    print(f"wrote an example run file to {path}; edit it, then run: {PROG} run {path}")
    return 0

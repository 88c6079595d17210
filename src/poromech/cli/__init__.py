"""The ``poromech`` command line: parse, call the library, print.

This is the only package that reads ``sys.argv``. Each command is one module
with ``HELP``, ``DESCRIPTION`` and ``EPILOG`` (what its help says),
``add_arguments(parser)``, which adds its options, and ``run(args)``, which
does the work and returns the exit status; :data:`COMMANDS` maps the command
names to these modules, and :func:`build_parser` makes a parser of each. The
options shared between commands (model, material, loading, progress) are built
once in :mod:`poromech.cli.options`, and the shared printing in
:mod:`poromech.cli.output`.

Bad arguments, including a ``ValueError`` raised by the library, end with exit
status 2 and one line on stderr, in argparse's style (a run file with mistakes
lists them all, one per line). A time integration that fails (``SolverError``)
ends ``run`` with exit status 1, one line on stderr and the partial solution
written beside the requested output file.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from poromech import __version__

from . import animate, explore, fit, indent, init, modulus, plot, reproduce, run, steady, sweep
from .output import PROG, UNITS_NOTE, Formatter, Parser, error_line

__all__ = ["COMMANDS", "INTERRUPTED", "build_parser", "main"]

#: The exit status after Ctrl-C (128 + SIGINT, as shells report it).
INTERRUPTED = 130

#: The commands by name, in the order of the help, each a module with add_arguments and run.
COMMANDS = {
    "steady": steady,
    "run": run,
    "plot": plot,
    "init": init,
    "sweep": sweep,
    "fit": fit,
    "indent": indent,
    "modulus": modulus,
    "reproduce": reproduce,
    "animate": animate,
    "explore": explore,
}

_DESCRIPTION = """\
poromech: large deformations of soft porous materials (gels, tissues, soils,
filter cakes) in uniaxial confined compression, after MacMinn, Dufresne &
Wettlaufer, "Large deformations of a soft porous material".

Run 'poromech COMMAND --help' for the options of each command.
"""


def build_parser() -> argparse.ArgumentParser:
    """The ``poromech`` parser with all its subcommands."""
    parser = Parser(
        prog=PROG,
        description=_DESCRIPTION,
        epilog=UNITS_NOTE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(
        title="commands", dest="command", metavar="COMMAND", required=True
    )
    for name, command in COMMANDS.items():
        p = subparsers.add_parser(
            name,
            help=command.HELP,
            description=command.DESCRIPTION,
            epilog=command.EPILOG,
            formatter_class=Formatter,
        )
        command.add_arguments(p)
        p.set_defaults(func=command.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``poromech`` command line and return its exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments, without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 on success, 1 if a time integration fails, 2 for bad arguments or data, 130
        when interrupted by Ctrl-C (each failure is one line on stderr).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and argument errors
        return exc.code if isinstance(exc.code, int) else 2
    prog = f"{PROG} {args.command}"
    try:
        return args.func(args)
    except ValueError as exc:
        error_line(prog, str(exc))
        return 2
    except KeyboardInterrupt as exc:  # Ctrl-C: one line, what was kept, exit status 130
        notes = "; ".join(getattr(exc, "__notes__", ()))
        error_line(prog, "interrupted" + (f": {notes}" if notes else ""))
        return INTERRUPTED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

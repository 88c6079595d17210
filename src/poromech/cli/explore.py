"""``poromech explore``: serve the interactive explorer on this machine."""

from __future__ import annotations

import argparse

from poromech.explore.controls import CELLS

from .options import at_least
from .output import PROG, error_line, wrap

_EXPLORE_DESCRIPTION = f"""\
Serve a web page to explore the models: pick a model, the relaxed porosity
phi0, a loading (creep, relaxation, fluid-driven or cyclic; a disc or a sphere), its level and the
drainage, and watch delta(t), the load, the porosity, stress and pressure
profiles and the deforming sample, with a time slider and a play button. Every
change runs the solver (coarse: the engine for constant loads, the moving grid
on {CELLS} cells otherwise; and cached); a setting past the model's limits, or a
run that fails, shows the library's message in the page.
The page works offline. It needs Bokeh: pip install 'poromech[explore]'.

examples:
  poromech explore
  poromech explore --port 8080 --no-browser
"""


#: What ``poromech --help`` says of the command.
HELP = "an interactive explorer of the models in the web browser (Bokeh)"
DESCRIPTION = _EXPLORE_DESCRIPTION
EPILOG = wrap(
    "The page is served on 127.0.0.1 (this machine only) unless --host names another "
    "address; Ctrl-C stops the server. Values are the paper's dimensionless groups: "
    "t/T_pe, lengths over L, stresses over M."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "--port",
        type=at_least(1, hi=65535),
        default=None,
        metavar="N",
        help="the port to serve on (default: 5006, or a free port when 5006 is busy)",
    )
    p.add_argument(
        "--host",
        default="127.0.0.1",
        metavar="ADDRESS",
        help="the address to listen on; 0.0.0.0 serves every network interface",
    )
    p.add_argument(
        "--no-browser",
        action="store_true",
        help="do not open the page in a web browser",
    )


def run(args: argparse.Namespace) -> int:
    try:
        import bokeh  # noqa: F401
    except ImportError:
        error_line(
            f"{PROG} explore",
            "needs Bokeh, which is not installed: pip install 'poromech[explore]'",
        )
        return 1
    from poromech.explore import serve

    try:
        serve(args.host, args.port, open_browser=not args.no_browser, echo=_echo)
    except KeyboardInterrupt:
        _echo("poromech explore: stopped")
    return 0


def _echo(text: str) -> None:
    print(text, flush=True)

"""``poromech animate``: animations of a consolidation and a fluid-driven run."""

from __future__ import annotations

import argparse

from poromech.material import Material
from poromech.models import model
from poromech.problems import FluidDriven
from poromech.steady import steady_state

from .options import add_model_choice, add_out_dir, at_least, make_out_dir, real
from .output import SIGNS_NOTE, wrap

_ANIMATE_DESCRIPTION = """\
Write animations of a consolidation run and of a fluid-driven run (phi0 = 0.5,
the paper's dimensionless units): the sample between its free edge and the
permeable wall, with material lines that move with the solid and the porosity
as colour, beside the porosity, effective stress and pressure profiles.
Writes DIR/consolidation.gif and DIR/fluid_driven.gif, and MP4 files too where
ffmpeg is available.
"""


#: What ``poromech --help`` says of the command.
HELP = "GIF (and MP4) animations of a consolidation and a fluid-driven run"
DESCRIPTION = _ANIMATE_DESCRIPTION
EPILOG = wrap(SIGNS_NOTE)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    add_out_dir(p, "the animations")
    add_model_choice(p, help="which of the paper's five models to animate")
    p.add_argument(
        "--load",
        type=real,
        default=-0.5,
        metavar="SIGMA",
        help="effective stress sigma'*/M of the consolidation run [-]; negative = compression",
    )
    p.add_argument(
        "--pressure-drop",
        type=real,
        default=0.5,
        metavar="DP",
        help="pressure drop Delta p*/M of the fluid-driven run [-]; positive compresses the "
        "sample against the wall",
    )
    p.add_argument(
        "--frames",
        type=at_least(1),
        default=None,
        metavar="N",
        help="frames per animation (default 60, 12 with --fast)",
    )
    p.add_argument(
        "--fast", action="store_true", help="few cells and frames at low resolution (for tests)"
    )


def run(args: argparse.Namespace) -> int:
    from poromech.reproduce import animate

    material = Material(phi0=0.5)
    m = model(args.model, material=material)
    m.phi_of_stress(args.load, "--load")  # loads past the model's limits: exit 2, nothing written
    steady_state(m, FluidDriven(pressure_drop=args.pressure_drop), points=2)
    make_out_dir(args.out)
    paths = animate(
        args.out,
        name=args.model,
        load=args.load,
        pressure_drop=args.pressure_drop,
        fast=args.fast,
        frames=args.frames,
    )
    for path in paths:
        print(f"wrote {path}")
    return 0

"""``poromech indent``: fit a force-relaxation indentation test of a gel."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from poromech.analysis.indentation import ConicalIndenter, FlatPunch, SphericalIndenter
from poromech.fitting.indentation import NAMES, IndentationTest, fit_indentation
from poromech.fitting.report import format_interval

from .options import quantity
from .output import UNITS_NOTE

_DESCRIPTION = """\
Fit the shear modulus G, the drained Poisson ratio nu and the diffusivity D of
a gel to a force-relaxation indentation test: the indenter pushed to a depth
and held there, the force on it falling as the solvent moves (the
small-strain poroelastic master curves of Hu, Zhao, Vlassak & Suo 2010 for a
sphere and a cone, Lai & Hu 2017 for a flat punch; poromech.fit_indentation).
The data file has a time column and a force column, their units in the
headers ('t [s]', 'time (min)', 'force [mN]', 'F [N]'); the time counts from
the moment the depth was reached. Prints the values with their 95 %
intervals, and the permeability with --mu.

examples:
  poromech indent relax.csv --indenter sphere --radius "1 mm" --depth "50 um"
  poromech indent relax.csv --indenter cone --half-angle 70.3 --depth "30 um" --json
  poromech indent relax.csv --indenter flat --radius "0.5 mm" --depth "20 um" --mu "1 mPa s"
"""

#: What ``poromech --help`` says of the command.
HELP = "fit G, nu and D of a gel to a force-relaxation indentation test"
DESCRIPTION = _DESCRIPTION
EPILOG = UNITS_NOTE

#: The indenters by their option's name.
INDENTERS = ("sphere", "cone", "flat")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument("data", type=Path, help="the test's CSV file (time and force columns)")
    group = p.add_argument_group("the test")
    group.add_argument(
        "--indenter",
        choices=INDENTERS,
        required=True,
        help="the indenter's shape: a sphere, a cone or a flat punch",
    )
    group.add_argument(
        "--radius",
        type=quantity("m", positive=True),
        help="the sphere's or the flat punch's radius [m]",
    )
    group.add_argument(
        "--half-angle",
        type=float,
        help="the cone's half-angle between its axis and its side [degrees], in (0, 90)",
    )
    group.add_argument(
        "--depth", type=quantity("m", positive=True), required=True, help="the depth held [m]"
    )
    group.add_argument(
        "--sigma",
        type=quantity("N", positive=True),
        help="the force's noise [N] (default: a sigma column, else estimated from the fit)",
    )
    group.add_argument(
        "--mu",
        type=quantity("Pa*s", positive=True),
        help="the solvent's viscosity [Pa s]: print the permeability k too",
    )
    group.add_argument("--json", action="store_true", help="print JSON instead of a report")


def indenter_from_args(args: argparse.Namespace):
    """The indenter the options describe; ValueError naming the option that is missing or
    does not apply."""
    if args.indenter == "cone":
        if args.half_angle is None or args.radius is not None:
            raise ValueError("--indenter cone takes --half-angle (degrees), and no --radius")
        return ConicalIndenter(args.half_angle)
    if args.radius is None or args.half_angle is not None:
        raise ValueError(f"--indenter {args.indenter} takes --radius, and no --half-angle")
    return (SphericalIndenter if args.indenter == "sphere" else FlatPunch)(args.radius)


def run(args: argparse.Namespace) -> int:
    indenter = indenter_from_args(args)
    test = IndentationTest.from_csv(args.data, args.depth, sigma=args.sigma)
    result = fit_indentation(indenter, test.depth, test.t, test.force, sigma=test.sigma)
    k = None if args.mu is None else result.permeability(args.mu)
    if args.json:
        out = {
            "indenter": repr(indenter),
            "depth_m": result.depth,
            "params": result.params,
            "stderr": result.stderr,
            "ci95": {name: list(v) for name, v in result.ci95.items()},
            "redchi": result.redchi,
            "ndata": result.ndata,
            "success": result.success,
            "warnings": list(result.warnings),
        }
        if k is not None:
            out["permeability_m2"] = k
        print(json.dumps(out, indent=1))
        return 0 if result.success else 1
    unit = {"shear_modulus": "Pa", "poisson": "", "diffusivity": "m^2/s"}
    print(f"Indentation fit of {args.data}: {indenter!r} held at {result.depth:.6g} m")
    print(f"  {result.ndata} points, reduced chi-square {result.redchi:.4g}")
    for name in NAMES:
        lo, hi = result.ci95[name]
        print(
            f"  {name:<14} {result.params[name]:<12.6g} {unit[name]:<6} "
            f"95 % {format_interval(lo, result.params[name], hi)}"
        )
    if k is not None:
        print(f"  {'permeability':<14} {k:<12.6g} {'m^2':<6} (with mu = {args.mu:g} Pa s)")
    for w in result.warnings:
        print(f"  warning: {w}")
    return 0 if result.success else 1

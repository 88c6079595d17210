"""The ``poromech`` command line: parse, call the library, print.

This is the only module that reads ``sys.argv``. Each subcommand is a pair of
functions: ``_add_<name>(subparsers)`` builds its parser and ``_run_<name>(args)``
does the work and returns the exit status. Options shared between subcommands
(model, material, loading) are added by :func:`add_model_options`,
:func:`add_material_options` and :func:`add_loading_options`, and turned into
library objects by :func:`model_from_args` and :func:`problem_from_args`.

Bad arguments, including a ``ValueError`` raised by the library, end with exit
status 2 and one line on stderr, in argparse's style (a run file with mistakes
lists them all, one per line). A time integration that
fails (``SolverError``) ends ``run`` with exit status 1, one line on stderr and
the partial solution written beside the requested output file.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from poromech import __version__, runfile, units
from poromech.finite_volume import DEFAULT_CELLS
from poromech.material import Material
from poromech.models import MODELS, Model, model
from poromech.problems import Consolidation, FluidDriven, Problem
from poromech.results import read_netcdf
from poromech.solver import DEFAULT_ATOL, DEFAULT_RTOL, SolverError, solve
from poromech.steady import steady_state

PROG = "poromech"

#: The profiles written by ``steady --fields``, in column order.
FIELD_COLUMNS = ("x", "X", "phi", "J", "u_s", "sigma_xx", "sigma_yy", "p")


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr, with exit status 2."""

    def error(self, message: str):
        _error_line(self.prog, message)
        self.exit(2)


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Keep the descriptions' line breaks; show the defaults that are values."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (
            "%(default)" not in text
            and not any(action.default is v for v in (None, False, argparse.SUPPRESS))
            and (action.option_strings or action.nargs in ("?", "*"))
        ):
            text += " (default: %(default)s)"
        return text


def _wrap(text: str) -> str:
    return textwrap.fill(" ".join(text.split()), width=78)


SIGNS_NOTE = (
    "Signs follow the paper: a compressive effective stress is negative, and a positive "
    "pressure drop or flux drives fluid from the free edge x = delta toward the permeable "
    "wall at x = L, compressing the sample against it."
)

UNITS_NOTE = _wrap(
    "Units: plain numbers are SI units (Pa, m, m^2, Pa s, m/s, s); a value may also carry its "
    "units, as in --load '-5 kPa', --k0 '1e-12 m^2', --mu '1 mPa s', --L '5 mm', "
    "--t-end '2 min'. With the default material "
    "(M = L = k0 = mu = 1) every number is the paper's dimensionless group: lengths over L, "
    "stresses and pressures over M, fluxes over k0 M/(mu L). " + SIGNS_NOTE
)


def _error_line(prog: str, message: str) -> None:
    message = " ".join(str(message).split())
    print(f"{prog}: error: {message} (see '{prog} --help')", file=sys.stderr)


# --- argument types --------------------------------------------------------------------------


def _real(text: str) -> float:
    """A finite real number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def _quantity(unit: str, positive: bool = False):
    """An argument type: a finite number in SI units, or a value with units, to SI.

    A value of the wrong dimension (``--L "10 kPa"``) is an argument error.
    """

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            try:
                value = units.to_si("value", text, unit)
            except units.UnitsError as exc:
                raise argparse.ArgumentTypeError(
                    f"wrong units in {text!r}: expected {exc.expected}, got {exc.got}"
                ) from None
            except ValueError:
                raise argparse.ArgumentTypeError(
                    f"invalid number or quantity: {text!r} (expected {units.expected(unit)}, "
                    f"such as {units.EXAMPLES[unit]!r})"
                ) from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
        if positive and not value > 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
        return value

    parse.__name__ = f"quantity in {unit}"
    return parse


def _points(text: str) -> int:
    """An integer number of points, at least 2."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid integer: {text!r}") from None
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be an integer >= 2, got {text!r}")
    return value


# --- shared option groups ----------------------------------------------------------------------


def add_model_options(parser: argparse.ArgumentParser, default: str = "nonlinear-kKC"):
    """Add ``--model`` and ``--phi0``; returns the argument group."""
    group = parser.add_argument_group("model")
    group.add_argument(
        "--model",
        choices=list(MODELS),
        default=default,
        help="one of the paper's five models (Sec. III.A): linear = linear poroelasticity; "
        "nonlinear-k0 / nonlinear-kKC = Hencky elasticity, exact kinematics, constant / "
        "Kozeny-Carman permeability; intermediate-k0 / intermediate-kKC = linear elasticity "
        "with exact kinematics",
    )
    group.add_argument(
        "--phi0",
        type=_quantity("dimensionless"),
        default=0.5,
        metavar="PHI0",
        help="relaxed porosity phi_f,0 [-], in (0, 1)",
    )
    return group


def add_material_options(parser: argparse.ArgumentParser):
    """Add ``--M``, ``--Lambda`` | ``--poisson``, ``--k0``, ``--mu``, ``--L``."""
    group = parser.add_argument_group(
        "material", "SI units; the defaults give the paper's dimensionless groups"
    )
    group.add_argument(
        "--M",
        type=_quantity("Pa"),
        default=1.0,
        metavar="M",
        help="drained oedometric (p-wave) modulus M = K + 4G/3 [Pa], > 0",
    )
    lateral = group.add_mutually_exclusive_group()
    lateral.add_argument(
        "--Lambda",
        type=_quantity("Pa"),
        default=None,
        metavar="LAMBDA",
        help="drained Lame first parameter Lambda = K - 2G/3 [Pa], in (-M/2, M); it sets "
        "only the lateral stress sigma'_yy on the confining walls (default: from --poisson)",
    )
    lateral.add_argument(
        "--poisson",
        type=_quantity("dimensionless"),
        default=None,
        metavar="NU",
        help="drained Poisson ratio [-], in (-1, 1/2); Lambda = M nu/(1 - nu) "
        "(default: 0.25 unless --Lambda is given)",
    )
    group.add_argument(
        "--k0",
        type=_quantity("m^2"),
        default=1.0,
        metavar="K0",
        help="relaxed permeability k(phi0) [m^2], > 0",
    )
    group.add_argument(
        "--mu",
        type=_quantity("Pa*s"),
        default=1.0,
        metavar="MU",
        help="pore-fluid viscosity [Pa s], > 0",
    )
    group.add_argument(
        "--L", type=_quantity("m"), default=1.0, metavar="L", help="relaxed sample length [m], > 0"
    )
    return group


def add_loading_options(parser: argparse.ArgumentParser):
    """Add ``--load`` and the mutually exclusive ``--pressure-drop`` | ``--flux``.

    Without ``--pressure-drop`` and ``--flux`` the problem is consolidation under
    ``--load``; with either, it is fluid-driven deformation (with ``--load``
    still applied at the free edge).
    """
    group = parser.add_argument_group(
        "loading",
        _wrap(
            "without --pressure-drop or --flux: consolidation under --load (paper Sec. IV); "
            "with one of them: fluid-driven deformation (Sec. V)"
        ),
    )
    group.add_argument(
        "--load",
        type=_quantity("Pa"),
        default=0.0,
        metavar="SIGMA",
        help="effective stress sigma'* applied at the free edge x = delta [Pa]; negative = "
        "compression (pushes the sample against the wall), positive = tension",
    )
    drive = group.add_mutually_exclusive_group()
    drive.add_argument(
        "--pressure-drop",
        type=_quantity("Pa"),
        default=None,
        metavar="DP",
        help="imposed pressure drop Delta p* = p(delta) - p(L) [Pa]; positive drives flow "
        "toward the wall at x = L and compresses the sample against it",
    )
    drive.add_argument(
        "--flux",
        type=_quantity("m/s"),
        default=None,
        metavar="Q",
        help="imposed total volume flux q* through the sample [m/s]; positive = flow from "
        "the free edge toward the wall (compressive)",
    )
    return group


def material_from_args(args: argparse.Namespace) -> Material:
    """The Material described by the model and material options."""
    return Material(
        phi0=args.phi0,
        M=args.M,
        Lambda=args.Lambda,
        poisson=args.poisson,
        k0=args.k0,
        mu=args.mu,
        L=args.L,
    )


def model_from_args(args: argparse.Namespace) -> Model:
    """The Model described by ``--model``, ``--phi0`` and the material options."""
    return model(args.model, material=material_from_args(args))


def problem_from_args(args: argparse.Namespace) -> Problem:
    """The Consolidation or FluidDriven problem described by the loading options."""
    if args.pressure_drop is None and args.flux is None:
        return Consolidation(load=args.load)
    return FluidDriven(pressure_drop=args.pressure_drop, flux=args.flux, load=args.load)


# --- presentation helpers ------------------------------------------------------------------------


def describe_model(m: Model) -> str:
    """A short description of a model's parts."""
    kin = "large-deformation kinematics" if m.exact else "linearised kinematics"
    elasticity, permeability = (
        getattr(law, "label", type(law).__name__) for law in (m.elasticity, m.permeability)
    )
    return f"{elasticity} elasticity, {permeability} permeability, {kin}"


def describe_problem(problem: Problem) -> str:
    if isinstance(problem, Consolidation):
        return "consolidation under an applied effective stress (ambient pressure at both edges)"
    what = "pressure drop" if problem.imposed == "pressure_drop" else "flux"
    return f"fluid-driven deformation, imposed {what}"


def _is_dimensionless(material: Material) -> bool:
    return (material.M, material.L, material.k0, material.mu) == (1.0, 1.0, 1.0, 1.0)


def _num(value: float) -> str:
    return f"{float(value):.6g}"


def _scalar(name: str, value) -> float:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 0:
        raise ValueError(f"{name} is not a scalar (shape {arr.shape})")
    return float(arr)


def steady_summary(state) -> dict:
    """The scalar outputs of a steady state, as a JSON-ready dict."""
    m = state.model
    mat = m.material
    return {
        "model": m.name,
        "kinematics": m.kinematics,
        "problem": "consolidation" if isinstance(state.problem, Consolidation) else "fluid-driven",
        "imposed": state.problem.imposed,
        "material": {
            "phi0": mat.phi0,
            "M": mat.M,
            "Lambda": mat.Lambda,
            "k0": mat.k0,
            "mu": mat.mu,
            "L": mat.L,
        },
        "load": _scalar("load", state.load),
        "delta": _scalar("delta", state.delta),
        "flux": _scalar("flux", state.flux),
        "pressure_drop": _scalar("pressure_drop", state.pressure_drop),
        "units": {"delta": "m", "flux": "m/s", "pressure_drop": "Pa", "load": "Pa"},
    }


def format_steady_table(state) -> str:
    """A readable table of delta*, q*, Delta p* and sigma'* of one steady state."""
    s = steady_summary(state)
    mat = state.model.material
    rows = [
        ("deflection of the free edge", "delta*", s["delta"], "m", s["delta"] / mat.L, "delta*/L"),
        (
            "total fluid flux",
            "q*",
            s["flux"],
            "m/s",
            s["flux"] / mat.flux_scale,
            "mu q* L/(k0 M)",
        ),
        (
            "pressure drop p(delta) - p(L)",
            "Delta p*",
            s["pressure_drop"],
            "Pa",
            s["pressure_drop"] / mat.M,
            "Delta p*/M",
        ),
        (
            "effective stress at free edge",
            "sigma'*",
            s["load"],
            "Pa",
            s["load"] / mat.M,
            "sigma'*/M",
        ),
    ]
    scaled = not _is_dimensionless(mat)
    lines = [
        f"Steady state of the {s['model']} model ({describe_model(state.model)})",
        f"problem:  {describe_problem(state.problem)}",
        f"material: phi0 = {_num(mat.phi0)}, M = {_num(mat.M)} Pa, Lambda = {_num(mat.Lambda)} Pa, "
        f"k0 = {_num(mat.k0)} m^2, mu = {_num(mat.mu)} Pa s, L = {_num(mat.L)} m",
        "",
    ]
    header = f"  {'quantity':<31}{'symbol':<10}{'value':>14}  {'unit':<5}"
    if scaled:
        header += f"  {'scaled':>12}  as"
    lines.append(header.rstrip())
    for label, symbol, value, unit, value_scaled, scaled_as in rows:
        line = f"  {label:<31}{symbol:<10}{_num(value):>14}  {unit:<5}"
        if scaled:
            line += f"  {_num(value_scaled):>12}  {scaled_as}"
        lines.append(line.rstrip())
    if not scaled:
        lines.append("  (default material: the values are the paper's dimensionless groups)")
    return "\n".join(lines)


def write_fields_csv(state, path: Path) -> None:
    """Write the profiles of a steady state as CSV with a header line."""
    columns = [np.ravel(getattr(state.fields, name)) for name in FIELD_COLUMNS]
    np.savetxt(
        path,
        np.column_stack(columns),
        delimiter=",",
        header=",".join(FIELD_COLUMNS),
        comments="",
        fmt="%.17g",
    )


# --- steady ------------------------------------------------------------------------------------

_STEADY_DESCRIPTION = """\
Compute the exact steady state of one model under one loading and print the
deflection delta* of the free edge, the total fluid flux q* and the pressure
drop Delta p* (the one not imposed is computed). Steady states follow the
paper's Sec. IV.A (consolidation, Eqs. 52-54) and Sec. V.A with Appendix D
(fluid-driven deformation, Eqs. 56-66, D1-D7).

examples:
  poromech steady --model nonlinear-kKC --phi0 0.5 --pressure-drop 0.5
  poromech steady --model linear --load -0.3 --json
  poromech steady --model nonlinear-k0 --flux 0.2 --fields profiles.csv --points 201
"""


def _add_steady(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "steady",
        help="print the exact steady state of one model (delta*, q*, Delta p*)",
        description=_STEADY_DESCRIPTION,
        epilog=UNITS_NOTE,
        formatter_class=_Formatter,
    )
    add_model_options(p)
    add_material_options(p)
    add_loading_options(p)
    out = p.add_argument_group("output")
    out.add_argument(
        "--json",
        action="store_true",
        help="print the results as one JSON object (SI units) instead of a table",
    )
    out.add_argument(
        "--fields",
        type=Path,
        default=None,
        metavar="FILE.csv",
        help="also write the steady profiles as CSV with the header "
        + ",".join(FIELD_COLUMNS)
        + " (x Eulerian and X Lagrangian position [m], porosity [-], Jacobian [-], "
        "displacement [m], axial and lateral effective stress [Pa], pressure [Pa])",
    )
    out.add_argument(
        "--points",
        type=_points,
        default=101,
        metavar="N",
        help="number of points of the profiles, uniform across the sample",
    )
    p.set_defaults(func=_run_steady)
    return p


def _run_steady(args: argparse.Namespace) -> int:
    state = steady_state(model_from_args(args), problem_from_args(args), points=args.points)
    summary = steady_summary(state)
    if args.fields is not None:
        try:
            write_fields_csv(state, args.fields)
        except OSError as exc:
            raise ValueError(
                f"--fields: cannot write {str(args.fields)!r}: {exc.strerror}"
            ) from None
        summary["fields_file"] = str(args.fields)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(format_steady_table(state))
        if args.fields is not None:
            print(f"\nwrote the profiles ({args.points} points) to {args.fields}")
    return 0


# --- reproduce --------------------------------------------------------------------------------

_REPRODUCE_DESCRIPTION = """\
Regenerate the paper's Figs. 1-11 (PNG and PDF, named after what they show,
e.g. fig04_consolidation_dynamics.png) and its headline numbers for phi0 = 0.5
in the paper's dimensionless units, and write DIR/report.md, DIR/report.html
(standalone, figures embedded) and DIR/numbers.json (every compared number).
Each row of the report's tables gives the paper's value, the interval its
stated precision allows, ours, and whether they agree.

The load sweeps of Figs. 3, 6, 8 and 11 (all five models) run on the local
cores with a progress bar. The full reproduction takes about a minute on two
cores; --fast does a coarse version (a few loads, small grids) in seconds.

exit status: 0 when every comparison agrees with the paper, 1 otherwise (the
report says which), 2 for bad arguments.
"""


def _workers(text: str) -> int:
    """A number of worker processes, at least 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def _add_reproduce(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "reproduce",
        help="regenerate the paper's figures and numbers, with a report",
        description=_REPRODUCE_DESCRIPTION,
        formatter_class=_Formatter,
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("out"),
        metavar="DIR",
        help="directory for the figures and the report (created if missing)",
    )
    p.add_argument(
        "--fast",
        action="store_true",
        help="coarse version: a few loads per sweep and small grids (seconds, for tests)",
    )
    p.add_argument(
        "--workers",
        type=_workers,
        default=None,
        metavar="N",
        help="worker processes for the sweeps and the figures (default: the usable cores)",
    )
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="do not show the sweeps' progress bars (shown when stderr is a terminal)",
    )
    p.set_defaults(func=_run_reproduce)
    return p


def _run_reproduce(args: argparse.Namespace) -> int:
    from poromech.reproduce import reproduce

    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"--out: cannot create {str(args.out)!r}: {exc.strerror}") from None
    progress = not args.no_progress and sys.stderr.isatty()
    what = "coarse reproduction (--fast)" if args.fast else "reproduction"
    print(f"poromech {what} of the paper's Figs. 1-11 into {args.out}")
    result = reproduce(
        args.out, fast=args.fast, workers=args.workers, progress=progress, echo=print
    )
    rows = json.loads(Path(result["numbers"]).read_text(encoding="utf-8"))["rows"]
    agree = sum(r["agrees"] for r in rows)
    print(f"{agree} of {len(rows)} comparisons with the paper agree within its precision")
    for r in rows:
        if not r["agrees"]:
            print(
                f"  differs: Fig. {r['figure']}, {r['quantity']}: paper {r['paper']}, "
                f"ours {r['ours_text']}"
            )
    print(f"done in {result['seconds']:.0f} s")
    print(f"report: {result['html']} (also {result['markdown']}, numbers in {result['numbers']})")
    return 0 if agree == len(rows) else 1


# --- animate ----------------------------------------------------------------------------------

_ANIMATE_DESCRIPTION = """\
Write animations of a consolidation run and of a fluid-driven run (phi0 = 0.5,
the paper's dimensionless units): the sample between its free edge and the
permeable wall, with material lines that move with the solid and the porosity
as colour, beside the porosity, effective stress and pressure profiles.
Writes DIR/consolidation.gif and DIR/fluid_driven.gif, and MP4 files too where
ffmpeg is available.
"""


def _add_animate(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "animate",
        help="GIF (and MP4) animations of a consolidation and a fluid-driven run",
        description=_ANIMATE_DESCRIPTION,
        epilog=_wrap(SIGNS_NOTE),
        formatter_class=_Formatter,
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("out"),
        metavar="DIR",
        help="directory for the animations (created if missing)",
    )
    p.add_argument(
        "--model",
        choices=list(MODELS),
        default="nonlinear-kKC",
        help="which of the paper's five models to animate",
    )
    p.add_argument(
        "--load",
        type=_real,
        default=-0.5,
        metavar="SIGMA",
        help="effective stress sigma'*/M of the consolidation run [-]; negative = compression",
    )
    p.add_argument(
        "--pressure-drop",
        type=_real,
        default=0.5,
        metavar="DP",
        help="pressure drop Delta p*/M of the fluid-driven run [-]; positive compresses the "
        "sample against the wall",
    )
    p.add_argument(
        "--frames",
        type=_workers,
        default=None,
        metavar="N",
        help="frames per animation (default 60, 12 with --fast)",
    )
    p.add_argument(
        "--fast", action="store_true", help="few cells and frames at low resolution (for tests)"
    )
    p.set_defaults(func=_run_animate)
    return p


def _run_animate(args: argparse.Namespace) -> int:
    from poromech.reproduce import animate

    material = Material(phi0=0.5)
    m = model(args.model, material=material)
    m.phi_of_stress(args.load, "--load")  # loads past the model's limits: exit 2, nothing written
    steady_state(m, FluidDriven(pressure_drop=args.pressure_drop), points=2)
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"--out: cannot create {str(args.out)!r}: {exc.strerror}") from None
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


# --- run ---------------------------------------------------------------------------------------

_RUN_DESCRIPTION = """\
Integrate one model in time from its relaxed state (phi = phi0, delta = 0)
under a step load at t = 0+ (paper Secs. IV.B and V.B, finite-volume method of
Appendix C on a moving grid), write the solution to a NetCDF file (read it
with poromech.read_netcdf or xarray; draw it with 'poromech plot') and print
a summary: the final deflection, flux and pressure drop beside the exact
steady state, and the work done.

Instead of the options, give a run file (FILE.toml, see 'poromech init'): it
describes the material with units, the model, the problem with its loading
history (constant, ramp or table), the run settings and the outputs. It is
checked whole before any work, every mistake reported at once; the solution
and a copy of the resolved inputs are written beside it.

exit status: 0 on success; 1 if the integration fails (for example when the
porosity would vanish under a flux above the model's largest steady flux):
one line on stderr gives the time and the cause, and what was computed is
written to the --out path with the suffix .partial.nc; 2 for bad arguments.

examples:
  poromech run --model nonlinear-kKC --phi0 0.5 --load -0.5 --t-end 1 --out run.nc
  poromech run --model nonlinear-k0 --pressure-drop 0.5 --t-end 0.3 --out fluid.nc
  poromech run --model linear --flux 0.2 --cells 100 --times 0,0.01,0.1,1 --out flux.nc
  poromech run --M "10 kPa" --k0 "1e-12 m^2" --mu "1 mPa s" --L "5 mm" --load "-5 kPa"
  poromech run study.toml
"""

#: Default output times: 0 and this many log-spaced times from 1e-4 t_end to t_end.
DEFAULT_TIMES = 200
FIRST_TIME = 1e-4


def _positive(text: str) -> float:
    """A finite real number > 0."""
    value = _real(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def _cells(text: str) -> int:
    """An integer number of cells, at least 3."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid integer: {text!r}") from None
    if value < 3:
        raise argparse.ArgumentTypeError(f"must be an integer >= 3, got {text!r}")
    return value


def _times(text: str) -> np.ndarray:
    """Comma-separated times >= 0, returned sorted and without repeats."""
    items = [item.strip() for item in text.split(",")]
    if not items or any(not item for item in items):
        raise argparse.ArgumentTypeError(f"expected comma-separated times, got {text!r}")
    values = np.array([_quantity("s")(item) for item in items])
    if np.any(values < 0):
        raise argparse.ArgumentTypeError(f"times must be >= 0, got {text!r}")
    return np.unique(values)


def output_times(t_end: float, times: np.ndarray | None = None) -> np.ndarray:
    """The output times of ``run``: ``times`` checked against t_end, or the default.

    The default is t = 0 and :data:`DEFAULT_TIMES` log-spaced times from
    ``FIRST_TIME * t_end`` to ``t_end``.
    """
    if times is None:
        return np.concatenate([[0.0], np.geomspace(FIRST_TIME * t_end, t_end, DEFAULT_TIMES)])
    if times[-1] > t_end:
        raise ValueError(
            f"--times must lie within [0, --t-end] = [0, {t_end:g}], got {times[-1]:g}"
        )
    return times


def partial_path(out: Path) -> Path:
    """Where ``run`` writes the partial solution of a failed integration."""
    return out.with_suffix(".partial.nc")


def _add_run(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "run",
        help="integrate one model in time and write the solution to NetCDF",
        description=_RUN_DESCRIPTION,
        epilog=UNITS_NOTE,
        formatter_class=_Formatter,
    )
    p.add_argument(
        "study",
        nargs="?",
        type=Path,
        default=None,
        metavar="FILE.toml",
        help="a run file describing the whole run (see 'poromech init'), instead of the "
        "options below; its outputs are written beside it",
    )
    add_model_options(p)
    add_material_options(p)
    add_loading_options(p)
    numerics = p.add_argument_group("time integration")
    numerics.add_argument(
        "--t-end",
        type=_quantity("s", positive=True),
        default=None,
        metavar="T",
        help="final time [s], > 0 (default: the poroelastic time T_pe = mu L^2/(k0 M), "
        "which is 1 with the default material)",
    )
    numerics.add_argument(
        "--times",
        type=_times,
        default=None,
        metavar="T1,T2,...",
        help="comma-separated output times [s] within [0, t_end] (default: t = 0 and "
        f"{DEFAULT_TIMES} log-spaced times from {FIRST_TIME:g} t_end to t_end)",
    )
    numerics.add_argument(
        "--cells",
        type=_cells,
        default=DEFAULT_CELLS,
        metavar="N",
        help="number of finite-volume cells, >= 3",
    )
    numerics.add_argument(
        "--rtol",
        type=_positive,
        default=DEFAULT_RTOL,
        metavar="RTOL",
        help="relative tolerance of the BDF time integration, > 0",
    )
    numerics.add_argument(
        "--atol",
        type=_positive,
        default=DEFAULT_ATOL,
        metavar="ATOL",
        help="absolute tolerance of the time integration, in units of porosity "
        "(and of L for delta), > 0",
    )
    out = p.add_argument_group("output")
    out.add_argument(
        "--out",
        type=Path,
        default=Path("run.nc"),
        metavar="FILE.nc",
        help="NetCDF file for the solution (time series delta, flux, pressure_drop, load "
        "and profiles x, X, phi, J, u_s, sigma_xx, sigma_yy, p, v_s, v_f)",
    )
    out.add_argument(
        "--no-progress",
        action="store_true",
        help="do not show the progress bar (it is shown only when stderr is a terminal)",
    )
    defaults = {a.dest: a.default for a in p._actions if a.option_strings}
    p.set_defaults(func=_run_run, run_defaults=defaults)
    return p


def _load_text(symbol: str, value, unit: str) -> str:
    """A constant load as ``symbol = value unit``; a history in words."""
    if isinstance(value, runfile.Ramp):
        return (
            f"{symbol} ramped from {_num(value.start)} to {_num(value.end)} {unit} over "
            f"{_num(value.duration)} s"
        )
    if isinstance(value, runfile.Table):
        return (
            f"{symbol} following a table of {len(value.times)} points to "
            f"{_num(value.values[-1])} {unit} at t = {_num(value.times[-1])} s"
        )
    if callable(value):
        return f"{symbol} a function of time"
    return f"{symbol} = {_num(value)} {unit}"


def describe_loading(problem: Problem) -> str:
    """The loads of a problem, in words with units."""
    load = _load_text("sigma'*", problem.load, "Pa")
    if isinstance(problem, Consolidation):
        return f"consolidation under an applied effective stress {load}"
    if problem.imposed == "flux":
        drive = f"an imposed flux {_load_text('q*', problem.flux, 'm/s')}"
    else:
        drive = f"an imposed pressure drop {_load_text('Delta p*', problem.pressure_drop, 'Pa')}"
    extra = f" and an applied effective stress {load}" if problem.load != 0 else ""
    return f"fluid-driven deformation under {drive}{extra}"


def run_summary(solution, args: argparse.Namespace) -> str:
    """The one-paragraph summary ``run`` prints after a successful integration."""
    m, problem = solution.model, solution.problem
    mat = m.material
    t_end = float(solution.t[-1])
    delta, flux, dp = (float(getattr(solution, k)[-1]) for k in ("delta", "flux", "pressure_drop"))
    final = problem
    if not problem.is_constant:  # compare with the steady state under the final loads
        loads = problem.at(t_end)
        if isinstance(problem, Consolidation):
            final = Consolidation(loads.load)
        else:
            final = FluidDriven(loads.pressure_drop, loads.flux, loads.load)
    try:
        state = steady_state(m, final, points=2)
    except ValueError:
        steady = " This loading has no steady state."
    else:
        steady = (
            f" The exact steady state{'' if final is problem else ' under the final loads'} "
            f"has delta* = {_num(state.delta)} m, "
            f"q* = {_num(state.flux)} m/s and Delta p* = {_num(state.pressure_drop)} Pa"
        )
        if float(state.delta) != 0.0:
            steady += f"; delta/delta* = {_num(delta / float(state.delta))}"
        steady += "."
    text = (
        f"Integrated the {m.name} model ({describe_model(m)}) in "
        f"{describe_loading(problem)}, from the relaxed state (phi0 = {_num(mat.phi0)}) "
        f"to t = {_num(t_end)} s ({_num(t_end / mat.T_pe)} T_pe) on {args.cells} cells with "
        f"rtol = {args.rtol:g} and atol = {args.atol:g}: {solution.nfev} evaluations of the "
        f"right-hand side, {solution.njev} of the Jacobian and {solution.nlu} LU "
        f"factorisations. At t = {_num(t_end)} s: delta = {_num(delta)} m, q = {_num(flux)} "
        f"m/s, Delta p = {_num(dp)} Pa.{steady} Wrote {solution.t.size} output times to "
        f"{args.out}."
    )
    return textwrap.fill(text, width=78, break_on_hyphens=False, break_long_words=False)


def _write_solution(solution, path: Path) -> None:
    try:
        solution.to_netcdf(path)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise ValueError(f"--out: cannot write {str(path)!r}: {reason}") from None


def _run_run(args: argparse.Namespace) -> int:
    if args.study is not None:
        return _run_study(args)
    m = model_from_args(args)
    problem = problem_from_args(args)
    t_end = args.t_end if args.t_end is not None else m.material.T_pe
    args.t_end = t_end
    times = output_times(t_end, args.times)
    folder = args.out.parent
    if not folder.is_dir():
        raise ValueError(f"--out: cannot write {str(args.out)!r}: no directory {str(folder)!r}")
    progress = not args.no_progress and sys.stderr.isatty()
    try:
        solution = solve(
            m,
            problem,
            t_end,
            times,
            cells=args.cells,
            rtol=args.rtol,
            atol=args.atol,
            progress=progress,
        )
    except SolverError as exc:
        line = f"{PROG} run: error: the integration failed at t = {exc.t:.6g} s: {exc.cause}"
        partial = exc.partial
        if partial is not None and partial.t.size:
            path = partial_path(args.out)
            try:
                partial.to_netcdf(path)
            except OSError as err:
                line += f"; could not write the partial solution to {path}: {err}"
            else:
                line += (
                    f"; wrote the partial solution ({partial.t.size} output times, to "
                    f"t = {float(partial.t[-1]):.6g} s) to {path}"
                )
        else:
            line += "; no output time was reached, nothing written"
        print(" ".join(line.split()), file=sys.stderr)
        return 1
    _write_solution(solution, args.out)
    print(run_summary(solution, args))
    return 0


def _differs(value, default) -> bool:
    if value is default:
        return False
    return value is None or default is None or bool(np.any(np.asarray(value) != default))


def _run_study(args: argparse.Namespace) -> int:
    """``run FILE.toml``: check the run file whole, run it, write beside it."""
    ignored = {"help", "no_progress"}
    given = [
        "--" + dest.replace("_", "-")
        for dest, default in args.run_defaults.items()
        if dest not in ignored and _differs(getattr(args, dest), default)
    ]
    if given:
        raise ValueError(
            f"give a run file or the options, not both: {str(args.study)!r} was given with "
            + ", ".join(given)
        )
    try:
        study = runfile.load(args.study)
    except runfile.RunFileError as exc:
        print(f"{PROG} run: error: {exc}", file=sys.stderr)
        return 2
    folder = args.study.parent
    progress = not args.no_progress and sys.stderr.isatty()
    try:
        solution = runfile.execute(study, folder, progress=progress)
    except SolverError as exc:
        line = f"{PROG} run: error: the integration failed at t = {exc.t:.6g} s: {exc.cause}"
        partial = runfile.partial_path(folder / study.netcdf)
        if partial.exists():
            line += f"; wrote the partial solution to {partial}"
        print(" ".join(line.split()), file=sys.stderr)
        return 1
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise ValueError(f"cannot write the outputs of {str(args.study)!r}: {reason}") from None
    args.cells, args.rtol, args.atol = study.cells, study.rtol, study.atol
    args.out = folder / study.netcdf
    print(run_summary(solution, args))
    print(f"Wrote the resolved inputs to {folder / study.inputs}.")
    return 0


# --- init --------------------------------------------------------------------------------------

_INIT_DESCRIPTION = """Write a commented example run file: every section and key, with its units,
valid range and default. Edit it, then run it with 'poromech run FILE.toml'.

examples:
  poromech init
  poromech init studies/gel.toml
"""


def _add_init(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "init",
        help="write a commented example run file for 'poromech run FILE.toml'",
        description=_INIT_DESCRIPTION,
        formatter_class=_Formatter,
    )
    p.add_argument(
        "path",
        nargs="?",
        type=Path,
        default=Path("study.toml"),
        metavar="FILE.toml",
        help="where to write the example run file",
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE.toml if it exists already")
    p.set_defaults(func=_run_init)
    return p


def _run_init(args: argparse.Namespace) -> int:
    path = args.path
    if path.exists() and not args.force:
        raise ValueError(f"{str(path)!r} exists already; give --force to overwrite it")
    try:
        path.write_text(runfile.template(), encoding="utf-8")
    except OSError as exc:
        raise ValueError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
    print(f"wrote an example run file to {path}; edit it, then run: {PROG} run {path}")
    return 0


# --- sweep -------------------------------------------------------------------------------------

_SWEEP_DESCRIPTION = """\
Run the parameter sweep that the [sweep] table of a TOML file describes
(see poromech.sweep.sweep_config_errors for its keys): one dimension per
swept parameter (model, load, pressure_drop, flux, phi0, material
parameters), a built-in task ("steady", "relaxation" or "dynamics"), and an
executor: "serial", local "processes" (the default) or "dask" with a
scheduler address. Points are written to the store directory as they finish,
a rerun skips the points already done, and a point that fails is recorded
with its error. The Dataset is written as NetCDF beside the file.

example FILE.toml:
  [sweep]
  task = "steady"
  [sweep.axes]
  model = ["linear", "nonlinear-k0", "nonlinear-kKC"]
  pressure_drop = [0.1, 0.2, 0.3, 0.4, 0.5]

examples:
  poromech sweep study.toml
  poromech sweep study.toml --scheduler tcp://host:8786 --out sweep.nc
"""


def _add_sweep(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "sweep",
        help="run the parameter sweep of a run file's [sweep] table",
        description=_SWEEP_DESCRIPTION,
        formatter_class=_Formatter,
    )
    p.add_argument("path", type=Path, metavar="FILE.toml", help="run file with a [sweep] table")
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="Dask scheduler address (tcp://host:8786); overrides the file's executor",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE.nc",
        help="where to write the Dataset (default: FILE.sweep.nc beside the run file)",
    )
    p.add_argument("--no-progress", action="store_true", help="do not show a progress bar")
    p.set_defaults(func=_run_sweep)
    return p


def _run_sweep(args: argparse.Namespace) -> int:
    import tomllib

    from poromech.sweep import sweep_from_config

    path = args.path
    try:
        with open(path, "rb") as f:
            config = tomllib.load(f)
    except OSError as exc:
        raise ValueError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{str(path)!r} is not valid TOML: {exc}") from None
    if "sweep" not in config:
        raise ValueError(f"{str(path)!r} has no [sweep] table")
    out = args.out or path.with_suffix(".sweep.nc")
    if not out.parent.exists():
        raise ValueError(f"--out: folder {str(out.parent)!r} does not exist")
    ds = sweep_from_config(
        config["sweep"],
        base_dir=path.parent,
        executor=args.scheduler,
        progress=not args.no_progress and sys.stderr.isatty(),
    )
    ds.to_netcdf(out, engine="h5netcdf")
    failed = int((ds["error"] != "").sum())
    print(f"swept {ds['error'].size} points ({failed} failed) over {', '.join(ds['error'].dims)}")
    print(f"wrote {out}")
    return 0


# --- plot --------------------------------------------------------------------------------------

_PLOT_DESCRIPTION = """\
Draw a solution written by 'poromech run' as a PNG: the deflection delta(t)
of the free edge on a linear and on a logarithmic time axis (compare the
paper's Figs. 5 and 10), and the porosity, displacement, effective stress and
pressure against the Lagrangian coordinate X at a few times, light to dark
(Figs. 4 and 9). Colours are the paper's: linear model blue, nonlinear-k0
red, nonlinear-kKC green; the intermediate models dashed.

examples:
  poromech plot run.nc
  poromech plot run.nc --out figures/run.png --times 0.01,0.1,1
"""


def _add_plot(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "plot",
        help="draw a NetCDF file written by 'run' as a PNG (delta(t) and profiles)",
        description=_PLOT_DESCRIPTION,
        epilog=_wrap(
            "Axes are in the paper's dimensionless groups: t/T_pe, lengths over L, "
            "stresses and pressures over M."
        ),
        formatter_class=_Formatter,
    )
    p.add_argument("file", type=Path, metavar="FILE.nc", help="a NetCDF file written by 'run'")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE.png",
        help="the PNG to write (default: FILE.nc with the suffix .png)",
    )
    p.add_argument(
        "--times",
        type=_times,
        default=None,
        metavar="T1,T2,...",
        help="comma-separated times [s] of the profiles, each drawn at the nearest output "
        "time (default: the paper's t/T_pe = 0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1 "
        "within the run)",
    )
    p.add_argument(
        "--dpi", type=_positive, default=120.0, metavar="DPI", help="resolution of the PNG"
    )
    p.set_defaults(func=_run_plot)
    return p


def _run_plot(args: argparse.Namespace) -> int:
    from poromech import plot

    if not args.file.is_file():
        raise ValueError(f"cannot read {str(args.file)!r}: no such file")
    try:
        ds = read_netcdf(args.file)
    except (OSError, ValueError) as exc:
        reason = getattr(exc, "strerror", None) or " ".join(str(exc).split())
        raise ValueError(f"cannot read {str(args.file)!r}: {reason}") from None
    out = args.out if args.out is not None else args.file.with_suffix(".png")
    needed = [name for name in ("t", "X", "delta", "phi") if name not in ds.variables]
    needed += [name for name in ("model", "material_L") if name not in ds.attrs]
    if needed:
        raise ValueError(
            f"{str(args.file)!r} is not a solution written by 'poromech run': it lacks "
            + ", ".join(needed)
        )
    try:
        fig = plot.solution_overview(ds, args.times)
    except ValueError as exc:
        raise ValueError(f"--times: {exc}" if args.times is not None else str(exc)) from None
    try:
        fig.savefig(out, dpi=args.dpi)
    except OSError as exc:
        raise ValueError(f"--out: cannot write {str(out)!r}: {exc.strerror or exc}") from None
    finally:
        plot.close(fig)
    print(f"wrote the plot of {args.file} ({ds.attrs.get('model', '?')} model) to {out}")
    return 0


# --- the parser and main ---------------------------------------------------------------------

_DESCRIPTION = """\
poromech: large deformations of soft porous materials (gels, tissues, soils,
filter cakes) in uniaxial confined compression, after MacMinn, Dufresne &
Wettlaufer, "Large deformations of a soft porous material".

Run 'poromech COMMAND --help' for the options of each command.
"""


def build_parser() -> argparse.ArgumentParser:
    """The ``poromech`` parser with all its subcommands."""
    parser = _Parser(
        prog=PROG,
        description=_DESCRIPTION,
        epilog=UNITS_NOTE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(
        title="commands", dest="command", metavar="COMMAND", required=True
    )
    for add in (
        _add_steady,
        _add_run,
        _add_plot,
        _add_init,
        _add_sweep,
        _add_reproduce,
        _add_animate,
    ):
        add(subparsers)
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
        0 on success, 1 if a time integration fails, 2 for bad arguments (each
        failure is one line on stderr).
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
        _error_line(prog, str(exc))
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

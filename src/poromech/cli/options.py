"""The options shared between commands, each built once, and their conversion to library objects.

A command adds the groups it needs: :func:`add_model_options` (``--model``,
``--phi0``, the laws ``--elasticity``, ``--permeability``, ``--kinematics`` and their
shape parameters ``--law-param``), :func:`add_material_options`, :func:`add_loading_options`;
:func:`model_from_args` and :func:`problem_from_args` turn the parsed options
into a Model and a problem. The argument types (numbers, quantities with
units, counts, lists of times) are here too.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from poromech import units
from poromech.laws import (
    ELASTICITY,
    PERMEABILITY,
    REGISTRIES,
    elasticity_law,
    law_parameters,
    permeability_law,
    split_law_parameters,
)
from poromech.material import Material
from poromech.models import MODELS, Model, model, model_from_parts
from poromech.problems import DRAINAGES, Consolidation, FluidDriven, Problem, protocols
from poromech.solver import MAX_OUTPUT_TIMES

from .output import wrap

#: The model of a command that names none.
DEFAULT_MODEL = "nonlinear-kKC"


# --- argument types --------------------------------------------------------------------------


def real(text: str) -> float:
    """A finite real number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def positive(text: str) -> float:
    """A finite real number > 0."""
    value = real(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def quantity(unit: str, positive: bool = False):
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


def at_least(lo: int, what: str = "integer", hi: int | None = None):
    """An argument type: an integer >= ``lo`` (and <= ``hi``, checked before any work)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid {what}: {text!r}") from None
        if value < lo or (hi is not None and value > hi):
            valid = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
            raise argparse.ArgumentTypeError(f"must be an integer {valid}, got {text!r}")
        return value

    parse.__name__ = f"integer >= {lo}"
    return parse


def times(text: str) -> np.ndarray:
    """Comma-separated times >= 0, returned sorted and without repeats."""
    items = [item.strip() for item in text.split(",")]
    if len(items) > MAX_OUTPUT_TIMES:
        raise argparse.ArgumentTypeError(f"at most {MAX_OUTPUT_TIMES} times, got {len(items)}")
    if not items or any(not item for item in items):
        raise argparse.ArgumentTypeError(f"expected comma-separated times, got {text!r}")
    values = np.array([quantity("s")(item) for item in items])
    if np.any(values < 0):
        raise argparse.ArgumentTypeError(f"times must be >= 0, got {text!r}")
    return np.unique(values)


# --- shared option groups ----------------------------------------------------------------------


def add_model_choice(group, default: str = DEFAULT_MODEL, help: str | None = None):
    """Add ``--model``: one of the paper's five models by name."""
    return group.add_argument(
        "--model",
        choices=list(MODELS),
        default=default,
        help=help
        or "one of the paper's five models (Sec. III.A): linear = linear poroelasticity; "
        "nonlinear-k0 / nonlinear-kKC = Hencky elasticity, exact kinematics, constant / "
        "Kozeny-Carman permeability; intermediate-k0 / intermediate-kKC = linear elasticity "
        "with exact kinematics",
    )


#: The quantity options of the model, material and loading groups:
#: flag -> (default, metavar, help); the SI unit is the parameter's (units.SI_UNITS).
QUANTITY_OPTIONS = {
    "--phi0": (0.5, "PHI0", "relaxed porosity phi_f,0 [-], in (1e-6, 1 - 1e-6)"),
    "--M": (1.0, "M", "drained oedometric (p-wave) modulus M = K + 4G/3 [Pa], > 0"),
    "--Lambda": (
        None,
        "LAMBDA",
        "drained Lame first parameter Lambda = K - 2G/3 [Pa], in (-M/2, M); it sets "
        "only the lateral stress sigma'_yy on the confining walls (default: from --poisson)",
    ),
    "--poisson": (
        None,
        "NU",
        "drained Poisson ratio [-], in (-1, 1/2); Lambda = M nu/(1 - nu) "
        "(default: 0.25 unless --Lambda is given)",
    ),
    "--k0": (1.0, "K0", "relaxed permeability k(phi0) [m^2], > 0"),
    "--mu": (1.0, "MU", "pore-fluid viscosity [Pa s], > 0"),
    "--L": (1.0, "L", "relaxed sample length [m], > 0"),
    "--area": (
        None,
        "A",
        "cross-section of the sample, the piston's area [m^2], > 0: results then give the "
        "force on the piston and the fluid volume expelled (default: per unit area)",
    ),
    "--load": (
        0.0,
        "SIGMA",
        "effective stress sigma'* applied at the free edge x = delta [Pa]; negative = "
        "compression (pushes the sample against the wall), positive = tension",
    ),
    "--pressure-drop": (
        None,
        "DP",
        "imposed pressure drop Delta p* = p(delta) - p(L) [Pa]; positive drives flow "
        "toward the wall at x = L and compresses the sample against it",
    ),
    "--flux": (
        None,
        "Q",
        "imposed total volume flux q* through the sample [m/s]; positive = flow from "
        "the free edge toward the wall (compressive)",
    ),
}


def _add_quantities(group, *flags: str) -> None:
    for flag in flags:
        default, metavar, text = QUANTITY_OPTIONS[flag]
        unit = units.SI_UNITS[flag.removeprefix("--").replace("-", "_")]
        group.add_argument(flag, type=quantity(unit), default=default, metavar=metavar, help=text)


def _law_parameters_text() -> str:
    """``beta (holmes-mow elasticity), ...``: every shipped law's shape parameters."""
    return ", ".join(
        f"{p} ({name} {kind})"
        for kind, registry in REGISTRIES.items()
        for name, cls in registry.items()
        for p in law_parameters(cls)
    )


def law_parameter(text: str) -> tuple[str, float]:
    """An argument type: ``NAME=VALUE``, a shape parameter of a shipped law and its value."""
    name, sep, value = (part.strip() for part in text.partition("="))
    known = {p for reg in REGISTRIES.values() for cls in reg.values() for p in law_parameters(cls)}
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, such as beta=0.5, got {text!r}")
    if name not in known:
        raise argparse.ArgumentTypeError(
            f"unknown law parameter {name!r}; the laws' parameters are: {_law_parameters_text()}"
        )
    try:
        return name, real(value)
    except argparse.ArgumentTypeError as exc:
        raise argparse.ArgumentTypeError(f"{name}: {exc}") from None


def add_model_options(parser: argparse.ArgumentParser, default: str = DEFAULT_MODEL):
    """Add ``--model``, ``--phi0``, the laws (``--elasticity``, ``--permeability``,
    ``--kinematics``) and their shape parameters (``--law-param``); returns the group."""
    group = parser.add_argument_group("model")
    add_model_choice(group, default)
    _add_quantities(group, "--phi0")
    group.add_argument(
        "--elasticity",
        choices=list(ELASTICITY),
        default=None,
        help="replace the model's elasticity law: the paper's linear or hencky, or the laws "
        "labs fit, neo-hookean or holmes-mow (default: that of --model)",
    )
    group.add_argument(
        "--permeability",
        choices=list(PERMEABILITY),
        default=None,
        help="replace the model's permeability law: the paper's constant or kozeny-carman, "
        "or exponential (Lai-Mow) or holmes-mow (default: that of --model)",
    )
    group.add_argument(
        "--kinematics",
        choices=["exact", "linear"],
        default=None,
        help="replace the model's kinematics (default: that of --model)",
    )
    group.add_argument(
        "--law-param",
        type=law_parameter,
        nargs="+",
        action="extend",
        default=None,
        metavar="NAME=VALUE",
        help="shape parameters [-] of the laws, >= 0, e.g. beta=0.5 kappa=3: "
        + _law_parameters_text()
        + " (default: each law's illustrative default)",
    )
    return group


def add_material_options(parser: argparse.ArgumentParser):
    """Add ``--M``, ``--Lambda`` | ``--poisson``, ``--k0``, ``--mu``, ``--L``."""
    group = parser.add_argument_group(
        "material", "SI units; the defaults give the paper's dimensionless groups"
    )
    _add_quantities(group, "--M")
    _add_quantities(group.add_mutually_exclusive_group(), "--Lambda", "--poisson")
    _add_quantities(group, "--k0", "--mu", "--L", "--area")
    return group


def add_loading_options(parser: argparse.ArgumentParser, with_protocols: bool = False):
    """Add ``--load`` and the mutually exclusive ``--pressure-drop`` | ``--flux``.

    Without ``--pressure-drop`` and ``--flux`` the problem is consolidation under
    ``--load``; with either, it is fluid-driven deformation (with ``--load``
    still applied at the free edge). ``with_protocols`` adds ``--displacement`` and
    ``--drainage``, and lets ``--load`` be a protocol (the commands that integrate in time).
    """
    group = parser.add_argument_group(
        "loading",
        wrap(
            "without --pressure-drop or --flux: consolidation under --load (paper Sec. IV); "
            "with one of them: fluid-driven deformation (Sec. V)"
        ),
    )
    if with_protocols:  # --load may be a protocol too
        default, metavar, text = QUANTITY_OPTIONS["--load"]
        group.add_argument(
            "--load",
            type=load_or_protocol(quantity(units.SI_UNITS["load"])),
            default=default,
            metavar=metavar,
            help=text + "; or a protocol, e.g. 'step -5 kPa, hold 10 min, step 0 Pa, hold 10 min'",
        )
        _add_protocol_options(group)
    else:
        _add_quantities(group, "--load")
    _add_quantities(group.add_mutually_exclusive_group(), "--pressure-drop", "--flux")
    return group


def _add_protocol_options(group) -> None:
    """Add ``--displacement`` and ``--drainage`` (laboratory protocols) to the loading group."""
    group.add_argument(
        "--displacement",
        default=None,
        metavar="PROTOCOL",
        help="impose the displacement of the free edge (stress relaxation): "
        + protocols.GRAMMAR
        + "; the load is then the reaction at the piston",
    )
    group.add_argument(
        "--drainage",
        choices=DRAINAGES,
        default="both",
        help="where the fluid leaves a consolidating sample: both faces (the paper's) or the "
        "piston only, over an impermeable wall",
    )


def load_or_protocol(parse_quantity):
    """An argument type: a protocol's text (it starts with a segment's name), or a quantity."""

    def parse(text: str):
        if text.split()[:1] and text.split()[0].lower() in ("step", "ramp", "hold", "sine"):
            try:
                return protocols.parse(text, "load")
            except ValueError as exc:
                raise argparse.ArgumentTypeError(str(exc)) from None
        return parse_quantity(text)

    return parse


def add_no_progress(parser, what: str = "the progress bar"):
    """``--no-progress``: do not show ``what``, which is shown only when stderr is a terminal."""
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help=f"do not show {what} (shown only when stderr is a terminal)",
    )


def add_out_dir(parser, what: str):
    """Add ``--out DIR`` (default ``out``), the directory for ``what``."""
    return parser.add_argument(
        "--out",
        type=Path,
        default=Path("out"),
        metavar="DIR",
        help=f"directory for {what} (created if missing)",
    )


def make_out_dir(path: Path) -> None:
    """Create the ``--out`` directory; a failure is a ValueError naming the option."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"--out: cannot create {str(path)!r}: {exc.strerror}") from None


# --- options -> library objects ----------------------------------------------------------------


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
        area=getattr(args, "area", None),
    )


def law_parameters_from_args(args: argparse.Namespace) -> dict[str, float]:
    """``--law-param`` as a dict; a parameter given twice is a ValueError naming it."""
    out: dict[str, float] = {}
    for name, value in getattr(args, "law_param", None) or ():
        if name in out:
            raise ValueError(f"--law-param: {name} is given twice ({out[name]:g} and {value:g})")
        out[name] = value
    return out


def model_parts_from_args(args: argparse.Namespace) -> tuple[str, str, str]:
    """The model's (elasticity, permeability, kinematics): those of ``--model``, each
    replaced by ``--elasticity``, ``--permeability``, ``--kinematics`` if given."""
    parts = MODELS[args.model].parts
    return tuple(
        getattr(args, key, None) or part
        for key, part in zip(("elasticity", "permeability", "kinematics"), parts, strict=True)
    )


def model_from_args(args: argparse.Namespace) -> Model:
    """The Model described by ``--model``, ``--phi0``, the laws and their parameters, and
    the material options.

    Raises
    ------
    ValueError
        Naming ``--law-param`` and the parameter, for one that neither law has (the
        message lists theirs) or a value out of its range.
    """
    material = material_from_args(args)
    parts = model_parts_from_args(args)
    parameters = law_parameters_from_args(args)
    if parts == MODELS[args.model].parts and not parameters:
        return model(args.model, material=material)
    for name, value in parameters.items():
        try:
            own_e, own_p = split_law_parameters(parts[0], parts[1], {name: value})
            elasticity_law(parts[0], **own_e), permeability_law(parts[1], **own_p)
        except ValueError as exc:
            raise ValueError(f"--law-param {name}={value:g}: {exc}") from None
    return model_from_parts(*parts, material=material, parameters=parameters)


def problem_from_args(args: argparse.Namespace) -> Problem:
    """The problem described by the loading options: consolidation (under a load, a
    displacement or a protocol) or fluid-driven deformation."""
    displacement = getattr(args, "displacement", None)
    drainage = getattr(args, "drainage", "both")
    flow = args.pressure_drop is not None or args.flux is not None
    if (
        displacement is not None
        or isinstance(args.load, protocols.Protocol)
        or (drainage != "both")
    ):
        if flow:
            raise ValueError(
                "--displacement, --drainage and protocols describe consolidation in a chamber; "
                "they do not combine with --pressure-drop or --flux"
            )
        if displacement is not None:
            if args.load != 0.0:
                raise ValueError("give --load or --displacement, not both")
            return protocols.parse(displacement, "displacement", drainage)
        if isinstance(args.load, protocols.Protocol):
            return protocols.Protocol(*args.load.segments, drainage=drainage)
        return Consolidation(load=args.load, drainage=drainage)
    if not flow:
        return Consolidation(load=args.load)
    return FluidDriven(pressure_drop=args.pressure_drop, flux=args.flux, load=args.load)


def progress_wanted(args: argparse.Namespace) -> bool:
    """Show a progress bar: unless ``--no-progress``, and only on a terminal."""
    return not args.no_progress and sys.stderr.isatty()

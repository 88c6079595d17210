"""``poromech steady``: the exact steady state of one model under one loading."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from poromech.problems import Consolidation
from poromech.steady import MAX_POINTS, steady_state

from .options import (
    add_loading_options,
    add_material_options,
    add_model_options,
    at_least,
    model_from_args,
    problem_from_args,
)
from .output import (
    UNITS_NOTE,
    describe_model,
    describe_problem,
    num,
)

#: The profiles written by ``steady --fields``, in column order.
FIELD_COLUMNS = ("x", "X", "phi", "J", "u_s", "sigma_xx", "sigma_yy", "p")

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


#: What ``poromech --help`` says of the command.
HELP = "print the exact steady state of one model (delta*, q*, Delta p*)"
DESCRIPTION = _STEADY_DESCRIPTION
EPILOG = UNITS_NOTE


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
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
        type=at_least(2, hi=MAX_POINTS),
        default=101,
        metavar="N",
        help="number of points of the profiles, uniform across the sample",
    )


def run(args: argparse.Namespace) -> int:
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


def _scalar(name: str, value) -> float:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 0:
        raise ValueError(f"{name} is not a scalar (shape {arr.shape})")
    return float(arr)


def _laws(m) -> dict:
    """The laws of a model that is not one of the paper's five: names, shape parameters."""
    from poromech.laws import law_parameters, registered_name

    if m.spec is not None:
        return {}
    return {
        "elasticity": registered_name(m.elasticity) or type(m.elasticity).__name__,
        "permeability": registered_name(m.permeability) or type(m.permeability).__name__,
        "law_parameters": {**law_parameters(m.elasticity), **law_parameters(m.permeability)},
    }


def steady_summary(state) -> dict:
    """The scalar outputs of a steady state, as a JSON-ready dict."""
    m = state.model
    mat = m.material
    return {
        "model": m.name,
        "kinematics": m.kinematics,
        **_laws(m),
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
    scaled = not mat.is_paper_scale
    lines = [
        f"Steady state of the {s['model']} model ({describe_model(state.model)})",
        f"problem:  {describe_problem(state.problem)}",
        f"material: phi0 = {num(mat.phi0)}, M = {num(mat.M)} Pa, Lambda = {num(mat.Lambda)} Pa, "
        f"k0 = {num(mat.k0)} m^2, mu = {num(mat.mu)} Pa s, L = {num(mat.L)} m",
        "",
    ]
    header = f"  {'quantity':<31}{'symbol':<10}{'value':>14}  {'unit':<5}"
    if scaled:
        header += f"  {'scaled':>12}  as"
    lines.append(header.rstrip())
    for label, symbol, value, unit, value_scaled, scaled_as in rows:
        line = f"  {label:<31}{symbol:<10}{num(value):>14}  {unit:<5}"
        if scaled:
            line += f"  {num(value_scaled):>12}  {scaled_as}"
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

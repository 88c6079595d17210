"""``poromech run``: integrate one model in time, from options or a run file."""

from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path

import numpy as np

from poromech import config
from poromech.analysis.oedometer import OedometerRun
from poromech.config.schema import DEFAULT_TIMES, FIRST_TIME
from poromech.problems import Consolidation
from poromech.problems.protocols import Protocol
from poromech.results.filling import FillingSolution
from poromech.results.radial import RadialSolution
from poromech.solver import SolverError, solve
from poromech.solving.options import (
    ALIASES,
    DEFAULT_ATOL,
    DEFAULT_CELLS,
    DEFAULT_RTOL,
    DEFAULT_TOL,
    MAX_CELLS,
    MAX_NODES,
    MAX_TOL,
    METHODS,
    MIN_TOL,
    finite_volume_tolerances,
    resolve,
)
from poromech.steady import steady_state

from .options import (
    add_loading_options,
    add_material_options,
    add_model_options,
    add_no_progress,
    at_least,
    model_from_args,
    positive,
    problem_from_args,
    progress_wanted,
    quantity,
    times,
)
from .output import (
    PROG,
    UNITS_NOTE,
    describe_loading,
    describe_model,
    num,
)

_RUN_DESCRIPTION = """\
Integrate one model in time from its relaxed state (phi = phi0, delta = 0)
under a step load at t = 0+ (paper Secs. IV.B and V.B, finite-volume method of
Appendix C on a moving grid; or, with --method engine, the engine of
poromech.engine to the accuracy --tol, its error estimated and written with the
solution), write the solution to a NetCDF file (read it
with poromech.read_netcdf or xarray; draw it with 'poromech plot') and print
a summary: the final deflection, flux and pressure drop beside the exact
steady state, and the work done.

Instead of the options, give a run file (FILE.toml, see 'poromech init'): it
describes the material with units, the model, the problem with its loading
history (constant, ramp or table), the run settings and the outputs. It is
checked whole before any work, every mistake reported at once; the solution
and a copy of the resolved inputs are written beside it. (Its [sweep] is run
by 'poromech sweep', its [fit] by 'poromech fit'.)

exit status: 0 on success; 1 if the integration fails (for example when the
porosity would vanish under a flux above the model's largest steady flux):
one line on stderr gives the time and the cause, and what was computed is
written to the --out path with the suffix .partial.nc; 2 for bad arguments.

examples:
  poromech run --model nonlinear-kKC --phi0 0.5 --load -0.5 --t-end 1 --out run.nc
  poromech run --model nonlinear-k0 --pressure-drop 0.5 --t-end 0.3 --out fluid.nc
  poromech run --model linear --flux 0.2 --cells 100 --times 0,0.01,0.1,1 --out flux.nc
  poromech run --method engine --tol 1e-8 --load -0.5 --out engine.nc
  poromech run --M "10 kPa" --k0 "1e-12 m^2" --mu "1 mPa s" --L "5 mm" --load "-5 kPa"
  poromech run --M "10 kPa" --k0 "1e-15 m^2" --mu "1 mPa s" --L "2 mm" --drainage piston \
      --displacement "ramp 0.1 mm over 100 s, hold 2000 s" --t-end 2100
  poromech run --load "step -0.3, hold 1, step 0, hold 1" --t-end 2 --out recovery.nc
  poromech run study.toml
"""


def output_times(t_end: float, times: np.ndarray | None = None, problem=None) -> np.ndarray:
    """The output times of ``run``: ``times`` checked against t_end, or the default.

    The default is a run file's (:class:`~poromech.config.OutputTimes`): t = 0
    and ``DEFAULT_TIMES`` log-spaced times from ``FIRST_TIME * t_end`` to ``t_end``, or,
    for a problem that oscillates, equally spaced times that resolve its period.
    """
    if times is None:
        return config.OutputTimes().resolve(t_end, problem)
    if times[-1] > t_end:
        raise ValueError(
            f"--times must lie within [0, --t-end] = [0, {t_end:g}], got {times[-1]:g}"
        )
    return times


def partial_path(out: Path) -> Path:
    """Where ``run`` writes the partial solution of a failed integration."""
    return out.with_suffix(".partial.nc")


#: What ``poromech --help`` says of the command.
HELP = "integrate one model in time and write the solution to NetCDF"
DESCRIPTION = _RUN_DESCRIPTION
EPILOG = UNITS_NOTE


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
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
    add_loading_options(p, with_protocols=True)
    numerics = p.add_argument_group("time integration")
    numerics.add_argument(
        "--t-end",
        type=quantity("s", positive=True),
        default=None,
        metavar="T",
        help="final time [s], > 0 (default: the poroelastic time T_pe = mu L^2/(k0 M), "
        "which is 1 with the default material)",
    )
    numerics.add_argument(
        "--times",
        type=times,
        default=None,
        metavar="T1,T2,...",
        help="comma-separated output times [s] within [0, t_end] (default: t = 0 and "
        f"{DEFAULT_TIMES} log-spaced times from {FIRST_TIME:g} t_end to t_end)",
    )
    numerics.add_argument(
        "--method",
        choices=(*METHODS, *ALIASES),
        default=None,
        help="engine (the default, as for every entry point): Chebyshev collocation "
        "in the material coordinate to the accuracy --tol; finite-volume: the paper's moving "
        "grid, with --cells",
    )
    numerics.add_argument(
        "--tol",
        type=positive,
        default=None,
        metavar="TOL",
        help=f"with --method engine: the accuracy asked of delta, q, the pressure drop "
        f"and the load, relative, in [{MIN_TOL:g}, {MAX_TOL:g}] (default {DEFAULT_TOL:g}); "
        "the engine chooses its settings and estimates its error",
    )
    numerics.add_argument(
        "--cells",
        type=at_least(3, hi=MAX_CELLS),
        default=None,
        metavar="N",
        help=f"number of finite-volume cells, >= 3 (default {DEFAULT_CELLS})",
    )
    numerics.add_argument(
        "--nodes",
        type=at_least(2, hi=MAX_NODES),
        default=None,
        metavar="N",
        help="with --method engine and --rtol/--atol instead of --tol: the number of "
        "Chebyshev intervals (default: the engine's choice)",
    )
    numerics.add_argument(
        "--rtol",
        type=positive,
        default=None,
        metavar="RTOL",
        help=f"relative tolerance of the time integration, > 0 (default {DEFAULT_RTOL:g}); "
        "for the engine, instead of --tol",
    )
    numerics.add_argument(
        "--atol",
        type=positive,
        default=None,
        metavar="ATOL",
        help="absolute tolerance of the time integration, in units of porosity "
        f"(and of L for delta; of J for the engine), > 0 (default {DEFAULT_ATOL:g})",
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
        "--force", action="store_true", help="overwrite output files that exist already"
    )
    add_no_progress(out)
    defaults = vars(p.parse_args([]))  # every option at its default
    del defaults["study"]
    p.set_defaults(run_defaults=defaults)


def solve_options(args: argparse.Namespace) -> dict:
    """The method and its settings from the options, as keyword arguments of ``solve``,
    by the rules every entry point shares (:func:`poromech.solving.options.resolve`):
    without --method, the engine. A setting the method does not take, or --tol with
    --rtol, --atol or --nodes, is a ValueError naming them."""
    given = {k: getattr(args, k) for k in ("tol", "rtol", "atol", "nodes", "cells")}
    return resolve(args.method, **given, spell=lambda name: f"--{name}").settings()


def describe_numerics(solution, options: dict) -> str:
    """How a run was made, for its summary: its cells or the engine's intervals, and the
    tolerances (with the engine to a tolerance, the estimated error)."""
    if options["method"] == "finite-volume":
        rtol, atol = finite_volume_tolerances(
            solution.model.phi0, options.get("rtol"), options.get("atol")
        )
        return f"on {options['cells']} cells with rtol = {rtol:g} and atol = {atol:g}"
    error = solution.error
    intervals = error.nodes if error is not None else solution.x.shape[-1] - 1
    text = f"on the engine ({intervals} Chebyshev intervals)"
    if "tol" in options:
        estimate = "not estimated" if error is None else f"estimated error {error.largest:.2g}"
        return f"{text} to tol = {options['tol']:g}, {estimate}"
    return f"{text} with rtol = {options['rtol']:g} and atol = {options['atol']:g}"


def run_summary(solution, args: argparse.Namespace) -> str:
    """The one-paragraph summary ``run`` prints after a successful integration."""
    m, problem = solution.model, solution.problem
    mat = m.material
    t_end = float(solution.t[-1])
    delta, flux, dp = (float(getattr(solution, k)[-1]) for k in ("delta", "flux", "pressure_drop"))
    # compare with the steady state under the final loads, in what the run did not impose:
    # the deflection under load control, the reaction under displacement control
    control = problem.controls[-1] if isinstance(problem, Protocol) else problem.control
    if isinstance(problem, Protocol):
        final = Consolidation(
            **(
                {"displacement": delta}
                if control == "displacement"
                else {"load": float(solution.load[-1])}
            ),
            drainage=problem.drainage,
        )
    else:
        final = problem if problem.is_constant else problem.held_at(t_end)
    try:
        state = steady_state(m, final, points=2)
    except ValueError:
        steady = " This loading has no steady state."
    else:
        steady = (
            f" The exact steady state{'' if final is problem else ' under the final loads'} "
            f"has delta* = {num(state.delta)} m, "
            f"q* = {num(state.flux)} m/s and Delta p* = {num(state.pressure_drop)} Pa"
        )
        if control == "displacement":
            load = float(solution.load[-1])
            steady += f", a reaction sigma'* = {num(state.load)} Pa"
            if float(state.load) != 0.0:
                steady += f"; sigma'/sigma'* = {num(load / float(state.load))}"
        elif float(state.delta) != 0.0:
            steady += f"; delta/delta* = {num(delta / float(state.delta))}"
        steady += "."
    text = (
        f"Integrated the {m.name} model ({describe_model(m)}) in "
        f"{describe_loading(problem)}, from the relaxed state (phi0 = {num(mat.phi0)}) "
        f"to t = {num(t_end)} s ({num(t_end / mat.T_pe)} T_pe) "
        f"{describe_numerics(solution, args.numerics)}: {solution.nfev} evaluations of the "
        f"right-hand side, {solution.njev} of the Jacobian and {solution.nlu} LU "
        f"factorisations. At t = {num(t_end)} s: delta = {num(delta)} m, q = {num(flux)} "
        f"m/s, Delta p = {num(dp)} Pa.{steady}{_instrument(solution)} Wrote "
        f"{solution.t.size} output times to {args.out}."
    )
    return textwrap.fill(text, width=78, break_on_hyphens=False, break_long_words=False)


def filling_summary(solution, problem, out) -> str:
    """The summary of a filling's run (:class:`~poromech.results.filling.FillingSolution`)."""
    t = float(solution.t[-1])
    text = (
        f"Filled a layer at {num(solution.rate)} m/s for {num(solution.duration)} s (the "
        f"base {'drained' if problem.drainage == 'both' else 'impermeable'}) on "
        f"{solution.s.size - 1} Chebyshev intervals of the growing layer, to t = {num(t)} s. "
        f"At t = {num(t)} s: {num(float(solution.deposited[-1]))} m filled, height "
        f"{num(float(solution.height[-1]))} m, settlement {num(float(solution.settlement[-1]))} "
        f"m, excess pore pressure at the base {num(float(solution.excess_pressure[-1, 0]))} Pa. "
        f"Wrote {solution.t.size} output times to {out}."
    )
    return textwrap.fill(text, width=78, break_on_hyphens=False, break_long_words=False)


def radial_summary(solution, problem, out) -> str:
    """The summary of a radial body's run (:class:`~poromech.results.radial.RadialSolution`):
    its outer radius, inner edge's pressure and (a cylinder's) axial stretch at the end."""
    t = float(solution.t[-1])
    body = solution.geometry
    edge = "centre" if body.inner == 0.0 else "cavity"
    force = "platen force" if type(problem).__name__ == "UnconfinedCompression" else "axial force"
    axial = (f", axial stretch {num(float(solution.lambda_z[-1]))}, {force} "
             f"{num(float(solution.force[-1]))} N" if body.metric == 1 else "")  # fmt: skip
    text = (
        f"Ran a {type(problem).__name__} of a {body.name} (outer radius {num(body.outer)} m) on "
        f"{solution.R.size} points of the radius to t = {num(t)} s. At t = {num(t)} s: outer "
        f"radius {num(float(solution.radius[-1]))} m, pressure at the {edge} "
        f"{num(float(solution.centre_pressure[-1]))} Pa{axial}. Wrote {solution.t.size} output "
        f"times to {out}."
    )
    return textwrap.fill(text, width=78, break_on_hyphens=False, break_long_words=False)


def oedometer_summary(run, out) -> str:
    """The summary of an oedometer test's run: a line per stage, with the constructions'
    c_v (:meth:`~poromech.analysis.oedometer.OedometerRun.c_v`)."""
    lines = [
        f"Ran an oedometer test of {len(run.stages)} stages (drained at "
        f"{'both faces' if run.drainage == 'both' else 'the top'}), each from rest:",
        "  stage [kPa]   settlement [mm]   e at rest   c_v Casagrande   c_v Taylor [m^2/s]",
    ]
    for stage, e, (cas, tay) in zip(run.stages, run.void_ratio, run.c_v(), strict=True):
        lines.append(
            f"  {stage.stress / 1e3:11.4g}   {stage.settlement[-1] * 1e3:15.4g}   {e:9.4g}   "
            f"{cas:14.4g}   {tay:10.4g}"
        )
    lines.append(f"Wrote the {len(run.stages)} stages' curves to {out}.")
    return "\n".join(lines)


def _instrument(solution) -> str:
    """What the instrument reads at the end: the piston's load (or force), the pore pressure
    at the wall, the fluid expelled."""
    load, wall, out = (
        float(v[-1]) for v in (solution.load, solution.wall_pressure, solution.expelled)
    )
    what = (
        "reaction"
        if getattr(solution.problem, "control", "load") != "load"
        or isinstance(solution.problem, Protocol)
        else "load"
    )
    text = f" The instrument reads: {what} on the piston {num(load)} Pa"
    if solution.force is not None:
        text += (
            f" ({num(float(solution.force[-1]))} N), fluid expelled "
            f"{num(float(solution.expelled_volume[-1]))} m^3"
        )
    else:
        text += f", fluid expelled {num(out)} m^3 per m^2"
    return text + f", pore pressure at the wall {num(wall)} Pa."


def _write_solution(solution, path: Path) -> None:
    try:
        solution.to_netcdf(path)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise ValueError(f"--out: cannot write {str(path)!r}: {reason}") from None


def run(args: argparse.Namespace) -> int:
    if args.study is not None:
        return _run_study(args)
    args.numerics = solve_options(args)
    m = model_from_args(args)
    problem = problem_from_args(args)
    t_end = args.t_end if args.t_end is not None else m.material.T_pe
    args.t_end = t_end
    t_eval = output_times(t_end, args.times, problem)
    folder = args.out.parent
    if not folder.is_dir():
        raise ValueError(f"--out: cannot write {str(args.out)!r}: no directory {str(folder)!r}")
    for path in (args.out, partial_path(args.out)):
        if path.exists() and not args.force:
            raise ValueError(f"--out: {str(path)!r} exists already; give --force to overwrite it")
    progress = progress_wanted(args)
    try:
        solution = solve(
            m,
            problem,
            t_end,
            t_eval,
            progress=progress,
            **args.numerics,
        )
    except KeyboardInterrupt as exc:  # keep what was computed, then one line and 130
        partial = getattr(exc, "partial", None)
        if partial is not None and partial.t.size:
            path = partial_path(args.out)
            partial.to_netcdf(path)
            exc.add_note(f"wrote the partial solution ({partial.t.size} output times) to {path}")
        raise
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
    ignored = {"help", "no_progress", "force"}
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
        study = config.load(args.study, need="run")
    except config.RunFileError as exc:
        print(f"{PROG} run: error: {exc}", file=sys.stderr)
        return 2
    folder = args.study.parent
    progress = progress_wanted(args)
    try:
        solution = config.execute(study, folder, progress=progress, force=args.force)
    except SolverError as exc:
        line = f"{PROG} run: error: the integration failed at t = {exc.t:.6g} s: {exc.cause}"
        partial = config.partial_path(folder / study.netcdf)
        if partial.exists():
            line += f"; wrote the partial solution to {partial}"
        print(" ".join(line.split()), file=sys.stderr)
        return 1
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise ValueError(f"cannot write the outputs of {str(args.study)!r}: {reason}") from None
    args.numerics = study.solve_options()
    args.out = folder / study.netcdf
    if isinstance(solution, FillingSolution):
        print(filling_summary(solution, study.problem, args.out))
    elif isinstance(solution, OedometerRun):
        print(oedometer_summary(solution, args.out))
    elif isinstance(solution, RadialSolution):
        print(radial_summary(solution, study.problem, args.out))
    else:
        print(run_summary(solution, args))
    print(f"Wrote the resolved inputs to {folder / study.inputs}.")
    if study.sweep is not None:
        print(
            f"This was the single run of {args.study}; run its [sweep] with: "
            f"{PROG} sweep {args.study}"
        )
    if study.fit is not None:
        print(
            f"This was the single run of {args.study}, from its [material] and [model]; "
            f"fit its [fit] with: {PROG} fit {args.study}"
        )
    return 0

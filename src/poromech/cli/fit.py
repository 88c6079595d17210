"""``poromech fit``: material parameters from measured data, with intervals, warnings, a report."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

from poromech import config, units
from poromech.config.data import DataFile, read_experiment
from poromech.config.fits import CRITERIA, SEARCHES, Fit
from poromech.finite_volume import MAX_CELLS
from poromech.fitting import FIT_SOLVER, OBSERVABLES
from poromech.fitting.parameters import MATERIAL_RANGES, free_parameters, model_parameters
from poromech.laws import REGISTRIES, law_parameters
from poromech.models import MODELS
from poromech.problems import Protocol
from poromech.solving.options import METHODS

from .options import (
    add_loading_options,
    add_material_options,
    add_model_options,
    at_least,
    model_from_args,
    positive,
    problem_from_args,
    quantity,
)
from .output import PROG, UNITS_NOTE

_FIT_DESCRIPTION = """\
Fit a model's parameters to measured data: creep, relaxation or protocol tests
(delta or load against time), or steady tests (a permeation test's flux against
the pressure drop). Each CSV file is one test of the sample, the loading given by
the options (--load, --displacement, --drainage, --pressure-drop, --flux); its
header names the columns with their units as labs write them: 't [s]', 'time
(min)', 't_h' or 't / s', and one of 'delta [mm]' (or deflection, or a creep
test's displacement), 'load [kPa]' (or stress; a force in N with --area),
'flux [um/s]' (a flow rate in mL/min with --area), 'pressure_drop [kPa]' (or dp),
and optionally 'sigma [...]', the noise of each point in the units of its column
(estimated from the residuals otherwise); comma, semicolon (decimal commas) or
tab delimited, UTF-8 with or without a byte-order mark; other columns skipped.
A file without a t column is a steady test, whose column named after the
problem's load (pressure_drop) gives the load of each point. Several files are
fitted jointly: they share the parameters.

The material options give the starting values of the --free parameters and the
values of the others; the lab laws' shape parameters (--law-param) can be free
too. Prints the parameters with their standard errors and 95% intervals (from the
Fisher information, or the profile likelihood with --profile), the statistics
(chi-square, AIC, BIC), the correlations and a warning for any parameter the data
cannot identify; with --compare, the ranking of the models first. Writes, after
the fit and only then, into --out (default: the first data file's folder):
NAME.fit.md, NAME.fit.html (the report, with the figure of the data, the fit and
the residuals; a page that loads nothing from anywhere) and NAME.fitted.toml (a
run file of the fitted model: 'poromech run' runs it at the data's times,
'poromech fit' fits again from it), NAME being the first data file's stem.

With --posterior, the Bayesian posterior is sampled after the fit (emcee, the
fit's best fit and noise levels as the start): NAME.posterior.md (means, credible
intervals, R-hat, effective sample sizes) and NAME.posterior.nc (the draws, ArviZ's
InferenceData as NetCDF) are written with the others.

Instead of the data and the options, give a run file with a [fit] section (see
'poromech init'): its [material], [model] and [problem] give the start and the
loading, its data files lie beside it, and its outputs are written beside it. A
[fit] with [fit.samples.NAME] tables (each sample's data, its own L, phi0 or area,
and the levels of fit.covariates) is a population fit (pm.fit_population):
NAME.population.md and NAME.population.html, the population's means and spreads
and each sample's estimates, alone and pooled.

exit status: 0 on success; 2 for bad arguments or data (one line naming the
option, the file or the key); 130 when interrupted (nothing written).

examples:
  poromech fit creep.csv --model nonlinear-kKC --free M k0 --phi0 0.8 --L "1.2 mm" \\
      --M "100 kPa" --k0 "2e-14 m^2" --mu "1 mPa s" --load "-120 kPa" --drainage piston
  poromech fit relax.csv --free M k0 --drainage piston \\
      --displacement "ramp 0.1 mm over 100 s, hold 2000 s" --profile
  poromech fit perm.csv --pressure-drop 0 --free M k0 --compare
  poromech fit creep.csv --elasticity holmes-mow --free M k0 beta --bounds "beta=0:5"
  poromech fit gel.toml
"""

#: What ``poromech --help`` says of the command.
HELP = "fit material parameters to measured data, with intervals and a report"
DESCRIPTION = _FIT_DESCRIPTION
EPILOG = UNITS_NOTE

#: The options that go with a run file as well as with data.
_WITH_A_RUN_FILE = {"out", "force"}


def bound(text: str) -> tuple[str, str, str]:
    """An argument type: ``NAME=LOWER:UPPER``, either side empty for an open one."""
    name, sep, rest = (part.strip() for part in text.partition("="))
    lo, colon, hi = (part.strip() for part in rest.partition(":"))
    if not sep or not name or not colon:
        raise argparse.ArgumentTypeError(
            f"expected NAME=LOWER:UPPER, such as 'k0=1e-16:1e-12' or 'M=10 kPa:', got {text!r}"
        )
    return name, lo, hi


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "inputs",
        nargs="+",
        type=Path,
        metavar="DATA.csv | FILE.toml",
        help="CSV files of measured data, one test each, units in the headers; or a run file "
        "with a [fit] section instead of the data and the options",
    )
    add_model_options(p)
    add_material_options(p)
    add_loading_options(p, with_protocols=True)
    group = p.add_argument_group("fit")
    group.add_argument(
        "--free",
        nargs="+",
        default=None,
        metavar="NAME",
        help="the parameters to fit: the material's (phi0, M, k0, mu, L, poisson) or the "
        "laws' shape parameters (beta, kappa, m_k); their options give the start",
    )
    group.add_argument(
        "--bounds",
        nargs="+",
        type=bound,
        action="extend",
        default=None,
        metavar="NAME=LO:HI",
        help="bounds of free parameters, SI or with units, a side left empty for none, "
        "e.g. 'k0=1e-16 m^2:1e-12 m^2' 'beta=0:5' (default: their natural ranges)",
    )
    group.add_argument(
        "--loads",
        nargs="+",
        type=quantity("Pa"),
        default=None,
        metavar="LOAD",
        help="one applied load per data file, in their order, SI or with units (e.g. "
        "--loads '-5 kPa' '-10 kPa' '-20 kPa' for creep tests at three loads): each file's "
        "test is the loading of the other options at its own load",
    )
    group.add_argument(
        "--observed",
        choices=OBSERVABLES,
        default=None,
        help="the measured column, where a file has several",
    )
    group.add_argument(
        "--profile",
        action="store_true",
        help="95%% intervals from the profile likelihood (a fit at each of a few values of "
        "each parameter: many more runs) instead of the Fisher information",
    )
    group.add_argument(
        "--compare",
        nargs="*",
        choices=list(MODELS),
        default=None,
        metavar="MODEL",
        help="fit these of the paper's models as well and rank them with the model of the "
        "options by --criterion; alone, the five (" + ", ".join(MODELS) + ")",
    )
    group.add_argument(
        "--criterion",
        choices=CRITERIA,
        default="aic",
        help="the ranking's information criterion (lower is better)",
    )
    group.add_argument(
        "--search",
        choices=SEARCHES,
        default=None,
        help="a global first stage, for a problem with several minima (many more runs)",
    )
    group.add_argument(
        "--seed",
        type=at_least(0),
        default=None,
        metavar="N",
        help="seed of the global stage's random numbers",
    )
    group.add_argument(
        "--posterior",
        action="store_true",
        help="after the fit, sample the Bayesian posterior with emcee (flat priors in the "
        "fitted coordinates; the bayes extra): writes NAME.posterior.md and NAME.posterior.nc",
    )
    group.add_argument(
        "--walkers",
        type=at_least(4),
        default=32,
        metavar="N",
        help="the posterior's walkers (even, at least twice the free parameters plus two)",
    )
    group.add_argument(
        "--steps",
        type=at_least(20),
        default=2000,
        metavar="N",
        help="the posterior's steps per walker (its statistics use the second half)",
    )
    group.add_argument(
        "--method",
        choices=METHODS,
        default=None,
        help="the forward runs' method: the engine (the default) or the paper's finite "
        "volumes (the default with --cells)",
    )
    group.add_argument(
        "--cells",
        type=at_least(3, hi=MAX_CELLS),
        default=None,
        metavar="N",
        help=f"cells of the forward runs on the finite volumes, >= 3 (default "
        f"{FIT_SOLVER['cells']})",
    )
    group.add_argument(
        "--rtol",
        type=positive,
        default=FIT_SOLVER["rtol"],
        metavar="RTOL",
        help="relative tolerance of the fit's forward runs, in (0, 0.1]",
    )
    out = p.add_argument_group("output")
    out.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="DIR",
        help="folder for the report and the fitted run file, created if missing (default: "
        "that of the first data file, or of the run file)",
    )
    out.add_argument(
        "--force", action="store_true", help="overwrite output files that exist already"
    )
    defaults = vars(p.parse_args(["x.csv"]))  # every option at its default
    del defaults["inputs"]
    p.set_defaults(fit_defaults=defaults)


def run(args: argparse.Namespace) -> int:
    inputs = list(args.inputs)
    if args.free:  # data named after --free (whose list takes every word) are data
        moved = [Path(w) for w in args.free if w.lower().endswith((".csv", ".toml"))]
        args.free = [w for w in args.free if not w.lower().endswith((".csv", ".toml"))]
        inputs += moved
    runs = [p for p in inputs if p.suffix.lower() == ".toml"]
    if runs:
        if len(inputs) > 1:
            raise ValueError(
                f"give one run file or CSV files of data, not {', '.join(map(str, inputs))}"
            )
        return _run_file(args, runs[0])
    if args.rtol > 0.1:
        raise ValueError(f"--rtol must lie in (0, 0.1], got {args.rtol:g}")
    if not args.free:
        raise ValueError("--free: name the parameters to fit, e.g. --free M k0")
    if len(set(args.free)) < len(args.free):
        twice = next(n for n in args.free if args.free.count(n) > 1)
        raise ValueError(f"--free: {twice} is given twice")
    the_model = model_from_args(args)
    compare = () if args.compare is None else tuple(args.compare or MODELS)
    bounds = _bounds(args.bounds or (), args.free)
    for m in Fit((), (), compare=compare).models(the_model, the_model.material):
        _check_free(args.free, m)
        free_parameters(m, args.free, bounds)  # the bounds and the start, before any work
    problem = problem_from_args(args)
    problems = [problem] * len(inputs)
    if args.loads is not None:
        if len(args.loads) != len(inputs):
            raise ValueError(
                f"--loads: {len(args.loads)} loads for {len(inputs)} data files; give one per file"
            )
        if isinstance(problem, Protocol) or getattr(problem, "control", "load") != "load":
            raise ValueError("--loads: give loads for tests under load control (not a protocol)")
        problems = [dataclasses.replace(problem, load=float(v)) for v in args.loads]
    data = []
    for path, test in zip(inputs, problems, strict=True):
        experiment = read_experiment(
            path, test, args.observed, choose="--observed NAME", area=the_model.material.area
        )
        data.append(
            DataFile(str(path), test, args.observed, args.loads is not None, path, experiment)
        )
    spec = Fit(
        data=tuple(data),
        free=tuple(args.free),
        bounds=bounds,
        profile=args.profile,
        compare=compare,
        criterion=args.criterion,
        search=args.search,
        seed=args.seed,
        cells=FIT_SOLVER["cells"] if args.cells is None else args.cells,
        rtol=args.rtol,
        method=args.method or ("finite-volume" if args.cells is not None else FIT_SOLVER["method"]),
        report=inputs[0].stem,
        posterior=_posterior(args),
    )
    study = config.Study(
        material=the_model.material,
        model=the_model,
        problem=problem,
        t_end=the_model.material.T_pe,
        fit=spec,
        title=f"fit of {', '.join(p.name for p in inputs)}",
    )
    out = args.out if args.out is not None else inputs[0].parent
    return _execute(study, out, args.force)


def _posterior(args) -> dict | None:
    """The posterior's settings of ``--posterior`` (None without it); --seed seeds it."""
    if not args.posterior:
        return None
    from poromech.fitting.posterior import check_settings

    settings = {"walkers": args.walkers, "steps": args.steps, "seed": args.seed or 0}
    try:
        check_settings(len(args.free), *settings.values())
    except ValueError as exc:
        raise ValueError(f"--posterior: {exc}") from None
    return settings


def _check_free(free, m) -> None:
    """Each ``--free`` name is a parameter of the model ``m``; else a ValueError that names
    it, lists the model's and says which law has one of that name."""
    known = model_parameters(m)
    for name in free:
        if name == "Lambda":
            raise ValueError("--free Lambda: fit poisson instead (Lambda = M nu/(1 - nu))")
        if name in known:
            continue
        laws = [
            f"the {law} {kind} law (--{kind} {law})"
            for kind, registry in REGISTRIES.items()
            for law, cls in registry.items()
            if name in law_parameters(cls)
        ]
        hint = f"; {name} is a parameter of {' and of '.join(laws)}" if laws else ""
        raise ValueError(
            f"--free {name}: not a parameter of the {m.name} model, whose parameters are "
            f"{', '.join(known)}{hint}"
        )


def _bounds(items, free) -> dict:
    """``--bounds`` in SI, by name; a ValueError names the option and the parameter."""
    out = {}
    for name, lo, hi in items:
        if name in out:
            raise ValueError(f"--bounds: {name} is given twice")
        if name not in free:
            raise ValueError(
                f"--bounds {name}: not a free parameter (free: {', '.join(free)}); add it to --free"
            )
        unit = units.SI_UNITS[name] if name in MATERIAL_RANGES else "dimensionless"
        sides = []
        for side, text in (("lower", lo), ("upper", hi)):
            if not text:
                sides.append(None)
                continue
            try:
                value = units.to_si(f"--bounds {name} ({side})", text, unit)
            except units.UnitsError as exc:
                raise ValueError(
                    f"--bounds {name}: {text!r} has the wrong units: expected {exc.expected}, "
                    f"got {exc.got}"
                ) from None
            if not np.isfinite(value):
                raise ValueError(f"--bounds {name}: the {side} bound must be finite, got {text!r}")
            sides.append(float(value))
        out[name] = tuple(sides)
    return out


def _run_file(args: argparse.Namespace, path: Path) -> int:
    """``fit FILE.toml``: check the run file whole, fit its [fit], write beside it."""
    given = [
        "--" + dest.replace("_", "-")
        for dest, default in args.fit_defaults.items()
        if dest not in _WITH_A_RUN_FILE and _differs(getattr(args, dest), default)
    ]
    if given:
        raise ValueError(
            f"give a run file or the data and the options, not both: {str(path)!r} was given "
            "with " + ", ".join(given)
        )
    try:
        study = config.load(path, need="fit")
    except config.RunFileError as exc:
        print(f"{PROG} fit: error: {exc}", file=sys.stderr)
        return 2
    out = args.out if args.out is not None else path.parent
    return _execute(study, out, args.force)


def _differs(value, default) -> bool:
    if value is default:
        return False
    return value is None or default is None or bool(np.any(np.asarray(value) != default))


def _execute(study, out: Path, force: bool) -> int:
    try:
        done = config.execute_fit(study, out, force=force)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise ValueError(f"cannot write the report into {str(out)!r}: {reason}") from None
    if done.comparison is not None:
        c = done.comparison
        print(f"Ranked {len(c.results)} models by {c.criterion.upper()} (lower is better):")
        print(c.report())
        print()
    print(done.result.report())
    if done.posterior is not None:
        print()
        print(done.posterior.report())
    files = list(done.files.values())
    print(f"Wrote {', '.join(map(str, files[:-1]))} and {files[-1]}.")
    return 0

"""The [fit] section of a run file: measured data, the parameters to fit, and how.

::

    [fit]
    data = ["creep.csv"]            # CSV files beside the run file, units in the headers
    free = ["M", "k0"]              # fitted; [material] and [model] give their start
    bounds = { k0 = ["1e-16 m^2", "1e-12 m^2"] }     # optional, SI or with units
    profile = false                 # profile-likelihood intervals instead of Fisher's
    compare = ["linear", "nonlinear-k0"]   # optional: rank these too ("all": the five)
    criterion = "aic"               # or "bic", for the ranking
    search = "multistart"           # optional global first stage (or "differential-evolution")
    seed = 1                        # of the global stage
    method = "engine"           # the forward runs' method (or "finite-volume")
    cells = 60                      # with method = "finite-volume" (cells alone imply it)
    rtol = 1e-5
    observed = "delta"              # the measured column, where a file has several
    report = "study"                # the outputs' stem: study.fit.md, .fit.html, .fitted.toml
    posterior = { walkers = 32, steps = 2000, seed = 0 }   # optional: then study.posterior.*

    # a population fit instead of data: one table per sample (pm.fit_population)
    covariates = ["bath"]           # optional: the samples' keys that shift the population
    pooling = { M = "partial" }     # or "shared", "per-sample"; default "partial"
    [fit.samples.plug1]
    data = ["plug1.csv"]            # the sample's tests, entries as fit.data's
    L = "1.1 mm"                    # optional: its own thickness, phi0, area
    bath = "0.15 M"                 # its level of each covariate

    # or the samples as a CSV table beside the run file, a row per sample:
    #   sample,data,L [mm],bath
    #   plug1,plug1.csv;plug1-b.csv,1.1,0.15 M
    samples = "samples.csv"

Each data file is one experiment (:meth:`poromech.Experiment.from_csv`) of the file's
[problem]; an entry may be a table that gives its own loading, the keys of [problem]
replacing its own (``{ file = "creep-60.csv", load = "-60 kPa" }``), so that one file fits
several tests of a sample jointly. The files are read when the run file is checked: a
missing file, a header without a unit it can read, a unit of the wrong dimension or a
value that is not a number is reported with the others, by its key (``fit.data[1]``).
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from poromech import units
from poromech.finite_volume import MAX_CELLS
from poromech.fitting import FIT_SOLVER, OBSERVABLES, Experiment, compare_models, fit
from poromech.fitting.parameters import MATERIAL_RANGES, model_parameters
from poromech.models import MODELS, model
from poromech.solving.options import ALIASES, METHODS, canonical

from .data import DataFile, read_data, read_experiment
from .samples import Sample, read_covariates, read_pooling, read_posterior, read_samples
from .schema import MISSING, Checker, problem_table, with_unit

__all__ = [
    "DataFile",
    "Fit",
    "Sample",
    "fit_table",
    "read_experiment",
    "read_fit",
    "relative_names",
]

FIT_KEYS = (
    "data",
    "free",
    "bounds",
    "profile",
    "compare",
    "criterion",
    "search",
    "seed",
    "method",
    "cells",
    "rtol",
    "observed",
    "report",
    "samples",
    "pooling",
    "covariates",
    "posterior",
)
CRITERIA = ("aic", "bic")
SEARCHES = ("multistart", "differential-evolution")


@dataclass(frozen=True)
class Fit:
    """A checked [fit] section: the data, the free parameters and the fit's settings.

    Attributes
    ----------
    data : tuple of DataFile
    free : tuple of str
    bounds : dict
        ``name -> (lower, upper)``, SI, None for an open side.
    profile : bool
        Profile-likelihood intervals (``ci="profile"`` of :func:`poromech.fit`).
    compare : tuple of str
        Models ranked besides the [model] (names of :data:`poromech.MODELS`); empty for a
        fit of the [model] alone.
    criterion : {"aic", "bic"}
    search : {"multistart", "differential-evolution"} or None
    seed : int or None
    method : {"engine", "finite-volume"}
    cells : int
    rtol : float
        The forward runs' method, the cells of runs on the finite volumes, and the
        tolerance.
    report : str
        The stem of the outputs: ``report.fit.md``, ``report.fit.html``,
        ``report.fitted.toml`` (``report.population.md`` and ``.html`` for a population).
    samples : tuple of Sample
        A population fit's samples (:func:`poromech.fit_population`; then ``data`` is
        empty), with ``pooling`` (name -> pooling) and ``covariates`` (their names).
    posterior : dict or None
        ``walkers``, ``steps`` and ``seed`` of :func:`poromech.sample_posterior`, run after
        the fit (``report.posterior.md`` and ``.nc``); None for none.
    """

    data: tuple[DataFile, ...]
    free: tuple[str, ...]
    bounds: dict = field(default_factory=dict)
    profile: bool = False
    compare: tuple[str, ...] = ()
    criterion: str = "aic"
    search: str | None = None
    seed: int | None = None
    cells: int = FIT_SOLVER["cells"]
    rtol: float = FIT_SOLVER["rtol"]
    method: str = FIT_SOLVER["method"]
    report: str = "study"
    samples: tuple[Sample, ...] = ()
    pooling: dict = field(default_factory=dict)
    covariates: tuple[str, ...] = ()
    posterior: dict | None = None

    def replace(self, **changes) -> Fit:
        """A copy with some settings changed."""
        return dataclasses.replace(self, **changes)

    @property
    def experiments(self) -> tuple[Experiment, ...]:
        data = self.data or tuple(d for s in self.samples for d in s.data)
        return tuple(d.experiment for d in data)

    @property
    def solver(self) -> dict:
        """The options of :func:`poromech.solve` of the fit's forward runs."""
        return {"method": self.method, "cells": self.cells, "rtol": self.rtol}

    @property
    def options(self) -> dict:
        """The keyword arguments of :func:`poromech.fit` besides model, data and free."""
        return {
            "bounds": dict(self.bounds) or None,
            "search": self.search,
            "seed": self.seed,
            "ci": "profile" if self.profile else "fisher",
            "solver": self.solver,
        }

    def models(self, the_model, material) -> list:
        """The models fitted: the [model] (if any), then those of ``compare`` it is not."""
        out = [] if the_model is None else [the_model]
        for name in self.compare:
            if the_model is None or the_model.name != name:
                out.append(model(name, material=material))
        return out

    def run(self, the_model, material):
        """Fit: ``(FitResult, None)``, or, with ``compare``, the preferred model's
        FitResult and the :class:`~poromech.ModelComparison`; with ``samples``, the
        :class:`~poromech.PopulationFit` and None."""
        if self.samples:
            from poromech.fitting.population import fit_population

            covariates = {k: {s.name: s.levels[k] for s in self.samples} for k in self.covariates}
            result = fit_population(
                the_model,
                {s.name: tuple(d.experiment for d in s.data) for s in self.samples},
                self.free,
                material={s.name: s.material for s in self.samples},
                pooling=dict(self.pooling) or "partial",
                covariates=covariates or None,
                bounds=dict(self.bounds) or None,
                solver=self.solver,
            )
            return result, None
        if not self.compare:
            return fit(the_model, self.experiments, self.free, **self.options), None
        ranking = compare_models(
            self.models(the_model, material),
            self.experiments,
            self.free,
            material,
            criterion=self.criterion,
            **self.options,
        )
        return ranking.best, ranking


# --- reading -----------------------------------------------------------------------------------


def read_fit(
    c: Checker,
    section: Any,
    *,
    folder: Path,
    stem: str,
    the_model,
    material,
    problem,
    problem_section: Any,
) -> Fit | None:
    """The [fit] section, its data files read; None after noting what is wrong.

    ``folder`` is where the data files are (the run file's); ``stem`` names the outputs by
    default; ``the_model``, ``material`` and ``problem`` are the file's checked [model],
    [material] and [problem] (None after an issue), ``problem_section`` the [problem] as
    written (an entry that gives its own loading starts from it).
    """
    t = c.table("fit", section, FIT_KEYS)
    if not isinstance(section, dict):
        return None
    before = len(c.issues)
    observed = None
    if "observed" in t:
        observed = c.choice("fit.observed", t["observed"], OBSERVABLES)
    compare = _compare(c, t.get("compare", MISSING))
    models = []
    if material is not None and compare is not None:
        models = Fit((), (), compare=compare).models(the_model, material)
    free = _free(c, t.get("free", MISSING), models)
    bounds = _bounds(c, t.get("bounds", MISSING), free or ())
    if free and models and len(c.issues) == before:
        from poromech.fitting.parameters import free_parameters

        for m in models:
            try:
                free_parameters(m, free, bounds)
            except ValueError as exc:
                key = "fit.bounds" if "bound" in str(exc) else "fit.free"
                c.add(key, t.get(key.split(".")[1]), f"for the {m.name} model: {exc}")
                break
    profile = t.get("profile", False)
    if not isinstance(profile, bool):
        c.add("fit.profile", profile, "expected true or false")
    criterion = c.choice("fit.criterion", t.get("criterion", "aic"), CRITERIA)
    search = None
    if "search" in t:
        search = c.choice("fit.search", t["search"], SEARCHES)
    seed = None
    if "seed" in t:
        seed = c.integer("fit.seed", t["seed"], 0)
    # cells without a method: the finite volumes (the method cells belong to)
    default = "finite-volume" if "cells" in t else FIT_SOLVER["method"]
    method = t.get("method", default)
    method = c.choice("fit.method", canonical(method) if method in ALIASES else method, METHODS)
    cells = c.integer("fit.cells", t.get("cells", FIT_SOLVER["cells"]), 3, MAX_CELLS)
    rtol = c.number("fit.rtol", t.get("rtol", FIT_SOLVER["rtol"]), "dimensionless", "in (0, 0.1]",
                    lambda v: 0 < v <= 0.1)  # fmt: skip
    report = c.inside("fit.report", c.string("fit.report", t.get("report", stem)))
    covariates = read_covariates(c, t.get("covariates", MISSING))
    pooling = read_pooling(c, t.get("pooling", MISSING), free or ())
    posterior = read_posterior(c, t.get("posterior", MISSING))
    samples, data = (), ()
    if posterior is not None and free and None not in posterior.values():
        from poromech.fitting.posterior import check_settings

        try:
            check_settings(len(free), *posterior.values())
        except ValueError as exc:
            c.add("fit.posterior", t.get("posterior"), str(exc))
    if "samples" in t:
        for key in ("data", "compare", "posterior", "search", "seed", "profile", "criterion"):
            if key in t:
                c.add(f"fit.{key}", t[key], "no such key beside fit.samples: a population "
                      "fit fits the [model] alone, by least squares with Fisher intervals, "
                      "to each sample's own data")  # fmt: skip
        samples = read_samples(c, t["samples"], folder, problem, problem_section, observed,
                           the_model, covariates or ())  # fmt: skip
    else:
        data = read_data(c, t.get("data", MISSING), folder, problem, problem_section, observed,
                     the_model)  # fmt: skip
    if len(c.issues) > before:
        return None
    return Fit(
        data=data,
        free=tuple(free),
        bounds=bounds,
        profile=profile,
        compare=compare,
        criterion=criterion,
        search=search,
        seed=seed,
        cells=cells,
        rtol=rtol,
        method=method,
        report=report,
        samples=samples,
        pooling=pooling or {},
        covariates=covariates or (),
        posterior=posterior,
    )


def _compare(c: Checker, value) -> tuple[str, ...] | None:
    if value is MISSING:
        return ()
    if value == "all":
        return tuple(MODELS)
    if not isinstance(value, list) or not value:
        c.add(
            "fit.compare", value, f'expected "all" or a list of model names ({", ".join(MODELS)})'
        )
        return None
    names = [c.choice(f"fit.compare[{i}]", v, MODELS) for i, v in enumerate(value)]
    if None in names:
        return None
    return tuple(dict.fromkeys(names))


def _free(c: Checker, value, models) -> list[str] | None:
    want = 'a non-empty list of the parameters to fit, such as ["M", "k0"]'
    if value is MISSING or not isinstance(value, list) or not value:
        c.add("fit.free", value, f"expected {want}")
        return None
    names = []
    known = {}
    for m in models:
        for name in model_parameters(m):
            known.setdefault(name, m)
    for i, name in enumerate(value):
        key = f"fit.free[{i}]"
        if not isinstance(name, str):
            c.add(key, name, "expected a parameter's name")
        elif name in names:
            c.add(key, name, "given twice")
        elif name == "Lambda":
            c.add(key, name, "fit 'poisson' instead (Lambda = M nu/(1 - nu))")
        elif models and any(name not in model_parameters(m) for m in models):
            m = next(m for m in models if name not in model_parameters(m))
            c.add(key, name, f"not a parameter of the {m.name} model; its parameters are: "
                  + ", ".join(model_parameters(m)))  # fmt: skip
        else:
            names.append(name)
    return names if len(names) == len(value) else None


def _bounds(c: Checker, value, free) -> dict:
    if value is MISSING:
        return {}
    if not isinstance(value, dict):
        c.add("fit.bounds", value, 'expected a table of [lower, upper] pairs, e.g. { k0 = '
              '["1e-16 m^2", "1e-12 m^2"] }')  # fmt: skip
        return {}
    out = {}
    for name, pair in value.items():
        key = f"fit.bounds.{name}"
        if name not in free:
            c.add(key, pair, f"bounds of a parameter that is not free (free: {', '.join(free)})")
            continue
        if not isinstance(pair, list) or len(pair) != 2:
            c.add(key, pair, "expected [lower, upper] (inf or -inf for an open side)")
            continue
        unit = units.SI_UNITS[name] if name in MATERIAL_RANGES else "dimensionless"
        sides = []
        for side, v in zip(("lower", "upper"), pair, strict=True):
            if isinstance(v, float) and math.isinf(v):
                sides.append(None)
            else:
                sides.append(c.number(f"{key} ({side})", v, unit))
        out[name] = tuple(sides)
    return out


# --- writing -----------------------------------------------------------------------------------


def fit_table(spec: Fit, names: dict[str, str] | None = None) -> dict:
    """The [fit] section as a TOML-ready table, every default filled in, units explicit.

    ``names`` maps each data file (as in ``spec``) to the name written (relative to the
    folder of the file written); default the names as they are.
    """
    names = names or {}
    data = []
    for d in spec.data:
        file = names.get(d.file, d.file)
        if not d.own and d.observed is None:
            data.append(file)
            continue
        entry: dict[str, Any] = {"file": file}
        if d.observed is not None:
            entry["observed"] = d.observed
        if d.own:
            entry.update(problem_table(d.problem)[0])
        data.append(entry)
    bounds = {}
    for name, (lo, hi) in spec.bounds.items():
        unit = units.SI_UNITS[name] if name in MATERIAL_RANGES else "dimensionless"
        bounds[name] = [_bound(lo, -math.inf, unit), _bound(hi, math.inf, unit)]
    out: dict[str, Any] = {"data": data, "free": list(spec.free)}
    if bounds:
        out["bounds"] = bounds
    out["profile"] = spec.profile
    if spec.compare:
        out["compare"] = list(spec.compare)
    out["criterion"] = spec.criterion
    if spec.search is not None:
        out["search"] = spec.search
    if spec.seed is not None:
        out["seed"] = spec.seed
    out["method"] = spec.method
    out.update(cells=int(spec.cells), rtol=float(spec.rtol), report=spec.report)
    return out


def _bound(value, open_side: float, unit: str):
    if value is None:
        return open_side
    return float(value) if unit == "dimensionless" else with_unit(value, unit)


def relative_names(spec: Fit, folder: Path) -> dict[str, str] | None:
    """The data files' names relative to ``folder``, or None if one lies outside it (a run
    file reads data only from its own folder)."""
    out = {}
    base = Path(os.path.abspath(folder))
    for d in spec.data:
        path = Path(os.path.abspath(d.path if d.path is not None else d.file))
        try:
            out[d.file] = path.relative_to(base).as_posix()
        except ValueError:
            return None
    return out

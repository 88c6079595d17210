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

import csv
import dataclasses
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from poromech import units
from poromech.finite_volume import MAX_CELLS
from poromech.fitting import FIT_SOLVER, OBSERVABLES, Experiment, compare_models, fit
from poromech.fitting.parameters import MATERIAL_RANGES, model_parameters
from poromech.models import MODELS, model
from poromech.solving.options import ALIASES, METHODS, canonical

from .schema import MISSING, PROBLEM_KEYS, Checker, problem_table, with_unit
from .sections import read_problem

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
#: A sample's keys in ``[fit.samples.NAME]``: its data, its own material, its covariates'
#: levels (the names of ``fit.covariates``).
SAMPLE_KEYS = ("data", "L", "phi0", "area")
#: ``fit.posterior``'s keys and their defaults (:func:`poromech.sample_posterior`).
POSTERIOR_KEYS = {"walkers": 32, "steps": 2000, "seed": 0}
#: The keys of a data entry given as a table: its file, its measured column, its loading.
DATA_KEYS = ("file", "observed", *PROBLEM_KEYS)
CRITERIA = ("aic", "bic")
SEARCHES = ("multistart", "differential-evolution")
#: The largest data file read [bytes]: far more points than a fit can use (a few thousand
#: suffice), checked before the file is read.
MAX_DATA_BYTES = 50_000_000
#: The keys of a loading that exclude each other: an entry that gives one drops the other
#: from the [problem] it starts from.
EXCLUSIVE = {"load": "displacement", "displacement": "load", "flux": "pressure_drop"}
EXCLUSIVE["pressure_drop"] = "flux"


@dataclass(frozen=True)
class DataFile:
    """One data file of a fit: its name, the test's problem and what it measured.

    Attributes
    ----------
    file : str
        As written (in a run file: relative to its folder).
    problem : Consolidation, FluidDriven or Protocol
        The loading of the test: the [problem], or the entry's own.
    observed : str or None
        The measured column, where the file has several.
    own : bool
        Whether the entry gives its own loading (then written back as a table).
    path : Path
        Where it was read from (not compared).
    experiment : Experiment
        The data read (not compared).
    """

    file: str
    problem: Any
    observed: str | None = None
    own: bool = False
    path: Path = field(default=None, compare=False, repr=False)
    experiment: Experiment = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Sample:
    """One sample of a population fit (``[fit.samples.NAME]``): its tests, its material
    (the [material] with the sample's own thickness, porosity and area) and its covariates'
    levels."""

    name: str
    data: tuple[DataFile, ...]
    material: Any
    levels: dict = field(default_factory=dict)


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


def read_experiment(
    path: Path,
    problem,
    observed: str | None = None,
    name: str = "",
    choose: str = 'fit.observed = "NAME"',
    area: float | None = None,
) -> Experiment:
    """One test from a CSV file (:meth:`poromech.Experiment.from_csv`), its size checked
    before it is read; every failure a ValueError of one line naming the file.

    ``name`` is how the file is named in messages (default: ``path``); ``choose`` how the
    message for a file of several measured columns says to choose one; ``area`` the
    sample's cross-section, to read forces and flow rates.
    """
    shown = name or str(path)
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise ValueError(f"{shown}: no such file") from None
    except OSError as exc:
        raise ValueError(f"{shown}: cannot be read: {exc.strerror or exc}") from None
    if not path.is_file():
        raise ValueError(f"{shown}: not a file")
    if size > MAX_DATA_BYTES:
        raise ValueError(
            f"{shown}: {size} bytes, more than a fit reads ({MAX_DATA_BYTES} bytes; a few "
            "thousand points suffice)"
        )
    try:
        return Experiment.from_csv(path, problem, observed=observed, area=area)
    except UnicodeDecodeError:
        raise ValueError(f"{shown}: cannot be read: not UTF-8 text") from None
    except csv.Error as exc:
        raise ValueError(f"{shown}: not a CSV file: {exc}") from None
    except OSError as exc:
        raise ValueError(f"{shown}: cannot be read: {exc.strerror or exc}") from None
    except ValueError as exc:
        text = " ".join(str(exc).split()).replace("pass observed=NAME", f"give {choose}")
        raise ValueError(text if text.startswith(str(path)) else f"{shown}: {text}") from None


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
    covariates = _covariates(c, t.get("covariates", MISSING))
    pooling = _pooling(c, t.get("pooling", MISSING), free or ())
    posterior = _posterior(c, t.get("posterior", MISSING))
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
        samples = _samples(c, t["samples"], folder, problem, problem_section, observed,
                           the_model, covariates or ())  # fmt: skip
    else:
        data = _data(c, t.get("data", MISSING), folder, problem, problem_section, observed,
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


def _covariates(c: Checker, value) -> tuple[str, ...] | None:
    if value is MISSING:
        return ()
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        c.add("fit.covariates", value, 'expected a list of the samples\' keys, e.g. ["bath"]')
        return None
    return tuple(value)


def _pooling(c: Checker, value, free) -> dict | None:
    from poromech.fitting.population import POOLINGS

    if value is MISSING:
        return {}
    if isinstance(value, str):
        value = {name: value for name in free}
    if not isinstance(value, dict):
        c.add("fit.pooling", value, f"expected one of {', '.join(POOLINGS)} or a table of them")
        return None
    out = {}
    for name, kind in value.items():
        if name not in free:
            c.add(f"fit.pooling.{name}", kind, f"a free parameter ({', '.join(free)})")
            continue
        choice = c.choice(f"fit.pooling.{name}", kind, POOLINGS)
        if choice is not None:
            out[name] = choice
    return out


def _posterior(c: Checker, value) -> dict | None:
    if value is MISSING or value is False:
        return None
    if value is True:
        return dict(POSTERIOR_KEYS)
    if not isinstance(value, dict):
        c.add("fit.posterior", value, "expected true or a table of walkers, steps and seed")
        return None
    t = c.table("fit.posterior", value, tuple(POSTERIOR_KEYS))
    out = dict(POSTERIOR_KEYS)
    for key, lo in (("walkers", 4), ("steps", 20), ("seed", 0)):
        if key in t:
            out[key] = c.integer(f"fit.posterior.{key}", t[key], lo)
    return out


#: A samples table's header: a name and, in brackets or parentheses, its unit.
_HEADER = re.compile(r"^\s*(?P<name>[^\[(]+?)\s*(?:[\[(](?P<unit>[^\])]*)[\])])?\s*$")


def _sample_table(c, name, folder) -> dict | None:
    """``fit.samples = "samples.csv"``: a CSV table beside the run file, a row per sample: its
    name (column ``sample``), its data files (``data``, separated by ``;``), optionally its
    ``L``, ``phi0`` and ``area`` (units in the header, as ``L [mm]``) and its levels of the
    covariates (columns named after them). Returns the tables [fit.samples.NAME] would
    hold, or None after noting what is wrong."""
    name = c.inside("fit.samples", c.string("fit.samples", name, ".csv"))
    if name is None:
        return None
    path = folder / name
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        c.add("fit.samples", name, f"a readable UTF-8 CSV file beside the run file ({exc})")
        return None
    numbered = [(i, line) for i, line in enumerate(text.splitlines(), start=1) if line.strip()]
    try:
        dialect = csv.Sniffer().sniff(numbered[0][1], delimiters=",;\t")
    except (csv.Error, IndexError):
        dialect = csv.excel
    rows = list(csv.reader([line for _, line in numbered], dialect))
    if len(rows) < 2:
        c.add("fit.samples", name, "a header line and a row per sample")
        return None
    heads = [_HEADER.match(h) for h in rows[0]]
    keys = [(m["name"].strip(), (m["unit"] or "").strip()) if m else (h, "")
            for m, h in zip(heads, rows[0], strict=True)]  # fmt: skip
    names = [k for k, _ in keys]
    twice = sorted({k for k in names if names.count(k) > 1})
    if twice:
        c.add("fit.samples", name, f"each column once (given twice: {', '.join(twice)})")
        return None
    for need in ("sample", "data"):
        if need not in names:
            c.add("fit.samples", name, f"a column named {need!r} (found {', '.join(names)})")
            return None
    out = {}
    for (line, _), row in zip(numbered[1:], rows[1:], strict=True):
        where = f"fit.samples ({name}, line {line})"
        if len(row) != len(keys):
            quote = 'quote a cell that holds the delimiter: "a.csv;b.csv" in a ; table'
            c.add(where, row, f"{len(keys)} cells, as the header ({quote})")
            continue
        entry, sample = {}, None
        for (key, unit), cell in zip(keys, row, strict=True):
            cell = cell.strip()
            if key == "sample":
                sample = cell
            elif key == "data":
                entry["data"] = [f.strip() for f in cell.split(";") if f.strip()]
            elif not cell:  # an empty material cell: the run file's [material] value
                if key not in ("L", "phi0", "area"):
                    c.add(where, row, f"a level of {key} (an empty cell)")
            elif key in ("L", "phi0", "area"):
                shown = unit if unit not in ("", "-", "1") else ""
                entry[key] = f"{cell} {shown}" if shown else _number(cell)
            else:
                entry[key] = f"{cell} {unit}" if unit else cell
        if not sample:
            c.add(where, row, "the sample's name")
        elif sample in out:
            c.add(where, sample, "a name no other row has")
        else:
            out[sample] = entry
    return out


def _number(text: str):
    try:
        return float(text)
    except ValueError:
        return text  # (refused by the check of the key, naming it)


def _samples(c, value, folder, problem, problem_section, observed, the_model, covariates):
    """The samples of ``[fit.samples.NAME]`` tables (or of a CSV table of them,
    :func:`_sample_table`): their data read, materials checked."""
    if isinstance(value, str):
        value = _sample_table(c, value, folder)
        if value is None:
            return ()
    if not isinstance(value, dict) or not value:
        c.add("fit.samples", value, "expected a table of samples: [fit.samples.NAME] with data")
        return ()
    out = []
    base = None if the_model is None else the_model.material
    for name, entry in value.items():
        key = f"fit.samples.{name}"
        t = c.table(key, entry, (*SAMPLE_KEYS, *covariates))
        if not isinstance(entry, dict):
            c.add(key, entry, "expected a table with the sample's data")
            continue
        own = {}
        for k, unit in (("L", "m"), ("phi0", "dimensionless"), ("area", "m^2")):
            if k in t:
                own[k] = c.number(f"{key}.{k}", t[k], unit)
        levels = {}
        for k in covariates:
            if k not in t:
                c.add(f"{key}.{k}", MISSING, f"the sample's level of the covariate {k}")
            else:
                levels[k] = str(t[k])
        if base is None or None in own.values():
            continue
        try:
            material = base.replace(**own)
        except ValueError as exc:
            c.add(key, entry, str(exc))
            continue
        model = the_model.replace(material=material)
        data = _data(c, t.get("data", MISSING), folder, problem, problem_section, observed,
                     model, key=f"{key}.data")  # fmt: skip
        out.append(Sample(str(name), data, material, levels))
    return tuple(out)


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


def _data(c, value, folder, problem, problem_section, observed, the_model, key="fit.data"):
    want = 'a non-empty list of CSV files beside the run file, such as ["creep.csv"]'
    if not isinstance(value, list) or not value:
        c.add(key, value, f"expected {want}")
        return ()
    out = []
    head = key
    for i, entry in enumerate(value):
        key = f"{head}[{i}]"
        own = {}
        entry_observed = observed
        if isinstance(entry, dict):
            c.table(key, entry, DATA_KEYS)
            file = entry.get("file", MISSING)
            if file is MISSING:
                c.add(f"{key}.file", MISSING, "the data file's name")
                continue
            own = {k: entry[k] for k in PROBLEM_KEYS if k in entry}
            if "observed" in entry:
                entry_observed = c.choice(f"{key}.observed", entry["observed"], OBSERVABLES)
        else:
            file = entry
        name = c.inside(key, c.string(key, file, ".csv"))
        if name is None:
            continue
        test = problem
        if own:
            test = _own_problem(c, key, own, problem_section, the_model)
        if test is None:
            continue  # the problem's issues are noted already
        path = folder / name
        try:
            area = None if the_model is None else the_model.material.area
            experiment = read_experiment(path, test, entry_observed, name, area=area)
        except ValueError as exc:
            c.add(key, name, str(exc))
            continue
        out.append(DataFile(name, test, entry_observed, bool(own), path, experiment))
    return tuple(out)


def _own_problem(c, key, own, problem_section, the_model):
    """An entry's loading: the [problem]'s keys, those of the entry replacing them (all of
    them where the entry names another type of problem)."""
    merged = dict(problem_section) if isinstance(problem_section, dict) else {}
    flow = "pressure_drop" in merged or "flux" in merged
    kind = merged.get("type", "fluid-driven" if flow else "consolidation")
    if own.get("type", kind) != kind:
        merged = {}
    for k in own:
        merged.pop(EXCLUSIVE.get(k, ""), None)
    merged.update(own)
    sub = Checker()
    test = read_problem(sub, merged, the_model, True)
    for issue in sub.issues:
        name = issue.key.split(".", 1)[-1]
        where = f"{key}.{name}" if name in own else issue.key
        c.add(where, issue.value, issue.expected)
    return test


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

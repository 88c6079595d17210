"""A study: a checked run file, its resolved inputs, and running it.

:func:`load` reads a run file once and checks it whole into a :class:`Study`
(its case: material, model, problem, run settings and outputs, and an
optional :class:`~poromech.config.sweeps.Sweep`); :func:`dumps` writes the
resolved inputs back as TOML, every default filled in and every unit
explicit; :func:`execute` runs the study's case and writes its solution and
the resolved inputs beside each other.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from poromech import __version__
from poromech._files import replacing, replacing_all, write_text
from poromech.laws import ELASTICITY, PERMEABILITY, law_parameters, registered_name
from poromech.material import Material
from poromech.models import Model
from poromech.problems import Consolidation, FluidDriven
from poromech.results import Solution
from poromech.solver import SolverError, solve
from poromech.solving.options import ENGINE, resolve

from .fits import Fit, fit_table, read_fit, relative_names
from .schema import (
    FIRST_TIME,
    MISSING,
    SECTIONS,
    Checker,
    Issue,
    RunFileError,
    contained,
    problem_table,
    toml_key,
    toml_value,
    with_unit,
)
from .sections import (
    OutputTimes,
    _drainage_only,
    read_material,
    read_model,
    read_output,
    read_problem,
    read_protocol,
    read_run,
)
from .sweeps import Sweep, read_sweep


@dataclass(frozen=True)
class Study:
    """A checked run file: its case (everything one run needs) and its sweep.

    Attributes
    ----------
    material : Material
    model : Model or None
        None only in a file that has a [sweep] and no [model].
    problem : Consolidation or FluidDriven or None
        Constant loads are floats; histories are :class:`Ramp` or :class:`Table`.
        None only in a file that has a [sweep] and no [problem].
    t_end : float
        Final time [s].
    times : OutputTimes
    cells : int or None
        Finite-volume cells; None with ``method = "engine"``.
    rtol, atol : float or None
        Tolerances of the time integration (see :func:`poromech.solve`); None for the
        engine run to an accuracy ``tol``, which chooses them.
    method : {"engine", "finite-volume"}
        The method of :func:`poromech.solve`; the default, the engine, is every entry
        point's (:mod:`poromech.solving.options`). The settings are filled in with their
        defaults as the study is made; a setting the method does not take is a ValueError.
    tol : float or None
        For ``method = "engine"``: the accuracy asked (:mod:`poromech.solving.accuracy`), or
        None when ``rtol`` and ``atol`` (and ``nodes``) are given instead.
    nodes : int or None
        For ``method = "engine"`` with rtol and atol: the Chebyshev intervals (None:
        the engine's choice).
    netcdf, inputs : str
        File names of the solution and of the resolved inputs, relative to the
        output folder of :func:`execute` (or absolute).
    sweep : Sweep or None
        The [sweep] section, its points' defaults taken from the case.
    fit : Fit or None
        The [fit] section, its data read (run by :func:`execute_fit`).
    title : str
    source : str
        Where the study was read from (not compared).
    """

    material: Material
    model: Model | None
    problem: Consolidation | FluidDriven | None
    t_end: float
    times: OutputTimes = OutputTimes()
    cells: int | None = None
    rtol: float | None = None
    atol: float | None = None
    method: str | None = None
    tol: float | None = None
    nodes: int | None = None
    netcdf: str = "study.nc"
    inputs: str = "study.inputs.toml"
    sweep: Sweep | None = None
    fit: Fit | None = None
    title: str = ""
    source: str = field(default="", compare=False)

    def __post_init__(self):
        # the method and its settings by the rules of every entry point, defaults filled in
        given = {k: getattr(self, k) for k in ("cells", "rtol", "atol", "tol", "nodes")}
        settings = resolve(self.method, **given).settings()
        for key in ("method", *given):
            object.__setattr__(self, key, settings.get(key))

    def solve_options(self) -> dict[str, Any]:
        """The method and its settings, as keyword arguments of :func:`poromech.solve`
        (checked as the study was made, by :func:`poromech.solving.options.resolve`)."""
        keys = ("method", "tol", "cells", "rtol", "atol", "nodes")
        return {k: getattr(self, k) for k in keys if getattr(self, k) is not None}

    @property
    def t_eval(self) -> np.ndarray:
        """The output times [s]."""
        return self.times.resolve(self.t_end, self.problem)

    def replace(self, **changes) -> Study:
        """A copy with some settings changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    @property
    def has_case(self) -> bool:
        """Whether the file describes a single run (a model and a problem)."""
        return self.model is not None and self.problem is not None


# --- reading ---


Need = Literal["run", "sweep", "fit"] | None


def load(path: str | Path, *, need: Need = None) -> Study:
    """Read and check a run file.

    Parameters
    ----------
    path : str or Path
        A TOML run file (see :func:`~poromech.config.template`).
    need : {"run", "sweep", "fit"}, optional
        What the file must describe: ``"run"``, a single run ([model] and
        [problem]); ``"sweep"``, a [sweep]; ``"fit"``, a [fit] with its [problem]
        (and its [model], unless the [fit] compares models); by default a single
        run unless the file has a [sweep]. The data files of a [fit] are read from
        the file's folder.

    Returns
    -------
    Study

    Raises
    ------
    RunFileError
        Listing every mistake found, each by its dotted key, with the value and
        what was expected (also a TOML syntax error, or a file that cannot be read).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        issue = Issue("(file)", str(path), f"cannot be read: {reason}")
        raise RunFileError([issue], str(path)) from None
    return loads(text, source=str(path), stem=path.stem, need=need, folder=path.parent)


def loads(
    text: str,
    *,
    source: str = "",
    stem: str = "study",
    need: Need = None,
    folder: str | Path = ".",
) -> Study:
    """Check a run file given as text; see :func:`load`.

    ``stem`` names the default output files (``stem.nc``, ``stem.inputs.toml``);
    ``folder`` is where a [fit] finds its data files.
    """
    deep = "TOML whose arrays and tables nest at most a few hundred deep"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RunFileError([Issue("(syntax)", MISSING, f"valid TOML: {exc}")], source) from None
    except RecursionError:
        raise RunFileError([Issue("(syntax)", MISSING, deep)], source) from None
    try:
        return from_dict(data, source=source, stem=stem, need=need, folder=folder)
    except RecursionError:  # a value nested deeply enough to exhaust the checks' recursion
        raise RunFileError([Issue("(syntax)", MISSING, deep)], source) from None


def from_dict(
    data: dict,
    *,
    source: str = "",
    stem: str = "study",
    need: Need = None,
    folder: str | Path = ".",
) -> Study:
    """Check a run file given as a parsed TOML document; see :func:`load`."""
    c = Checker()
    c.table("", data, SECTIONS)
    title = data.get("title", "")
    if not isinstance(title, str):
        c.add("title", title, "expected a string")
        title = ""
    has_sweep = isinstance(data, dict) and "sweep" in data
    fit_section = data.get("fit", MISSING) if isinstance(data, dict) else MISSING
    required = need == "run" or (need is None and not has_sweep)
    why = " (the [sweep] alone is run by 'poromech sweep')" if has_sweep else ""
    model_required = required
    if need == "fit":  # the [model] gives the start, unless the [fit] compares models
        compares = isinstance(fit_section, dict) and "compare" in fit_section
        required, model_required, why = (
            True,
            not compares,
            " (the model whose parameters [fit] fits)",
        )
    material, given = read_material(c, data.get("material", MISSING))
    the_model = read_model(c, data.get("model", MISSING), material, model_required, why)
    problem_section = data.get("problem", MISSING)
    protocol = data.get("protocol", MISSING)
    if protocol is not MISSING and problem_section is MISSING:
        problem_section = {}
    problem = read_problem(
        c, problem_section, the_model, required, why, has_protocol=protocol is not MISSING
    )
    if isinstance(problem, _drainage_only):
        problem = read_protocol(c, protocol, problem)
    run = read_run(c, data.get("run", MISSING), material)
    out = read_output(c, data.get("output", MISSING), stem)
    the_sweep = None
    if has_sweep:
        sections = problem_section if isinstance(problem_section, dict) else {}
        the_sweep = read_sweep(c, data["sweep"], given, the_model, problem, sections)
    elif need == "sweep":
        c.add("sweep", MISSING, "a [sweep] table (see 'poromech sweep --help')")
    the_fit = None
    if fit_section is not MISSING:
        the_fit = read_fit(
            c,
            fit_section,
            folder=Path(folder),
            stem=stem,
            the_model=the_model,
            material=material,
            problem=problem,
            problem_section=problem_section,
        )
    elif need == "fit":
        c.add("fit", MISSING, "a [fit] table (see 'poromech fit --help')")
    if c.issues:
        raise RunFileError(c.issues, source)
    return Study(
        material=material,
        model=the_model,
        problem=problem,
        sweep=the_sweep,
        fit=the_fit,
        title=title,
        source=source,
        **run,
        **out,
    )


# --- writing ---


def _model_parts(m: Model) -> tuple[str, str, str]:
    names = []
    for law in (m.elasticity, m.permeability):
        name = registered_name(law)
        if name is None:
            raise ValueError(
                f"the law {law!r} is not one a run file can name; run files know the "
                f"elasticity laws {', '.join(ELASTICITY)} and the permeability laws "
                f"{', '.join(PERMEABILITY)}"
            )
        names.append(name)
    return names[0], names[1], m.kinematics


def to_dict(study: Study) -> dict:
    """The resolved inputs of a study's run as a TOML-ready dict: every default filled in, SI.

    The [sweep] is not part of them (they are the inputs of one run).

    Raises
    ------
    ValueError
        For a study without a case (no model or no problem), or one that a
        run file cannot write (see :func:`dumps`).
    """
    if not study.has_case:
        missing = "[model]" if study.model is None else "[problem]"
        raise ValueError(f"the study {study.source!r} has no single run: it has no {missing}")
    mat = study.material
    parts = _model_parts(study.model)
    prob, protocol = problem_table(study.problem)
    times = study.times
    if times.spacing == "list":
        times_value: Any = [with_unit(v, "s") for v in times.values]
    else:
        times_value = {"spacing": times.spacing, "count": times.count}
        if times.spacing == "log":
            first = FIRST_TIME * study.t_end if times.first is None else times.first
            times_value["first"] = with_unit(first, "s")
    return {
        "title": study.title,
        "material": {
            "phi0": float(mat.phi0),
            "M": with_unit(mat.M, "Pa"),
            "Lambda": with_unit(mat.Lambda, "Pa"),
            "k0": with_unit(mat.k0, "m^2"),
            "mu": with_unit(mat.mu, "Pa*s"),
            "L": with_unit(mat.L, "m"),
            **({"area": with_unit(mat.area, "m^2")} if mat.area is not None else {}),
        },
        "model": {
            "name": study.model.name,
            "elasticity": parts[0],
            "permeability": parts[1],
            "kinematics": parts[2],
            **law_parameters(study.model.elasticity),
            **law_parameters(study.model.permeability),
        },
        "problem": prob,
        **({"protocol": protocol} if protocol is not None else {}),
        "run": {"t_end": with_unit(study.t_end, "s"), "times": times_value, **_settings(study)},
        "output": {"netcdf": study.netcdf, "inputs": study.inputs},
    }


def _settings(study: Study) -> dict:
    """The [run] method and its settings, in the order of the template."""
    options = study.solve_options()
    out: dict[str, Any] = {"method": options["method"]}
    for key, kind in (("tol", float), ("cells", int), ("rtol", float), ("atol", float)):
        if key in options:
            out[key] = kind(options[key])
    if "nodes" in options:
        out["nodes"] = int(options["nodes"])
    return out


def dumps(study: Study, *, header: Sequence[str] | None = None, fit: dict | None = None) -> str:
    """The resolved inputs of a study as TOML text (read back by :func:`loads`).

    Every default is filled in and every value with a unit is written in SI
    units with the unit named, as the shortest decimal that reads back to
    the same float, so that the text re-loads to an equal :class:`Study`.

    ``header`` replaces the comment lines at the top (without their ``#``), and
    ``fit`` is a [fit] table to write (:func:`~poromech.config.fits.fit_table`); the
    resolved inputs of a run have no [fit], as they have no [sweep].

    Raises
    ------
    ValueError
        For a study whose laws or loads a run file cannot name (user-defined
        laws, loads given as Python functions).
    """
    data = to_dict(study)
    if fit is not None:
        data["fit"] = fit
    if header is None:
        header = [
            "Resolved inputs of a poromech run: every default filled in, every unit explicit",
            f"(SI). Written by poromech {__version__}"
            + (f" from {study.source}." if study.source else "."),
            "Run it again with `poromech run` on this file.",
        ]
    lines = [f"# {line}".rstrip() for line in header]
    lines += ["", f"title = {toml_value(data['title'])}"]
    comments = {
        ("material", "Lambda"): "Lame first parameter (from the Poisson ratio if that was given)",
        ("run", "times"): "output times",
    }
    for section in SECTIONS[1:]:
        if section not in data:
            continue
        if section == "protocol":
            for seg in data[section]:
                lines += ["", "[[protocol]]"]
                lines += [f"{toml_key(k)} = {toml_value(v)}" for k, v in seg.items()]
            continue
        lines += ["", f"[{section}]"]
        for key, value in data[section].items():
            line = f"{toml_key(key)} = {toml_value(value)}"
            comment = comments.get((section, key))
            lines.append(f"{line}  # {comment}" if comment else line)
    return "\n".join(lines) + "\n"


# --- running ----------------------------------------------------------------------------------


def execute(
    study: Study, out_dir: str | Path, *, progress: bool = False, force: bool = False
) -> Solution:
    """Run a study's case and write its solution and its resolved inputs into ``out_dir``.

    After the run succeeds, the solution of :func:`poromech.solve` is written to
    ``study.netcdf`` (NetCDF-4, see :meth:`Solution.to_netcdf`), with the
    resolved inputs (:func:`dumps`) stored as its attribute ``inputs``, and the
    resolved inputs to ``study.inputs``; after a failure, only the partial
    solution. Both names are relative to ``out_dir`` and stay inside it (the
    run file's checker refuses absolute names and '..'). Files that exist are
    not overwritten unless ``force``; the run file itself never is.

    Parameters
    ----------
    study : Study
        From :func:`load`.
    out_dir : str or Path
        Folder for the files (created if missing).
    progress : bool
        Show a progress bar on the terminal.
    force : bool
        Overwrite outputs that exist already.

    Returns
    -------
    Solution
        The same as ``poromech.solve(study.model, study.problem, study.t_end,
        study.t_eval, **study.solve_options())``: the method and its settings (with
        the engine to ``tol``, the error estimate included).

    Raises
    ------
    ValueError
        For a study without a case (a file with a [sweep] and no [model] or
        [problem]), an output that exists already (without ``force``) or that
        is the run file itself, before anything is computed or written.
    SolverError
        If the integration fails; what was computed until then is written to
        the NetCDF name with the suffix ``.partial.nc`` first.
    OSError
        If the files cannot be written.
    """
    out_dir = Path(out_dir)
    text = dumps(study)
    netcdf = contained(out_dir, study.netcdf, "output.netcdf")
    inputs = contained(out_dir, study.inputs, "output.inputs")
    outputs = (netcdf, inputs, partial_path(netcdf))
    source = Path(study.source).resolve() if study.source else None
    for path in outputs:
        if source is not None and path.resolve() == source:
            raise ValueError(f"{str(path)!r} is the run file itself: choose another [output] name")
        if path.exists() and not force:
            raise ValueError(f"{str(path)!r} exists already; give --force to overwrite it")
    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        options = study.solve_options()
        solution = solve(
            study.model, study.problem, study.t_end, study.t_eval, progress=progress, **options
        )
    except SolverError as exc:
        if exc.partial is not None and exc.partial.t.size:
            _write(exc.partial, partial_path(netcdf), text, study.inputs)
        raise
    except KeyboardInterrupt as exc:  # Ctrl-C: what was computed is written, as for a failure
        partial = getattr(exc, "partial", None)
        if partial is not None and partial.t.size:
            _write(partial, partial_path(netcdf), text, study.inputs)
            exc.add_note(f"wrote the partial solution to {partial_path(netcdf)}")
        raise
    _write(solution, netcdf, text, study.inputs)
    write_text(inputs, text)
    return solution


def partial_path(netcdf: Path) -> Path:
    """Where :func:`execute` writes the partial solution of a failed run."""
    return netcdf.with_suffix(".partial.nc")


def _write(solution: Solution, path: Path, text: str, inputs: str) -> None:
    ds = solution.to_xarray()
    ds.attrs["inputs"] = text
    ds.attrs["inputs_file"] = inputs
    with replacing(path) as temp:
        ds.to_netcdf(temp, engine="h5netcdf")


# --- fitting ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class FitRun:
    """What :func:`execute_fit` did.

    Attributes
    ----------
    result : FitResult or PopulationFit
        The fit (with ``comparison``, the preferred model's; with samples, the population's).
    comparison : ModelComparison or None
        The ranking, when the [fit] compares models.
    files : dict
        ``"markdown"``, ``"html"``, ``"fitted"`` (or ``"population"``, ``"population_html"``),
        and with a posterior ``"posterior"``, ``"posterior_nc"`` -> the Path written.
    posterior : Posterior or None
        With ``fit.posterior``: the posterior sampled from the fit.
    """

    result: Any
    comparison: Any
    files: dict
    posterior: Any = None


def fit_outputs(study: Study, out_dir: str | Path) -> dict[str, Path]:
    """The files :func:`execute_fit` writes in ``out_dir``, REPORT being the [fit]'s
    ``report``: ``REPORT.fit.md``, ``REPORT.fit.html`` and ``REPORT.fitted.toml``, or for a
    population ``REPORT.population.md`` and ``.html``; with a posterior also
    ``REPORT.posterior.md`` and ``REPORT.posterior.nc``."""
    stem, out_dir = study.fit.report, Path(out_dir)
    if study.fit.samples:
        names = {"population": ".population.md", "population_html": ".population.html"}
    else:
        names = {"markdown": ".fit.md", "html": ".fit.html", "fitted": ".fitted.toml"}
    if study.fit.posterior is not None:
        names.update(posterior=".posterior.md", posterior_nc=".posterior.nc")
    return {k: contained(out_dir, f"{stem}{v}", "fit.report") for k, v in names.items()}


def execute_fit(study: Study, out_dir: str | Path, *, force: bool = False) -> FitRun:
    """Run a study's [fit] and write its report and the fitted run file into ``out_dir``.

    The model of [model] (and, with ``compare``, the others, ranked) is fitted to the
    data by :func:`poromech.fit` (:func:`poromech.compare_models`), from the values of
    [material] and [model]. After the fit, and only then, three files are written (see
    :func:`fit_outputs`): the report as markdown and as a self-contained HTML page with
    the figure (:mod:`poromech.display.fit_documents`), and the resolved inputs at the fitted
    values, a run file of the preferred model that ``poromech run`` runs at the data's
    times and whose [fit] fits again from there (left out when the data lie outside
    ``out_dir``, where a run file cannot name them).

    Parameters
    ----------
    study : Study
        From :func:`load` with a [fit] (``need="fit"``), or built with a
        :class:`~poromech.config.fits.Fit`.
    out_dir : str or Path
        Folder for the files (created if missing).
    force : bool
        Overwrite outputs that exist already; the run file and the data never are.

    Returns
    -------
    FitRun

    Raises
    ------
    ValueError
        For a study without a [fit], an output that exists already (without
        ``force``) or that is the run file or a data file, before anything is fitted;
        as :func:`poromech.fit` raises.
    OSError
        If the folder or the files cannot be written.
    KeyboardInterrupt
        On Ctrl-C, with a note that nothing was written.
    """
    spec = study.fit
    if spec is None:
        raise ValueError(f"the study {study.source!r} has no [fit]")
    out_dir = Path(out_dir)
    files = fit_outputs(study, out_dir)
    every = (*spec.data, *(d for sample in spec.samples for d in sample.data))
    kept = {Path(d.path).resolve(): "a data file" for d in every if d.path is not None}
    if study.source:
        kept[Path(study.source).resolve()] = "the run file"
    for path in files.values():
        what = kept.get(path.resolve())
        if what is not None:
            raise ValueError(f"{str(path)!r} is {what}: choose another [fit] report name")
    for path in files.values():
        if path.exists() and not force:
            raise ValueError(f"{str(path)!r} exists already; give --force to overwrite it")
    made = [p for p in (out_dir, *out_dir.parents) if not p.exists()]  # the leaf first
    out_dir.mkdir(parents=True, exist_ok=True)  # (an unwritable folder fails before the fit)
    posterior = None
    try:  # (the documents are made inside too: an interrupt there leaves nothing either)
        result, ranking = spec.run(study.model, study.material)
        if spec.posterior is not None:
            from poromech.fitting.posterior import sample_posterior

            posterior = sample_posterior(
                result.model, result.experiments, result.free, start=result,
                solver=spec.solver, **spec.posterior,
            )  # fmt: skip
        documents = _documents(study, spec, result, ranking, posterior, files, out_dir)
    except BaseException as exc:
        for folder in made:  # nothing was written: no folder is left behind either
            folder.rmdir()
        if isinstance(exc, KeyboardInterrupt):
            exc.add_note("the fit stopped before it ended; nothing was written")
        raise
    # all together: none is renamed onto its name before all are whole
    with replacing_all([files[k] for k in documents]) as temps:
        for temp, document in zip(temps, documents.values(), strict=True):
            if isinstance(document, str):
                temp.write_text(document, encoding="utf-8")
            else:  # the posterior's draws, as ArviZ writes them (NetCDF)
                document.to_arviz().to_netcdf(str(temp), engine="h5netcdf")
    return FitRun(result, ranking, files, posterior)


def _documents(study, spec, result, ranking, posterior, files, out_dir) -> dict:
    """What :func:`execute_fit` writes, by the keys of :func:`fit_outputs`: the texts, and the
    posterior itself for its NetCDF file."""
    from poromech.display.fit_documents import (
        html_document,
        markdown_document,
        population_html,
        population_markdown,
    )

    data = spec.data or [d for sample in spec.samples for d in sample.data]
    notes = [f"data: {', '.join(d.file for d in data)}"]
    if study.source:
        notes.insert(0, f"run file: {study.source}")
    if spec.samples:
        documents = {
            "population": population_markdown(result, notes=notes),
            "population_html": population_html(result, notes=notes),
        }
    else:
        text = fitted_text(study, result, out_dir)
        notes.append(f"the fitted run file: {files['fitted'].name}")
        documents = {
            "markdown": markdown_document(result, ranking, notes=notes),
            "html": html_document(result, ranking, notes=notes),
            "fitted": text,
        }
    if posterior is not None:
        documents["posterior"] = posterior.report() + "\n"
        documents["posterior_nc"] = posterior
    return documents


def fitted_text(study: Study, result, out_dir: str | Path) -> str:
    """The resolved inputs at a fit's values, as a run file written into ``out_dir``.

    The material and the model are the fit's (the preferred model's), [run] runs to the
    data's last time at their times (a file of steady tests keeps the study's), and the
    [fit], its data named from ``out_dir``, fits again from the fitted values.
    """
    from poromech.fitting.report import format_interval, format_value, unit_of
    from poromech.solver import MAX_OUTPUT_TIMES

    spec = study.fit
    stem = spec.report
    changes: dict[str, Any] = {
        "material": result.material,
        "model": result.model,
        "sweep": None,
        "fit": None,
        "netcdf": f"{stem}.fitted.nc",
        "inputs": f"{stem}.fitted.inputs.toml",
    }
    # the method and the settings the fit's forward runs used (engine: its nodes chosen to
    # rtol; finite volumes: their cells), so that a run of the file is what the fit saw
    solver = getattr(result, "solver", None) or {}
    if "method" in solver:
        own = ("rtol", "atol", "nodes") if solver["method"] == ENGINE else ("cells", "rtol", "atol")
        changes["method"] = solver["method"]
        changes["tol"] = None
        changes.update(
            {k: solver.get(k) if k in own else None for k in ("cells", "rtol", "atol", "nodes")}
        )
    times = [e.t for e in spec.experiments if e.t is not None]
    if times:
        t = np.unique(np.concatenate(times))
        changes["t_end"] = float(t[-1])
        if t.size <= MAX_OUTPUT_TIMES:
            changes["times"] = OutputTimes("list", t.size, None, tuple(float(v) for v in t))
        else:
            changes["times"] = OutputTimes()
    fitted = study.replace(**changes)
    names = relative_names(spec, out_dir)

    def value(name, v):
        unit = unit_of(result, name)
        return f"{name} = {format_value(v)}{' ' + unit if unit else ''}"

    fitted_values = "; ".join(
        f"{value(n, result.params[n])} in "
        f"{format_interval(result.ci95[n][0], result.params[n], result.ci95[n][1])}"
        for n in result.free
    )
    header = [
        f"Fitted inputs of poromech {__version__}: the {result.model.name} model at the "
        "fitted values, every default",
        "filled in, every unit explicit (SI)"
        + (f"; fitted to the data of {study.source}." if study.source else "."),
        f"Fitted, with 95% intervals ({result.ci_method}): {fitted_values}.",
        "Started from: " + ", ".join(value(n, v) for n, v in result.init.items()) + ".",
    ]
    header += [f"Warning: {w}" for w in result.warnings]
    header.append("`poromech run` on this file runs the fitted model at the data's times;")
    if names is None:
        header.append("the data lie outside this folder, so there is no [fit] to fit again.")
        return dumps(fitted, header=header)
    header.append("`poromech fit` on it fits again, from the fitted values.")
    again = spec.replace(report=f"{stem}.fitted")
    return dumps(fitted, header=header, fit=fit_table(again, names))

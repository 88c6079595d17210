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
from poromech._files import replacing, write_text
from poromech.laws import ELASTICITY, PERMEABILITY, law_parameters, registered_name
from poromech.material import Material
from poromech.models import Model
from poromech.problems import RADIAL_PROBLEMS, Consolidation, FluidDriven
from poromech.problems.filling import Filling
from poromech.results import Solution
from poromech.solver import SolverError, solve
from poromech.solving.options import resolve

from .fits import Fit, read_fit
from .radial import RADIAL_RUN_KEYS, radial_table  # noqa: E402
from .schema import (
    FIRST_TIME,
    MISSING,
    SECTIONS,
    SOIL_PROBLEMS,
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
from .soils import (
    OedometerSection,
    SoilSection,
    filling_table,
    oedometer_table,
    read_soil,
    soil_table,
    surcharge_table,
)
from .sweeps import Sweep, read_sweep

#: The [run] settings a filling takes (:func:`poromech.solve` on its collocation), and all.
FILLING_RUN_KEYS = ("nodes", "rtol", "atol")
RUN_SETTINGS = ("method", "tol", "cells", "nodes", "rtol", "atol")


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
        The [fit] section, its data read (run by :func:`~poromech.config.fit_run.execute_fit`).
    title : str
    soil : SoilSection or None
        The [soil] section (:mod:`~poromech.config.soils`), whose model is ``model``.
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
    soil: SoilSection | None = None
    source: str = field(default="", compare=False)

    def __post_init__(self):
        if isinstance(self.problem, RADIAL_PROBLEMS):  # (a collocation, or finite volumes)
            if self.tol is not None:
                raise ValueError(
                    f"tol = {self.tol!r}: a radial body takes {', '.join(RADIAL_RUN_KEYS)}"
                )
            if self.method == "engine":  # (the collocation: the default, written as none)
                object.__setattr__(self, "method", None)
            return
        if isinstance(self.problem, Filling):  # (its own collocation: nodes, rtol, atol)
            return
        # the method and its settings by the rules of every entry point, defaults filled in
        given = {k: getattr(self, k) for k in ("cells", "rtol", "atol", "tol", "nodes")}
        settings = resolve(self.method, **given).settings()
        for key in ("method", *given):
            object.__setattr__(self, key, settings.get(key))

    def solve_options(self) -> dict[str, Any]:
        """The method and its settings, as keyword arguments of :func:`poromech.solve`
        (checked as the study was made, by :func:`poromech.solving.options.resolve`)."""
        keys = ("method", "tol", "cells", "rtol", "atol", "nodes")
        if isinstance(self.problem, Filling):
            keys = FILLING_RUN_KEYS
        elif isinstance(self.problem, RADIAL_PROBLEMS):
            keys = RADIAL_RUN_KEYS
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
    soil = None
    if isinstance(data, dict) and "soil" in data:
        for section in ("material", "model"):
            if section in data:
                c.add(section, data[section], "no table: the [soil] makes the material and model")
        soil = read_soil(c, data["soil"])
        material = None if soil is None else soil.model.material
        the_model, given = (None if soil is None else soil.model), {}
    else:
        material, given = read_material(c, data.get("material", MISSING))
        the_model = read_model(c, data.get("model", MISSING), material, model_required, why)
    problem_section = data.get("problem", MISSING)
    protocol = data.get("protocol", MISSING)
    if soil is not None or (isinstance(data, dict) and "soil" in data):
        if protocol is not MISSING:
            c.add(
                "protocol",
                protocol,
                'no [[protocol]] with a [soil]: a [problem] type = "surcharge"',
            )
            protocol = MISSING
        kind = problem_section.get("type") if isinstance(problem_section, dict) else None
        if not (isinstance(kind, str) and kind in SOIL_PROBLEMS) and problem_section is not MISSING:
            c.add("problem.type", kind if kind is not None else MISSING,
                  '"surcharge" (the [soil]\'s loading from its stress to final), "filling" '
                  '(its material deposited at a rate) or "oedometer" (a test of it in '
                  "stages)")  # fmt: skip
    if protocol is not MISSING and problem_section is MISSING:
        problem_section = {}
    problem = read_problem(
        c, problem_section, the_model, required, why, has_protocol=protocol is not MISSING,
        soil=soil,
    )  # fmt: skip
    if isinstance(problem, _drainage_only):
        problem = read_protocol(c, protocol, problem)
    run = read_run(c, data.get("run", MISSING), material)
    if isinstance(problem, Filling):
        raw = data.get("run") if isinstance(data.get("run"), dict) else {}
        for key in ("method", "tol", "cells"):
            if key in raw:
                c.add(
                    f"run.{key}",
                    raw[key],
                    "no value with a filling: it runs on its own collocation of the growing "
                    f"layer, which takes {', '.join(FILLING_RUN_KEYS)}",
                )
        # (the defaults of the other methods do not apply: only what was given)
        run = run | {k: (raw.get(k) if k in FILLING_RUN_KEYS else None) for k in RUN_SETTINGS}
    if isinstance(problem, RADIAL_PROBLEMS):
        raw = data.get("run") if isinstance(data.get("run"), dict) else {}
        if "tol" in raw:
            c.add("run.tol", raw["tol"], "no value with a radial body: it takes "
                  f"{', '.join(RADIAL_RUN_KEYS)} (a collocation, or finite volumes)")  # fmt: skip
        # (the defaults of the slab's methods do not apply: only what was given)
        run = run | {k: (raw.get(k) if k in RADIAL_RUN_KEYS else None) for k in RUN_SETTINGS}
        if run.get("method") == "engine":
            run["method"] = None
    if isinstance(problem, OedometerSection):
        raw = data.get("run") if isinstance(data.get("run"), dict) else {}
        for key in ("t_end", "times"):
            if key in raw:
                c.add(
                    f"run.{key}",
                    raw[key],
                    "no value with an oedometer test: its stages' durations end it, and each "
                    "stage has [problem] points outputs in log time",
                )
        run["t_end"] = problem.duration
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
        soil=soil,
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
    if study.soil is not None:
        table = (
            filling_table if isinstance(study.problem, Filling)
            else oedometer_table if isinstance(study.problem, OedometerSection)
            else surcharge_table
        )  # fmt: skip
        prob, protocol = table(study.problem), None
    else:
        parts = _model_parts(study.model)
        if isinstance(study.problem, RADIAL_PROBLEMS):
            prob, protocol = radial_table(study.problem), None
        else:
            prob, protocol = problem_table(study.problem)
    times = study.times
    if times.spacing == "list":
        times_value: Any = [with_unit(v, "s") for v in times.values]
    else:
        times_value = {"spacing": times.spacing, "count": times.count}
        if times.spacing == "log":
            first = FIRST_TIME * study.t_end if times.first is None else times.first
            times_value["first"] = with_unit(first, "s")
    if study.soil is not None:
        case = {"soil": soil_table(study.soil)}
    else:
        case = {
            "material": _material_table(mat),
            "model": {
                "name": study.model.name,
                "elasticity": parts[0],
                "permeability": parts[1],
                "kinematics": parts[2],
                **law_parameters(study.model.elasticity),
                **law_parameters(study.model.permeability),
            },
        }
    return {
        "title": study.title,
        **case,
        "problem": prob,
        **({"protocol": protocol} if protocol is not None else {}),
        "run": (
            _settings(study)
            if isinstance(study.problem, OedometerSection)
            else {"t_end": with_unit(study.t_end, "s"), "times": times_value, **_settings(study)}
        ),  # fmt: skip
        "output": {"netcdf": study.netcdf, "inputs": study.inputs},
    }


def _material_table(mat) -> dict:
    return {
        "phi0": float(mat.phi0),
        "M": with_unit(mat.M, "Pa"),
        "Lambda": with_unit(mat.Lambda, "Pa"),
        "k0": with_unit(mat.k0, "m^2"),
        "mu": with_unit(mat.mu, "Pa*s"),
        "L": with_unit(mat.L, "m"),
        **({"area": with_unit(mat.area, "m^2")} if mat.area is not None else {}),
    }


def _settings(study: Study) -> dict:
    """The [run] method and its settings, in the order of the template."""
    options = study.solve_options()
    out: dict[str, Any] = {"method": options["method"]} if "method" in options else {}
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
    if isinstance(study.problem, OedometerSection):  # (stage by stage, from rest)
        run = study.problem.run(study.soil, study.solve_options())
        _write(run, netcdf, text, study.inputs)
        write_text(inputs, text)
        return run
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

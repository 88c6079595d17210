"""Run files: a study described in TOML, checked whole, run, and recorded.

A run file names the material (values with units as strings, ``"10 kPa"``),
the model (one of the paper's five by name, or its parts), the problem and
its loading history, the run settings and the output files.
:func:`template` returns a commented example of every section (the text that
``poromech init`` writes). :func:`load` reads and checks a file and returns a
:class:`Study`; every mistake in it is reported at once, by its dotted key, in
one :class:`RunFileError`. :func:`execute` runs a study and writes the
solution (NetCDF) and a copy of the resolved inputs, every default filled in
and every unit explicit, beside it, so that each result says how it was made.

The file's sections and keys::

    title = "..."                       optional
    [material]  phi0, M, Lambda | poisson, k0, mu, L
    [model]     name | elasticity, permeability, kinematics (and a name label)
    [problem]   type = "consolidation" | "fluid-driven", load,
                pressure_drop | flux
    [run]       t_end, times, cells, rtol, atol
    [output]    netcdf, inputs

A load is a constant (a number in SI units or a string with units), a ramp
``{type = "ramp", start, end, duration}`` or a piecewise-linear table
``{type = "table", points = [[t0, v0], [t1, v1], ...]}`` starting at t = 0;
both are held at their last value afterwards.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, NamedTuple

import numpy as np

from poromech import __version__, units
from poromech.grid import DEFAULT_CELLS
from poromech.laws import ELASTICITY, PERMEABILITY, law_name
from poromech.material import Material
from poromech.models import MODELS, Model, model, model_from_parts
from poromech.problems import Consolidation, FluidDriven, Ramp, Table
from poromech.results import Solution
from poromech.solver import DEFAULT_ATOL, DEFAULT_RTOL, SolverError, boundary_data, solve

#: Default output times: t = 0 and this many log-spaced times from FIRST_TIME t_end to t_end.
DEFAULT_TIMES = 200
FIRST_TIME = 1e-4

SECTIONS = ("title", "material", "model", "problem", "run", "output")
MATERIAL_KEYS = ("phi0", "M", "Lambda", "poisson", "k0", "mu", "L")
MODEL_KEYS = ("name", "elasticity", "permeability", "kinematics")
PROBLEM_KEYS = ("type", "load", "pressure_drop", "flux")
RUN_KEYS = ("t_end", "times", "cells", "rtol", "atol")
OUTPUT_KEYS = ("netcdf", "inputs")

KINEMATICS = ("exact", "linear")


@dataclass(frozen=True)
class OutputTimes:
    """The output times of a run.

    ``spacing = "log"``: t = 0 and ``count`` log-spaced times from ``first``
    to t_end; ``"linear"``: ``count`` equally spaced times from 0 to t_end;
    ``"list"``: the given ``values``.
    """

    spacing: Literal["log", "linear", "list"] = "log"
    count: int = DEFAULT_TIMES
    first: float | None = None
    values: tuple[float, ...] = ()

    def resolve(self, t_end: float) -> np.ndarray:
        """The times [s] for a run to ``t_end``."""
        if self.spacing == "list":
            return np.array(self.values, dtype=float)
        if self.spacing == "linear":
            return np.linspace(0.0, t_end, self.count)
        first = FIRST_TIME * t_end if self.first is None else self.first
        return np.concatenate([[0.0], np.geomspace(first, t_end, self.count)])


@dataclass(frozen=True)
class Study:
    """A checked run file: everything one run needs.

    Attributes
    ----------
    material : Material
    model : Model
    problem : Consolidation or FluidDriven
        Constant loads are floats; histories are :class:`Ramp` or :class:`Table`.
    t_end : float
        Final time [s].
    times : OutputTimes
    cells : int
    rtol, atol : float
        Tolerances of the time integration (see :func:`poromech.solve`).
    netcdf, inputs : str
        File names of the solution and of the resolved inputs, relative to the
        output folder of :func:`execute` (or absolute).
    title : str
    source : str
        Where the study was read from (not compared).
    """

    material: Material
    model: Model
    problem: Consolidation | FluidDriven
    t_end: float
    times: OutputTimes = OutputTimes()
    cells: int = DEFAULT_CELLS
    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL
    netcdf: str = "study.nc"
    inputs: str = "study.inputs.toml"
    title: str = ""
    source: str = field(default="", compare=False)

    @property
    def t_eval(self) -> np.ndarray:
        """The output times [s]."""
        return self.times.resolve(self.t_end)

    def replace(self, **changes) -> Study:
        """A copy with some settings changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)


# --- errors -----------------------------------------------------------------------------------


class Issue(NamedTuple):
    """One mistake in a run file: its dotted key, the value found and what was expected."""

    key: str
    value: Any
    expected: str

    def __str__(self) -> str:
        if self.value is _MISSING:
            return f"{self.key}: missing; expected {self.expected}"
        return f"{self.key} = {_show(self.value)}: {self.expected}"


class RunFileError(ValueError):
    """A run file that cannot be run; ``errors`` lists every mistake found.

    Attributes
    ----------
    errors : list of Issue
        Each with ``key`` (dotted, e.g. ``"material.L"``), ``value`` and ``expected``.
    source : str
        The file.
    """

    def __init__(self, errors: list[Issue], source: str = ""):
        self.errors = list(errors)
        self.source = source
        where = f"{source}: " if source else ""
        n = len(self.errors)
        head = f"{where}{n} error{'s' if n != 1 else ''} in the run file"
        super().__init__(head + ":\n" + "\n".join(f"  {e}" for e in self.errors))


class _Missing:
    def __repr__(self) -> str:
        return "<missing>"


_MISSING = _Missing()


def _show(value: Any, limit: int = 60) -> str:
    text = _toml_value(value) if _is_tomlable(value) else repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class _Checker:
    """Collects issues while reading the sections."""

    def __init__(self):
        self.issues: list[Issue] = []

    def add(self, key: str, value: Any, expected: str) -> None:
        self.issues.append(Issue(key, value, expected))

    def table(self, key: str, value: Any, allowed: tuple[str, ...]) -> dict:
        """A TOML table with only ``allowed`` keys (unknown ones are reported)."""
        if value is _MISSING:
            return {}
        if not isinstance(value, dict):
            self.add(key, value, "expected a table")
            return {}
        for k, v in value.items():
            if k not in allowed:
                close = difflib.get_close_matches(k, allowed, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                self.add(
                    f"{key}.{k}" if key else k,
                    v,
                    f"unknown key; expected one of {', '.join(allowed)}{hint}",
                )
        return value

    def number(self, key: str, value: Any, unit: str, rule: str = "", test=None):
        """A finite number (SI) or a string with units; None after an issue."""
        want = units.expected(unit) + (f" {rule}" if rule else "")
        if unit == "dimensionless":
            form = f"a number{' ' + rule if rule else ''}"
        else:
            form = (
                f"{want} (a number in SI units or a string with units such as "
                f"{json.dumps(units.EXAMPLES[unit])})"
            )
        if isinstance(value, bool) or not isinstance(value, int | float | str):
            self.add(key, value, f"expected {form}")
            return None
        try:
            number = units.to_si(key, value, unit)
        except units.UnitsError as exc:
            self.add(key, value, f"wrong units: expected {want}, got {exc.got}")
            return None
        except ValueError:
            self.add(key, value, f"expected {form}")
            return None
        if not math.isfinite(number) or (test is not None and not test(number)):
            self.add(key, value, f"expected {form}")
            return None
        return float(number)

    def choice(self, key: str, value: Any, choices) -> str | None:
        choices = tuple(choices)
        if not isinstance(value, str) or value not in choices:
            close = []
            if isinstance(value, str):
                close = [c for c in choices if c.lower() == value.lower()]
                close = close or difflib.get_close_matches(value, choices, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            self.add(key, value, f"expected one of {', '.join(choices)}{hint}")
            return None
        return value

    def integer(self, key: str, value: Any, lo: int) -> int | None:
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            self.add(key, value, f"expected an integer >= {lo}")
            return None
        return value

    def string(self, key: str, value: Any, suffix: str = "") -> str | None:
        if not isinstance(value, str) or not value.strip() or not value.endswith(suffix):
            extra = f" ending in {suffix!r}" if suffix else ""
            self.add(key, value, f"expected a non-empty file name{extra}")
            return None
        return value


# --- reading ----------------------------------------------------------------------------------


def load(path: str | Path) -> Study:
    """Read and check a run file.

    Parameters
    ----------
    path : str or Path
        A TOML run file (see :func:`template`).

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
    return loads(text, source=str(path), stem=path.stem)


def loads(text: str, *, source: str = "", stem: str = "study") -> Study:
    """Check a run file given as text; see :func:`load`.

    ``stem`` names the default output files (``stem.nc``, ``stem.inputs.toml``).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RunFileError([Issue("(syntax)", _MISSING, f"valid TOML: {exc}")], source) from None
    return from_dict(data, source=source, stem=stem)


def from_dict(data: dict, *, source: str = "", stem: str = "study") -> Study:
    """Check a run file given as a parsed TOML document; see :func:`load`."""
    c = _Checker()
    c.table("", data, SECTIONS)
    title = data.get("title", "")
    if not isinstance(title, str):
        c.add("title", title, "expected a string")
        title = ""
    material = _read_material(c, data.get("material", _MISSING))
    the_model = _read_model(c, data.get("model", _MISSING), material)
    problem = _read_problem(c, data.get("problem", _MISSING), the_model)
    run = _read_run(c, data.get("run", _MISSING), material)
    out = _read_output(c, data.get("output", _MISSING), stem)
    if c.issues:
        raise RunFileError(c.issues, source)
    return Study(
        material=material,
        model=the_model,
        problem=problem,
        title=title,
        source=source,
        **run,
        **out,
    )


def _read_material(c: _Checker, section: Any) -> Material | None:
    t = c.table("material", section, MATERIAL_KEYS)
    before = len(c.issues)
    values: dict[str, float | None] = {}
    rules = {
        "phi0": ("in (0, 1)", lambda v: 0 < v < 1),
        "M": ("> 0", lambda v: v > 0),
        "k0": ("> 0", lambda v: v > 0),
        "mu": ("> 0", lambda v: v > 0),
        "L": ("> 0", lambda v: v > 0),
        "poisson": ("in (-1, 1/2)", lambda v: -1 < v < 0.5),
        "Lambda": ("", None),
    }
    for name, (rule, test) in rules.items():
        if name in t:
            values[name] = c.number(f"material.{name}", t[name], units.SI_UNITS[name], rule, test)
    if "Lambda" in t and "poisson" in t:
        c.add(
            "material.poisson", t["poisson"], "give material.Lambda or material.poisson, not both"
        )
    if len(c.issues) > before:
        return None
    try:
        return Material(**values)
    except ValueError as exc:
        key = "material.Lambda" if "Lambda" in str(exc) else "material"
        c.add(key, t.get("Lambda", section) if key.endswith("Lambda") else section, str(exc))
        return None


def _read_model(c: _Checker, section: Any, material: Material | None) -> Model | None:
    t = c.table("model", section, MODEL_KEYS)
    if section is _MISSING:
        c.add("model", _MISSING, "a [model] table with a name (" + ", ".join(MODELS) + ")")
        return None
    before = len(c.issues)
    parts_given = [k for k in ("elasticity", "permeability", "kinematics") if k in t]
    name = t.get("name")
    if name is not None and not isinstance(name, str):
        c.add("model.name", name, "expected a string")
        name = None
    if not parts_given:
        if "name" not in t:
            c.add("model.name", _MISSING, "one of " + ", ".join(MODELS) + " (or the model's parts)")
            return None
        if name is None or c.choice("model.name", name, MODELS) is None:
            return None
        return model(name, material=material) if material is not None else None
    defaults = MODELS.get(name or "", MODELS["nonlinear-kKC"]).parts
    chosen = []
    for key, choices, default in zip(
        ("elasticity", "permeability", "kinematics"),
        (ELASTICITY, PERMEABILITY, KINEMATICS),
        defaults,
        strict=True,
    ):
        chosen.append(c.choice(f"model.{key}", t.get(key, default), choices))
    if len(c.issues) > before:
        return None
    parts = tuple(chosen)
    if name in MODELS and MODELS[name].parts != parts:
        e, p, k = MODELS[name].parts
        c.add(
            "model.name",
            name,
            f"the {name} model has elasticity = {e!r}, permeability = {p!r}, kinematics = "
            f"{k!r}; drop the name, or the parts that differ",
        )
        return None
    if material is None:
        return None
    return model_from_parts(*parts, material=material, name=name)


_DRIVE_UNITS = {"load": "Pa", "pressure_drop": "Pa", "flux": "m/s"}


def _read_problem(c: _Checker, section: Any, the_model: Model | None):
    t = c.table("problem", section, PROBLEM_KEYS)
    if section is _MISSING:
        c.add("problem", _MISSING, "a [problem] table with a type and its loads")
        return None
    before = len(c.issues)
    given = [k for k in ("pressure_drop", "flux") if k in t]
    kind = t.get("type", "fluid-driven" if given else "consolidation")
    kind = c.choice("problem.type", kind, ("consolidation", "fluid-driven"))
    loads = {
        k: _read_loading(c, f"problem.{k}", t[k], _DRIVE_UNITS[k])
        for k in PROBLEM_KEYS[1:]
        if k in t
    }
    if kind == "consolidation":
        for k in given:
            c.add(
                f"problem.{k}",
                t[k],
                "not a load of consolidation (ambient pressure at both edges); "
                'for a throughflow set problem.type = "fluid-driven"',
            )
        if "load" not in t:
            c.add("problem.load", _MISSING, "the effective stress applied at the free edge [Pa]")
    elif kind == "fluid-driven" and len(given) != 1:
        if given:
            c.add(
                "problem.flux",
                t["flux"],
                "give exactly one of problem.pressure_drop and problem.flux, not both",
            )
        else:
            c.add(
                "problem.pressure_drop",
                _MISSING,
                "exactly one of problem.pressure_drop [Pa] and problem.flux [m/s]",
            )
    if len(c.issues) > before:
        return None
    if kind == "consolidation":
        problem = Consolidation(load=loads["load"])
    else:
        problem = FluidDriven(
            pressure_drop=loads.get("pressure_drop"),
            flux=loads.get("flux"),
            load=loads.get("load", 0.0),
        )
    if the_model is not None:
        _check_limits(c, problem, the_model, t)
    return problem


def _read_loading(c: _Checker, key: str, value: Any, unit: str):
    """A constant, or a Ramp or Table history; None after an issue."""
    if not isinstance(value, dict):
        return c.number(key, value, unit)
    kind = value.get("type", _MISSING)
    if kind is _MISSING:
        c.add(f"{key}.type", _MISSING, "one of constant, ramp, table")
        return None
    kind = c.choice(f"{key}.type", kind, ("constant", "ramp", "table"))
    allowed = {
        "constant": ("type", "value"),
        "ramp": ("type", "start", "end", "duration"),
        "table": ("type", "points"),
        None: tuple(value),
    }[kind]
    c.table(key, value, allowed)
    before = len(c.issues)
    if kind == "constant":
        return c.number(f"{key}.value", value.get("value", _MISSING), unit)
    if kind == "ramp":
        start = c.number(f"{key}.start", value.get("start", 0.0), unit)
        end = c.number(f"{key}.end", value.get("end", _MISSING), unit)
        duration = c.number(
            f"{key}.duration", value.get("duration", _MISSING), "s", "> 0", lambda v: v > 0
        )
        return None if len(c.issues) > before else Ramp(start, end, duration)
    if kind == "table":
        points = value.get("points", _MISSING)
        want = "a list of at least two [time, value] pairs, times from 0 strictly increasing"
        if not isinstance(points, list) or len(points) < 2:
            c.add(f"{key}.points", points, f"expected {want}")
            return None
        times, values = [], []
        for i, point in enumerate(points):
            if not isinstance(point, list) or len(point) != 2:
                c.add(f"{key}.points[{i}]", point, "expected a [time, value] pair")
                continue
            times.append(c.number(f"{key}.points[{i}][0]", point[0], "s", ">= 0", lambda v: v >= 0))
            values.append(c.number(f"{key}.points[{i}][1]", point[1], unit))
        if len(c.issues) > before:
            return None
        if times[0] != 0.0:
            c.add(f"{key}.points[0][0]", points[0][0], "expected 0: the table starts at t = 0")
        bad = [i for i in range(1, len(times)) if not times[i] > times[i - 1]]
        for i in bad:
            c.add(
                f"{key}.points[{i}][0]",
                points[i][0],
                f"expected a time after the previous one ({times[i - 1]:g} s)",
            )
        return None if len(c.issues) > before else Table(tuple(times), tuple(values))
    return None


def _check_limits(c: _Checker, problem, the_model: Model, raw: dict) -> None:
    """Loads the model cannot carry, at t = 0 and at each corner of a history."""
    moments = {0.0}
    for name in PROBLEM_KEYS[1:]:
        history = getattr(problem, name, None)
        if isinstance(history, Ramp | Table):
            moments.update(history.breakpoints)
    for t in sorted(moments):
        loads = problem.at(t)
        if isinstance(problem, Consolidation):
            frozen = Consolidation(loads.load)
        else:
            frozen = FluidDriven(loads.pressure_drop, loads.flux, loads.load)
        try:
            boundary_data(the_model, frozen)
        except ValueError as exc:
            message = str(exc)
            key = "problem.pressure_drop" if "pressure_drop" in message else "problem.load"
            when = "" if problem.is_constant else f" (at t = {t:g} s)"
            c.add(key, raw.get(key.split(".")[1], 0.0), f"{message}{when}")
            return


def _read_run(c: _Checker, section: Any, material: Material | None) -> dict:
    t = c.table("run", section, RUN_KEYS)
    out: dict[str, Any] = {}
    if "t_end" in t:
        out["t_end"] = c.number("run.t_end", t["t_end"], "s", "> 0", lambda v: v > 0)
    elif material is not None:
        out["t_end"] = material.T_pe
    else:
        out["t_end"] = None
    out["cells"] = c.integer("run.cells", t.get("cells", DEFAULT_CELLS), 3)
    for name, default in (("rtol", DEFAULT_RTOL), ("atol", DEFAULT_ATOL)):
        out[name] = c.number(
            f"run.{name}", t.get(name, default), "dimensionless", "> 0", lambda v: v > 0
        )
    out["times"] = _read_times(c, t.get("times", _MISSING), out["t_end"])
    return out


def _read_times(c: _Checker, value: Any, t_end: float | None) -> OutputTimes | None:
    key = "run.times"
    if value is _MISSING:
        value = {}  # the default spacing, with its first time from t_end
    if isinstance(value, list):
        if not value:
            c.add(key, value, "expected a non-empty list of times")
            return None
        before = len(c.issues)
        times = [
            c.number(f"{key}[{i}]", v, "s", ">= 0", lambda v: v >= 0) for i, v in enumerate(value)
        ]
        if len(c.issues) > before:
            return None
        for i in range(1, len(times)):
            if not times[i] > times[i - 1]:
                c.add(f"{key}[{i}]", value[i], f"expected a time after {times[i - 1]:g} s")
                return None
        if t_end is not None and times[-1] > t_end:
            c.add(
                f"{key}[{len(times) - 1}]",
                value[-1],
                f"expected a time within [0, run.t_end] = [0, {t_end:g} s]",
            )
            return None
        return OutputTimes("list", len(times), None, tuple(times))
    if not isinstance(value, dict):
        c.add(key, value, "expected a list of times or a table {spacing, count, first}")
        return None
    c.table(key, value, ("spacing", "count", "first"))
    before = len(c.issues)
    spacing = c.choice(f"{key}.spacing", value.get("spacing", "log"), ("log", "linear"))
    count = c.integer(f"{key}.count", value.get("count", DEFAULT_TIMES), 2)
    first = None
    if spacing == "linear" and "first" in value:
        c.add(f"{key}.first", value["first"], 'only for spacing = "log"')
    if spacing == "log":
        if "first" in value:
            first = c.number(f"{key}.first", value["first"], "s", "> 0", lambda v: v > 0)
            if first is not None and t_end is not None and not first < t_end:
                c.add(
                    f"{key}.first", value["first"], f"expected a time below run.t_end = {t_end:g} s"
                )
        elif t_end is not None:
            first = FIRST_TIME * t_end
    if len(c.issues) > before:
        return None
    return OutputTimes(spacing, count, first)


def _read_output(c: _Checker, section: Any, stem: str) -> dict:
    t = c.table("output", section, OUTPUT_KEYS)
    netcdf = c.string("output.netcdf", t.get("netcdf", f"{stem}.nc"), ".nc")
    inputs = c.string("output.inputs", t.get("inputs", f"{stem}.inputs.toml"), ".toml")
    if netcdf is not None and inputs is not None and Path(netcdf) == Path(inputs):
        c.add("output.inputs", inputs, "expected a file other than output.netcdf")
    return {"netcdf": netcdf, "inputs": inputs}


# --- writing ----------------------------------------------------------------------------------


def _is_tomlable(value: Any) -> bool:
    if isinstance(value, bool | int | str):
        return True
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, list | tuple):
        return all(_is_tomlable(v) for v in value)
    if isinstance(value, dict):
        return all(isinstance(k, str) and _is_tomlable(v) for k, v in value.items())
    return False


def _toml_key(key: str) -> str:
    if key and all(ch.isalnum() or ch in "-_" for ch in key) and key.isascii():
        return key
    return _toml_value(key)


def _toml_value(value: Any) -> str:
    """A TOML value: strings, booleans, integers, finite floats, arrays, inline tables."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        items = ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items())
        return "{ " + items + " }" if items else "{}"
    raise TypeError(f"cannot write {value!r} as TOML")


def _with_unit(value: float, unit: str) -> str:
    symbol = units.UNIT_SYMBOLS[unit]
    return f"{float(value)!r} {symbol}"


def _loading_value(value, unit: str):
    if isinstance(value, Ramp):
        return {
            "type": "ramp",
            "start": _with_unit(value.start, unit),
            "end": _with_unit(value.end, unit),
            "duration": _with_unit(value.duration, "s"),
        }
    if isinstance(value, Table):
        points = [
            [_with_unit(t, "s"), _with_unit(v, unit)]
            for t, v in zip(value.times, value.values, strict=True)
        ]
        return {"type": "table", "points": points}
    if callable(value):
        raise ValueError(
            f"a load {value!r} that is a Python function cannot be written to a run file; "
            "use a Ramp or a Table"
        )
    return _with_unit(value, unit)


def _model_parts(m: Model) -> tuple[str, str, str]:
    names = []
    for law in (m.elasticity, m.permeability):
        name = law_name(law)
        if name is None:
            raise ValueError(
                f"the law {law!r} is not one a run file can name; run files know the "
                f"elasticity laws {', '.join(ELASTICITY)} and the permeability laws "
                f"{', '.join(PERMEABILITY)}"
            )
        names.append(name)
    return names[0], names[1], m.kinematics


def to_dict(study: Study) -> dict:
    """The resolved inputs of a study as a TOML-ready dict: every default filled in, SI units."""
    mat = study.material
    parts = _model_parts(study.model)
    problem = study.problem
    prob: dict[str, Any] = {
        "type": "consolidation" if isinstance(problem, Consolidation) else "fluid-driven",
        "load": _loading_value(problem.load, "Pa"),
    }
    if isinstance(problem, FluidDriven):
        name = problem.imposed
        prob[name] = _loading_value(getattr(problem, name), _DRIVE_UNITS[name])
    times = study.times
    if times.spacing == "list":
        times_value: Any = [_with_unit(v, "s") for v in times.values]
    else:
        times_value = {"spacing": times.spacing, "count": times.count}
        if times.spacing == "log":
            first = FIRST_TIME * study.t_end if times.first is None else times.first
            times_value["first"] = _with_unit(first, "s")
    return {
        "title": study.title,
        "material": {
            "phi0": float(mat.phi0),
            "M": _with_unit(mat.M, "Pa"),
            "Lambda": _with_unit(mat.Lambda, "Pa"),
            "k0": _with_unit(mat.k0, "m^2"),
            "mu": _with_unit(mat.mu, "Pa*s"),
            "L": _with_unit(mat.L, "m"),
        },
        "model": {
            "name": study.model.name,
            "elasticity": parts[0],
            "permeability": parts[1],
            "kinematics": parts[2],
        },
        "problem": prob,
        "run": {
            "t_end": _with_unit(study.t_end, "s"),
            "times": times_value,
            "cells": int(study.cells),
            "rtol": float(study.rtol),
            "atol": float(study.atol),
        },
        "output": {"netcdf": study.netcdf, "inputs": study.inputs},
    }


def dumps(study: Study) -> str:
    """The resolved inputs of a study as TOML text (read back by :func:`loads`).

    Every default is filled in and every value with a unit is written in SI
    units with the unit named, as the shortest decimal that reads back to
    the same float, so that the text re-loads to an equal :class:`Study`.

    Raises
    ------
    ValueError
        For a study whose laws or loads a run file cannot name (user-defined
        laws, loads given as Python functions).
    """
    data = to_dict(study)
    lines = [
        "# Resolved inputs of a poromech run: every default filled in, every unit explicit",
        f"# (SI). Written by poromech {__version__}"
        + (f" from {study.source}." if study.source else "."),
        "# Run it again with `poromech run` on this file.",
        "",
        f"title = {_toml_value(data['title'])}",
    ]
    comments = {
        ("material", "Lambda"): "Lame first parameter (from the Poisson ratio if that was given)",
        ("run", "times"): "output times",
    }
    for section in SECTIONS[1:]:
        lines += ["", f"[{section}]"]
        for key, value in data[section].items():
            line = f"{_toml_key(key)} = {_toml_value(value)}"
            comment = comments.get((section, key))
            lines.append(f"{line}  # {comment}" if comment else line)
    return "\n".join(lines) + "\n"


# --- running ----------------------------------------------------------------------------------


def execute(study: Study, out_dir: str | Path, *, progress: bool = False) -> Solution:
    """Run a study and write its solution and its resolved inputs into ``out_dir``.

    The resolved inputs (:func:`dumps`) are written first, to ``study.inputs``;
    then the solution of :func:`poromech.solve` to ``study.netcdf`` (NetCDF-4,
    see :meth:`Solution.to_netcdf`), with the resolved inputs also stored as
    its attribute ``inputs``. Both names are relative to ``out_dir``.

    Parameters
    ----------
    study : Study
        From :func:`load`.
    out_dir : str or Path
        Folder for the files (created if missing).
    progress : bool
        Show a progress bar on the terminal.

    Returns
    -------
    Solution
        The same as ``poromech.solve(study.model, study.problem, study.t_end,
        study.t_eval, cells=study.cells, rtol=study.rtol, atol=study.atol)``.

    Raises
    ------
    SolverError
        If the integration fails; what was computed until then is written to
        the NetCDF name with the suffix ``.partial.nc`` first.
    OSError
        If the files cannot be written.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    text = dumps(study)
    (out_dir / study.inputs).write_text(text, encoding="utf-8")
    netcdf = out_dir / study.netcdf
    try:
        solution = solve(
            study.model,
            study.problem,
            study.t_end,
            study.t_eval,
            cells=study.cells,
            rtol=study.rtol,
            atol=study.atol,
            progress=progress,
        )
    except SolverError as exc:
        if exc.partial is not None and exc.partial.t.size:
            _write(exc.partial, partial_path(netcdf), text, study.inputs)
        raise
    _write(solution, netcdf, text, study.inputs)
    return solution


def partial_path(netcdf: Path) -> Path:
    """Where :func:`execute` writes the partial solution of a failed run."""
    return netcdf.with_suffix(".partial.nc")


def _write(solution: Solution, path: Path, text: str, inputs: str) -> None:
    ds = solution.to_xarray()
    ds.attrs["inputs"] = text
    ds.attrs["inputs_file"] = inputs
    ds.to_netcdf(path, engine="h5netcdf")


# --- the example ------------------------------------------------------------------------------

_TEMPLATE = """\
# A poromech run file: one time-dependent run of one model under one loading
# history (MacMinn, Dufresne & Wettlaufer, "Large deformations of a soft porous
# material"). Run it with
#
#     poromech run study.toml
#
# which checks the whole file first (every mistake is reported at once), then
# writes beside it the solution as NetCDF (read it with poromech.read_netcdf or
# xarray, draw it with `poromech plot`) and a copy of these inputs with every
# default filled in and every unit made explicit.
#
# Values with units are strings: "10 kPa", "1e-12 m^2", "1 mPa s", "5 mm",
# "30 s", "2 um/s". Plain numbers are SI units (with the default material,
# M = k0 = mu = L = 1, they are the paper's dimensionless groups). Signs follow
# the paper: a compressive effective stress is negative; a positive pressure
# drop or flux drives fluid from the free edge toward the permeable wall at
# x = L and compresses the sample against it. Keys left out take the default
# shown in their comment.

title = "Consolidation of a soft gel under a load applied over two seconds"

[material]
phi0 = 0.5              # relaxed porosity [-], in (0, 1) (default 0.5)
M = "10 kPa"            # drained oedometric (p-wave) modulus, > 0 (default 1 Pa)
poisson = 0.25          # drained Poisson ratio, in (-1, 1/2) (default 0.25);
                        # or give the Lame parameter instead: Lambda = "2.5 kPa"
k0 = "1e-12 m^2"        # relaxed permeability, > 0 (default 1 m^2)
mu = "1 mPa s"          # pore-fluid viscosity, > 0 (default 1 Pa s)
L = "5 mm"              # relaxed sample length, > 0 (default 1 m)

[model]
# One of the paper's five models (Sec. III.A): linear, nonlinear-k0,
# nonlinear-kKC, intermediate-k0, intermediate-kKC. Or give its parts:
#   elasticity = "hencky"            # or "linear"
#   permeability = "kozeny-carman"   # or "constant"
#   kinematics = "exact"             # or "linear" (linear poroelasticity)
name = "nonlinear-kKC"

[problem]
# "consolidation": the effective stress `load` at the free edge, ambient
#     pressure at both edges (paper Sec. IV);
# "fluid-driven": a throughflow driven by exactly one of `pressure_drop`
#     (p(delta) - p(L)) and `flux` (the volume flux q), with an optional
#     `load` at the free edge (default 0) (Sec. V), e.g.
#       type = "fluid-driven"
#       pressure_drop = "3 kPa"       # or: flux = "2 um/s"
type = "consolidation"
# A load is a constant ("-5 kPa", applied as a step at t = 0+), a ramp from
# `start` (default 0) to `end` over `duration`, or a table of [time, value]
# points from t = 0, joined by straight lines; the last value is held, e.g.
#   load = { type = "table", points = [["0 s", 0], ["5 s", "-5 kPa"], ["20 s", "-2 kPa"]] }
load = { type = "ramp", start = "0 kPa", end = "-5 kPa", duration = "2 s" }

[run]
t_end = "20 s"          # final time, > 0 (default: the poroelastic time
                        # T_pe = mu L^2/(k0 M), here 2.5 s)
# Output times: a list of times within [0, t_end], such as ["0 s", "1 s", "10 s"],
# or t = 0 and `count` times spaced "log" from `first` to t_end, or `count`
# times spaced "linear" from 0 to t_end
# (default: spacing = "log", count = 200, first = 1e-4 t_end).
times = { spacing = "log", count = 100, first = "10 ms" }
cells = 200             # finite-volume cells, >= 3 (default 500)
rtol = 1e-6             # relative tolerance of the time integration, > 0
atol = 1e-8             # absolute tolerance, in porosity (and L for delta), > 0

[output]
# File names relative to the folder of this file (default: named after it).
netcdf = "study.nc"             # the solution
inputs = "study.inputs.toml"    # the resolved inputs
"""


def template() -> str:
    """A commented example run file, showing every section and key (``poromech init``)."""
    return _TEMPLATE

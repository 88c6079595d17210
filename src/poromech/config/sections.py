"""Reading the sections of a run file into library objects, every mistake noted.

Each ``read_*`` function takes the :class:`~poromech.config.schema.Checker`
and one section as parsed from TOML, and returns the library object (a
Material, a Model, a problem with its loading histories, the run settings),
or None after noting what is wrong.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from poromech import units
from poromech.finite_volume import BoundaryData
from poromech.laws import (
    ELASTICITY,
    PERMEABILITY,
    elasticity_law,
    permeability_law,
    split_law_parameters,
)
from poromech.material import Material
from poromech.models import MODELS, Model, model, model_from_parts
from poromech.problems import DRAINAGES, Consolidation, FluidDriven, Ramp, Table
from poromech.problems.histories import Sine
from poromech.problems.protocols import Hold, Oscillate, Protocol, RampTo, Step
from poromech.solver import MAX_OUTPUT_TIMES
from poromech.solving.options import (
    ALIASES,
    METHODS,
    MIN_CELLS,
    MIN_NODES,
    OptionError,
    canonical,
    check,
    resolve,
)

from .schema import (
    DEFAULT_TIMES,
    FIRST_TIME,
    KINEMATICS,
    LAW_PARAMETERS,
    LOAD_UNITS,
    MATERIAL_KEYS,
    MATERIAL_RULES,
    MISSING,
    MODEL_KEYS,
    OUTPUT_KEYS,
    PROBLEM_KEYS,
    PROBLEM_TYPES,
    RUN_KEYS,
    SEGMENT_TYPES,
    SOIL_PROBLEMS,
    Checker,
)

#: The default output times of an oscillating run take at least this many a period.
POINTS_PER_PERIOD = 24


def _shortest_period(problem) -> float | None:
    """The period [s] of the fastest oscillation a problem imposes, None if none."""
    if problem is None:
        return None
    if isinstance(problem, Protocol):
        omegas = [s.frequency for s in problem.segments if hasattr(s, "frequency")]
    else:
        names = ("load", "displacement", "pressure_drop", "flux")
        values = (getattr(problem, n, None) for n in names)
        omegas = [v.frequency for v in values if isinstance(v, Sine)]
    return 2.0 * math.pi / max(omegas) if omegas else None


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

    def resolve(self, t_end: float, problem=None) -> np.ndarray:
        """The times [s] for a run to ``t_end`` of ``problem``.

        The default (``OutputTimes()``) of a problem that oscillates (a sine history, a
        protocol's :class:`~poromech.Oscillate`) is equally spaced, at least
        :data:`POINTS_PER_PERIOD` a period of the fastest oscillation: log-spaced times
        would alias a sine into a zig-zag."""
        period = _shortest_period(problem)
        if self == OutputTimes() and period is not None:
            count = max(self.count, math.ceil(POINTS_PER_PERIOD * t_end / period) + 1)
            return np.linspace(0.0, t_end, min(count, MAX_OUTPUT_TIMES))
        if self.spacing == "list":
            return np.array(self.values, dtype=float)
        if self.spacing == "linear":
            return np.linspace(0.0, t_end, self.count)
        first = FIRST_TIME * t_end if self.first is None else self.first
        return np.concatenate([[0.0], np.geomspace(first, t_end, self.count)])


def read_material(c: Checker, section: Any) -> tuple[Material | None, dict[str, float]]:
    """The Material, and the parameters the file gives (SI), by name."""
    t = c.table("material", section, MATERIAL_KEYS)
    before = len(c.issues)
    values: dict[str, float | None] = {}
    for name, (rule, test) in MATERIAL_RULES.items():
        if name in t:
            values[name] = c.number(f"material.{name}", t[name], units.SI_UNITS[name], rule, test)
    if "Lambda" in t and "poisson" in t:
        c.add(
            "material.poisson", t["poisson"], "give material.Lambda or material.poisson, not both"
        )
    if len(c.issues) > before:
        return None, {}
    try:
        return Material(**values), values
    except ValueError as exc:
        key = "material.Lambda" if "Lambda" in str(exc) else "material"
        c.add(key, t.get("Lambda", section) if key.endswith("Lambda") else section, str(exc))
        return None, {}


def _absent(c: Checker, name: str, section: Any, required: bool, expected: str) -> bool:
    """Whether a section is missing (an issue if it is ``required``)."""
    if section is MISSING and required:
        c.add(name, MISSING, expected)
    return section is MISSING


def read_model(
    c: Checker, section: Any, material: Material | None, required: bool = True, why: str = ""
) -> Model | None:
    """The Model; a missing section is an issue if ``required`` (``why`` is added).

    The laws' shape parameters are keys of the section beside the laws' names
    (``beta = 0.5`` with ``elasticity = "holmes-mow"``), each checked against the laws
    chosen and against its range.
    """
    t = c.table("model", section, MODEL_KEYS)
    expected = f"a [model] table with a name ({', '.join(MODELS)}){why}"
    if _absent(c, "model", section, required, expected):
        return None
    before = len(c.issues)
    parts_given = [k for k in ("elasticity", "permeability", "kinematics") if k in t]
    name = t.get("name")
    if name is not None and not isinstance(name, str):
        c.add("model.name", name, "expected a string")
        name = None
    parameters = {
        key: c.number(f"model.{key}", t[key], "dimensionless") for key in LAW_PARAMETERS if key in t
    }
    if not parts_given:
        if "name" not in t:
            c.add("model.name", MISSING, "one of " + ", ".join(MODELS) + " (or the model's parts)")
            return None
        if name is None or c.choice("model.name", name, MODELS) is None:
            return None
        if not parameters:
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
    if not _law_parameters(c, parts, parameters, t):
        return None
    if material is None:
        return None
    return model_from_parts(*parts, material=material, name=name, parameters=parameters)


def _law_parameters(c: Checker, parts, parameters: dict, raw: dict) -> bool:
    """Each shape parameter belongs to one of the laws chosen and lies in its range."""
    before = len(c.issues)
    for key, value in parameters.items():
        try:
            own_e, own_p = split_law_parameters(parts[0], parts[1], {key: value})
            elasticity_law(parts[0], **own_e), permeability_law(parts[1], **own_p)
        except ValueError as exc:
            c.add(f"model.{key}", raw[key], str(exc))
    return len(c.issues) == before


def read_problem(
    c: Checker,
    section: Any,
    the_model: Model | None,
    required: bool = True,
    why: str = "",
    has_protocol: bool = False,
    soil=None,
):
    """The problem with its loads; a missing section is an issue if ``required``. With a
    [[protocol]] (``has_protocol``) the section holds only the drainage, returned as
    ``_drainage_only`` for :func:`read_protocol`; ``type = "surcharge"`` loads the [soil]
    (:func:`~poromech.config.soils.surcharge`)."""
    t = c.table("problem", section, PROBLEM_KEYS)
    expected = f"a [problem] table with a type and its loads{why}"
    if _absent(c, "problem", section, required, expected):
        return None
    from .radial import RADIAL_TYPES, radial_problem

    if isinstance(t.get("type"), str) and t["type"] in RADIAL_TYPES:
        L = the_model.material.L if the_model is not None else None
        return radial_problem(c, t, t["type"], L)
    for kind, keys in RADIAL_TYPES.items():
        for key in keys:
            if key in t and key not in LOAD_UNITS:
                c.add(f"problem.{key}", t[key], f'a key of type = "{kind}" only')
    if isinstance(t.get("type"), str) and t["type"] in SOIL_PROBLEMS:
        from .soils import filling, oedometer, surcharge

        reader = {"surcharge": surcharge, "filling": filling, "oedometer": oedometer}
        return reader[t["type"]](c, t, soil)
    for kind, keys in SOIL_PROBLEMS.items():
        for key in keys:
            if key in t and key != "drainage":
                c.add(f"problem.{key}", t[key], f'a key of type = "{kind}" only')
    before = len(c.issues)
    given = [k for k in ("pressure_drop", "flux") if k in t]
    kind = t.get("type", "fluid-driven" if given else "consolidation")
    kind = c.choice("problem.type", kind, (*PROBLEM_TYPES, *SOIL_PROBLEMS, *RADIAL_TYPES))
    loads = {k: read_loading(c, f"problem.{k}", t[k], LOAD_UNITS[k]) for k in LOAD_UNITS if k in t}
    drainage = c.choice("problem.drainage", t.get("drainage", "both"), DRAINAGES)
    if kind == "consolidation":
        for k in given:
            c.add(
                f"problem.{k}",
                t[k],
                "not a load of consolidation (ambient pressure at both edges); "
                'for a throughflow set problem.type = "fluid-driven"',
            )
        if ("load" in t) == ("displacement" in t) and not has_protocol:
            c.add(
                "problem.load",
                t.get("load", MISSING),
                "exactly one of problem.load (the effective stress applied at the free edge "
                "[Pa]) and problem.displacement (the edge's imposed displacement [m])",
            )
    elif "drainage" in t or "displacement" in t:
        key = "drainage" if "drainage" in t else "displacement"
        c.add(f"problem.{key}", t[key], "a setting of consolidation in a chamber only")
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
                MISSING,
                "exactly one of problem.pressure_drop [Pa] and problem.flux [m/s]",
            )
    if len(c.issues) > before:
        return None
    if kind == "consolidation" and has_protocol:
        return _drainage_only(drainage)
    if kind == "consolidation":
        problem = Consolidation(loads.get("load"), loads.get("displacement"), drainage)
        if problem.control == "displacement":
            return problem
    else:
        problem = FluidDriven(
            pressure_drop=loads.get("pressure_drop"),
            flux=loads.get("flux"),
            load=loads.get("load", 0.0),
        )
    if the_model is not None:
        check_limits(c, problem, the_model, t)
    return problem


class _drainage_only(str):
    """The drainage of a [problem] whose loading is a [[protocol]]."""


def read_protocol(c: Checker, section: Any, drainage: str) -> Protocol | None:
    """A [[protocol]]: an array of segment tables, in order; None after an issue."""
    if not isinstance(section, list) or not section:
        c.add("protocol", section, "an array of segment tables ([[protocol]] entries)")
        return None
    segments = []
    for i, seg in enumerate(section):
        key = f"protocol[{i}]"
        if not isinstance(seg, dict):
            c.add(key, seg, "expected a segment table with a type")
            continue
        kind = c.choice(f"{key}.type", seg.get("type", MISSING), SEGMENT_TYPES)
        if kind is None:
            continue
        allowed = ("type", *SEGMENT_ARGS[kind])
        before = len(c.issues)
        c.table(key, seg, allowed)
        if len(c.issues) > before:
            continue
        try:
            segments.append(_SEGMENTS[kind](**{k: v for k, v in seg.items() if k != "type"}))
        except (TypeError, ValueError) as exc:
            c.add(key, seg, f"a {kind} segment takes {SEGMENT_HELP[kind]}: {exc}")
    if len(segments) != len(section):
        return None
    return Protocol(*segments, drainage=str(drainage))


_SEGMENTS = {"step": Step, "ramp": RampTo, "hold": Hold, "sine": Oscillate}
#: The keys each segment type takes.
SEGMENT_ARGS = {
    "step": ("load", "displacement", "duration"),  # a displacement: refused, with why
    "ramp": ("load", "displacement", "over"),
    "hold": ("duration",),
    "sine": ("load", "displacement", "frequency", "cycles"),
}
#: What each segment type takes, for messages.
SEGMENT_HELP = {
    "step": "load",
    "ramp": "load or displacement, and over",
    "hold": "duration",
    "sine": "load or displacement (the amplitude), frequency [rad/s] and cycles",
}


def read_loading(c: Checker, key: str, value: Any, unit: str):
    """A constant, or a Ramp or Table history; None after an issue."""
    if not isinstance(value, dict):
        return c.number(key, value, unit)
    kind = value.get("type", MISSING)
    if kind is MISSING:
        c.add(f"{key}.type", MISSING, "one of constant, ramp, table")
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
        return c.number(f"{key}.value", value.get("value", MISSING), unit)
    if kind == "ramp":
        start = c.number(f"{key}.start", value.get("start", 0.0), unit)
        end = c.number(f"{key}.end", value.get("end", MISSING), unit)
        duration = c.number(
            f"{key}.duration", value.get("duration", MISSING), "s", "> 0", lambda v: v > 0
        )
        return None if len(c.issues) > before else Ramp(start, end, duration)
    if kind == "table":
        points = value.get("points", MISSING)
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


def check_limits(c: Checker, problem, the_model: Model, raw: dict) -> None:
    """Loads the model cannot carry, at t = 0 and at each corner of a history.

    The stresses at the free edge and at the wall are checked for all the
    corners at once; if one fails, the first corner that fails is found by
    bisection on the checked prefix, and named. O(n log n) in the corners.
    """
    moments = {0.0}
    for name in PROBLEM_KEYS[1:]:
        history = getattr(problem, name, None)
        if isinstance(history, Ramp | Table):
            moments.update(history.breakpoints)
    times = sorted(moments)
    loads = [problem.at(t) for t in times]
    rows = [np.array([ld.load for ld in loads])]
    if all(ld.flux is None for ld in loads):
        rows.append(np.array([ld.load - ld.pressure_drop for ld in loads]))
    first = min(_first_failing(the_model, stresses) for stresses in rows)
    if first == len(times):
        return
    t = times[first]
    try:
        BoundaryData(the_model, problem.held_at(t))
    except ValueError as exc:
        message = str(exc)
        key = "problem.pressure_drop" if "pressure_drop" in message else "problem.load"
        when = "" if problem.is_constant else f" (at t = {t:g} s)"
        c.add(key, raw.get(key.split(".")[1], 0.0), f"{message}{when}")


def _carries(model: Model, stresses: np.ndarray) -> bool:
    try:
        model.phi_of_stress(stresses)
    except ValueError:
        return False
    return True


def _first_failing(model: Model, stresses: np.ndarray) -> int:
    """The index of the first stress the model cannot carry (len(stresses) if none)."""
    if _carries(model, stresses):
        return len(stresses)
    lo, hi = 0, len(stresses)  # stresses[:lo] are carried, stresses[:hi] are not
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if _carries(model, stresses[:mid]) else (lo, mid)
    return lo


def read_run(c: Checker, section: Any, material: Material | None) -> dict:
    """The run settings: t_end, times, the method and its settings.

    The method and its settings follow the rules of every entry point
    (:func:`poromech.solving.options.resolve`): no method is the engine, to the accuracy
    ``tol`` (default 1e-6) or instead the expert ``rtol`` and ``atol`` with optional
    ``nodes``; ``method = "finite-volume"`` (or ``cells`` without a method) takes cells,
    rtol and atol. The settings are filled in with their defaults; the ones a method does
    not use are None.
    """
    t = c.table("run", section, RUN_KEYS)
    out: dict[str, Any] = {}
    if "t_end" in t:
        out["t_end"] = c.number("run.t_end", t["t_end"], "s", "> 0", lambda v: v > 0)
    elif material is not None:
        out["t_end"] = material.T_pe
    else:
        out["t_end"] = None
    out.update(_method_settings(c, t))
    out["times"] = read_times(c, t.get("times", MISSING), out["t_end"])
    return out


def _method_settings(c: Checker, t: dict) -> dict:
    """[run] method, tol, cells, nodes, rtol and atol: their types here, their rules by
    :func:`~poromech.solving.options.resolve` (an issue keyed on the option it names)."""
    out: dict[str, Any] = dict.fromkeys(("method", "tol", "cells", "nodes", "rtol", "atol"))
    issues = len(c.issues)
    method = t.get("method")
    if isinstance(method, str) and method in ALIASES:
        method = canonical(method)
    if method is not None:
        method = c.choice("run.method", method, METHODS)
    given = {}
    for key in ("tol", "rtol", "atol", "cells", "nodes"):
        if key not in t:
            continue
        if key in ("cells", "nodes"):
            lo = MIN_CELLS if key == "cells" else MIN_NODES
            given[key] = c.integer(f"run.{key}", t[key], lo)
        else:
            given[key] = c.number(f"run.{key}", t[key], "dimensionless")
        if given[key] is not None:
            try:  # each value's range, so that every bad one is listed at once
                check(key, given[key], spell=lambda name: f"run.{name}")
            except OptionError as exc:
                c.add(f"run.{key}", t[key], str(exc))
    if len(c.issues) > issues:
        return out
    try:
        options = resolve(method, **given, spell=lambda name: f"run.{name}")
    except OptionError as exc:
        c.add(f"run.{exc.option}", t.get(exc.option, exc.value), str(exc))
        return out
    return out | options.settings()


def read_times(c: Checker, value: Any, t_end: float | None) -> OutputTimes | None:
    """The output times: a list, or a spacing with a count (and a first time)."""
    key = "run.times"
    if value is MISSING:
        value = {}  # the default spacing, with its first time from t_end
    if isinstance(value, list):
        if not value:
            c.add(key, value, "expected a non-empty list of times")
            return None
        if len(value) > MAX_OUTPUT_TIMES:
            c.add(key, f"[{len(value)} times]", f"expected at most {MAX_OUTPUT_TIMES} times")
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
    count = c.integer(f"{key}.count", value.get("count", DEFAULT_TIMES), 2, MAX_OUTPUT_TIMES)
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


def read_output(c: Checker, section: Any, stem: str) -> dict:
    """The output file names, by default named after the run file."""
    t = c.table("output", section, OUTPUT_KEYS)
    netcdf = c.string("output.netcdf", t.get("netcdf", f"{stem}.nc"), ".nc")
    inputs = c.string("output.inputs", t.get("inputs", f"{stem}.inputs.toml"), ".toml")
    netcdf, inputs = c.inside("output.netcdf", netcdf), c.inside("output.inputs", inputs)
    if netcdf is not None and inputs is not None and Path(netcdf) == Path(inputs):
        c.add("output.inputs", inputs, "expected a file other than output.netcdf")
    return {"netcdf": netcdf, "inputs": inputs}

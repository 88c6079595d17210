"""The run file's schema: its sections and keys, the error type, and the checker helpers.

Every check adds an :class:`Issue` (the dotted key, the value found, what was
expected) to a :class:`Checker` instead of raising, so that a run file's
mistakes are all reported at once, in one :class:`RunFileError`. The TOML
writing helpers live here too: an issue shows its value as TOML.
"""

from __future__ import annotations

import difflib
import json
import math
from pathlib import Path, PurePath
from typing import Any, NamedTuple

from poromech import units
from poromech.laws import ELASTICITY, PERMEABILITY, law_parameters
from poromech.material import RANGES, describe_range, in_range
from poromech.models import MODELS
from poromech.problems import PROBLEMS, Consolidation, FluidDriven, Ramp, RampHold, Table
from poromech.problems.protocols import Hold, Protocol, RampTo, Step
from poromech.units import SI_UNITS

#: Default output times: t = 0 and this many log-spaced times from FIRST_TIME t_end to t_end.
DEFAULT_TIMES = 200
FIRST_TIME = 1e-4

SECTIONS = (
    "title", "soil", "material", "model", "problem", "protocol", "run", "output", "sweep", "fit",
)  # fmt: skip
MATERIAL_KEYS = ("phi0", "M", "Lambda", "poisson", "k0", "mu", "L", "area")
#: The shape parameters of the shipped laws, by the name a [model] gives them (flat, as the
#: laws' fields and the free parameters of a fit name them).
LAW_PARAMETERS = tuple(
    dict.fromkeys(
        name
        for registry in (ELASTICITY, PERMEABILITY)
        for cls in registry.values()
        for name in law_parameters(cls)
    )
)
MODEL_KEYS = ("name", "elasticity", "permeability", "kinematics", *LAW_PARAMETERS)
PROBLEM_KEYS = (
    "type", "load", "pressure_drop", "flux", "displacement", "drainage", "initial", "final",
    "rate", "specific_gravity", "stages", "points", "first", "radius", "thickness", "geometry",
    "bath_pressure", "axial", "inner", "outer",
)  # fmt: skip
#: The [problem] types of a [soil], and the keys each takes besides its type.
SOIL_PROBLEMS = {
    "surcharge": ("initial", "final", "drainage"),
    "filling": ("rate", "specific_gravity", "drainage"),
    "oedometer": ("stages", "drainage", "points", "first"),
}
SEGMENT_TYPES = ("step", "ramp", "hold", "sine")
RUN_KEYS = ("t_end", "times", "method", "tol", "cells", "nodes", "rtol", "atol")
OUTPUT_KEYS = ("netcdf", "inputs")
SWEEP_KEYS = ("task", "options", "axes", "fixed", "executor", "scheduler", "workers", "store")

KINEMATICS = ("exact", "linear")
PROBLEM_TYPES = tuple(PROBLEMS)

#: The keys whose value is a choice by name, and the names.
CHOICES: dict[str, tuple[str, ...]] = {
    "model": tuple(MODELS),
    "elasticity": tuple(ELASTICITY),
    "permeability": tuple(PERMEABILITY),
    "kinematics": KINEMATICS,
    "problem": PROBLEM_TYPES,
}

#: The SI units of the loads.
LOAD_UNITS = {name: SI_UNITS[name] for name in ("load", "pressure_drop", "flux", "displacement")}

#: The ranges of the material parameters: name -> (rule in words, test).
MATERIAL_RULES = {
    name: (describe_range(name), lambda v, name=name: in_range(name, v)) for name in RANGES
}  # (the material's own ranges, :data:`poromech.material.RANGES`)
MATERIAL_RULES["Lambda"] = ("", None)


class Issue(NamedTuple):
    """One mistake in a run file: its dotted key, the value found and what was expected."""

    key: str
    value: Any
    expected: str

    def __str__(self) -> str:
        if self.value is MISSING:
            return f"{self.key}: missing; expected {self.expected}"
        return f"{self.key} = {show(self.value)}: {self.expected}"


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


MISSING = _Missing()


def show(value: Any, limit: int = 60) -> str:
    text = toml_value(value) if is_tomlable(value) else repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class Checker:
    """Collects issues while reading the sections."""

    def __init__(self):
        self.issues: list[Issue] = []

    def add(self, key: str, value: Any, expected: str) -> None:
        self.issues.append(Issue(key, value, expected))

    def table(self, key: str, value: Any, allowed: tuple[str, ...]) -> dict:
        """A TOML table with only ``allowed`` keys (unknown ones are reported)."""
        if value is MISSING:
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

    def integer(self, key: str, value: Any, lo: int, hi: int | None = None) -> int | None:
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            self.add(key, value, f"expected an integer >= {lo}")
            return None
        if hi is not None and value > hi:
            self.add(key, value, f"expected an integer in [{lo}, {hi}]")
            return None
        return value

    def string(self, key: str, value: Any, suffix: str = "") -> str | None:
        if not isinstance(value, str) or not value.strip() or not value.endswith(suffix):
            extra = f" ending in {suffix!r}" if suffix else ""
            self.add(key, value, f"expected a non-empty file name{extra}")
            return None
        return value

    def inside(self, key: str, value: str | None) -> str | None:
        """A path that stays inside the run file's folder: relative, without '..', without
        control characters (a NUL, a newline); where the folder's links lead is checked as
        the files are written (:func:`contained`)."""
        if value is None:
            return None
        bad = next((ch for ch in value if ord(ch) < 32 or ord(ch) == 127), None)
        if bad is not None:
            why = f"expected a file name without control characters (it has {bad!r})"
            self.add(key, value, why)
            return None
        path = PurePath(value)
        if path.is_absolute() or path.anchor or ".." in path.parts:
            self.add(key, value, "expected a path inside the run file's folder (relative, no '..')")
            return None
        return value


# --- writing TOML ---


def is_tomlable(value: Any) -> bool:
    if isinstance(value, bool | int | str):
        return True
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, list | tuple):
        return all(is_tomlable(v) for v in value)
    if isinstance(value, dict):
        return all(isinstance(k, str) and is_tomlable(v) for k, v in value.items())
    return False


def toml_key(key: str) -> str:
    if key and all(ch.isalnum() or ch in "-_" for ch in key) and key.isascii():
        return key
    return toml_value(key)


def toml_value(value: Any) -> str:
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
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        items = ", ".join(f"{toml_key(k)} = {toml_value(v)}" for k, v in value.items())
        return "{ " + items + " }" if items else "{}"
    raise TypeError(f"cannot write {value!r} as TOML")


def with_unit(value: float, unit: str) -> str:
    symbol = units.UNIT_SYMBOLS[unit]
    return f"{float(value)!r} {symbol}"


def loading_value(value, unit: str):
    """A constant load, a Ramp (a RampHold is one from 0) or a Table as a run file's value
    (SI, units named)."""
    if isinstance(value, RampHold):  # (the same history: a ramp from 0, then held)
        value = Ramp(0.0, value.peak, value.ramp_time)
    if isinstance(value, Ramp):
        return {
            "type": "ramp",
            "start": with_unit(value.start, unit),
            "end": with_unit(value.end, unit),
            "duration": with_unit(value.duration, "s"),
        }
    if isinstance(value, Table):
        points = [
            [with_unit(t, "s"), with_unit(v, unit)]
            for t, v in zip(value.times, value.values, strict=True)
        ]
        return {"type": "table", "points": points}
    if callable(value):
        raise ValueError(
            f"a load {value!r} that is a Python function cannot be written to a run file; "
            "use a Ramp or a Table"
        )
    return with_unit(value, unit)


def segment_value(seg) -> dict:
    """A protocol segment as a [[protocol]] table."""
    if isinstance(seg, Hold):
        return {"type": "hold", "duration": with_unit(seg.duration, "s")}
    value = {
        seg.control: with_unit(
            getattr(seg, "value", getattr(seg, "amplitude", None)), LOAD_UNITS[seg.control]
        )
    }
    if isinstance(seg, Step):
        return {"type": "step", **value, "duration": with_unit(seg.duration, "s")}
    if isinstance(seg, RampTo):
        return {"type": "ramp", **value, "over": with_unit(seg.duration, "s")}
    return {
        "type": "sine",
        **value,
        "frequency": with_unit(seg.frequency, "rad/s"),
        "cycles": float(seg.cycles),
    }


def problem_table(problem) -> tuple[dict, list | None]:
    """A problem as a [problem] table, and a protocol's [[protocol]] segments (else None)."""
    protocol = None
    if isinstance(problem, Protocol):
        prob: dict[str, Any] = {"type": "consolidation", "drainage": problem.drainage}
        protocol = [segment_value(seg) for seg in problem.segments]
    elif isinstance(problem, Consolidation):
        name = problem.control
        prob = {
            "type": problem.name,
            name: loading_value(getattr(problem, name), LOAD_UNITS[name]),
            "drainage": problem.drainage,
        }
    else:
        prob = {"type": problem.name, "load": loading_value(problem.load, "Pa")}
    if isinstance(problem, FluidDriven):
        name = problem.imposed
        prob[name] = loading_value(getattr(problem, name), LOAD_UNITS[name])
    return prob, protocol


def contained(folder, name: str, key: str) -> Path:
    """``folder / name``, checked to lie inside ``folder`` once every link on the way is
    followed (a link to a folder elsewhere, a dangling link to a file elsewhere): a
    ValueError naming the key otherwise, before anything is written."""
    folder = Path(folder)
    path = folder / name
    root = folder.resolve()
    where = path.resolve()
    if where != root and root not in where.parents:
        raise ValueError(
            f"{key} = {name!r} leads outside the run file's folder {str(root)!r}, to "
            f"{str(where)!r} (through a link): write outputs inside it"
        )
    return path

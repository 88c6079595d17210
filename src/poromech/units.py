"""Physical units: parameters given as quantities, results returned with units.

poromech computes in SI units. Wherever a material parameter, a load or a
time is accepted, it may also be given as a `pint <https://pint.readthedocs.io>`_
Quantity or as a string with units, which is converted to SI here::

    Material(phi0=0.3, M="10 kPa", k0="1e-12 m^2", mu="1 mPa s", L="5 mm")
    Consolidation(load="-5 kPa")

A plain number keeps meaning SI (with the default material, SI and the
paper's dimensionless groups coincide). A quantity of the wrong dimension, a
length given as a stress, raises ``ValueError`` naming the parameter, the
value and the dimension expected. Quantities of any pint registry are
accepted; those made here come from one shared registry, :data:`ureg`.

:func:`with_units` attaches units to the numbers of a result.

pint is imported only when a quantity or a string with units is met, so that
work in plain SI numbers does not pay for it.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from poromech import _validate


@dataclass(frozen=True)
class Parameter:
    """What the library knows of a named input: its SI unit (a pint expression), what it
    is in words, and, for the material's parameters, their open range (None elsewhere: the
    loads take any real number, the Lame parameter's range depends on M, and the times' and
    tolerances' rules are those of the solvers' own checks)."""

    unit: str
    description: str
    range: tuple[float, float] | None = None


_POSITIVE = (0.0, np.inf)
#: How close the relaxed porosity may come to 0 or 1.
PHI0_MARGIN = 1e-6

#: Every named input (the material's parameters, the loads, the times, the tolerances):
#: the one table of their units, descriptions and ranges. The material
#: (:data:`poromech.material.RANGES`), run files, the command line, sweeps and fits read it.
PARAMETERS: dict[str, Parameter] = {
    # within 1e-6 of 0 or 1, the fluid or solid fraction keeps fewer than 10 of its digits
    # through phi = 1 - (1 - phi0) / J (Eq. 27), and the permeability laws' powers of it
    # overflow: such a material is refused, not computed wrongly
    "phi0": Parameter("dimensionless", "relaxed porosity", (PHI0_MARGIN, 1.0 - PHI0_MARGIN)),
    "poisson": Parameter("dimensionless", "drained Poisson ratio", (-1.0, 0.5)),
    "M": Parameter("Pa", "oedometric modulus", _POSITIVE),
    "Lambda": Parameter("Pa", "Lame first parameter"),
    "k0": Parameter("m^2", "relaxed permeability", _POSITIVE),
    "mu": Parameter("Pa*s", "pore-fluid viscosity", _POSITIVE),
    "L": Parameter("m", "relaxed sample length", _POSITIVE),
    "area": Parameter("m^2", "cross-section of the sample (the piston's area)", _POSITIVE),
    "load": Parameter("Pa", "applied effective stress at the free edge"),
    "pressure_drop": Parameter("Pa", "imposed pressure drop p(delta) - p(L)"),
    "flux": Parameter("m/s", "imposed total volume flux"),
    "displacement": Parameter("m", "imposed displacement of the free edge"),
    "prestrain": Parameter("m", "static displacement of the free edge under an oscillation"),
    "amplitude": Parameter("m", "displacement amplitude of an oscillation"),
    "peak": Parameter("m", "largest displacement of a ramp-and-hold"),
    "ramp_time": Parameter("s", "duration of a ramp"),
    "frequency": Parameter("rad/s", "angular frequency of an oscillation"),
    "t": Parameter("s", "time"),
    "t_end": Parameter("s", "end of a run"),
    "t_eval": Parameter("s", "output times"),
    "times": Parameter("s", "output times"),
    "duration": Parameter("s", "duration of a protocol's step"),
    "rtol": Parameter("dimensionless", "relative integration tolerance"),
    "atol": Parameter("dimensionless", "absolute integration tolerance"),
}

#: The SI unit of each named parameter (a pint unit expression), from :data:`PARAMETERS`.
SI_UNITS: dict[str, str] = {name: p.unit for name, p in PARAMETERS.items()}


def attribute_unit(name: str) -> str:
    """Parameter ``name``'s SI unit (:data:`SI_UNITS`) as data attributes write it (the
    spelling of :data:`FIELDS`, CF's): ``"1"`` for a dimensionless number, ``"Pa s"``."""
    unit = SI_UNITS[name]
    return "1" if unit == "dimensionless" else unit.replace("*", " ")


#: What each SI unit measures, in words, for error messages.
DIMENSION_NAMES: dict[str, str] = {
    "dimensionless": "a dimensionless number",
    "Pa": "a stress or pressure",
    "m^2": "an area (permeability)",
    "Pa*s": "a dynamic viscosity",
    "m": "a length",
    "m/s": "a velocity (volume flux per unit area)",
    "s": "a time",
    "rad/s": "an angular frequency",
}

#: An example of a value with units of each SI unit, for messages.
EXAMPLES: dict[str, str] = {
    "dimensionless": "0.3",
    "Pa": "10 kPa",
    "m^2": "1e-12 m^2",
    "Pa*s": "1 mPa s",
    "m": "5 mm",
    "m/s": "2 um/s",
    "s": "30 s",
    "rad/s": "6.28 rad/s",
}

#: How SI units are written in files and messages.
UNIT_SYMBOLS: dict[str, str] = {
    "dimensionless": "",
    "Pa": "Pa",
    "m^2": "m^2",
    "Pa*s": "Pa s",
    "m": "m",
    "m/s": "m/s",
    "s": "s",
    "rad/s": "rad/s",
}


class UnitsError(ValueError):
    """A quantity of the wrong dimension for its parameter.

    Attributes
    ----------
    parameter : str
        The parameter's name.
    value : str
        The value given.
    expected : str
        What was expected, in words with the SI unit (``"a length [m]"``).
    got : str
        What the value given measures, in words (``"a stress or pressure"``).
    """

    def __init__(self, parameter: str, value: str, unit: str, got: str):
        self.parameter, self.value, self.expected, self.got = parameter, value, expected(unit), got
        super().__init__(
            f"{parameter} = {value!r} has the wrong units: expected {self.expected}, got {got}"
        )


@cache
def registry():
    """The shared pint ``UnitRegistry`` (created on first use)."""
    import pint

    return pint.UnitRegistry()


def __getattr__(name: str):
    # ``units.ureg`` and ``units.Quantity`` without importing pint on ``import poromech``
    if name == "ureg":
        return registry()
    if name == "Quantity":
        return registry().Quantity
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def is_quantity(value: Any) -> bool:
    """True for a pint Quantity (of any registry)."""
    pint = sys.modules.get("pint")
    return pint is not None and isinstance(value, pint.Quantity)


def expected(unit: str) -> str:
    """``unit`` described in words, e.g. ``'a length [m]'``."""
    words = DIMENSION_NAMES.get(unit, "a quantity")
    symbol = UNIT_SYMBOLS.get(unit, unit)
    return f"{words} [{symbol or '-'}]"


def describe(q) -> str:
    """What a Quantity measures, in words: ``'a length'``, or its pint dimensionality."""
    for unit, words in DIMENSION_NAMES.items():
        if q.is_compatible_with(unit):
            return words
    return f"a quantity of dimension {q.dimensionality}"


#: Limits of the strings :func:`parse` accepts: characters, exponent digits, nesting.
MAX_TEXT = 80
MAX_EXPONENT_DIGITS = 2
MAX_NESTING = 2

_TOKEN = re.compile(
    r"\s*(?:"
    r"(?P<number>[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d{1,3})?)"
    r"|(?P<name>%|[^\W\d_][^\W\d]*)"
    r"|(?P<power>\*\*|\^)"
    r"|(?P<op>[*/])"
    r"|(?P<paren>[()])"
    r")"
)
_EXPONENT = re.compile(rf"\s*[+-]?\d{{1,{MAX_EXPONENT_DIGITS}}}(?![\d.eE])")


def _check_syntax(text: str) -> str | None:
    """Why ``text`` is not a number with a unit expression, or None if it may be one.

    The grammar is small and bounded: an optional leading number, then unit
    names joined by spaces, ``*`` and ``/``, each with an optional integer
    exponent (``^`` or ``**``) of at most two digits, in parentheses nested at
    most twice, in at most ``MAX_TEXT`` characters. Nothing outside it ever
    reaches pint's parser, which evaluates exponents and nesting unbounded.
    """
    if len(text) > MAX_TEXT:
        return f"longer than {MAX_TEXT} characters"
    pos, depth, first, after_term = 0, 0, True, False
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            return f"unexpected {text[pos:].strip()[:10]!r}"
        kind = m.lastgroup
        if kind == "number" and not first:
            return "a number only at the start"
        if kind == "power":
            if not after_term:
                return "an exponent must follow a unit"
            e = _EXPONENT.match(text, m.end())
            if e is None:
                return f"exponents are integers of at most {MAX_EXPONENT_DIGITS} digits"
            pos, first, after_term = e.end(), False, False
            continue
        if kind == "paren":
            depth += 1 if m.group(kind) == "(" else -1
            if depth > MAX_NESTING:
                return f"parentheses nested more than {MAX_NESTING} deep"
            if depth < 0:
                return "unbalanced parentheses"
        after_term = kind == "name" or (kind == "paren" and m.group(kind) == ")")
        pos, first = m.end(), False
    return "unbalanced parentheses" if depth else None


def parse(name: str, text: str):
    """A string such as ``"10 kPa"`` as a pint Quantity, through a bounded, safe parser.

    Raises
    ------
    ValueError
        Naming ``name`` and the text if it is not a finite number with a unit
        expression of the accepted grammar (see ``_check_syntax``), or if pint
        cannot read it; never one of pint's own exceptions.
    """
    import pint

    shown = text if len(text) <= MAX_TEXT else text[:MAX_TEXT] + "..."
    why = _check_syntax(text)
    q = None
    if why is None:
        try:
            q = registry().Quantity(text.strip())
        except (pint.errors.PintError, Exception) as exc:  # every failure is ours to word
            q, why = None, " ".join(str(exc).split())[:80] or type(exc).__name__
        if not is_quantity(q):  # an empty string parses to a bare number
            q = None
        elif not np.all(np.isfinite(np.asarray(q.magnitude, dtype=float))):
            why = "its number is not finite"
            q = None
    if q is None:
        reason = f" ({why})" if why else ""
        raise ValueError(
            f"{name} = {shown!r} is neither a number nor a quantity with units{reason} "
            "(examples: '10 kPa', '1e-12 m^2', '1 mPa s', '5 mm')"
        ) from None
    return q


def _convert(name: str, q, unit: str, shown) -> float | np.ndarray:
    if not q.is_compatible_with(unit):
        raise UnitsError(name, shown, unit, describe(q))
    magnitude = np.asarray(q.to(unit).magnitude, dtype=float)
    return float(magnitude) if magnitude.ndim == 0 else magnitude


def to_si(name: str, value: Any, unit: str | None = None):
    """``value`` in SI units, checked to have the dimension of parameter ``name``.

    Parameters
    ----------
    name : str
        The parameter, used in error messages and, without ``unit``, to look
        up its SI unit in :data:`SI_UNITS`.
    value : number, array, str, pint Quantity, sequence of these, callable or None
        A number or array is taken to be in SI units and returned unchanged;
        a string is a number (SI) or a quantity with units (``"-5 kPa"``); a
        Quantity is converted; ``None`` and callables (loads as functions of
        time, which must take seconds and return SI numbers) are returned
        unchanged.
    unit : str, optional
        The SI unit (a pint expression such as ``"Pa"`` or ``"m/s"``).

    Returns
    -------
    float, ndarray or the value unchanged

    Raises
    ------
    UnitsError
        A ``ValueError`` naming the parameter, the value and the dimension
        expected, for a quantity of the wrong dimension.
    ValueError
        For a string that is neither a number nor a quantity.

    Examples
    --------
    >>> to_si("L", "5 mm")
    0.005
    >>> to_si("load", -5000.0)
    -5000.0
    """
    if unit is None:
        try:
            unit = SI_UNITS[name]
        except KeyError:
            raise ValueError(f"no SI unit is known for parameter {name!r}") from None
    if value is None or (callable(value) and not is_quantity(value)):
        return value
    if isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            return _convert(name, parse(name, value), unit, value)
        return number
    if is_quantity(value):
        return _convert(name, value, unit, str(value))
    if isinstance(value, list | tuple) and any(isinstance(v, str) or is_quantity(v) for v in value):
        return np.array([to_si(f"{name}[{i}]", v, unit) for i, v in enumerate(value)])
    return value


def quantity(value, unit: str):
    """``value`` (SI, a number or an array) as a Quantity in ``unit`` of the shared registry."""
    return registry().Quantity(value, unit)


#: Every field and series of a result by name: (its unit, its description). The one table
#: of them: NetCDF attributes (:meth:`poromech.Solution.to_xarray`), sweeps' outputs and
#: :func:`with_units` read it.
FIELDS: dict[str, tuple[str, str]] = {
    "t": ("s", "time"),
    "delta": ("m", "deflection of the free edge"),
    "flux": ("m/s", "total volume flux q"),
    "pressure_drop": ("Pa", "pressure drop p(delta) - p(L)"),
    "load": (
        "Pa",
        "effective stress at the free edge: applied, or the reaction under displacement control",
    ),
    "x": ("m", "Eulerian position"),
    "X": ("m", "Lagrangian position"),
    "phi": ("1", "porosity"),
    "J": ("1", "Jacobian determinant"),
    "u_s": ("m", "solid displacement"),
    "sigma_xx": ("Pa", "axial effective stress"),
    "sigma_yy": ("Pa", "lateral effective stress"),
    "p": ("Pa", "pore pressure"),
    "v_s": ("m/s", "solid velocity"),
    "v_f": ("m/s", "fluid velocity"),
    "wall_pressure": ("Pa", "pore pressure at the wall p(L)"),
    "expelled": ("m", "fluid volume expelled per unit area"),
    "force": ("N", "force on the piston (load times area)"),
    "expelled_volume": ("m^3", "fluid volume expelled"),
    "x_faces": ("m", "Eulerian position of the cell faces"),
    "X_faces": ("m", "Lagrangian position of the cell faces"),
}


def _result_units() -> dict[str, str]:
    table = {k: ("dimensionless" if u == "1" else u) for k, (u, _) in FIELDS.items()}
    table["load"] = "Pa"
    return table


class Quantities(Mapping):
    """Named pint Quantities, read as a mapping or as attributes.

    Returned by :func:`with_units`; ``q.delta`` and ``q["delta"]`` are the same.
    """

    def __init__(self, items: dict[str, Any]):
        object.__setattr__(self, "_items", dict(items))

    def __getitem__(self, key: str):
        return self._items[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __getattr__(self, name: str):
        try:
            return self._items[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        raise AttributeError("Quantities are read-only")

    def __repr__(self) -> str:
        return f"Quantities({', '.join(self._items)})"


def with_units(result) -> Quantities:
    """The numbers of a result as pint Quantities in SI units.

    Parameters
    ----------
    result : SteadyState, Solution or MaxValues
        A result of :func:`~poromech.steady_state`, :func:`~poromech.solve`,
        :func:`~poromech.max_values` or :func:`~poromech.linear_solution`.

    Returns
    -------
    Quantities
        Each scalar, series and profile of the result (the profiles of a
        steady state included, under their own names) as a Quantity: times in
        s, lengths in m, stresses and pressures in Pa, fluxes and velocities
        in m/s, porosity and J dimensionless. With the default material the
        magnitudes are the paper's dimensionless groups.

    Raises
    ------
    ValueError
        If ``result`` holds none of the known quantities.

    Examples
    --------
    >>> import poromech as pm
    >>> mat = pm.Material(phi0=0.3, M="10 kPa", k0="1e-12 m^2", mu="1 mPa s", L="5 mm")
    >>> state = pm.steady_state(pm.model("linear", material=mat), pm.Consolidation("-1 kPa"))
    >>> with_units(state).delta.to("mm")  # doctest: +SKIP
    <Quantity(0.5, 'millimeter')>
    """
    table = _result_units()
    items: dict[str, Any] = {}
    sources = [result]
    fields = getattr(result, "fields", None)
    if fields is not None and not isinstance(fields, dict):
        sources.append(fields)
    for source in sources:
        for name, unit in table.items():
            value = getattr(source, name, None)
            if value is None or callable(value) or name in items:
                continue
            try:
                arr = np.asarray(value, dtype=float)
            except (TypeError, ValueError):
                continue
            items[name] = quantity(float(arr) if arr.ndim == 0 else arr, unit)
    if not items:
        raise ValueError(f"result = {result!r} holds none of the quantities of a poromech result")
    return Quantities(items)


def angular_frequency(value) -> np.ndarray:
    """The frequency as an array of angular frequencies [rad/s], checked finite and > 0.

    A frequency in hertz (``"1 Hz"``, ``"50 mHz"``, a pint Quantity in Hz) is a number of
    cycles per second, f, and becomes omega = 2 pi f: pint alone would take 1 Hz for
    1 rad/s, since both are 1/s to it. Plain numbers and ``rad/s`` (or ``1/s``) are angular
    frequencies already.
    """
    listed = isinstance(value, list | tuple)
    items = list(value) if listed else [value]
    for i, item in enumerate(items):
        q = parse("frequency", item) if _is_unit_string(item) else item
        if is_quantity(q) and "hertz" in str(q.units):
            items[i] = 2.0 * np.pi * np.asarray(q.to("Hz").magnitude, dtype=float)
    value = items if listed else items[0]
    omega = to_si("frequency", value, "rad/s")
    if np.iscomplexobj(omega):
        raise ValueError(f"frequency must be real, got {value!r}")
    omega = np.asarray(_validate.finite("frequency", omega), dtype=float)
    if omega.size == 0:
        raise ValueError("frequency is empty: give at least one angular frequency")
    if np.any(omega <= 0):
        first = float(omega.ravel()[int(np.argmax(omega.ravel() <= 0))])
        raise ValueError(
            f"frequency must be positive [rad/s], got {first:g} (valid range: 0 < frequency)"
        )
    return omega


def _is_unit_string(item) -> bool:
    if not isinstance(item, str):
        return False
    try:
        float(item)
    except ValueError:
        return True
    return False

"""Lab data tables: CSV files as instruments and spreadsheets write them.

A data file has a header line and rows of numbers. The header names each column and,
optionally, its unit, in any of the ways labs write them:

=====================  ==========================================
``t [s]``, ``t[s]``     the unit in brackets
``time (min)``          in parentheses
``t_s``, ``delta_mm``   as a suffix after an underscore
``t / s``               as quantity calculus writes it
``t``                   no unit: SI
=====================  ==========================================

Names are read without regard to case, with spaces and hyphens as underscores, and with the
usual synonyms (:data:`NAMES`: ``time``, ``deflection``, ``stress``, ``force``,
``flow rate``, ``dp``, ...); columns of other names (an index, a temperature) are skipped.
Units are any that pint reads (``min``, ``h``, ``um``, ``µm``, ``kPa``, ``mN``,
``mL/min``). A force (a ``force`` column, or a ``load`` in newtons) is read as the stress
force / area, and a volume flow rate (``mL/min``) as the flux rate / area, with the
sample's cross-section ``area``; forces keep the library's sign (load times area:
compression negative).

The file may be UTF-8 (with or without Excel's byte-order mark), UTF-16 with its mark, or
Windows-1252; the delimiter is a comma, a semicolon or a tab (found from the header), and
with a semicolon or a tab a decimal comma (``1,5``) is read as a decimal point.
"""

from __future__ import annotations

import codecs
import csv
import io
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from poromech import units

__all__ = ["NAMES", "Table", "in_si", "parse_header", "read_table"]

#: The names a header may give each column, by the library's name of the column
#: (``force`` and ``flow_rate`` are read as ``load`` and ``flux`` with the sample's area).
NAMES: dict[str, tuple[str, ...]] = {
    "t": ("time", "elapsed_time", "time_elapsed"),
    "delta": ("delta", "δ", "deflection", "compression", "settlement"),
    "load": ("load", "stress", "applied_stress", "effective_stress", "sigma_xx"),
    "force": ("force", "reaction_force"),
    "flux": ("flux", "darcy_flux", "superficial_velocity"),
    "flow_rate": ("flow_rate", "flow", "volume_flow_rate", "discharge"),
    "pressure_drop": ("pressure_drop", "dp", "delta_p", "Δp", "pressure_difference"),
    "displacement": ("displacement", "imposed_displacement", "piston_displacement"),
    "sigma": ("sigma", "std", "standard_deviation", "noise"),
}
_ALIASES = {alias.casefold(): name for name, aliases in NAMES.items() for alias in aliases}
_ALIASES.update({name: name for name in NAMES if name != "t"})
#: One-letter names, whose unit decides what they are (``T [s]`` a time, ``T [degC]`` skipped;
#: ``F [N]`` a force, ``F [Hz]`` skipped): name -> ((column, SI unit), ...); without a unit
#: the first column that has a default.
_LETTERS: dict[str, tuple[tuple[str, str], ...]] = {
    "t": (("t", "s"),),
    "q": (("flux", "m/s"), ("flow_rate", "m^3/s")),
    "f": (("force", "N"),),
}
_LETTER_DEFAULTS = {"t": "t", "q": "flux"}
#: What a column of each kind is read as, and the SI unit it is read in.
_READ_AS = {"force": ("load", "N"), "flow_rate": ("flux", "m^3/s")}

_BRACKETS = re.compile(r"^(?P<name>.*?)\s*(?:\[(?P<b>[^\]]*)\]|\((?P<p>[^)]*)\))\s*$")
_SLASH = re.compile(r"^(?P<name>[^/]*?)\s*/\s*(?P<unit>\S.*?)\s*$")
_DECIMAL_COMMA = re.compile(r"^\s*[+-]?(\d+,\d*|,\d+)([eE][+-]?\d+)?\s*$")
#: The encodings tried, in order, after a byte-order mark.
_ENCODINGS = ("utf-8", "cp1252")


def _key(text: str) -> str:
    return re.sub(r"[\s\-]+", "_", text.strip()).casefold()


def parse_header(text: str) -> tuple[str | None, str | None]:
    """The library's name of a column and its unit as written, from its header.

    Returns ``(name, unit)``: ``name`` is a key of :data:`NAMES` or None for a column the
    library does not read; ``unit`` is None where the header gives none (SI). A known name
    whose unit's bracket is not closed (``delta [mm``) is a ValueError.

    >>> parse_header("time (min)")
    ('t', 'min')
    >>> parse_header("delta_mm")
    ('delta', 'mm')
    >>> parse_header("temperature [C]")
    (None, 'C')
    """
    text = text.strip()
    m = _BRACKETS.match(text)
    if m is not None:
        unit = (m["b"] if m["b"] is not None else m["p"]).strip() or None
        return _name(m["name"], unit), unit
    name = _name(text, None)
    if name is not None:
        return name, None
    m = _SLASH.match(text)
    if m is not None and _name(m["name"], m["unit"]) is not None:
        return _name(m["name"], m["unit"]), m["unit"]
    head, sep, tail = text.rpartition("_")
    if sep and _is_unit(tail) and _name(head, tail) is not None:
        return _name(head, tail), tail
    opened = re.match(r"^(?P<name>[^\[(]*?)\s*[\[(]", text)
    if opened is not None and _name(opened["name"], None) is not None:
        raise ValueError(
            f"cannot read the header {text!r}: its unit's bracket is not closed; write a "
            "name and its unit in brackets, e.g. 'delta [mm]'"
        )
    return None, None


def _name(text: str, unit: str | None) -> str | None:
    key = _key(text)
    return _ALIASES.get(key) or _by_unit(key, unit)


def _by_unit(key: str, unit: str | None) -> str | None:
    """What a one-letter name is, by its unit (:data:`_LETTERS`); None for other names."""
    if key not in _LETTERS:
        return None
    if unit is None:
        return _LETTER_DEFAULTS.get(key)
    return next((name for name, si in _LETTERS[key] if _has_dimension(unit, si)), None)


def _is_unit(text: str) -> bool:
    try:
        units.to_si("unit", f"1 {text}", "dimensionless")
    except units.UnitsError:
        return True  # a unit, of some dimension
    except ValueError:
        return False
    return True


@dataclass(frozen=True)
class Table:
    """The columns a data file holds, read.

    Attributes
    ----------
    source : str
        How the file is named in messages.
    headers : tuple of str
        Every column's header as written.
    columns : dict
        The library's name of each column read -> (values, unit as written or None):
        ``t``, ``delta``, ``load``, ``flux``, ``pressure_drop``, ``displacement``,
        ``sigma``; forces and flow rates already divided by the area (SI, unit None),
        or with ``forces`` a ``force`` as written.
    read_as : dict
        Each header read -> the library's name of its column.
    """

    source: str
    headers: tuple[str, ...]
    columns: dict[str, tuple[np.ndarray, str | None]]
    read_as: dict[str, str]

    def describe(self) -> str:
        """The columns as the messages list them: "'time (min)' as t, 'T [C]' skipped"."""
        parts = [
            f"{h!r} as {self.read_as[h]}" if h in self.read_as else f"{h!r} skipped"
            for h in self.headers
        ]
        return ", ".join(parts) or "no columns"

    def in_si(self, name: str, si: str) -> np.ndarray:
        """The column ``name`` in the SI unit ``si`` (:func:`in_si`)."""
        values, unit = self.columns[name]
        return in_si(values, unit, si, f"{name} (in {self.source})")


#: Units that say a column has none (it is in SI, or dimensionless, already).
NO_UNIT = ("", "1", "-")


def in_si(values, unit: str | None, si: str, what: str):
    """A column's ``values`` in its header's ``unit`` converted to the SI unit ``si``
    (none, or one of :data:`NO_UNIT`: as they are); ``what`` names the column in the
    message of a unit of the wrong dimension."""
    if unit is None or str(unit).strip() in NO_UNIT:
        return values
    return values * units.to_si(what, f"1 {str(unit).strip()}", si)


def read_table(
    path, *, delimiter: str | None = None, area: float | None = None, forces: bool = False
) -> Table:
    """The columns of a CSV data file (see the module docstring for what it may hold).

    Parameters
    ----------
    path : str or path-like
    delimiter : str, optional
        The delimiter; found from the header line when None.
    area : float, optional
        The sample's cross-section [m^2] (a pint quantity or a string with units is
        converted), to read a force as a stress and a flow rate as a flux.
    forces : bool
        Keep a force as a force: the column ``force``, in the unit of its header (an
        indentation test's; ``area`` is then not needed for it).

    Raises
    ------
    ValueError
        Naming the file (and the line and column where it applies): text in no known
        encoding, no header or no data, a header naming a column twice, a cell that is
        not a number, a unit of the wrong dimension, a force or a flow rate without an
        area.
    """
    path = Path(path)
    source = str(path)
    text = _decode(path.read_bytes(), source)
    lines = [line for line in text.splitlines() if line.strip()]
    if len(lines) < 2:
        raise ValueError(f"{source}: expected a header line and at least one row of data")
    if delimiter is None:
        delimiter = max((";", "\t", ","), key=lines[0].count) if lines[0] else ","
        if lines[0].count(delimiter) == 0:
            delimiter = ","
    rows = list(csv.reader(io.StringIO("\n".join(lines)), delimiter=delimiter))
    header, body = [h.strip() for h in rows[0]], rows[1:]
    if area is not None:
        area = units.to_si("area", area, "m^2")
    columns: dict[str, tuple[np.ndarray, str | None]] = {}
    read_as: dict[str, str] = {}
    for j, head in enumerate(header):
        try:
            kind, unit = parse_header(head)
        except ValueError as exc:
            raise ValueError(f"{source}: {exc} (column {j + 1})") from None
        if kind is None:
            continue
        values = _numbers(body, j, head, source, decimal_comma=delimiter != ",")
        kind, values, unit = _per_area(kind, values, unit, head, area, source, forces)
        if kind in columns:
            first = next(h for h, k in read_as.items() if k == kind)
            raise ValueError(
                f"{source}: the columns {first!r} and {head!r} are both read as {kind}; "
                "rename one of them"
            )
        columns[kind] = (values, unit)
        read_as[head] = kind
    return Table(source, tuple(header), columns, read_as)


def _decode(data: bytes, source: str) -> str:
    for bom, encoding in (
        (codecs.BOM_UTF8, "utf-8-sig"),
        (codecs.BOM_UTF16_LE, "utf-16"),
        (codecs.BOM_UTF16_BE, "utf-16"),
    ):
        if data.startswith(bom):
            try:
                return data.decode(encoding)
            except UnicodeDecodeError as exc:
                raise ValueError(
                    f"{source}: cannot be read as {encoding} text (its byte-order mark says "
                    f"so): {exc.reason} at byte {exc.start}"
                ) from None
    for encoding in _ENCODINGS:
        try:
            return data.decode(encoding)
        except UnicodeDecodeError:
            continue
    raise ValueError(
        f"{source}: cannot be read as text: neither UTF-8 nor Windows-1252 (save it as 'CSV UTF-8')"
    )


def _numbers(body, j: int, head: str, source: str, decimal_comma: bool) -> np.ndarray:
    values = np.empty(len(body))
    for i, row in enumerate(body):
        cell = row[j].strip() if j < len(row) else ""
        if decimal_comma and _DECIMAL_COMMA.match(cell):
            cell = cell.replace(",", ".")
        try:
            values[i] = float(cell)
        except ValueError:
            raise ValueError(
                f"{source}, line {i + 2}, column {head!r}: {cell!r} is not a number"
            ) from None
    return values


def _per_area(kind, values, unit, head, area, source, forces=False):
    """A force or a volume flow rate (by its name or its unit) over the area; the rest as
    read (a force too, with ``forces``)."""
    if kind in ("load", "flux") and unit is not None:
        per_area = {"load": "force", "flux": "flow_rate"}[kind]
        if _has_dimension(unit, _READ_AS[per_area][1]):
            kind = per_area
    if kind not in _READ_AS or (forces and kind == "force"):
        return kind, values, unit
    target, si = _READ_AS[kind]
    if area is None:
        raise ValueError(
            f"{source}: the column {head!r} is a {kind.replace('_', ' ')}: give the sample's "
            f"area (the material's area, --area) to read it as a {target}"
        )
    factor = 1.0 if unit is None else units.to_si(f"{head} (in {source})", f"1 {unit}", si)
    return target, values * (factor / area), None


def _has_dimension(unit: str, si: str) -> bool:
    try:
        units.to_si("unit", f"1 {unit}", si)
    except ValueError:
        return False
    return True

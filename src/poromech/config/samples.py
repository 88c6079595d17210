"""A population fit's samples in a run file, and a fit's posterior settings.

``[fit.samples.NAME]`` tables (or ``fit.samples = "samples.csv"``, a row per sample) give
each sample's data files, its own thickness, porosity or area, and its levels of
``fit.covariates``; ``fit.pooling`` says how each free parameter is pooled
(:func:`poromech.fit_population`); ``fit.posterior`` asks for :func:`poromech.sample_posterior`
after the fit.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field
from typing import Any

from .data import DataFile, read_data
from .schema import MISSING, Checker

__all__ = [
    "POSTERIOR_KEYS",
    "SAMPLE_KEYS",
    "Sample",
    "read_covariates",
    "read_pooling",
    "read_posterior",
    "read_samples",
]

#: A sample's keys in ``[fit.samples.NAME]``: its data, its own material, its covariates'
#: levels (the names of ``fit.covariates``).
SAMPLE_KEYS = ("data", "L", "phi0", "area")
#: ``fit.posterior``'s keys and their defaults (:func:`poromech.sample_posterior`).
POSTERIOR_KEYS = {"walkers": 32, "steps": 2000, "seed": 0}


@dataclass(frozen=True)
class Sample:
    """One sample of a population fit (``[fit.samples.NAME]``): its tests, its material
    (the [material] with the sample's own thickness, porosity and area) and its covariates'
    levels."""

    name: str
    data: tuple[DataFile, ...]
    material: Any
    levels: dict = field(default_factory=dict)


def read_covariates(c: Checker, value) -> tuple[str, ...] | None:
    if value is MISSING:
        return ()
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        c.add("fit.covariates", value, 'expected a list of the samples\' keys, e.g. ["bath"]')
        return None
    return tuple(value)


def read_pooling(c: Checker, value, free) -> dict | None:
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


def read_posterior(c: Checker, value) -> dict | None:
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


def read_samples(c, value, folder, problem, problem_section, observed, the_model, covariates):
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
        data = read_data(c, t.get("data", MISSING), folder, problem, problem_section, observed,
                     model, key=f"{key}.data")  # fmt: skip
        out.append(Sample(str(name), data, material, levels))
    return tuple(out)

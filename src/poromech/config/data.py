"""The data files of a fit: each a test's CSV file, read with its loading.

An entry of ``fit.data`` (or of a sample's ``data``) names a CSV file beside the run file,
or is a table that gives its file, its measured column and its own loading (the keys of
[problem] replacing its own). The files are read when the run file is checked
(:func:`read_experiment`): a missing file, a header without a unit it can read, a unit of
the wrong dimension or a value that is not a number is reported by its key.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from poromech.fitting import OBSERVABLES, Experiment

from .schema import MISSING, PROBLEM_KEYS, Checker
from .sections import read_problem

__all__ = ["DATA_KEYS", "DataFile", "read_data", "read_experiment"]

#: The keys of a data entry given as a table: its file, its measured column, its loading.
DATA_KEYS = ("file", "observed", *PROBLEM_KEYS)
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


def read_data(c, value, folder, problem, problem_section, observed, the_model, key="fit.data"):
    """The data files of a list (``fit.data``, or a sample's ``data``) read into
    :class:`DataFile` s, each issue noted by its key (``fit.data[1]``)."""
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

"""The ``[sweep]`` table of a run file: its checker and the sweep it describes.

Kept as it was while the run-file schema moves to one package for run,
sweep and fit.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from poromech.sweep.driver import sweep
from poromech.sweep.points import CHOICES as _CHOICES
from poromech.sweep.points import PARAMETERS, split_parameters
from poromech.sweep.points import case_errors as _case_errors
from poromech.sweep.tasks import TASKS

#: Keys of a run file's [sweep] table.
CONFIG_KEYS = ("task", "options", "axes", "fixed", "executor", "scheduler", "workers", "store")


def sweep_config_errors(table: Mapping[str, Any], prefix: str = "sweep") -> list[str]:
    """Every error in a run file's ``[sweep]`` table, each naming its key.

    The table::

        [sweep]
        task = "dynamics"               # "steady", "relaxation" or "dynamics"
        executor = "processes"          # "serial", "processes" or "dask"
        scheduler = "tcp://host:8786"   # with executor = "dask"
        workers = 2                     # with executor = "processes"
        store = "sweep-out"             # optional: the directory of finished points
        [sweep.options]                 # the task's options (Steady, Relaxation, Dynamics)
        times = [0.01, 0.1, 1.0]
        [sweep.axes]                    # a list is swept, a scalar is held fixed
        model = ["linear", "nonlinear-kKC"]
        load = [-0.1, -0.2]
        [sweep.fixed]                   # optional: parameters held fixed
        phi0 = 0.5

    Parameters
    ----------
    table : mapping
        The parsed table.
    prefix : str
        How the keys are named in the messages (``prefix.key``).

    Returns
    -------
    list of str
        Empty when the table is valid.
    """
    if not isinstance(table, Mapping):
        return [f"{prefix} = {table!r}: expected a table"]
    errors: list[str] = []

    def err(key: str, value, expected: str) -> None:
        errors.append(f"{prefix}.{key} = {value!r}: expected {expected}")

    for key in table:
        if key not in CONFIG_KEYS:
            err(key, table[key], f"no such key (the keys are: {', '.join(CONFIG_KEYS)})")
    name = table.get("task")
    if name not in TASKS:
        err("task", name, f"one of {', '.join(map(repr, TASKS))}")
    options = table.get("options", {})
    if not isinstance(options, Mapping):
        err("options", options, "a table of the task's options")
    elif name in TASKS:
        valid = [f.name for f in dataclasses.fields(TASKS[name])]
        unknown = [k for k in options if k not in valid]
        for k in unknown:
            err(f"options.{k}", options[k], f"an option of {name!r}: {', '.join(valid) or 'none'}")
        if not unknown:
            try:
                TASKS[name](**options)
            except (TypeError, ValueError) as exc:
                err("options", dict(options), f"valid options ({exc})")
    merged: dict[str, list] = {}
    seen: set[str] = set()
    if "axes" not in table:
        err("axes", None, "a table of the swept parameters")
    for part in ("axes", "fixed"):
        sub = table.get(part, {})
        if not isinstance(sub, Mapping):
            err(part, sub, "a table of parameters")
            continue
        for k, v in sub.items():
            where = f"{part}.{k}"
            if k not in PARAMETERS:
                err(where, v, f"a parameter: {', '.join(PARAMETERS)}")
            elif k in seen:
                err(where, v, "a parameter given once (it is in sweep.axes too)")
            else:
                seen.add(k)
                try:
                    ax, fx = split_parameters({k: v})
                except ValueError as exc:
                    err(where, v, f"a value or a list of values ({exc})")
                    continue
                values = ax.get(k, [fx.get(k)])
                wrong = [x for x in values if _case_errors({k: x})]
                if wrong:
                    expected = (
                        f"one of {', '.join(map(repr, _CHOICES[k]))}"
                        if k in _CHOICES
                        else "a real number"
                    )
                    err(where, v, expected + ("" if part == "fixed" else " (or a list of them)"))
                else:
                    merged[k] = values
    imposed = {k: 0.0 for k in ("pressure_drop", "flux") if k in merged}
    for kind in merged.get("problem", [None]):
        if kind in (None, *_CHOICES["problem"]):
            case = {**imposed, **({"problem": kind} if kind else {})}
            for e in _case_errors(case):
                err("axes", "...", f"a consistent problem: {e}")
    executor = table.get("executor", "processes")
    scheduler = table.get("scheduler")
    address = isinstance(executor, str) and "://" in executor
    if executor not in ("serial", "processes", "dask") and not address:
        err("executor", executor, "'serial', 'processes', 'dask' or a scheduler address")
    if executor == "dask" and not (isinstance(scheduler, str) and "://" in scheduler):
        err("scheduler", scheduler, "a Dask scheduler address such as 'tcp://host:8786'")
    if scheduler is not None and executor != "dask":
        err("scheduler", scheduler, "no scheduler unless executor = 'dask'")
    workers = table.get("workers")
    if workers is not None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            err("workers", workers, "an integer >= 1")
        elif executor != "processes":
            err("workers", workers, "no workers unless executor = 'processes'")
    store = table.get("store")
    if store is not None and not isinstance(store, str):
        err("store", store, "a directory path (a string)")
    return errors


def sweep_from_config(
    table: Mapping[str, Any],
    *,
    base_dir: str | os.PathLike | None = None,
    executor: str | Any | None = None,
    store: str | os.PathLike | None = None,
    progress: bool = True,
):
    """Run the sweep that a run file's ``[sweep]`` table describes.

    Parameters
    ----------
    table : mapping
        The parsed ``[sweep]`` table (see :func:`sweep_config_errors`).
    base_dir : str or PathLike, optional
        Directory that a relative ``store`` is taken from (the run file's).
    executor : str or dask.distributed.Client, optional
        Overrides the table's executor (for a command line's ``--scheduler``).
    store : str or PathLike, optional
        Overrides the table's store.
    progress : bool
        Show a progress bar.

    Returns
    -------
    xarray.Dataset
        As :func:`sweep`.

    Raises
    ------
    ValueError
        Listing every error of the table at once, before any work starts.
    """
    errors = sweep_config_errors(table)
    if errors:
        raise ValueError("invalid [sweep] table:\n  " + "\n  ".join(errors))
    task = TASKS[table["task"]](**table.get("options", {}))
    if executor is None:
        executor = table.get("executor", "processes")
        if executor == "dask":
            executor = table["scheduler"]
    if store is None and table.get("store") is not None:
        store = Path(table["store"])
        if base_dir is not None and not store.is_absolute():
            store = Path(base_dir) / store
    return sweep(
        task,
        executor=executor,
        store=store,
        progress=progress,
        workers=table.get("workers"),
        **table["axes"],
        **table.get("fixed", {}),
    )

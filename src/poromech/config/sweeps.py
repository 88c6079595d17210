"""The [sweep] section of a run file: a parameter sweep around the file's case.

The section::

    [sweep]
    task = "dynamics"               # "steady", "relaxation" or "dynamics"
    executor = "auto"               # "auto", "serial", "processes" or "dask"
    scheduler = "tcp://host:8786"   # with executor = "dask"
    workers = 2                     # with executor = "processes" or "auto"
    store = "sweep-out"             # optional: the directory of finished points
    [sweep.options]                 # the task's options (Steady, Relaxation, Dynamics)
    times = [0.01, 0.1, 1.0]
    [sweep.axes]                    # a list is swept, a single value is held fixed
    model = ["linear", "nonlinear-kKC"]
    load = ["-1 kPa", "-2 kPa"]     # numbers in SI units, or strings with units
    [sweep.fixed]                   # optional: parameters held fixed
    phi0 = 0.5

The parameters are those of :data:`poromech.sweep.PARAMETERS`. The rest of
the file gives the defaults of every point: the material parameters that
[material] gives, the model of [model] (unless the sweep names the model or
one of its parts), and the constant loads of [problem] (``load`` unless the
sweep names it; the imposed pressure drop or flux unless the sweep names
``problem``, ``pressure_drop`` or ``flux``). :func:`read_sweep` checks the
section into a :class:`Sweep`; :meth:`Sweep.run` runs it with
:func:`poromech.sweep.sweep`.
"""

from __future__ import annotations

import dataclasses
import difflib
import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from poromech import units
from poromech.laws import law_parameters
from poromech.models import MODELS, Model
from poromech.problems import FluidDriven

from .schema import (
    CHOICES,
    MATERIAL_RULES,
    MISSING,
    PROBLEM_TYPES,
    SWEEP_KEYS,
    Checker,
    contained,
)

# the module (the package's attribute ``poromech.sweep`` is the function)
sweep_module = importlib.import_module("poromech.sweep")

EXECUTORS = ("auto", "serial", "processes", "dask")
MODEL_PARAMETERS = ("model", "elasticity", "permeability", "kinematics")
DRIVE_PARAMETERS = ("problem", "pressure_drop", "flux")


@dataclass(frozen=True)
class Sweep:
    """A checked [sweep] section.

    Attributes
    ----------
    task : str
        A built-in task of :data:`poromech.sweep.TASKS`.
    options : dict
        The task's options.
    axes : dict of str to list
        The swept parameters, in order, values in SI units.
    fixed : dict of str to scalar
        The parameters held fixed, with the defaults from the rest of the file.
    executor : str
        ``"auto"`` (the default), ``"serial"``, ``"processes"`` or a Dask scheduler address.
    workers : int or None
        Worker processes of the ``"processes"`` executor.
    store : str or None
        The directory of finished points, inside the run file's folder.
    """

    task: str
    axes: dict[str, list]
    fixed: dict[str, Any] = field(default_factory=dict)
    options: dict[str, Any] = field(default_factory=dict)
    executor: str = "auto"
    workers: int | None = None
    store: str | None = None

    def arguments(
        self,
        base_dir: str | Path | None = None,
        *,
        executor: Any = None,
        store: str | Path | None = None,
        allow_network: bool = False,
    ) -> tuple[Any, dict[str, Any]]:
        """The task and the keyword arguments of :func:`poromech.sweep.sweep`.

        ``executor`` and ``store`` override the section's (a command line's
        ``--scheduler``); a relative store is taken from ``base_dir``. A network
        address that only the file names is used only with ``allow_network``: a
        file alone never makes poromech connect anywhere.

        Raises
        ------
        ValueError
            For a scheduler address from the file without ``allow_network``.
        """
        if executor is None and "://" in str(self.executor) and not allow_network:
            raise ValueError(
                f"sweep.scheduler = {self.executor!r}: the run file names a network address, "
                "which is used only when the command line allows it; give --allow-network "
                "to connect to it, or --scheduler ADDRESS"
            )
        task = sweep_module.TASKS[self.task](**self.options)
        if store is None and self.store is not None:
            store = Path(self.store)
            if base_dir is not None and not store.is_absolute():
                store = contained(base_dir, self.store, "sweep.store")
        kwargs = {
            "executor": self.executor if executor is None else executor,
            "store": store,
            "workers": self.workers,
            **self.axes,
            **self.fixed,
        }
        return task, kwargs

    def run(
        self,
        base_dir: str | Path | None = None,
        *,
        executor: Any = None,
        store: str | Path | None = None,
        progress: bool = True,
        allow_network: bool = False,
    ):
        """Run the sweep (see :meth:`arguments`): the Dataset of :func:`poromech.sweep.sweep`."""
        task, kwargs = self.arguments(
            base_dir, executor=executor, store=store, allow_network=allow_network
        )
        return sweep_module.sweep(task, progress=progress, **kwargs)


def read_sweep(
    c: Checker,
    section: Any,
    material: dict[str, float],
    the_model: Model | None,
    problem: Any,
    problem_section: Any,
) -> Sweep | None:
    """The [sweep] section, with the defaults of its points from the rest of the file.

    ``material`` holds the parameters that [material] gives (SI), ``the_model``
    and ``problem`` the file's case (None where absent), ``problem_section``
    the [problem] table as parsed.
    """
    if not isinstance(section, dict):
        c.add("sweep", section, "expected a table")
        return None
    t = c.table("sweep", section, SWEEP_KEYS)
    before = len(c.issues)
    task = _read_task(c, t)
    axes, fixed = _read_parameters(c, t)
    _check_problem(c, {**axes, **fixed})
    executor = _read_executor(c, t)
    store = t.get("store")
    if store is not None and (not isinstance(store, str) or not store.strip()):
        c.add("sweep.store", store, "expected a directory path (a string)")
    elif store is not None:
        store = c.inside("sweep.store", store)
    named = set(axes) | set(fixed)
    defaults = _defaults(c, named, material, the_model, problem, problem_section)
    if len(c.issues) > before:
        return None
    return Sweep(
        task=task,
        axes=axes,
        fixed={**fixed, **defaults},
        options=dict(t.get("options", {})),
        executor=executor,
        workers=t.get("workers"),
        store=store,
    )


def _read_task(c: Checker, t: dict) -> str | None:
    tasks = sweep_module.TASKS
    if "task" not in t:
        c.add("sweep.task", MISSING, f"one of {', '.join(tasks)}")
        return None
    name = c.choice("sweep.task", t["task"], tasks)
    options = t.get("options", {})
    if not isinstance(options, dict):
        c.add("sweep.options", options, "expected a table of the task's options")
        return name
    if name is None:
        return None
    valid = [f.name for f in dataclasses.fields(tasks[name])]
    unknown = [k for k in options if k not in valid]
    for k in unknown:
        c.add(
            f"sweep.options.{k}", options[k], f"an option of {name!r}: {', '.join(valid) or 'none'}"
        )
    if not unknown:
        try:
            tasks[name](**options)
        except (TypeError, ValueError) as exc:
            c.add("sweep.options", options, f"valid options of {name!r} ({exc})")
    return name


def _read_parameters(c: Checker, t: dict) -> tuple[dict[str, list], dict[str, Any]]:
    """The swept and the fixed parameters, checked and in SI units."""
    parameters = sweep_module.PARAMETERS
    axes: dict[str, list] = {}
    fixed: dict[str, Any] = {}
    seen: set[str] = set()
    if "axes" not in t:
        c.add("sweep.axes", MISSING, "a table of the swept parameters")
    for part in ("axes", "fixed"):
        sub = t.get(part, {})
        if not isinstance(sub, dict):
            c.add(f"sweep.{part}", sub, "expected a table of parameters")
            continue
        for name, value in sub.items():
            key = f"sweep.{part}.{name}"
            if name not in parameters:
                close = difflib.get_close_matches(name, parameters, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                c.add(
                    key, value, f"unknown parameter; expected one of {', '.join(parameters)}{hint}"
                )
            elif name in seen:
                c.add(key, value, "a parameter given once (it is in sweep.axes too)")
            elif isinstance(value, list) and part == "fixed":
                c.add(key, value, "expected a single value (a swept parameter goes in sweep.axes)")
            elif isinstance(value, list):
                values = [_read_value(c, f"{key}[{i}]", name, v) for i, v in enumerate(value)]
                if all(v is not None for v in values):
                    try:
                        sweep_module.split_parameters({name: values})
                    except ValueError as exc:
                        c.add(key, value, f"expected a list of distinct values ({exc})")
                    else:
                        axes[name] = values
            else:
                single = _read_value(c, key, name, value)
                if single is not None:
                    fixed[name] = single
            seen.add(name)
    return axes, fixed


def _read_value(c: Checker, key: str, name: str, value: Any):
    """One value of a parameter: a choice by name, or a number (SI or with units)."""
    if name in CHOICES:
        return c.choice(key, value, CHOICES[name])
    rule, test = MATERIAL_RULES.get(name, ("", None))
    return c.number(key, value, units.SI_UNITS.get(name, "dimensionless"), rule, test)


def _check_problem(c: Checker, parameters: dict[str, Any]) -> None:
    """Every kind of problem the points describe takes the loads they give."""
    imposed = {k: 0.0 for k in ("pressure_drop", "flux") if k in parameters}
    kinds = parameters.get("problem", [None])
    for kind in kinds if isinstance(kinds, list) else [kinds]:
        if kind not in (None, *PROBLEM_TYPES):
            continue
        try:
            sweep_module.make_case(**imposed, **({"problem": kind} if kind else {}))
        except ValueError as exc:
            c.add("sweep.axes", "...", f"a consistent problem: {exc}")


def _read_executor(c: Checker, t: dict) -> str | None:
    executor = t.get("executor", "auto")
    scheduler = t.get("scheduler")
    address = isinstance(executor, str) and "://" in executor
    if executor not in EXECUTORS and not address:
        c.add(
            "sweep.executor",
            executor,
            "expected 'auto', 'serial', 'processes', 'dask' or a scheduler address",
        )
    if executor == "dask" and not (isinstance(scheduler, str) and "://" in scheduler):
        c.add(
            "sweep.scheduler",
            MISSING if scheduler is None else scheduler,
            "a Dask scheduler address such as 'tcp://host:8786' (with executor = 'dask')",
        )
    if scheduler is not None and executor != "dask":
        c.add("sweep.scheduler", scheduler, "no scheduler unless executor = 'dask'")
    workers = t.get("workers")
    if workers is not None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            c.add("sweep.workers", workers, "expected an integer >= 1")
        elif executor not in ("processes", "auto"):
            c.add("sweep.workers", workers, "no workers unless executor = 'processes' or 'auto'")
    return scheduler if executor == "dask" else executor


def _defaults(c, named, material, the_model, problem, problem_section) -> dict[str, Any]:
    """The parameters the rest of the file gives every point, unless the sweep names them."""
    out: dict[str, Any] = {}
    if the_model is not None and None in the_model.parts:  # laws with other shape parameters
        tuned = {
            **law_parameters(the_model.elasticity),
            **law_parameters(the_model.permeability),
        }
        c.add(
            "sweep",
            "...",
            "the points of a [sweep] build their laws by name, with the default shape "
            f"parameters; this [model] sets {', '.join(f'{k} = {v:g}' for k, v in tuned.items())}"
            ": drop them from [model] for the sweep",
        )
    lateral = {"Lambda", "poisson"}
    for name, value in material.items():
        if name not in named and not (name in lateral and lateral & named):
            out[name] = value
    if the_model is not None and not named & set(MODEL_PARAMETERS):
        name = next((n for n, s in MODELS.items() if s.parts == the_model.parts), None)
        if name is not None:
            out["model"] = name
        else:
            out.update(
                zip(("elasticity", "permeability", "kinematics"), the_model.parts, strict=True)
            )
    if problem is None:
        return out
    loads = []
    if "load" in problem_section and "load" not in named:
        loads.append("load")
    if isinstance(problem, FluidDriven) and not named & set(DRIVE_PARAMETERS):
        loads.append(problem.imposed)
    for name in loads:
        value = getattr(problem, name)
        if callable(value):
            c.add(
                f"problem.{name}",
                problem_section.get(name, "..."),
                "a constant for the points of the [sweep] (or sweep it in sweep.axes)",
            )
        else:
            out[name] = float(value)
    return out

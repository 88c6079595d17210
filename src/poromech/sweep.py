"""Parameter sweeps: one task at every point of a grid of parameters.

:func:`sweep` evaluates a *task* at every combination of the swept
parameters and returns an :class:`xarray.Dataset` with one dimension per
swept parameter::

    ds = sweep(
        "steady",
        model=["linear", "nonlinear-k0", "nonlinear-kKC"],
        pressure_drop=np.linspace(0.1, 1.0, 10),
        phi0=[0.3, 0.5, 0.7],
        store="steady-sweep",
    )
    ds.delta.sel(model="nonlinear-kKC", phi0=0.5)

Parameters
----------
A keyword whose value is a list, a tuple, a range or a 1-D array is swept
(one dimension, in the order given); a scalar (number, string, bool) is held
fixed (a scalar coordinate of the Dataset). The built-in tasks understand the
parameters in :data:`PARAMETERS`: the model (``model``, by the paper's names,
and optionally ``elasticity``, ``permeability`` and ``kinematics`` to change
its parts), the material (``phi0``, ``M``, ``Lambda``, ``poisson``, ``k0``,
``mu``, ``L``) and the problem (``problem``, ``load``, ``pressure_drop``,
``flux``); :func:`make_case` turns them into a Model and a problem. Every
point is described by such plain values, never by closures, so that it can be
sent to other processes and machines. A coordinate named like a Dataset method
is read by item: ``ds["load"]``, not ``ds.load``.

Tasks
-----
``"steady"`` (:class:`Steady`)
    The exact steady state: ``delta``, ``flux``, ``pressure_drop``.
``"relaxation"`` (:class:`Relaxation`)
    The relaxation time ``tau`` of the late approach to the steady state.
``"dynamics"`` (:class:`Dynamics`)
    ``delta``, ``flux`` and ``pressure_drop`` at given times (dimension ``t``).
A user task is any picklable callable ``f(**parameters)`` that returns a dict
of numbers, numpy arrays (dimensions ``<name>_0``, ``<name>_1``, ...) or
xarray DataArrays (their dimensions and coordinates are kept); it may use any
parameter names. Outputs are stored as floats. The built-in tasks leave out an
output that is also a parameter of the point (an imposed pressure drop is not
returned again).

Executors
---------
``"serial"`` runs in this process; ``"processes"`` (the default) on a pool of
local worker processes; a Dask scheduler address (``"tcp://host:8786"``) or a
``dask.distributed.Client`` on a Dask cluster (``pip install poromech[dask]``).

Failures, interruptions and the store
-------------------------------------
A point whose task raises an exception (a load past the model's limit gives a
``ValueError``, a failed time integration a ``SolverError``) is recorded with
its message in the string variable ``error`` and NaN values; the other points
go on. ``error`` is ``""`` where a point succeeded.

With ``store`` a directory, each point is written there as soon as it
finishes, as one NetCDF file (``points/<key>.nc``, written to a temporary name
and renamed, so that a file is either complete or absent); ``sweep.json``
records the task and the last sweep's parameters. One sweep at a time may
write to a store. Writing a point costs a few milliseconds, more than a
steady state takes: a store pays off for the costlier tasks.
A rerun with the same store computes only the points that are not there yet
(its parameters may differ: any point already computed with the same
parameter values is reused), so a sweep stopped by Ctrl-C or by a killed
process loses only the points that were running. Points that failed in their
task are stored too, and are not tried again unless ``retry_failed=True``
(the only case in which a point's file is replaced).
A point is keyed by its parameter values under one task: after changing what
a user task computes, use a new store. A worker process that dies is replaced
and its points are tried again (the process pool isolates the point that
kills it; Dask retries tasks from lost workers); a point that keeps killing
its worker is recorded as failed but not stored, so that a rerun tries again.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import hashlib
import json
import math
import multiprocessing
import numbers
import os
import pickle
import signal
import uuid
from collections import deque
from collections.abc import Callable, Mapping
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from poromech.analysis import relaxation_time
from poromech.laws import ELASTICITY, PERMEABILITY
from poromech.material import Material
from poromech.models import MODELS, Model, model_from_parts
from poromech.problems import Consolidation, FluidDriven, Problem
from poromech.solver import DEFAULT_ATOL, DEFAULT_RTOL, solve
from poromech.steady import steady_state

#: Model of a point that names none (the command line's default).
DEFAULT_MODEL = "nonlinear-kKC"
#: Times a worker process may die running one point alone before the point is failed.
MAX_ATTEMPTS = 3
#: Points in flight per worker process (keeps the workers busy while results are written).
IN_FLIGHT_PER_WORKER = 2
#: Seconds to wait for a Dask scheduler given by its address.
CONNECT_TIMEOUT = 10.0
#: Format tag and version of a store's ``sweep.json``.
STORE_FORMAT = "poromech-sweep"
STORE_VERSION = 1

#: The parameters that the built-in tasks understand: name -> (units, meaning).
PARAMETERS: dict[str, tuple[str, str]] = {
    "model": ("", "model name: " + ", ".join(MODELS)),
    "elasticity": ("", "elasticity law: 'linear' or 'hencky'"),
    "permeability": ("", "permeability law: 'constant' or 'kozeny-carman'"),
    "kinematics": ("", "kinematics: 'exact' or 'linear'"),
    "phi0": ("1", "relaxed porosity"),
    "M": ("Pa", "oedometric modulus"),
    "Lambda": ("Pa", "Lame first parameter"),
    "poisson": ("1", "drained Poisson ratio"),
    "k0": ("m^2", "relaxed permeability"),
    "mu": ("Pa s", "pore-fluid viscosity"),
    "L": ("m", "relaxed sample length"),
    "problem": ("", "problem: 'consolidation' or 'fluid-driven'"),
    "load": ("Pa", "applied effective stress at the free edge"),
    "pressure_drop": ("Pa", "imposed pressure drop p(delta) - p(L)"),
    "flux": ("m/s", "imposed total volume flux"),
}

_MATERIAL_PARAMETERS = ("phi0", "M", "Lambda", "poisson", "k0", "mu", "L")
_CHOICES = {
    "model": tuple(MODELS),
    "elasticity": tuple(ELASTICITY),
    "permeability": tuple(PERMEABILITY),
    "kinematics": ("exact", "linear"),
    "problem": ("consolidation", "fluid-driven"),
}
_OUTPUTS = {
    "delta": ("m", "deflection of the free edge"),
    "flux": ("m/s", "total volume flux q"),
    "pressure_drop": ("Pa", "pressure drop p(delta) - p(L)"),
    "tau": ("s", "relaxation time"),
}

Scalar = str | bool | int | float


# --- points: plain parameter values -> model and problem ---


def make_case(**parameters: Scalar) -> tuple[Model, Problem]:
    """The model and the problem that a point's parameters describe.

    Parameters
    ----------
    **parameters
        Any of :data:`PARAMETERS`. ``model`` (default ``"nonlinear-kKC"``)
        names one of the paper's five models; ``elasticity``,
        ``permeability`` and ``kinematics`` replace its parts (a combination
        that is one of the five gets that name, any other is ``"custom"``).
        The material parameters default to :class:`~poromech.material.Material`'s.
        ``problem`` defaults to ``"fluid-driven"`` when ``pressure_drop`` or
        ``flux`` is given and to ``"consolidation"`` otherwise; ``load``
        defaults to 0.

    Returns
    -------
    (Model, Consolidation or FluidDriven)

    Raises
    ------
    ValueError
        For an unknown parameter or choice, an inconsistent problem, or
        parameters out of range (raised by Material and the problems).
    """
    errors = _case_errors(parameters)
    if errors:
        raise ValueError("; ".join(errors))
    material = Material(**{k: parameters[k] for k in _MATERIAL_PARAMETERS if k in parameters})
    base = parameters.get("model", DEFAULT_MODEL)
    parts = list(MODELS[base].parts)
    for i, name in enumerate(("elasticity", "permeability", "kinematics")):
        parts[i] = parameters.get(name, parts[i])
    mdl = model_from_parts(*parts, material=material)
    load = parameters.get("load", 0.0)
    if _problem_kind(parameters) == "consolidation":
        return mdl, Consolidation(load)
    return mdl, FluidDriven(
        pressure_drop=parameters.get("pressure_drop"), flux=parameters.get("flux"), load=load
    )


def _problem_kind(parameters: Mapping[str, Any]) -> str:
    if "problem" in parameters:
        return parameters["problem"]
    driven = "pressure_drop" in parameters or "flux" in parameters
    return "fluid-driven" if driven else "consolidation"


def _case_errors(parameters: Mapping[str, Any]) -> list[str]:
    """What is wrong with a point's parameters, short of numerical ranges."""
    errors = []
    for name, value in parameters.items():
        if name not in PARAMETERS:
            errors.append(
                f"unknown parameter {name!r}; the built-in tasks take: {', '.join(PARAMETERS)}"
            )
        elif name in _CHOICES:
            if value not in _CHOICES[name]:
                errors.append(
                    f"{name} = {value!r} is not one of: {', '.join(map(repr, _CHOICES[name]))}"
                )
        elif isinstance(value, bool) or not isinstance(value, numbers.Real):
            errors.append(f"{name} = {value!r} must be a real number")
    if errors:
        return errors
    kind = _problem_kind(parameters)
    given = [n for n in ("pressure_drop", "flux") if n in parameters]
    if kind == "consolidation" and given:
        errors.append(
            f"a consolidation problem takes no {' or '.join(given)}; "
            "set problem = 'fluid-driven' or leave them out"
        )
    if kind == "fluid-driven" and len(given) != 1:
        errors.append(
            "a fluid-driven problem needs exactly one of pressure_drop and flux, "
            f"got {', '.join(given) if given else 'neither'}"
        )
    return errors


# --- tasks ---


@dataclass(frozen=True)
class Steady:
    """Task: the exact steady state (Secs. IV.A, V.A, App. D).

    Returns ``delta`` [m], ``flux`` [m/s] and ``pressure_drop`` [Pa] of
    :func:`~poromech.steady.steady_state`, less any that is a parameter.
    """

    name = "steady"
    parameters = frozenset(PARAMETERS)

    def __call__(self, **parameters: Scalar) -> dict[str, Any]:
        mdl, problem = make_case(**parameters)
        s = steady_state(mdl, problem, points=2)
        return _described(
            {"delta": s.delta, "flux": s.flux, "pressure_drop": s.pressure_drop}, parameters
        )


@dataclass(frozen=True)
class Relaxation:
    """Task: the relaxation time ``tau`` [s] of delta(t) (paper Figs. 5, 6, 10, 11).

    Parameters
    ----------
    method : {"eigenvalue", "fit"}
        See :func:`~poromech.analysis.relaxation_time`.
    """

    method: Literal["eigenvalue", "fit"] = "eigenvalue"
    name = "relaxation"
    parameters = frozenset(PARAMETERS)

    def __post_init__(self):
        if self.method not in ("eigenvalue", "fit"):
            raise ValueError(f"method must be 'eigenvalue' or 'fit', got {self.method!r}")

    def __call__(self, **parameters: Scalar) -> dict[str, Any]:
        mdl, problem = make_case(**parameters)
        return _described({"tau": relaxation_time(mdl, problem, method=self.method)}, parameters)


@dataclass(frozen=True)
class Dynamics:
    """Task: delta, flux and pressure drop at given times after a step load.

    Runs :func:`~poromech.solver.solve` to the last time and returns
    ``delta`` [m], ``flux`` [m/s] and ``pressure_drop`` [Pa] (less any that
    is a parameter) along a dimension ``t``.

    Parameters
    ----------
    times : sequence of float
        Output times, increasing and > 0: in seconds, or in units of each
        point's T_pe with ``time_scale="T_pe"`` (the same with the default
        material).
    time_scale : {"T_pe", "s"}
        Units of ``times`` (and of the coordinate ``t``).
    cells, rtol, atol
        Passed to :func:`~poromech.solver.solve`.
    """

    times: tuple[float, ...] = (0.01, 0.1, 1.0)
    time_scale: Literal["T_pe", "s"] = "T_pe"
    cells: int = 500
    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL
    name = "dynamics"
    parameters = frozenset(PARAMETERS)

    def __post_init__(self):
        times = tuple(float(t) for t in np.atleast_1d(np.asarray(self.times, dtype=float)))
        if not times or not all(math.isfinite(t) and t > 0 for t in times):
            raise ValueError(f"times must be finite and > 0, got {self.times!r}")
        if any(b <= a for a, b in zip(times, times[1:], strict=False)):
            raise ValueError(f"times must be strictly increasing, got {self.times!r}")
        object.__setattr__(self, "times", times)
        if self.time_scale not in ("T_pe", "s"):
            raise ValueError(f"time_scale must be 'T_pe' or 's', got {self.time_scale!r}")

    def __call__(self, **parameters: Scalar) -> dict[str, Any]:
        import xarray as xr

        mdl, problem = make_case(**parameters)
        scale = mdl.material.T_pe if self.time_scale == "T_pe" else 1.0
        t = np.asarray(self.times) * scale
        run = solve(mdl, problem, t[-1], t_eval=t, cells=self.cells, rtol=self.rtol, atol=self.atol)
        coords = {
            "t": ("t", np.asarray(self.times), {"units": self.time_scale, "long_name": "time"})
        }
        out = {}
        for name, value in _described(
            {"delta": run.delta, "flux": run.flux, "pressure_drop": run.pressure_drop}, parameters
        ).items():
            out[name] = xr.DataArray(value.data, dims="t", coords=coords, attrs=value.attrs)
        return out


#: The built-in tasks by name.
TASKS: dict[str, type] = {"steady": Steady, "relaxation": Relaxation, "dynamics": Dynamics}


@dataclass(frozen=True)
class _Described:
    data: Any
    attrs: dict


def _described(values: dict[str, Any], parameters: Mapping[str, Any]) -> dict[str, _Described]:
    """The outputs that are not parameters, with their units and long names."""
    return {
        name: _Described(value, {"units": _OUTPUTS[name][0], "long_name": _OUTPUTS[name][1]})
        for name, value in values.items()
        if name not in parameters
    }


def _task(task) -> Callable[..., Mapping[str, Any]]:
    if isinstance(task, str):
        if task not in TASKS:
            raise ValueError(f"unknown task {task!r}; the built-in tasks are: {', '.join(TASKS)}")
        return TASKS[task]()
    if not callable(task):
        raise ValueError(
            f"task must be a built-in task's name ({', '.join(TASKS)}) or a callable, got {task!r}"
        )
    return task


def task_key(task) -> str:
    """A stable description of a task: what its stored points are keyed under.

    The repr of a dataclass task (its options included), the qualified name
    of a function or of a callable's class otherwise.
    """
    if dataclasses.is_dataclass(task) and not isinstance(task, type):
        return f"{type(task).__module__}.{task!r}"
    owner = task if callable(task) and hasattr(task, "__qualname__") else type(task)
    return f"{getattr(owner, '__module__', '?')}.{owner.__qualname__}"


# --- one point's outcome ---


@dataclass(frozen=True)
class Output:
    """One output of a point: float data on its own dimensions."""

    dims: tuple[str, ...]
    data: np.ndarray
    coords: dict[str, tuple[np.ndarray, dict]] = field(default_factory=dict)
    attrs: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Outcome:
    """What a point gave: its outputs, or the error that stopped it (``""`` if none).

    ``stored`` is False for failures of the machinery (a worker that kept
    dying), which a rerun should try again.
    """

    outputs: dict[str, Output]
    error: str = ""
    stored: bool = True


def _evaluate(task, parameters: dict[str, Scalar]) -> Outcome:
    """Run a task at one point; an exception becomes the point's error."""
    try:
        return Outcome(_outputs(task(**parameters), parameters))
    except Exception as exc:  # noqa: BLE001 - every failure of a point is recorded
        return Outcome({}, f"{type(exc).__name__}: {exc}")


def _outputs(result, parameters: Mapping[str, Any]) -> dict[str, Output]:
    """A task's result as Outputs, checked: numeric data, no clash with the parameters."""
    if not isinstance(result, Mapping):
        raise TypeError(f"a task must return a dict of outputs, got {type(result).__name__}")
    outputs: dict[str, Output] = {}
    seen: dict[str, np.ndarray] = {}
    for name, value in result.items():
        if not isinstance(name, str) or not name:
            raise TypeError(f"output names must be non-empty strings, got {name!r}")
        if name in parameters or name == "error":
            raise ValueError(f"output {name!r} has the name of a parameter (or of 'error')")
        attrs: dict = {}
        coords: dict[str, tuple[np.ndarray, dict]] = {}
        dims = None
        if isinstance(value, _Described):
            value, attrs = value.data, dict(value.attrs)
        if hasattr(value, "dims") and hasattr(value, "coords"):  # an xarray DataArray
            dims = tuple(str(d) for d in value.dims)
            attrs = {**dict(value.attrs), **attrs}
            for d in dims:
                if d in value.coords:
                    c = value.coords[d]
                    coords[d] = (np.asarray(c.values), dict(c.attrs))
            value = value.values
        if value is None:
            raise TypeError(f"output {name!r} is None; a task returns numbers or arrays")
        try:
            data = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(
                f"output {name!r} must be a number or an array of numbers, got {value!r}"
            ) from None
        if dims is None:
            dims = tuple(f"{name}_{i}" for i in range(data.ndim))
        for d in dims:
            if d in parameters:
                raise ValueError(f"output {name!r} has a dimension {d!r} named like a parameter")
            if d in coords:
                known = seen.setdefault(d, coords[d][0])
                if known.shape != coords[d][0].shape or np.any(known != coords[d][0]):
                    raise ValueError(f"outputs disagree on the coordinate {d!r}")
        outputs[name] = Output(dims, data, coords, attrs)
    return outputs


# --- the store ---


def _canonical(value: Scalar):
    if isinstance(value, str | bool):
        return value
    return float(value)


def point_key(parameters: Mapping[str, Scalar]) -> str:
    """The key of a point in a store: a hash of its parameter values.

    Numbers are compared as floats (``0`` and ``0.0`` are the same point).
    """
    text = json.dumps(
        {k: _canonical(v) for k, v in parameters.items()}, sort_keys=True, separators=(",", ":")
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]


class Store:
    """A directory of finished points, one NetCDF file each, never rewritten.

    Parameters
    ----------
    path : str or PathLike
        The directory (created if missing).
    task : str
        The task key (:func:`task_key`); a store holds the points of one task.

    Raises
    ------
    ValueError
        If the directory holds the points of another task, or is not a store.
    """

    def __init__(self, path, task: str):
        self.path = Path(path)
        self.points = self.path / "points"
        manifest = self.path / "sweep.json"
        if manifest.exists():
            meta = json.loads(manifest.read_text(encoding="utf-8"))
            if meta.get("format") != STORE_FORMAT:
                raise ValueError(f"store = {str(self.path)!r} is not a poromech sweep store")
            if meta.get("task") != task:
                raise ValueError(
                    f"store = {str(self.path)!r} holds points of the task {meta.get('task')!r}, "
                    f"not {task!r}; use another store for another task"
                )
        elif self.path.exists() and any(self.path.iterdir()):
            raise ValueError(
                f"store = {str(self.path)!r} is a directory that is not empty and not a "
                "poromech sweep store (it has no sweep.json)"
            )
        self.task = task
        self.points.mkdir(parents=True, exist_ok=True)
        if not manifest.exists():
            self.describe({}, {})
        for stale in self.points.glob(".tmp-*"):  # left by a process killed while writing
            stale.unlink(missing_ok=True)
        self._done = {p.stem for p in self.points.glob("*.nc")}

    def describe(self, axes: Mapping[str, list], fixed: Mapping[str, Scalar]) -> None:
        """Record the task and the current sweep's parameters in ``sweep.json``."""
        meta = {
            "format": STORE_FORMAT,
            "version": STORE_VERSION,
            "task": self.task,
            "axes": {k: [_json_scalar(v) for v in vs] for k, vs in axes.items()},
            "fixed": {k: _json_scalar(v) for k, v in fixed.items()},
        }
        _atomic_write(self.path / "sweep.json", json.dumps(meta, indent=1).encode())

    def __contains__(self, key: str) -> bool:
        return key in self._done

    def write(self, key: str, parameters: Mapping[str, Scalar], outcome: Outcome) -> None:
        """Write one finished point (complete or not at all)."""
        ds = _point_dataset(outcome)
        ds.attrs.update(
            task=self.task,
            error=outcome.error,
            parameters=json.dumps({k: _json_scalar(v) for k, v in parameters.items()}),
        )
        tmp = self.points / f".tmp-{key}-{os.getpid()}-{uuid.uuid4().hex[:8]}.part"
        try:
            ds.to_netcdf(tmp, engine="h5netcdf")
            os.replace(tmp, self.points / f"{key}.nc")
        finally:
            tmp.unlink(missing_ok=True)
        self._done.add(key)

    def read(self, key: str) -> Outcome:
        """The outcome of a stored point."""
        import xarray as xr

        with xr.open_dataset(self.points / f"{key}.nc", engine="h5netcdf") as ds:
            ds.load()
            outputs = {}
            for name, var in ds.data_vars.items():
                coords = {
                    d: (np.asarray(ds[d].values), dict(ds[d].attrs)) for d in var.dims if d in ds
                }
                outputs[str(name)] = Output(
                    tuple(str(d) for d in var.dims),
                    np.asarray(var.values, dtype=float),
                    coords,
                    dict(var.attrs),
                )
            return Outcome(outputs, str(ds.attrs.get("error", "")))


def _point_dataset(outcome: Outcome):
    import xarray as xr

    data_vars, coords = {}, {}
    for name, out in outcome.outputs.items():
        data_vars[name] = xr.Variable(out.dims, out.data, out.attrs)
        for d, (values, attrs) in out.coords.items():
            coords[d] = xr.Variable(d, values, attrs)
    return xr.Dataset(data_vars, coords=coords)


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".tmp-{path.name}-{os.getpid()}-{uuid.uuid4().hex[:8]}")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _json_scalar(value: Scalar):
    if isinstance(value, str | bool):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    return float(value)


# --- the sweep ---


def sweep(
    task: str | Callable[..., Mapping[str, Any]],
    /,
    *,
    executor: str | Any = "processes",
    store: str | os.PathLike | None = None,
    progress: bool = True,
    workers: int | None = None,
    retry_failed: bool = False,
    **parameters: Any,
):
    """Evaluate a task at every combination of the swept parameters.

    Parameters
    ----------
    task : str or callable
        ``"steady"``, ``"relaxation"``, ``"dynamics"`` (the built-in tasks
        with their default options), a task object (:class:`Steady`,
        :class:`Relaxation`, :class:`Dynamics` with options), or a picklable
        callable ``f(**parameters) -> dict`` of numbers, arrays or xarray
        DataArrays.
    executor : str or dask.distributed.Client
        ``"serial"`` (in this process), ``"processes"`` (a pool of local
        worker processes), a Dask scheduler address such as
        ``"tcp://host:8786"``, or a ``dask.distributed.Client``.
    store : str or PathLike, optional
        A directory where each point is written as it finishes, and from
        which a rerun takes the points already done (see the module docstring).
    progress : bool
        Show a progress bar (points done, rate, time left) on stderr.
    workers : int, optional
        Number of worker processes of the ``"processes"`` executor (default:
        the usable cores).
    retry_failed : bool
        Compute again the stored points whose task failed.
    **parameters
        The point parameters: a list, tuple, range or 1-D array is swept (one
        dimension, in the order given), a scalar is held fixed. The built-in
        tasks take the names in :data:`PARAMETERS`.

    Returns
    -------
    xarray.Dataset
        One dimension per swept parameter (coordinates: its values), the
        fixed parameters as scalar coordinates, one variable per output of
        the task (NaN where a point failed) and the string variable ``error``
        (``""`` where a point succeeded); ``attrs["task"]`` names the task.

    Raises
    ------
    ValueError
        For a bad task, executor, store or parameters (an unknown name or
        choice for a built-in task, an empty or repeated sweep axis), before
        any work starts.
    OSError
        If the Dask scheduler at the given address cannot be reached.
    KeyboardInterrupt
        Passed on after the points finished so far have been recorded.
    """
    fn = _task(task)
    axes, fixed = split_parameters(parameters)
    grid = _grid(fn, axes, fixed)
    kind = _executor_kind(executor)
    workers = _workers(workers)
    if kind == "processes":
        _check_picklable(fn)
    key_of = {index: point_key(p) for index, p in grid}
    points = {key_of[index]: p for index, p in grid}
    db = None
    if store is not None:
        db = Store(store, task_key(fn))
        db.describe(axes, fixed)
    results: dict[str, Outcome] = {}
    if db is not None:
        for key in points:
            if key in db:
                outcome = db.read(key)
                if not (outcome.error and retry_failed):
                    results[key] = outcome
    todo = [(key, p) for key, p in points.items() if key not in results]
    recorder = _Recorder(results, points, db, _bar(len(points), len(results), fn, progress))
    client = None
    try:
        if kind == "serial":
            for key, p in todo:
                recorder(key, _evaluate(fn, p))
        elif kind == "processes":
            _run_processes(fn, todo, recorder, workers)
        elif todo:
            client = _connect(executor) if kind == "address" else executor
            _run_dask(fn, todo, recorder, client)
    except KeyboardInterrupt as exc:
        where = f" in {str(db.path)!r}" if db is not None else ""
        exc.add_note(f"sweep interrupted: {len(results)} of {len(points)} points recorded{where}")
        raise
    finally:
        recorder.bar.close()
        if kind == "address" and client is not None:
            client.close()
    return _assemble(axes, fixed, key_of, results, task_key(fn), _is_builtin(fn))


class _Recorder:
    """Keeps each finished point: in memory, in the store, on the progress bar."""

    def __init__(self, results, points, db, bar):
        self.results, self.points, self.db, self.bar = results, points, db, bar
        self.failed = sum(1 for o in results.values() if o.error)
        if self.failed:
            bar.set_postfix(failed=self.failed, refresh=False)

    def __call__(self, key: str, outcome: Outcome) -> None:
        self.results[key] = outcome
        if self.db is not None and outcome.stored:
            self.db.write(key, self.points[key], outcome)
        if outcome.error:
            self.failed += 1
            self.bar.set_postfix(failed=self.failed, refresh=False)
        self.bar.update(1)


def split_parameters(parameters: Mapping[str, Any]) -> tuple[dict[str, list], dict[str, Scalar]]:
    """Split point parameters into swept axes (lists of values) and fixed values.

    Returns
    -------
    axes : dict of str to list
        The swept parameters, in order, with their values as Python scalars.
    fixed : dict of str to scalar
        The parameters held fixed.

    Raises
    ------
    ValueError
        For an empty axis, repeated or mixed-type values, an array of more
        than one dimension, or a value that is not a number, a string or a bool.
    """
    axes, fixed = {}, {}
    for name, value in parameters.items():
        if isinstance(value, list | tuple | range) or (
            isinstance(value, np.ndarray) and value.ndim > 0
        ):
            try:
                arr = np.asarray(value)
            except ValueError:
                raise ValueError(
                    f"{name} = {value!r}: a swept parameter is a flat list of values"
                ) from None
            if arr.ndim != 1:
                raise ValueError(f"{name}: a swept parameter must be 1-D, got shape {arr.shape}")
            values = [_scalar(name, v) for v in value]
            if not values:
                raise ValueError(f"{name}: a swept parameter needs at least one value, got []")
            kinds = {_kind(v) for v in values}
            if len(kinds) > 1:
                raise ValueError(
                    f"{name}: the swept values must all be numbers, all strings or all bools, "
                    f"got {values!r}"
                )
            if len({point_key({name: v}) for v in values}) != len(values):
                raise ValueError(f"{name}: the swept values repeat, got {values!r}")
            axes[name] = values
        else:
            fixed[name] = _scalar(name, value)
    return axes, fixed


def _kind(value: Scalar) -> type:
    return str if isinstance(value, str) else bool if isinstance(value, bool) else float


def _scalar(name: str, value) -> Scalar:
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, str | bool):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        if not math.isfinite(value):
            raise ValueError(f"{name} = {value!r} must be finite")
        return float(value)
    raise ValueError(
        f"{name} = {value!r}: a parameter value must be a number, a string or a bool "
        "(or a list of them to sweep it)"
    )


def _is_builtin(fn) -> bool:
    return isinstance(fn, Steady | Relaxation | Dynamics)


def _grid(fn, axes, fixed) -> list[tuple[tuple[int, ...], dict[str, Scalar]]]:
    """Every point: (index along each axis, its parameters), checked for built-in tasks."""
    points = []
    for index in np.ndindex(*(len(v) for v in axes.values())):
        p = {n: axes[n][i] for n, i in zip(axes, index, strict=True)}
        p.update(fixed)
        points.append((index, p))
    if _is_builtin(fn):
        errors: list[str] = []
        for _, p in points:
            errors.extend(e for e in _case_errors(p) if e not in errors)
        if errors:
            raise ValueError(f"task {fn.name!r}: " + "; ".join(errors))
    return points


def _executor_kind(executor) -> str:
    if executor in ("serial", "processes"):
        return executor
    if isinstance(executor, str) and "://" in executor:
        return "address"
    if type(executor).__name__ == "Client" and type(executor).__module__.startswith("distributed"):
        return "client"
    raise ValueError(
        f"executor = {executor!r} is not one of: 'serial', 'processes', a Dask scheduler "
        "address such as 'tcp://host:8786', or a dask.distributed.Client"
    )


def _workers(workers) -> int:
    if workers is None:
        usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
        return usable or os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, numbers.Integral) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return int(workers)


def _connect(address: str):
    try:
        return _distributed().Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise OSError(f"cannot reach the Dask scheduler at {address!r}: {exc}") from exc


def _distributed():
    try:
        import distributed
    except ImportError:
        raise ImportError(
            "a Dask executor needs dask.distributed: pip install 'poromech[dask]'"
        ) from None
    return distributed


def _check_picklable(fn) -> None:
    try:
        pickle.dumps(fn)
    except Exception as exc:  # noqa: BLE001 - any pickling failure means the same
        raise ValueError(
            f"task {fn!r} cannot be sent to worker processes ({type(exc).__name__}: {exc}); "
            "define it at module level (not as a lambda or a local function), "
            "or use executor='serial'"
        ) from None


def _bar(total: int, done: int, fn, progress: bool):
    from tqdm.auto import tqdm

    name = getattr(fn, "name", getattr(fn, "__name__", type(fn).__name__))
    return tqdm(
        total=total,
        initial=done,
        desc=f"sweep {name}",
        unit="point",
        disable=not progress,
        dynamic_ncols=True,
    )


# --- executors ---


def _ignore_sigint() -> None:
    """Worker processes leave Ctrl-C to the parent, which stops them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_processes(fn, todo, record: _Recorder, workers: int) -> None:
    """Run the points on local worker processes, replacing a pool whose worker died.

    After a worker dies, the points that were in flight are run one at a time
    until each has either finished or killed a worker alone ``MAX_ATTEMPTS``
    times, which fails it (not stored: a rerun tries it again).
    """
    context = _process_context()
    pending = deque(todo)
    suspects: deque = deque()
    deaths: dict[str, int] = {}
    while pending or suspects:
        pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=workers, mp_context=context, initializer=_ignore_sigint
        )
        running: dict[concurrent.futures.Future, tuple[str, dict]] = {}
        try:
            broken = False
            while (pending or suspects or running) and not broken:
                window = 1 if suspects else workers * IN_FLIGHT_PER_WORKER
                while len(running) < window and (suspects or pending):
                    source = suspects if suspects else pending
                    try:
                        fut = pool.submit(_evaluate, fn, source[0][1])
                    except BrokenProcessPool:  # a worker died since the last wait
                        broken = True
                        break
                    running[fut] = source.popleft()
                if broken:
                    break
                done, _ = concurrent.futures.wait(
                    running, return_when=concurrent.futures.FIRST_COMPLETED
                )
                for fut in done:
                    if isinstance(fut.exception(), BrokenProcessPool):
                        broken = True
                    else:
                        record(running.pop(fut)[0], _future_outcome(fut))
            if broken:
                concurrent.futures.wait(running, timeout=60)
                lost = []
                for fut, (key, p) in running.items():
                    if fut.done() and fut.exception() is None:
                        record(key, fut.result())
                    else:
                        lost.append((key, p))
                running.clear()
                if len(lost) == 1:  # it died alone: it killed its worker
                    key = lost[0][0]
                    deaths[key] = deaths.get(key, 0) + 1
                    if deaths[key] >= MAX_ATTEMPTS:
                        record(key, _died(deaths[key]))
                        lost = []
                suspects.extend(lost)
        except BaseException:
            _terminate(pool)
            for fut, (key, _) in running.items():  # keep what had finished
                if fut.done() and not fut.cancelled() and fut.exception() is None:
                    record(key, fut.result())
            raise
        finally:
            pool.shutdown(wait=not running, cancel_futures=True)


def _process_context():
    """Worker processes forked from a server that has numpy, scipy and poromech loaded.

    Forking the parent itself is unsafe once it runs threads (a progress bar's
    monitor, a Dask client), and a fresh interpreter per worker would import
    numpy and scipy each time. The fork server is started once per session,
    with :data:`_PRELOAD` imported and one BLAS thread per process
    (:data:`WORKER_ENV`, unless set already): the parallelism is the
    processes', and BLAS threads competing for the same cores slow dense
    linear algebra (the relaxation time's eigenvalues) several-fold.
    """
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    from multiprocessing import forkserver

    context = multiprocessing.get_context("forkserver")
    preload = list(getattr(forkserver._forkserver, "_preload_modules", None) or ["__main__"])
    context.set_forkserver_preload([*preload, *(m for m in _PRELOAD if m not in preload)])
    saved = {k: os.environ.get(k) for k in WORKER_ENV}
    try:
        for k, v in WORKER_ENV.items():
            os.environ.setdefault(k, v)
        forkserver.ensure_running()  # no-op once it runs
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return context


#: Modules that the worker processes' fork server imports once.
_PRELOAD = ("poromech.sweep", "xarray")
#: Environment of the worker processes' fork server: one BLAS/OpenMP thread each.
WORKER_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
}


def _future_outcome(fut) -> Outcome:
    exc = fut.exception()
    if exc is None:
        return fut.result()
    if isinstance(exc, KeyboardInterrupt):
        raise exc
    return Outcome({}, f"{type(exc).__name__}: {exc}", stored=False)


def _died(times: int) -> Outcome:
    message = f"WorkerDied: the worker process running this point died ({times} times)"
    return Outcome({}, message, stored=False)


def _terminate(pool) -> None:
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        if process.is_alive():
            process.terminate()


def _run_dask(fn, todo, record: _Recorder, client) -> None:
    """Run the points on a Dask cluster; Dask reruns the tasks of lost workers."""
    distributed = _distributed()
    token = uuid.uuid4().hex[:8]
    futures = {
        client.submit(_evaluate, fn, p, key=f"poromech-sweep-{token}-{key}", pure=False): key
        for key, p in todo
    }
    try:
        for fut in distributed.as_completed(futures):
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker: the cluster gave up
                outcome = Outcome({}, f"{type(exc).__name__}: {exc}", stored=False)
            record(futures[fut], outcome)
            fut.release()
    except BaseException:
        client.cancel(list(futures))
        raise


# --- the Dataset ---


def _assemble(axes, fixed, key_of, results: Mapping[str, Outcome], task: str, builtin: bool):
    """One Dataset of all the points: a dimension per axis, NaN where a point failed."""
    import xarray as xr

    shape = tuple(len(v) for v in axes.values())
    dims = tuple(axes)
    templates: dict[str, Output] = {}
    arrays: dict[str, np.ndarray] = {}
    error = np.full(shape, "", dtype=object)
    for index, key in key_of.items():
        outcome = results.get(key)
        if outcome is None:
            error[index] = "not computed"
            continue
        error[index] = outcome.error
        for name, out in outcome.outputs.items():
            if name not in templates:
                templates[name] = out
                arrays[name] = np.full(shape + out.data.shape, np.nan)
            t = templates[name]
            if out.dims != t.dims or out.data.shape != t.data.shape:
                raise ValueError(
                    f"output {name!r} has dimensions {out.dims} and shape {out.data.shape} at "
                    f"one point but {t.dims} and {t.data.shape} at another"
                )
            arrays[name][index] = out.data

    def attrs_of(name: str) -> dict:
        if not builtin or name not in PARAMETERS:
            return {}
        units, long_name = PARAMETERS[name]
        return {"units": units, "long_name": long_name} if units else {"long_name": long_name}

    coords: dict[str, Any] = {}
    for name, values in axes.items():
        coords[name] = xr.Variable(name, np.asarray(values), attrs_of(name))
    for name, value in fixed.items():
        coords[name] = xr.Variable((), np.asarray(value), attrs_of(name))
    data_vars = {}
    for name, t in templates.items():
        data_vars[name] = xr.Variable(dims + t.dims, arrays[name], t.attrs)
        for d, (values, attrs) in t.coords.items():
            coords.setdefault(d, xr.Variable(d, values, attrs))
    data_vars["error"] = xr.Variable(
        dims, error.astype(str), {"long_name": "error of the point ('' if none)"}
    )
    return xr.Dataset(data_vars, coords=coords, attrs={"task": task})


def load_store(path: str | os.PathLike):
    """The Dataset of the last sweep recorded in a store, as far as it got.

    Points not computed yet have NaN values and the error ``"not computed"``.

    Raises
    ------
    ValueError
        If ``path`` is not a sweep store.
    """
    manifest = Path(path) / "sweep.json"
    if not manifest.exists():
        raise ValueError(f"path = {str(path)!r} is not a poromech sweep store (no sweep.json)")
    meta = json.loads(manifest.read_text(encoding="utf-8"))
    db = Store(path, meta["task"])
    axes, fixed = meta["axes"], meta["fixed"]
    key_of, results = {}, {}
    for index in np.ndindex(*(len(v) for v in axes.values())):
        p = {n: axes[n][i] for n, i in zip(axes, index, strict=True)}
        p.update(fixed)
        key_of[index] = key = point_key(p)
        if key in db:
            results[key] = db.read(key)
    builtin = meta["task"].startswith(__name__ + ".")
    return _assemble(axes, fixed, key_of, results, meta["task"], builtin)


# --- run files ---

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

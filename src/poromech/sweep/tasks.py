"""Tasks of a sweep: what is computed at each point, and what a point gives.

The built-in tasks (:class:`Steady`, :class:`Relaxation`, :class:`Dynamics`)
take the parameters of :data:`~poromech.sweep.points.PARAMETERS`; a user task
is any picklable callable ``f(**parameters)`` that returns a dict of numbers,
numpy arrays or xarray DataArrays. :func:`evaluate` runs a task at one point
and turns its result, or the exception that stopped it, into an
:class:`Outcome` of :class:`Output` s. :func:`task_key` names a task in a store.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from poromech.analysis import METHODS, Method, relaxation_time
from poromech.solver import solve
from poromech.solving.options import DEFAULT_ATOL, DEFAULT_RTOL, resolve
from poromech.steady import steady_state
from poromech.sweep.points import PARAMETERS, Scalar, make_case
from poromech.units import FIELDS

#: The outputs of the built-in tasks: name -> (units, meaning).
_OUTPUTS = {name: FIELDS[name] for name in ("delta", "flux", "pressure_drop")}
_OUTPUTS["tau"] = ("s", "relaxation time")

#: How the keys of the built-in tasks start (part of the store format).
BUILTIN_PREFIX = "poromech.sweep."


# --- the built-in tasks ---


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
    method : {"spectral", "eigenvalue", "fit"}
        See :func:`~poromech.analysis.relaxation_time`.
    """

    method: Method = "spectral"
    name = "relaxation"
    parameters = frozenset(PARAMETERS)

    def __post_init__(self):
        if self.method not in METHODS:
            valid = ", ".join(repr(m) for m in METHODS)
            raise ValueError(f"method must be one of {valid}, got {self.method!r}")

    def __call__(self, **parameters: Scalar) -> dict[str, Any]:
        mdl, problem = make_case(**parameters)
        return _described({"tau": relaxation_time(mdl, problem, method=self.method)}, parameters)


@dataclass(frozen=True, repr=False)
class Dynamics:
    """Task: delta, flux and pressure drop at given times after a step load.

    Runs :func:`~poromech.solver.solve` to the last time and returns
    ``delta`` [m], ``flux`` [m/s] and ``pressure_drop`` [Pa] (less any that
    is a parameter) along a dimension ``t``. The options are checked when the
    task is made, by the rules of :func:`~poromech.solver.method_options`.

    Parameters
    ----------
    times : sequence of float
        Output times, increasing and > 0: in seconds, or in units of each
        point's T_pe with ``time_scale="T_pe"`` (the same with the default
        material).
    time_scale : {"T_pe", "s"}
        Units of ``times`` (and of the coordinate ``t``).
    method : {"engine", "finite-volume"}
        The engine (:mod:`poromech.engine`; the default, as for every entry point:
        :mod:`poromech.solving.options`), or the finite volumes on the paper's moving
        grid (the default when ``cells`` is given), 20-100 times slower.
    cells, rtol, atol
        The finite volumes' settings (default 500 cells, rtol 1e-6, atol 1e-8); with
        the engine, ``rtol``, ``atol`` and ``nodes`` are the experts' settings.
    tol, nodes
        The engine's: the accuracy asked (default 1e-6 when neither ``rtol``,
        ``atol`` nor ``nodes`` is given; :mod:`poromech.solving.accuracy`), or its
        Chebyshev intervals.
    """

    times: tuple[float, ...] = (0.01, 0.1, 1.0)
    time_scale: Literal["T_pe", "s"] = "T_pe"
    cells: int | None = None
    rtol: float | None = None
    atol: float | None = None
    method: Literal["engine", "finite-volume"] | None = None
    tol: float | None = None
    nodes: int | None = None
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
        object.__setattr__(self, "method", resolve(self.method, **self._given()).method)

    def _given(self) -> dict[str, Any]:
        """The options given to solve (None: solve's default)."""
        names = ("cells", "rtol", "atol", "tol", "nodes")
        return {k: getattr(self, k) for k in names if getattr(self, k) is not None}

    def _settings(self) -> dict[str, Any]:
        """The options of :func:`solve` for this task, its defaults resolved."""
        settings = resolve(self.method, **self._given()).settings()
        del settings["method"]
        return settings

    def __repr__(self) -> str:
        """The task with its settings resolved: the key of its stored points. The finite
        volumes' is the same as before the engine's options existed (their default
        tolerances named as the defaults, whatever the solid fraction makes of them)."""
        settings = self._settings()
        fv = self.method == "finite-volume"
        if fv:
            settings = {"rtol": DEFAULT_RTOL, "atol": DEFAULT_ATOL, **settings}
        order = ("cells", "rtol", "atol") if fv else ("tol", "rtol", "atol", "nodes")
        shown = [f"times={self.times!r}", f"time_scale={self.time_scale!r}"]
        if not fv:
            shown.append(f"method={self.method!r}")
        shown += [f"{k}={settings[k]!r}" for k in order if k in settings]
        return f"Dynamics({', '.join(shown)})"

    def __call__(self, **parameters: Scalar) -> dict[str, Any]:
        import xarray as xr

        mdl, problem = make_case(**parameters)
        scale = mdl.material.T_pe if self.time_scale == "T_pe" else 1.0
        t = np.asarray(self.times) * scale
        run = solve(mdl, problem, t[-1], t_eval=t, method=self.method, **self._settings())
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


def resolve_task(task) -> Callable[..., Mapping[str, Any]]:
    """The task to run: a built-in task by name (default options), or ``task`` itself.

    Raises
    ------
    ValueError
        For an unknown name or a task that is not callable.
    """
    if isinstance(task, str):
        if task not in TASKS:
            raise ValueError(f"unknown task {task!r}; the built-in tasks are: {', '.join(TASKS)}")
        return TASKS[task]()
    if not callable(task):
        raise ValueError(
            f"task must be a built-in task's name ({', '.join(TASKS)}) or a callable, got {task!r}"
        )
    return task


def is_builtin(task) -> bool:
    """Whether ``task`` is a built-in task (which takes :data:`PARAMETERS`)."""
    return isinstance(task, Steady | Relaxation | Dynamics)


def task_key(task) -> str:
    """A stable description of a task: what its stored points are keyed under.

    ``"poromech.sweep."`` and the repr of a built-in task (its options
    included), the module and the repr of another dataclass task, the module
    and qualified name of a function or of a callable's class otherwise.
    """
    if is_builtin(task):
        return BUILTIN_PREFIX + repr(task)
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


def evaluate(task, parameters: dict[str, Scalar]) -> Outcome:
    """Run a task at one point; an exception becomes the point's error."""
    try:
        return Outcome(outputs_of(task(**parameters), parameters))
    except Exception as exc:  # noqa: BLE001 - every failure of a point is recorded
        return Outcome({}, f"{type(exc).__name__}: {exc}")


def outputs_of(result, parameters: Mapping[str, Any]) -> dict[str, Output]:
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

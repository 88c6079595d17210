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
``dask.distributed.Client`` on a Dask cluster (``pip install poromech[dask]``);
any :class:`concurrent.futures.Executor` (a thread pool, an MPI pool) through
its ``submit``; or an :class:`~poromech.sweep.executors.Executor`, the one
interface they all follow, which a user may also implement.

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
The store's format is given in :mod:`poromech.sweep.store`.

The package
-----------
:mod:`~poromech.sweep.points` (parameters, the grid, point keys, the case of a
point), :mod:`~poromech.sweep.tasks` (the built-in tasks, a point's outputs),
:mod:`~poromech.sweep.store` (the store and its format),
:mod:`~poromech.sweep.executors`, :mod:`~poromech.sweep.dataset` (the result)
and :mod:`~poromech.sweep.driver` (:func:`sweep`).
"""

from poromech.sweep.driver import sweep
from poromech.sweep.executors import (
    CONNECT_TIMEOUT,
    IN_FLIGHT_PER_WORKER,
    MAX_ATTEMPTS,
    WORKER_ENV,
    DaskExecutor,
    Executor,
    FuturesExecutor,
    ProcessExecutor,
    SerialExecutor,
)
from poromech.sweep.points import (
    DEFAULT_MODEL,
    PARAMETERS,
    make_case,
    point_key,
    split_parameters,
)
from poromech.sweep.store import STORE_FORMAT, STORE_VERSION, Store, load_store
from poromech.sweep.tasks import TASKS, Dynamics, Outcome, Output, Relaxation, Steady, task_key

__all__ = [
    "CONNECT_TIMEOUT",
    "DEFAULT_MODEL",
    "IN_FLIGHT_PER_WORKER",
    "MAX_ATTEMPTS",
    "PARAMETERS",
    "STORE_FORMAT",
    "STORE_VERSION",
    "TASKS",
    "WORKER_ENV",
    "DaskExecutor",
    "Dynamics",
    "Executor",
    "FuturesExecutor",
    "Outcome",
    "Output",
    "ProcessExecutor",
    "Relaxation",
    "SerialExecutor",
    "Steady",
    "Store",
    "load_store",
    "make_case",
    "point_key",
    "split_parameters",
    "sweep",
    "task_key",
]

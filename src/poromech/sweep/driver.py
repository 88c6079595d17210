"""The driver: :func:`sweep` evaluates a task at every point of a grid of parameters.

It checks everything before any work starts, takes the points already in the
store, runs the others on an executor, records each as it finishes (in
memory, in the store, on the progress bar) and assembles the Dataset.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from typing import Any

from poromech.sweep.dataset import assemble
from poromech.sweep.executors import Executor, executor_for
from poromech.sweep.points import Scalar, case_errors, grid, point_key, split_parameters
from poromech.sweep.store import Store, UnreadablePoint
from poromech.sweep.tasks import Outcome, is_builtin, resolve_task, task_key


def sweep(
    task: str | Callable[..., Mapping[str, Any]],
    /,
    *,
    executor: str | Executor | Any = "auto",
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
        with their default options), a task object
        (:class:`~poromech.sweep.Steady`, :class:`~poromech.sweep.Relaxation`,
        :class:`~poromech.sweep.Dynamics` with options), or a picklable
        callable ``f(**parameters) -> dict`` of numbers, arrays or xarray
        DataArrays.
    executor : str, dask.distributed.Client, concurrent.futures.Executor or Executor
        ``"auto"`` (the default: in this process while the points are cheap, on a pool
        of local worker processes when the rest would take more than a few seconds,
        :class:`~poromech.sweep.executors.AutoExecutor`), ``"serial"`` (in this
        process), ``"processes"`` (a pool of local worker processes), a Dask scheduler
        address such as
        ``"tcp://host:8786"``, a ``dask.distributed.Client``, any
        :class:`concurrent.futures.Executor` (the caller's, left running), or
        an :class:`~poromech.sweep.executors.Executor`.
    store : str or PathLike, optional
        A directory where each point is written as it finishes, and from
        which a rerun takes the points already done (see :mod:`poromech.sweep`).
    progress : bool
        Show a progress bar (points done, rate, time left) on stderr.
    workers : int, optional
        Number of worker processes of the ``"processes"`` and ``"auto"`` executors
        (default: the usable cores).
    retry_failed : bool
        Compute again the stored points whose task failed.
    **parameters
        The point parameters: a list, tuple, range or 1-D array is swept (one
        dimension, in the order given), a scalar is held fixed. The built-in
        tasks take the names in :data:`~poromech.sweep.PARAMETERS`.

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
    fn = resolve_task(task)
    axes, fixed = split_parameters(parameters)
    points = _checked_grid(fn, axes, fixed)
    runner = executor_for(executor, workers)
    runner.check(fn)
    key_of = {index: point_key(p) for index, p in points}
    by_key = {key_of[index]: p for index, p in points}
    db = None
    if store is not None:
        db = Store(store, task_key(fn))
        db.describe(axes, fixed)
    results: dict[str, Outcome] = {}
    if db is not None:
        for key in by_key:
            if key in db:
                try:
                    outcome = db.read(key)
                except UnreadablePoint:  # truncated by a killed process: compute it again
                    continue
                if not (outcome.error and retry_failed):
                    results[key] = outcome
    todo = [(key, p) for key, p in by_key.items() if key not in results]
    recorder = _Recorder(results, by_key, db, _bar(len(by_key), len(results), fn, progress))
    try:
        runner.run(fn, todo, recorder)
    except KeyboardInterrupt as exc:
        where = f" in {str(db.path)!r}" if db is not None else ""
        exc.add_note(f"sweep interrupted: {len(results)} of {len(by_key)} points recorded{where}")
        raise
    finally:
        recorder.bar.close()
    return assemble(axes, fixed, key_of, results, task_key(fn), is_builtin(fn))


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


def _checked_grid(fn, axes, fixed) -> list[tuple[tuple[int, ...], dict[str, Scalar]]]:
    """Every point (:func:`~poromech.sweep.points.grid`), checked for a built-in task."""
    points = grid(axes, fixed)
    if is_builtin(fn):
        errors: list[str] = []
        for _, p in points:
            errors.extend(e for e in case_errors(p) if e not in errors)
        if errors:
            raise ValueError(f"task {fn.name!r}: " + "; ".join(errors))
    return points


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

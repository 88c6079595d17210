"""Many runs at once: ``solve_batch(models, problems, t_end, t_eval) -> BatchSolution``.

A batch is a list of members, each a model and a problem (one of either is broadcast to
the others), solved at the same options to the same output times (or to times of their
own, a row each). Each member is a :func:`poromech.solve` of its own, with its own step
control: a member that fails (a load past its model's limits, the pores closing) is
reported alone, with what it computed before failing, and the others are unaffected.
The options are resolved once for the batch (:func:`poromech.solving.options.resolve`),
so that a bad option is refused before any member runs.

The members run one after another in this process, on ``workers`` threads of it, or
spread over a Dask cluster (``client=``: one task per chunk of members, the chunks in
order, the results the same numbers as the local run). Within a process the members take
the engine's compiled path (the ``fast`` extra) or, without numba, its numpy path, with
the same answers to rounding. Each member is a solve of its own, its Python around the
compiled intervals; the compiled integrator releases the interpreter, so threads run the
intervals of two members at once. That pays where the intervals are most of a member's
time (many nodes: loads near their limits, tight tolerances) and costs where they are not
(the threads then queue for the interpreter): measured in benchmarks/README.md, "Batches".
The answers do not depend on ``workers`` (each member's arithmetic is its own).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from poromech import _validate, units
from poromech.results._frozen import _frozen_array
from poromech.results.solution import Solution
from poromech.solving.options import ENGINE, resolve
from poromech.solving.stepping import SolverError

__all__ = ["BatchSolution", "check_client", "connected", "solve_batch"]

#: How long connecting to a Dask scheduler given by its address may take [s].
CONNECT_TIMEOUT = 30.0

#: The keyword options of :func:`poromech.solve` a batch passes on to every member.
SOLVE_OPTIONS = (
    "method", "tol", "rtol", "atol", "nodes", "compiled", "cells", "grading", "relax", "initial",
)  # fmt: skip
#: The series a batch holds as (members, times) arrays.
SERIES = ("delta", "flux", "pressure_drop", "load")


@dataclass(frozen=True, eq=False)
class BatchSolution:
    """The result of :func:`solve_batch`: the members' series side by side.

    Attributes
    ----------
    t : ndarray
        (n, nt): each member's output times [s].
    delta, flux, pressure_drop, load : ndarray
        (n, nt): the series of :class:`~poromech.Solution` for each member, NaN from
        where a failed member stopped.
    ok : ndarray of bool
        (n,): which members finished.
    errors : tuple of (str or None)
        The message of each failed member (None for one that finished).
    solutions : tuple of (Solution or None)
        Each member's Solution (a failed member's: the part computed before it failed,
        if any).

    ``batch[i]`` is member i's Solution (a failed member's partial one; a ValueError for
    a member refused before it ran); ``len(batch)`` the number of members.
    """

    t: np.ndarray
    delta: np.ndarray
    flux: np.ndarray
    pressure_drop: np.ndarray
    load: np.ndarray
    ok: np.ndarray
    errors: tuple
    solutions: tuple

    def __len__(self) -> int:
        return len(self.solutions)

    def __getitem__(self, i: int) -> Solution:
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"member {i} of a batch of {n}")
        solution = self.solutions[i]
        if solution is None:
            raise ValueError(f"member {i % n} of the batch did not run: {self.errors[i]}")
        return solution

    def __iter__(self):
        return (self.solutions[i] for i in range(len(self)))

    def __repr__(self) -> str:
        failed = int(np.count_nonzero(~self.ok))
        return (
            f"BatchSolution({len(self)} members, {self.t.shape[1]} output times, {failed} failed)"
        )

    def to_xarray(self):
        """The series as an :class:`xarray.Dataset` over ``member`` and ``time`` (the output
        index), with each member's times ``t`` and ``ok``, ``error`` by member."""
        import xarray as xr

        dims = ("member", "time")
        data = {k: (dims, getattr(self, k)) for k in ("t", *SERIES)}
        data["ok"] = ("member", self.ok)
        data["error"] = ("member", [e or "" for e in self.errors])
        return xr.Dataset(data, coords={"member": np.arange(len(self))})


def _broadcast(models, problems) -> tuple[list, list]:
    many_m = isinstance(models, list | tuple)
    many_p = isinstance(problems, list | tuple)
    models = list(models) if many_m else [models]
    problems = list(problems) if many_p else [problems]
    n = max(len(models), len(problems))
    if not models or not problems:
        raise ValueError("solve_batch needs at least one member: models and problems are empty")
    if many_m and many_p and len(models) != len(problems):
        raise ValueError(
            f"models and problems must be lists of equal length (or one of either, "
            f"broadcast): got {len(models)} models and {len(problems)} problems"
        )
    return (models * n if len(models) == 1 else models), (
        problems * n if len(problems) == 1 else problems
    )


def _times(t_end, t_eval, n: int) -> tuple[list, np.ndarray]:
    """Each member's t_end and output times (a row each): t_eval shared (1-D) or (n, nt)."""
    if t_eval is None:
        raise ValueError(
            "solve_batch needs t_eval (the output times, shared or a row per member): its "
            "series are (members, times) arrays"
        )
    times = np.asarray(t_eval, dtype=float)
    if times.ndim == 1:
        times = np.broadcast_to(times, (n, times.size))
    if times.ndim != 2 or times.shape[0] != n or times.shape[1] == 0:
        raise ValueError(
            f"t_eval must be a 1-D array of output times or a (members, times) array with "
            f"{n} rows, got shape {np.shape(t_eval)}"
        )
    if not np.all(np.isfinite(times)) or np.any(times < 0):
        raise ValueError("t_eval must hold finite times >= 0 [s]")
    ends = np.asarray(t_end, dtype=object)
    if ends.ndim == 0:
        ends = [t_end] * n
    elif ends.shape != (n,):
        raise ValueError(f"t_end must be one time or {n} times (one per member), got {ends.shape}")
    ends = [_validate.positive("t_end", units.to_si("t_end", e)) for e in ends]
    return ends, times


def solve_batch(
    models,
    problems,
    t_end,
    t_eval: Sequence[float] | np.ndarray,
    *,
    client=None,
    chunks: int | None = None,
    workers: int = 1,
    **options,
) -> BatchSolution:
    """Solve many members (a model and a problem each) at the same options.

    Parameters
    ----------
    models : Model or list of Model
    problems : problem or list of problems
        Lists of equal length, or one model or one problem for every member.
    t_end : float or sequence of float
        The final time [s], one for all or one per member.
    t_eval : array_like
        The output times [s]: one 1-D array for all members, or (members, times).
    client : dask.distributed.Client or str, optional
        Run the members on a Dask cluster (:func:`connected`: a client, a scheduler's
        address, or ``"local"``), ``chunks`` tasks (default: twice its workers' threads),
        the members in order; the same numbers as the local run.
    chunks : int, optional
        How many tasks the members are cut into on the cluster.
    workers : int, optional
        Threads of this process that solve members at once (default 1: one after
        another); with a client, the threads of each task. The finite volumes run on one
        (their check runs set the process's warning filters, which threads share).

    **options
        Options of :func:`poromech.solve` (``tol``, ``rtol``, ``atol``, ``nodes``,
        ``method``, ``cells``, ...), the same for every member, checked once.

    Returns
    -------
    BatchSolution

    Raises
    ------
    ValueError
        For bad options, lists of unequal lengths, or output times of the wrong shape,
        before any member runs. A member's own failure (bad loads for its model, a
        failed integration) is not raised: it is in ``errors``.

    Examples
    --------
    >>> import numpy as np, poromech as pm
    >>> m = pm.model("nonlinear-kKC")
    >>> batch = pm.solve_batch(m, [pm.Consolidation(load=s) for s in (-0.2, -0.4)],
    ...                        1.0, np.geomspace(1e-3, 1.0, 5))
    >>> batch.delta.shape
    (2, 5)
    """
    unknown = sorted(set(options) - set(SOLVE_OPTIONS))
    if unknown:
        raise TypeError(
            f"solve_batch got unexpected option(s) {', '.join(unknown)}; the options of "
            f"poromech.solve are {', '.join(SOLVE_OPTIONS)}"
        )
    resolved = resolve(options.get("method"), **_option_names(options))  # the options, once
    models, problems = _broadcast(models, problems)
    ends, times = _times(t_end, t_eval, len(models))
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise ValueError(f"workers must be a positive integer (threads), got {workers!r}")
    if resolved.method != ENGINE:
        workers = 1
    members = list(zip(models, problems, ends, times, strict=True))
    if client is None:
        if chunks is not None:
            raise ValueError("chunks cuts the members into tasks on a cluster: give a client")
        outcomes = _run_members(members, options, int(workers))
    else:
        with connected(client) as dask:
            outcomes = _on_cluster(dask, members, options, chunks, int(workers))
    return _collect(outcomes, times)


def check_client(client) -> None:
    """A ValueError for a ``client=`` that :func:`connected` cannot use: not a Dask client
    (something with ``map`` and ``gather``), a scheduler's address (``"tcp://host:8786"``)
    or ``"local"``. Checked before any work."""
    if isinstance(client, str):
        ok = client == "local" or "://" in client
    else:
        ok = hasattr(client, "map") and hasattr(client, "gather")
    if not ok:
        raise ValueError(
            f"client must be a dask.distributed.Client, a scheduler's address such as "
            f'"tcp://host:8786" or "local", got {client!r}'
        )


@contextlib.contextmanager
def connected(client):
    """The Dask client of a ``client=`` argument, for the length of a call.

    A :class:`dask.distributed.Client` is used as it is (the caller's: not closed here); a
    scheduler's address (``"tcp://host:8786"``) is connected to (within
    :data:`CONNECT_TIMEOUT`) and disconnected from after; ``"local"`` starts a
    LocalCluster of this machine's cores (worker processes) and closes it after.

    Raises
    ------
    ValueError
        For another value. ImportError without dask.distributed (``poromech[dask]``);
        OSError for an address that cannot be reached.
    """
    check_client(client)
    if not isinstance(client, str):
        yield client
        return
    try:
        import distributed
    except ImportError:
        raise ImportError(
            "a Dask client needs dask.distributed: pip install 'poromech[dask]'"
        ) from None
    if client == "local":
        with distributed.LocalCluster(dashboard_address=None) as cluster:
            with distributed.Client(cluster) as own:
                yield own
        return
    try:
        own = distributed.Client(client, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise OSError(f"cannot reach the Dask scheduler at {client!r}: {exc}") from exc
    try:
        yield own
    finally:
        own.close()


def _option_names(options: dict) -> dict:
    """The options that :func:`poromech.solving.options.resolve` checks (the rest, such as
    ``progress`` and ``initial``, are checked by each solve)."""
    names = ("cells", "grading", "relax", "rtol", "atol", "nodes", "tol", "compiled")
    return {k: options[k] for k in names if k in options}


def _run_members(
    members, options: dict, workers: int = 1
) -> list[tuple[Solution | None, str | None]]:
    """(solution, error) of each member, in order: the Solution, or the partial one and
    the message of its SolverError, or None and a refusal's message; on ``workers``
    threads."""
    if workers == 1 or len(members) < 2:
        return [_member(m, options) for m in members]
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(min(workers, len(members))) as pool:
        return list(pool.map(lambda m: _member(m, options), members))


def _member(member, options: dict) -> tuple[Solution | None, str | None]:
    from poromech.solver import solve

    model, problem, t_end, t = member
    try:
        return solve(model, problem, t_end, t, **options), None
    except SolverError as exc:
        return exc.partial, str(exc)
    except (ValueError, ArithmeticError) as exc:  # refused before it ran
        return None, f"{type(exc).__name__}: {exc}"


def _on_cluster(client, members, options: dict, chunks: int | None, workers: int = 1):
    """The members on a Dask cluster, cut into ``chunks`` tasks in order."""
    if chunks is None:
        threads = sum(client.nthreads().values()) or 1
        chunks = 2 * threads
    if not (isinstance(chunks, int) and chunks >= 1):
        raise ValueError(f"chunks must be a positive integer, got {chunks!r}")
    size = max(1, math.ceil(len(members) / chunks))
    parts = [members[i : i + size] for i in range(0, len(members), size)]
    n = len(parts)
    futures = client.map(_run_members, parts, [options] * n, [workers] * n, pure=False)
    return [o for part in client.gather(futures) for o in part]


def _collect(outcomes, times: np.ndarray) -> BatchSolution:
    n, nt = times.shape
    series = {k: np.full((n, nt), np.nan) for k in SERIES}
    ok = np.array([error is None for _, error in outcomes])
    ok.setflags(write=False)
    for i, (solution, _) in enumerate(outcomes):
        if solution is None:
            continue
        m = min(solution.t.size, nt)  # (a partial run: its first outputs)
        for k in SERIES:
            series[k][i, :m] = getattr(solution, k)[:m]
    return BatchSolution(
        t=_frozen_array(np.array(times)),
        **{k: _frozen_array(v) for k, v in series.items()},
        ok=ok,
        errors=tuple(e for _, e in outcomes),
        solutions=tuple(s for s, _ in outcomes),
    )

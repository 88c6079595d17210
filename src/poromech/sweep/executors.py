"""Executors of a sweep: where the points run, behind one interface.

An :class:`Executor` runs a task at a list of points and reports each
point's :class:`~poromech.sweep.tasks.Outcome` as it finishes, through the
public APIs of the libraries it uses only:

* :class:`SerialExecutor`: in this process, one point after another;
* :class:`ProcessExecutor`: on local worker processes
  (:class:`concurrent.futures.ProcessPoolExecutor` on a fork server), replacing
  a pool whose worker died and isolating the point that killed it;
* :class:`DaskExecutor`: on a Dask cluster (``client.submit``,
  ``distributed.as_completed``), which reruns the tasks of lost workers;
* :class:`FuturesExecutor`: on any :class:`concurrent.futures.Executor`
  (``submit``, ``as_completed``), for instance a thread pool or an MPI pool.

:func:`executor_for` turns what :func:`~poromech.sweep.sweep` is given
(``"serial"``, ``"processes"``, a scheduler address, a Dask client, a
:class:`concurrent.futures.Executor` or an :class:`Executor`) into one.
"""

from __future__ import annotations

import ast
import concurrent.futures
import multiprocessing
import numbers
import os
import pickle
import signal
import sys
import threading
import time
import uuid
import warnings
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from poromech.sweep.points import Scalar
from poromech.sweep.tasks import Outcome, evaluate

#: Times a worker process may die running one point alone before the point is failed.
MAX_ATTEMPTS = 3
#: Points in flight per worker process (keeps the workers busy while results are written).
IN_FLIGHT_PER_WORKER = 2
#: Seconds to wait for a Dask scheduler given by its address.
CONNECT_TIMEOUT = 10.0
#: Seconds to wait for the points in flight to settle after a worker process died.
SETTLE_TIMEOUT = 60.0
#: Modules that the worker processes' fork server imports once.
PRELOAD = ("__main__", "poromech.sweep", "xarray")
#: Environment of the worker processes' fork server: one BLAS/OpenMP thread each.
WORKER_ENV = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "VECLIB_MAXIMUM_THREADS": "1",
}

Point = tuple[str, dict[str, Scalar]]
Record = Callable[[str, Outcome], None]


class Executor:
    """Runs a task at points; the interface every executor of a sweep follows.

    A subclass implements :meth:`run` and, if it cannot run some tasks,
    :meth:`check`.
    """

    def check(self, task) -> None:
        """Raise ValueError if this executor cannot run ``task``; called before any work."""

    def run(self, task, todo: Sequence[Point], record: Record) -> None:
        """Evaluate ``task`` at every point of ``todo``.

        Parameters
        ----------
        task : callable
            ``task(**parameters) -> dict``; run through
            :func:`~poromech.sweep.tasks.evaluate`, which turns an exception
            of the task into the point's error.
        todo : sequence of (key, parameters)
            The points to run.
        record : callable
            ``record(key, outcome)``, called in this process as each point
            finishes, in any order, exactly once per point.

        Raises
        ------
        KeyboardInterrupt
            Passed on after stopping the work and recording the points that
            had finished.
        """
        raise NotImplementedError


class SerialExecutor(Executor):
    """Runs the points in this process, in order."""

    def run(self, task, todo: Sequence[Point], record: Record) -> None:
        for key, p in todo:
            record(key, evaluate(task, p))


#: An "auto" sweep moves to worker processes when the points after its first would take
#: longer than this in this process: starting a pool and its workers' imports costs a few
#: seconds (measured: a pool 25x slower than serial for a sweep of cheap points).
AUTO_POOL_SECONDS = 5.0


class AutoExecutor(Executor):
    """Runs the first point in this process, timed; the rest in this process too where
    they would take under :data:`AUTO_POOL_SECONDS` (or only one core is usable, or the
    task cannot be sent to workers), else on a :class:`ProcessExecutor` of ``workers``."""

    def __init__(self, workers: int | None = None):
        self.workers = check_workers(workers)

    def run(self, task, todo: Sequence[Point], record: Record) -> None:
        if not todo:
            return
        start = time.perf_counter()
        key, p = todo[0]
        record(key, evaluate(task, p))
        first = time.perf_counter() - start
        rest = todo[1:]
        runner: Executor = SerialExecutor()
        cores = self.workers or default_workers()
        if rest and cores > 1 and first * len(rest) > AUTO_POOL_SECONDS:
            pool = ProcessExecutor(self.workers)
            try:
                pool.check(task)
            except ValueError:  # (not picklable: it stays here)
                pass
            else:
                runner = pool
        runner.run(task, rest, record)


def default_workers() -> int:
    """The usable cores of this process."""
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    return usable or os.cpu_count() or 1


def check_workers(workers) -> int | None:
    """``workers`` as an int (None stays None); ValueError unless an integer >= 1."""
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, numbers.Integral) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return int(workers)


class ProcessExecutor(Executor):
    """Runs the points on local worker processes.

    The workers are forked from a server that has numpy, scipy and poromech
    loaded, with one BLAS thread each (:data:`WORKER_ENV`, unless set
    already): the parallelism is the processes', and BLAS threads competing
    for the same cores slow dense linear algebra (the relaxation time's
    eigenvalues) several-fold. Forking the parent itself is unsafe once it
    runs threads (a progress bar's monitor, a Dask client), and a fresh
    interpreter per worker would import numpy and scipy each time.

    A worker that dies is replaced: the points that were in flight are run
    one at a time until each has either finished or killed a worker alone
    :data:`MAX_ATTEMPTS` times, which fails it (not stored: a rerun tries it
    again). Workers leave Ctrl-C to this process, which stops them.

    Parameters
    ----------
    workers : int, optional
        Number of worker processes (default: the usable cores).
    """

    def __init__(self, workers: int | None = None):
        workers = check_workers(workers)
        self.workers = default_workers() if workers is None else workers

    def __repr__(self) -> str:
        return f"ProcessExecutor(workers={self.workers})"

    def check(self, task) -> None:
        try:
            pickle.dumps(task)
        except Exception as exc:  # noqa: BLE001 - any pickling failure means the same
            raise ValueError(
                f"task {task!r} cannot be sent to worker processes ({type(exc).__name__}: {exc}); "
                "define it at module level (not as a lambda or a local function), "
                "or use executor='serial'"
            ) from None

    def run(self, task, todo: Sequence[Point], record: Record) -> None:
        script = unguarded_script()
        if script is not None:  # its workers would run the whole script again, each
            warnings.warn(
                f'sweep: {script} calls the sweep outside `if __name__ == "__main__":`, '
                "and worker processes import the script they are started from: each would "
                "run all of it again. The points run in this process instead; put the "
                "script's work under that guard to run them on worker processes.",
                RuntimeWarning,
                stacklevel=_caller_level(),
            )
            SerialExecutor().run(task, todo, record)
            return
        context = worker_context()
        pending = deque(todo)
        suspects: deque = deque()  # points in flight when a worker died: run one at a time
        deaths: dict[str, int] = {}
        while pending or suspects:
            lost = self._run_pool(context, task, pending, suspects, record)
            if len(lost) == 1:  # it died alone: it killed its worker
                key = lost[0][0]
                deaths[key] = deaths.get(key, 0) + 1
                if deaths[key] >= MAX_ATTEMPTS:
                    record(key, _died(deaths[key]))
                    lost = []
            suspects.extend(lost)

    def _run_pool(self, context, task, pending: deque, suspects: deque, record: Record):
        """Run points on one pool until all are done or a worker dies; the points lost."""
        pids = context.SimpleQueue()
        pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=context,
            initializer=_start_worker,
            initargs=(pids, os.getpid()),
        )
        running: dict[concurrent.futures.Future, Point] = {}
        try:
            broken = False
            while (pending or suspects or running) and not broken:
                window = 1 if suspects else self.workers * IN_FLIGHT_PER_WORKER
                while len(running) < window and (suspects or pending):
                    source = suspects if suspects else pending
                    try:
                        fut = pool.submit(evaluate, task, source[0][1])
                    except BrokenProcessPool:  # a worker died since the last wait
                        broken = True
                        break
                    running[fut] = source.popleft()
                if broken or not running:
                    break
                done, _ = concurrent.futures.wait(
                    running, return_when=concurrent.futures.FIRST_COMPLETED
                )
                for fut in done:
                    if isinstance(fut.exception(), BrokenProcessPool):
                        broken = True
                    else:
                        record(running.pop(fut)[0], _future_outcome(fut))
            if not broken:
                return []
            concurrent.futures.wait(running, timeout=SETTLE_TIMEOUT)
            lost = []
            for fut, point in running.items():
                if fut.done() and fut.exception() is None:
                    record(point[0], fut.result())
                else:
                    lost.append(point)
            running.clear()
            return lost
        except BaseException:
            _terminate(pids)
            for fut, (key, _) in running.items():  # keep what had finished
                if fut.done() and not fut.cancelled() and fut.exception() is None:
                    record(key, fut.result())
            raise
        finally:
            pool.shutdown(wait=not running, cancel_futures=True)
            pids.close()


_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep


def _caller_level() -> int:
    """The ``stacklevel`` of a warning from the caller of this function's caller that names
    the first frame outside poromech (the user's line)."""
    level, frame = 2, sys._getframe(2)
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE):
        level, frame = level + 1, frame.f_back
    return level


def _is_main_guard(node: ast.stmt) -> bool:
    """Whether a statement is ``if __name__ == "__main__":`` (either way round)."""
    if not isinstance(node, ast.If) or not isinstance(node.test, ast.Compare):
        return False
    test = node.test
    if len(test.ops) != 1 or not isinstance(test.ops[0], ast.Eq):
        return False
    sides = [test.left, *test.comparators]
    names = [s for s in sides if isinstance(s, ast.Name) and s.id == "__name__"]
    mains = [s for s in sides if isinstance(s, ast.Constant) and s.value == "__main__"]
    return len(names) == 1 and len(mains) == 1


def unguarded_script() -> str | None:
    """Where the script this process runs calls into poromech outside its
    ``if __name__ == "__main__":`` guard ("path:line"), else None.

    Worker processes started by a fork server or by spawning import the main
    script again (Python's "safe importing of the main module"): what it does
    outside the guard, it does in every worker. The statement of the script's
    module code that is running now is found on the call stack and looked up in
    the script's source (:mod:`ast`); None for an interactive session, a
    notebook, ``python -c``, or a call that does not come from the script's
    module code.
    """
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if not path or not str(path).endswith(".py"):
        return None
    frame = sys._getframe(1)
    while frame is not None and not (
        frame.f_code.co_name == "<module>" and frame.f_globals.get("__name__") == "__main__"
    ):
        frame = frame.f_back
    if frame is None:
        return None
    line = frame.f_lineno
    try:
        with open(frame.f_code.co_filename, encoding="utf-8") as f:
            tree = ast.parse(f.read())
    except (OSError, SyntaxError, ValueError, UnicodeDecodeError):
        return None
    for node in tree.body:
        if node.lineno <= line <= (node.end_lineno or node.lineno):
            return None if _is_main_guard(node) else f"{path}:{line}"
    return None


def worker_context():
    """The multiprocessing context of poromech's worker processes (sweeps, the
    reproduction's figures): a fork server started with WORKER_ENV.

    The fork server is started once per session (by a first, empty process)
    with :data:`PRELOAD` imported and :data:`WORKER_ENV` set, which its
    children, the workers, inherit; this process's environment is left as
    it was.
    """
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(list(PRELOAD))  # no effect once the server runs
    saved = {k: os.environ.get(k) for k in WORKER_ENV}
    try:
        for k, v in WORKER_ENV.items():
            os.environ.setdefault(k, v)
        first = context.Process(target=os.getpid)  # starts the server if it is not running
        first.start()
        first.join()
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return context


#: How often a worker checks that the sweep that started it is still alive [s].
WATCHDOG_INTERVAL = 0.5


def _start_worker(pids, driver: int) -> None:
    """Initialise a worker process: leave Ctrl-C to the parent, tell it the process id, and
    exit within WATCHDOG_INTERVAL of the sweep's process dying (a SIGKILL leaves no one to
    stop the pool)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    pids.put(os.getpid())
    watch_parent(driver)


def watch_parent(driver: int) -> None:
    """Start the watchdog of a worker process: it exits within WATCHDOG_INTERVAL of the
    process ``driver`` dying (the initializer of every pool of workers poromech starts)."""
    threading.Thread(target=_watch, args=(driver,), daemon=True, name="poromech-watchdog").start()


def _watch(driver: int) -> None:
    while True:
        time.sleep(WATCHDOG_INTERVAL)
        try:
            os.kill(driver, 0)
        except ProcessLookupError:
            os._exit(1)
        except PermissionError:  # the pid was reused by another user's process
            os._exit(1)


def _terminate(pids) -> None:
    """Stop the worker processes that announced themselves on ``pids``."""
    while not pids.empty():
        try:
            os.kill(pids.get(), signal.SIGTERM)
        except ProcessLookupError:  # it had exited already
            pass


def _future_outcome(fut) -> Outcome:
    """The outcome of a finished future; a failure of the machinery is not stored."""
    exc = fut.exception()
    if exc is None:
        return fut.result()
    if isinstance(exc, KeyboardInterrupt):
        raise exc
    return Outcome({}, f"{type(exc).__name__}: {exc}", stored=False)


def _died(times: int) -> Outcome:
    message = f"WorkerDied: the worker process running this point died ({times} times)"
    return Outcome({}, message, stored=False)


class FuturesExecutor(Executor):
    """Runs the points on a :class:`concurrent.futures.Executor` (``submit``, ``as_completed``).

    The executor is the caller's: it is neither started nor shut down here.
    A point whose future fails (the pool broke, the task could not be sent)
    is recorded as failed but not stored, so that a rerun tries it again.
    """

    def __init__(self, executor: concurrent.futures.Executor):
        self.executor = executor

    def __repr__(self) -> str:
        return f"FuturesExecutor({self.executor!r})"

    def run(self, task, todo: Sequence[Point], record: Record) -> None:
        futures = {self.executor.submit(evaluate, task, p): key for key, p in todo}
        recorded: set[concurrent.futures.Future] = set()
        try:
            for fut in concurrent.futures.as_completed(futures):
                record(futures[fut], _future_outcome(fut))
                recorded.add(fut)
        except BaseException:
            for fut in futures:
                fut.cancel()
            for fut, key in futures.items():  # keep what had finished
                if fut not in recorded and fut.done() and not fut.cancelled():
                    if fut.exception() is None:
                        record(key, fut.result())
            raise


class DaskExecutor(Executor):
    """Runs the points on a Dask cluster; Dask reruns the tasks of lost workers.

    Parameters
    ----------
    client : dask.distributed.Client or str
        A client (the caller's: it is not closed here), or the address of a
        scheduler such as ``"tcp://host:8786"``, connected to for each run
        (within :data:`CONNECT_TIMEOUT`) and disconnected from after it.
    """

    def __init__(self, client: Any):
        self.client = client

    def __repr__(self) -> str:
        return f"DaskExecutor({self.client!r})"

    def run(self, task, todo: Sequence[Point], record: Record) -> None:
        if not todo:
            return
        distributed = _distributed()
        own = isinstance(self.client, str)
        client = _connect(self.client) if own else self.client
        try:
            _run_dask(distributed, client, task, todo, record)
        finally:
            if own:
                client.close()


def _run_dask(distributed, client, task, todo: Sequence[Point], record: Record) -> None:
    token = uuid.uuid4().hex[:8]
    futures = {
        client.submit(evaluate, task, p, key=f"poromech-sweep-{token}-{key}", pure=False): key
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


def _is_dask_client(executor) -> bool:
    distributed = sys.modules.get("distributed")  # a client exists only once it is imported
    return distributed is not None and isinstance(executor, distributed.Client)


def executor_for(executor, workers: int | None = None) -> Executor:
    """The :class:`Executor` that a sweep's ``executor`` argument names.

    Parameters
    ----------
    executor : str, Executor, dask.distributed.Client or concurrent.futures.Executor
        ``"auto"`` (:class:`AutoExecutor`), ``"serial"``, ``"processes"``, a Dask
        scheduler address such as
        ``"tcp://host:8786"``, a Dask client, a
        :class:`concurrent.futures.Executor`, or an :class:`Executor`
        (returned as it is).
    workers : int, optional
        Worker processes of ``"processes"`` (default: the usable cores).

    Raises
    ------
    ValueError
        For anything else, or a bad number of workers.
    """
    workers = check_workers(workers)
    if isinstance(executor, Executor):
        return executor
    if isinstance(executor, str):
        if executor == "serial":
            return SerialExecutor()
        if executor == "auto":
            return AutoExecutor(workers)
        if executor == "processes":
            return ProcessExecutor(workers)
        if "://" in executor:
            return DaskExecutor(executor)
    elif _is_dask_client(executor):
        return DaskExecutor(executor)
    elif isinstance(executor, concurrent.futures.Executor):
        return FuturesExecutor(executor)
    raise ValueError(
        f"executor = {executor!r} is not one of: 'serial', 'processes', a Dask scheduler "
        "address such as 'tcp://host:8786', a dask.distributed.Client, "
        "a concurrent.futures.Executor or a poromech.sweep.Executor"
    )

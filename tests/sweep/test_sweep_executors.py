"""Executors of a sweep: each gives the serial Dataset; dead workers, Ctrl-C, other pools.

The executors are held to give identical Datasets; crashed and interrupted
sweeps are held to the Dataset of an uninterrupted one.
"""

import concurrent.futures
import importlib
import os
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_sweep import (
    STEADY_AXES,
    USER_AXES,
    assert_same_points,
    blas_threads,
    crash_always,
    crash_once,
    interrupt_once,
    poly,
)

from poromech.sweep import (
    DaskExecutor,
    Executor,
    ProcessExecutor,
    SerialExecutor,
    sweep,
)
from poromech.sweep.executors import default_workers, executor_for
from poromech.sweep.tasks import evaluate


def sleep_or_interrupt(a, pids):
    """Ctrl-C at a = 0 once the other points run; the others sleep, their pids in ``pids``."""
    if a == 0:
        deadline = time.monotonic() + 60
        while len(list(Path(pids).iterdir())) < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        raise KeyboardInterrupt
    (Path(pids) / str(os.getpid())).touch()
    time.sleep(120)
    return {"y": a}


class Reversed(Executor):
    """A user executor: the points in reverse order, in this process; keeps what it ran."""

    def __init__(self):
        self.keys = []

    def run(self, task, todo, record):
        for key, p in reversed(todo):
            self.keys.append(key)
            record(key, evaluate(task, p))


@pytest.fixture(scope="module")
def steady_serial():
    return sweep("steady", executor="serial", progress=False, **STEADY_AXES)


def test_processes_give_the_serial_dataset(steady_serial):
    xr.testing.assert_identical(
        sweep("steady", executor="processes", workers=2, progress=False, **STEADY_AXES),
        steady_serial,
    )
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    xr.testing.assert_identical(
        sweep(poly, executor="processes", progress=False, **USER_AXES), serial
    )


def test_process_workers_run_one_blas_thread_each():
    before = dict(os.environ)
    ds = sweep(blas_threads, executor="processes", progress=False, a=[1, 2])
    assert os.environ == before
    np.testing.assert_array_equal(ds.threads, float(before.get("OPENBLAS_NUM_THREADS", 1)))


def test_dask_gives_the_serial_dataset(steady_serial, client, cluster):
    xr.testing.assert_identical(
        sweep("steady", executor=client, progress=False, **STEADY_AXES), steady_serial
    )
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    by_address = sweep(poly, executor=cluster.scheduler_address, progress=False, **USER_AXES)
    xr.testing.assert_identical(by_address, serial)
    # a lambda goes to Dask workers too (Dask pickles functions by value)
    squares = sweep(lambda a: {"y": a * a}, executor=client, progress=False, a=[1, 2, 3])
    np.testing.assert_array_equal(squares.y, [1, 4, 9])


def test_unreachable_scheduler_is_an_os_error(monkeypatch):
    pytest.importorskip("distributed")
    # the module that reads it, even once poromech.sweep names the function
    monkeypatch.setattr(importlib.import_module("poromech.sweep.executors"), "CONNECT_TIMEOUT", 1.0)
    with pytest.raises(OSError, match="cannot reach the Dask scheduler at 'tcp://127.0.0.1:1'"):
        sweep(poly, executor="tcp://127.0.0.1:1", progress=False, a=[1], b=1)


def test_killed_dask_worker_loses_no_point(tmp_path, fresh_client):
    client = fresh_client
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    marker = tmp_path / "crashed"
    ds = sweep(crash_once, executor=client, progress=False, marker=str(marker), **USER_AXES)
    assert marker.exists()  # a worker did die
    assert_same_points(ds, serial)


def test_killed_process_worker_loses_no_point(tmp_path):
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    marker = tmp_path / "crashed"
    store = tmp_path / "store"
    ds = sweep(
        crash_once,
        store=store,
        executor="processes",
        progress=False,
        marker=str(marker),
        **USER_AXES,
    )
    assert marker.exists()
    assert_same_points(ds, serial)
    assert len(list((store / "points").glob("*.nc"))) == 12


@pytest.mark.slow
def test_point_that_always_kills_its_worker_fails_alone(tmp_path):
    ds = sweep(crash_always, store=tmp_path, executor="processes", progress=False, **USER_AXES)
    point = ds.sel(a=1, b=1)
    assert point.error.item().startswith("WorkerDied:") and np.isnan(point.total)
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    others = ~((ds.a == 1) & (ds.b == 1))
    for name in ("total", "powers", "series", "error"):
        xr.testing.assert_identical(ds[name].where(others, 0), serial[name].where(others, 0))
    # the other points are all there, the dead one is not stored (a rerun tries it again)
    assert len(list((tmp_path / "points").glob("*.nc"))) == 11


@pytest.mark.slow
def test_point_that_always_kills_its_dask_worker_fails_alone(tmp_path, fresh_client):
    client = fresh_client
    ds = sweep(crash_always, executor=client, store=tmp_path, progress=False, **USER_AXES)
    assert ds.error.sel(a=1, b=1).item().startswith("KilledWorker:")
    # Dask also blames the points that were queued on a worker when it died; on a loaded
    # machine more of them can run out of retries beside the killer, and are reported the
    # same way (never silently wrong): most points must still complete
    killed = ds.error.str.startswith("KilledWorker:")
    assert killed.sum() <= 6
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    for name in ("total", "powers", "series", "error"):
        xr.testing.assert_identical(ds[name].where(~killed, 0), serial[name].where(~killed, 0))
    # the points given up are not stored, so that a rerun tries them again
    assert len(list((tmp_path / "points").glob("*.nc"))) == 12 - int(killed.sum())


def test_interrupted_process_sweep_keeps_its_points(tmp_path):
    log, marker, store = tmp_path / "log", tmp_path / "marker", tmp_path / "store"
    fixed = dict(log=str(log), marker=str(marker))
    with pytest.raises(KeyboardInterrupt):
        sweep(
            interrupt_once,
            store=store,
            workers=2,
            executor="processes",
            progress=False,
            **fixed,
            **USER_AXES,
        )
    stored = len(list((store / "points").glob("*.nc")))
    assert stored < 12
    resumed = sweep(
        interrupt_once,
        store=store,
        workers=2,
        executor="processes",
        progress=False,
        **fixed,
        **USER_AXES,
    )
    whole = sweep(poly, executor="serial", progress=False, log=str(log), **USER_AXES)
    assert_same_points(resumed, whole)


def test_ctrl_c_stops_the_workers_still_running(tmp_path):
    pids = tmp_path / "pids"
    pids.mkdir()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        sweep(
            sleep_or_interrupt,
            workers=2,
            executor="processes",
            progress=False,
            a=[0, 1, 2],
            pids=str(pids),
        )
    assert time.monotonic() - start < 60  # the sleeping points did not run to their end
    running = [int(p.name) for p in pids.iterdir()]
    assert running  # a point was running when Ctrl-C came
    deadline = time.monotonic() + 10
    alive = running
    while alive and time.monotonic() < deadline:
        alive = [pid for pid in running if _alive(pid)]
        time.sleep(0.05)
    assert alive == []


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_any_concurrent_futures_executor_gives_the_serial_dataset():
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        xr.testing.assert_identical(sweep(poly, executor=pool, progress=False, **USER_AXES), serial)
        # the pool is the caller's: still usable after the sweep
        assert pool.submit(pow, 2, 3).result() == 8
        # a lambda runs in threads
        squares = sweep(lambda a: {"y": a * a}, executor=pool, progress=False, a=[1, 2, 3])
    np.testing.assert_array_equal(squares.y, [1, 4, 9])


def test_a_user_executor_runs_every_point_once():
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    mine = Reversed()
    xr.testing.assert_identical(sweep(poly, executor=mine, progress=False, **USER_AXES), serial)
    assert len(mine.keys) == len(set(mine.keys)) == 12


def test_executor_for_names_the_executors():
    assert isinstance(executor_for("serial"), SerialExecutor)
    assert executor_for("processes", workers=3).workers == 3
    assert executor_for("processes").workers == default_workers() >= 1
    assert isinstance(executor_for("tcp://host:8786"), DaskExecutor)
    mine = Reversed()
    assert executor_for(mine) is mine
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        assert executor_for(pool).executor is pool
    for bad in ("threads", 3, None):
        with pytest.raises(ValueError, match="is not one of: 'serial', 'processes'"):
            executor_for(bad)
    with pytest.raises(ValueError, match="workers must be an integer >= 1, got True"):
        ProcessExecutor(workers=True)


SLEEPER = """
import os, sys, time
from pathlib import Path
from poromech.sweep import sweep

def nap(a, folder):
    Path(folder, f"{os.getpid()}.pid").write_text("")
    time.sleep(60)
    return {"a": a}

if __name__ == "__main__":
    sweep(nap, executor="processes", workers=2, progress=False, a=[1, 2, 3, 4], folder=sys.argv[1])
"""


@pytest.mark.slow
def test_workers_exit_soon_after_their_sweep_is_killed(tmp_path):
    import subprocess
    import sys
    import time

    script = tmp_path / "sleeper.py"
    script.write_text(SLEEPER, encoding="utf-8")
    proc = subprocess.Popen([sys.executable, str(script), str(tmp_path)], cwd=tmp_path)
    try:
        deadline = time.monotonic() + 60
        while len(list(tmp_path.glob("*.pid"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        workers = [int(p.stem) for p in tmp_path.glob("*.pid")]
        assert len(workers) == 2, "the workers did not start"
        proc.kill()  # SIGKILL: no handler runs in the sweep's process
        proc.wait(timeout=10)
        deadline = time.monotonic() + 5
        alive = workers
        while alive and time.monotonic() < deadline:
            time.sleep(0.1)
            alive = [pid for pid in workers if _alive(pid)]
        assert alive == [], f"workers {alive} outlived their sweep by 5 s"
    finally:
        proc.kill()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie waiting for its parent to read its status is not running
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            return f.read().split()[2] != "Z"
    except OSError:
        return False


def _cheap(a):
    return {"y": a * 2.0, "pid": float(os.getpid())}


def _slow(a):
    time.sleep(0.6)
    return {"pid": float(os.getpid())}


def test_auto_keeps_cheap_points_in_this_process():
    """Finding 6 of the lab-data issue: the default pool was 25x slower than serial for a
    sweep of cheap points, and ran a script's unguarded top-level code in each worker."""
    ds = sweep(_cheap, progress=False, a=list(range(20)))  # the default: "auto"
    assert set(ds["pid"].values) == {float(os.getpid())}
    np.testing.assert_array_equal(ds["y"].values, 2.0 * np.arange(20))


def test_auto_moves_costly_points_to_worker_processes(monkeypatch):
    from poromech.sweep import executors

    if executors.default_workers() < 2:
        pytest.skip("one usable core: auto stays in this process")
    monkeypatch.setattr(executors, "AUTO_POOL_SECONDS", 1.0)  # 0.6 s x 3 points after the first
    ds = sweep(_slow, progress=False, a=[0, 1, 2, 3])
    pids = ds["pid"].values
    assert pids[0] == os.getpid()  # the first, timed here
    assert os.getpid() not in set(pids[1:])  # the rest on the workers

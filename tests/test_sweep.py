"""Parameter sweeps: points against direct calls, executors against each other, the store.

The reference for every point is the library called directly (vectorised
steady states, the linear series, the closed-form relaxation times); the
executors are held to give identical Datasets; interrupted, resumed and
crashed sweeps are held to the Dataset of an uninterrupted one.
"""

import importlib
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from poromech.linear import linear_solution
from poromech.material import Material
from poromech.models import model
from poromech.problems import Consolidation, FluidDriven
from poromech.steady import max_values, steady_state
from poromech.sweep import (
    PARAMETERS,
    Dynamics,
    Relaxation,
    Steady,
    Store,
    load_store,
    make_case,
    point_key,
    split_parameters,
    sweep,
    sweep_config_errors,
    sweep_from_config,
)

MODELS3 = ["linear", "nonlinear-k0", "nonlinear-kKC"]
# pressure drops on both sides of the linear model's limit (0.5 at phi0 = 0.5) and of
# the nonlinear models' limits at phi0 = 0.3 (about 0.51): some points fail
STEADY_AXES = dict(model=MODELS3, pressure_drop=[0.2, 0.45, 0.6], phi0=[0.3, 0.5])


# --- tasks at module level, so that worker processes can import them ---------------------


def poly(a, b, log=""):
    """A user task: a scalar, an array and a DataArray; logs each call to ``log``."""
    if log:
        with open(log, "a", encoding="utf-8") as f:
            f.write(f"{a} {b}\n")
    if a < 0:
        raise ValueError(f"a = {a} must be >= 0")
    return {
        "total": a + b,
        "powers": np.array([a, a**2, a**3]) * b,
        "series": xr.DataArray([a * b, -a * b], dims="side", coords={"side": ["left", "right"]}),
    }


def interrupt_once(a, b, log, marker):
    """Ctrl-C at the point a = 2, b = 1, the first time it runs."""
    if (a, b) == (2, 1) and not os.path.exists(marker):
        Path(marker).touch()
        raise KeyboardInterrupt
    return poly(a, b, log)


def crash_once(a, b, marker):
    """Kill the worker process at the point a = 1, b = 1, the first time it runs."""
    if (a, b) == (1, 1) and not os.path.exists(marker):
        Path(marker).touch()
        os._exit(1)
    return poly(a, b)


def crash_always(a, b):
    """Kill the worker process at every run of the point a = 1, b = 1."""
    if (a, b) == (1, 1):
        os._exit(1)
    return poly(a, b)


def blas_threads(a):
    return {"threads": float(os.environ.get("OPENBLAS_NUM_THREADS", "nan"))}


def collide(a):
    return {"a": a}


USER_AXES = dict(a=[-1, 0, 1, 2], b=[1, 2, 3])


def expected_poly(ds):
    """The user task evaluated independently at every point of the Dataset."""
    for a in ds.a.values:
        for b in ds.b.values:
            point = ds.sel(a=a, b=b)
            if a < 0:
                assert point.error.item() == f"ValueError: a = {a} must be >= 0"
                assert np.isnan(point.total) and np.all(np.isnan(point.powers))
                continue
            assert point.error.item() == ""
            assert point.total.item() == a + b
            np.testing.assert_array_equal(point.powers, [a * b, a * a * b, a**3 * b])
            np.testing.assert_array_equal(point.series, [a * b, -a * b])


def assert_same_points(ds, reference):
    """The same points, coordinates and values as ``reference``, from another user task."""
    extra = [c for c in ds.coords if c not in reference.coords]
    ds = ds.drop_vars(extra).assign_attrs(task=reference.attrs["task"])
    xr.testing.assert_identical(ds, reference)


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as lc:
        yield lc


@pytest.fixture(scope="module")
def client(cluster):
    from distributed import Client

    with Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def steady_serial():
    return sweep("steady", executor="serial", progress=False, **STEADY_AXES)


# --- points: parameters -> model and problem ---------------------------------------------


@pytest.mark.parametrize(
    "parts, name",
    [
        ({"model": "nonlinear-k0", "permeability": "kozeny-carman"}, "nonlinear-kKC"),
        ({"model": "linear", "kinematics": "exact"}, "intermediate-k0"),
        ({"model": "nonlinear-kKC", "elasticity": "linear"}, "intermediate-kKC"),
        ({"elasticity": "hencky", "permeability": "constant"}, "nonlinear-k0"),
        ({}, "nonlinear-kKC"),
    ],
)
def test_make_case_names_the_papers_models(parts, name):
    mdl, problem = make_case(phi0=0.3, k0=2.0, **parts)
    assert mdl == model(name, material=Material(phi0=0.3, k0=2.0))
    assert problem == Consolidation(0.0)


def test_make_case_builds_other_combinations_and_the_problems():
    mdl, problem = make_case(model="linear", elasticity="hencky", flux=0.1, load=-0.2, M=3.0)
    assert mdl.name == "custom" and mdl.kinematics == "linear"
    assert type(mdl.elasticity).__name__ == "Hencky" and mdl.material.M == 3.0
    assert problem == FluidDriven(flux=0.1, load=-0.2)
    assert make_case(pressure_drop=0.2)[1] == FluidDriven(pressure_drop=0.2)
    assert make_case(problem="consolidation", load=-0.1)[1] == Consolidation(-0.1)


@pytest.mark.parametrize(
    "params, message",
    [
        ({"model": "nonlinear"}, "model = 'nonlinear' is not one of"),
        ({"phio": 0.5}, "unknown parameter 'phio'"),
        ({"permeability": "kc"}, "permeability = 'kc' is not one of"),
        ({"load": "big"}, "load = 'big' must be a real number"),
        ({"problem": "consolidation", "flux": 0.1}, "consolidation problem takes no flux"),
        ({"problem": "fluid-driven"}, "exactly one of pressure_drop and flux, got neither"),
        ({"flux": 0.1, "pressure_drop": 0.1}, "got pressure_drop, flux"),
    ],
)
def test_make_case_rejects_bad_parameters(params, message):
    with pytest.raises(ValueError, match=message):
        make_case(**params)


def test_split_parameters():
    axes, fixed = split_parameters(
        {"model": ["linear"], "load": np.array([0, -0.5]), "phi0": 0.5, "n": range(2), "x": "a"}
    )
    assert axes == {"model": ["linear"], "load": [0.0, -0.5], "n": [0, 1]}
    assert fixed == {"phi0": 0.5, "x": "a"}
    assert isinstance(axes["n"][0], int) and isinstance(axes["load"][0], float)
    for bad, message in [
        ([], "at least one value"),
        ([0, 0.0], "repeat"),
        (np.zeros((2, 2)), "1-D"),
        ([1, "a"], "all be numbers, all strings"),
        (math.nan, "finite"),
        ({"a": 1}, "must be a number, a string or a bool"),
    ]:
        with pytest.raises(ValueError, match=message):
            split_parameters({"p": bad})


def test_point_keys_compare_numbers_as_floats():
    assert point_key({"load": 0, "model": "linear"}) == point_key({"model": "linear", "load": 0.0})
    assert point_key({"load": 0.1}) != point_key({"load": 0.1 + 1e-15})


# --- the built-in tasks against the library called directly ------------------------------


def test_steady_sweep_matches_vectorised_steady_states(steady_serial):
    ds = steady_serial
    assert ds.delta.dims == ("model", "pressure_drop", "phi0")
    assert "pressure_drop" not in ds.data_vars  # it is a parameter here
    assert ds.delta.attrs["units"] == "m" and ds.pressure_drop.attrs["units"] == "Pa"
    dp = np.asarray(STEADY_AXES["pressure_drop"])
    failed = 0
    for name in MODELS3:
        for phi0 in STEADY_AXES["phi0"]:
            mdl = model(name, phi0=phi0)
            point = ds.sel(model=name, phi0=phi0)
            ok = dp < max_values(mdl).pressure_drop
            ref = steady_state(mdl, FluidDriven(pressure_drop=dp[ok]), points=2)
            np.testing.assert_allclose(point.delta[ok], ref.delta, rtol=1e-12, atol=1e-14)
            np.testing.assert_allclose(point.flux[ok], ref.flux, rtol=1e-12, atol=1e-14)
            assert np.all(point.error[ok] == "")
            # past the limit: recorded with the library's message, NaN values
            assert np.all(np.isnan(point.delta[~ok])) and np.all(np.isnan(point.flux[~ok]))
            for e in point.error.values[~ok]:
                assert e.startswith("ValueError: pressure_drop = ") and "valid range" in e
            failed += int((~ok).sum())
    assert 0 < failed < ds.error.size


def test_relaxation_sweep_gives_the_linear_models_closed_forms():
    # tau = T_pe/pi^2 with the pressure imposed at the wall, 4 T_pe/pi^2 with the flux
    ds = sweep(
        Relaxation(),
        executor="serial",
        progress=False,
        model="linear",
        L=[1.0, 2.0],
        load=-0.2,
    )
    T = np.array([1.0, 4.0])  # T_pe = mu L^2/(k0 M)
    np.testing.assert_allclose(ds.tau, T / np.pi**2, rtol=1e-5)
    assert ds.tau.attrs["units"] == "s" and ds["load"].item() == -0.2
    flux = sweep("relaxation", executor="serial", progress=False, model="linear", flux=0.1)
    np.testing.assert_allclose(flux.tau.item(), 4 / np.pi**2, rtol=1e-5)


def test_dynamics_sweep_matches_the_linear_series():
    times = (0.01, 0.1, 0.5)
    ds = sweep(
        Dynamics(times=times, cells=200, rtol=1e-9, atol=1e-11),
        executor="serial",
        progress=False,
        model="linear",
        M=[1.0, 2.0],
        load=[-0.1, -0.3],
    )
    assert ds.delta.dims == ("M", "load", "t")
    np.testing.assert_array_equal(ds.t, times)
    assert ds.t.attrs["units"] == "T_pe"
    for M in (1.0, 2.0):
        material = Material(M=M)
        for load in (-0.1, -0.3):
            t = np.asarray(times) * material.T_pe
            ref = linear_solution(Consolidation(load), 0.5, t, [0.0, 1.0], material)
            point = ds.sel(M=M, load=load)
            np.testing.assert_allclose(point.delta, ref.delta, rtol=2e-3)
            np.testing.assert_allclose(point.flux, ref.flux, atol=2e-3 * abs(load) / M)
    seconds = sweep(
        Dynamics(times=(0.05,), time_scale="s", cells=100),
        executor="serial",
        progress=False,
        model="linear",
        M=2.0,
        load=-0.2,
    )
    ref = linear_solution(Consolidation(-0.2), 0.5, [0.05], [0.0], Material(M=2.0))
    np.testing.assert_allclose(seconds.delta.values, ref.delta, rtol=5e-3)


def test_task_options_are_checked():
    with pytest.raises(ValueError, match="strictly increasing"):
        Dynamics(times=(0.1, 0.1))
    with pytest.raises(ValueError, match="times must be finite and > 0"):
        Dynamics(times=(0.0, 1.0))
    with pytest.raises(ValueError, match="time_scale"):
        Dynamics(time_scale="min")
    with pytest.raises(ValueError, match="method"):
        Relaxation(method="guess")


# --- user tasks, bad input -----------------------------------------------------------------


def test_user_task_outputs_keep_their_dimensions_and_failures_are_recorded():
    ds = sweep(poly, executor="serial", progress=False, **USER_AXES)
    assert ds.total.dims == ("a", "b")
    assert ds.powers.dims == ("a", "b", "powers_0")
    assert ds.series.dims == ("a", "b", "side")
    assert list(ds.side.values) == ["left", "right"]
    assert ds.attrs["task"] == "test_sweep.poly"
    expected_poly(ds)


def test_output_named_like_a_parameter_is_a_failed_point():
    ds = sweep(collide, executor="serial", progress=False, a=[1, 2])
    assert list(ds.data_vars) == ["error"]
    assert all("output 'a' has the name of a parameter" in e for e in ds.error.values)


def test_bad_sweeps_fail_before_any_work(tmp_path):
    log = tmp_path / "log"
    for kwargs, message in [
        ({"executor": "threads"}, "executor = 'threads' is not one of"),
        ({"workers": 0}, "workers must be an integer >= 1"),
        ({"b": []}, "at least one value"),
    ]:
        with pytest.raises(ValueError, match=message):
            sweep(poly, progress=False, **{"a": [1], "b": 1, "log": str(log), **kwargs})
    with pytest.raises(ValueError, match="cannot be sent to worker processes"):
        sweep(lambda a: {"x": a}, executor="processes", progress=False, a=[1])
    with pytest.raises(ValueError, match="unknown task 'stedy'"):
        sweep("stedy", a=[1])
    with pytest.raises(ValueError, match=r"unknown parameter 'phio'.*model = 'elastic'"):
        sweep("steady", phio=[0.5], model=["linear", "elastic"])
    assert not log.exists()


def test_progress_bar_shows_points(capsys):
    sweep(poly, executor="serial", progress=True, a=[0, 1, 2], b=1)
    err = capsys.readouterr().err
    assert "sweep poly" in err and "3/3" in err and "point" in err


# --- executors -----------------------------------------------------------------------------


def test_processes_give_the_serial_dataset(steady_serial):
    xr.testing.assert_identical(
        sweep("steady", executor="processes", workers=2, progress=False, **STEADY_AXES),
        steady_serial,
    )
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    xr.testing.assert_identical(sweep(poly, progress=False, **USER_AXES), serial)


def test_process_workers_run_one_blas_thread_each():
    before = dict(os.environ)
    ds = sweep(blas_threads, progress=False, a=[1, 2])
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


def test_killed_dask_worker_loses_no_point(tmp_path, client):
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    marker = tmp_path / "crashed"
    ds = sweep(crash_once, executor=client, progress=False, marker=str(marker), **USER_AXES)
    assert marker.exists()  # a worker did die
    assert_same_points(ds, serial)
    client.wait_for_workers(2, timeout=300)  # the nanny restarts it


def test_killed_process_worker_loses_no_point(tmp_path):
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    marker = tmp_path / "crashed"
    store = tmp_path / "store"
    ds = sweep(crash_once, store=store, progress=False, marker=str(marker), **USER_AXES)
    assert marker.exists()
    assert_same_points(ds, serial)
    assert len(list((store / "points").glob("*.nc"))) == 12


@pytest.mark.slow
def test_point_that_always_kills_its_worker_fails_alone(tmp_path):
    ds = sweep(crash_always, store=tmp_path, progress=False, **USER_AXES)
    point = ds.sel(a=1, b=1)
    assert point.error.item().startswith("WorkerDied:") and np.isnan(point.total)
    serial = sweep(poly, executor="serial", progress=False, **USER_AXES)
    others = ~((ds.a == 1) & (ds.b == 1))
    for name in ("total", "powers", "series", "error"):
        xr.testing.assert_identical(ds[name].where(others, 0), serial[name].where(others, 0))
    # the other points are all there, the dead one is not stored (a rerun tries it again)
    assert len(list((tmp_path / "points").glob("*.nc"))) == 11


@pytest.mark.slow
def test_point_that_always_kills_its_dask_worker_fails_alone(tmp_path, client):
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
    client.wait_for_workers(2, timeout=300)


# --- the store: written as points finish, resumed, never rewritten --------------------------


def calls(log: Path) -> list[str]:
    return log.read_text(encoding="utf-8").splitlines() if log.exists() else []


def test_interrupted_sweep_resumes_to_the_uninterrupted_dataset(tmp_path):
    log, marker, store = tmp_path / "log", tmp_path / "marker", tmp_path / "store"
    fixed = dict(log=str(log), marker=str(marker))
    marker.touch()  # no interruption
    whole = sweep(interrupt_once, executor="serial", progress=False, **fixed, **USER_AXES)
    marker.unlink()
    log.unlink()
    with pytest.raises(KeyboardInterrupt) as info:
        sweep(interrupt_once, executor="serial", store=store, progress=False, **fixed, **USER_AXES)
    # points run in C order; a = 2, b = 1 is the 10th of 12: nine were recorded
    assert "9 of 12 points recorded" in str(info.value.__notes__)
    assert len(list((store / "points").glob("*.nc"))) == 9
    done = calls(log)
    partial = load_store(store)
    assert (partial.error == "not computed").sum() == 3
    resumed = sweep(
        interrupt_once, executor="serial", store=store, progress=False, **fixed, **USER_AXES
    )
    xr.testing.assert_identical(resumed, whole)
    xr.testing.assert_identical(load_store(store), whole)
    # the rerun computed each missing point once and none of the finished ones
    again = calls(log)[len(done) :]
    assert sorted(done + again) == sorted(f"{a} {b}" for a in (-1, 0, 1, 2) for b in (1, 2, 3))
    # a third run computes nothing; failed points are stored too
    sweep(interrupt_once, executor="serial", store=store, progress=False, **fixed, **USER_AXES)
    assert len(calls(log)) == 12


def test_interrupted_process_sweep_keeps_its_points(tmp_path):
    log, marker, store = tmp_path / "log", tmp_path / "marker", tmp_path / "store"
    fixed = dict(log=str(log), marker=str(marker))
    with pytest.raises(KeyboardInterrupt):
        sweep(interrupt_once, store=store, workers=2, progress=False, **fixed, **USER_AXES)
    stored = len(list((store / "points").glob("*.nc")))
    assert stored < 12
    resumed = sweep(interrupt_once, store=store, workers=2, progress=False, **fixed, **USER_AXES)
    whole = sweep(poly, executor="serial", progress=False, log=str(log), **USER_AXES)
    assert_same_points(resumed, whole)


def test_rerun_with_more_values_reuses_the_points_done(tmp_path):
    log, store = tmp_path / "log", tmp_path / "store"
    sweep(poly, executor="serial", store=store, progress=False, a=[0, 1], b=[1, 2], log=str(log))
    assert len(calls(log)) == 4
    ds = sweep(
        poly, executor="serial", store=store, progress=False, a=[0, 1, 2], b=[1, 2], log=str(log)
    )
    assert len(calls(log)) == 6
    expected_poly(ds.drop_vars("log"))
    meta = json.loads((store / "sweep.json").read_text())
    assert meta["axes"] == {"a": [0, 1, 2], "b": [1, 2]} and meta["task"] == "test_sweep.poly"


def test_retry_failed_runs_the_failed_points_again(tmp_path):
    log, store = tmp_path / "log", tmp_path / "store"
    kwargs = dict(executor="serial", store=store, progress=False, a=[-1, 1], b=1, log=str(log))
    first = sweep(poly, **kwargs)
    assert len(calls(log)) == 2
    xr.testing.assert_identical(sweep(poly, retry_failed=True, **kwargs), first)
    assert calls(log)[2:] == ["-1 1"]


def test_store_refuses_another_task_and_foreign_directories(tmp_path):
    sweep(poly, executor="serial", store=tmp_path / "s", progress=False, a=[1], b=1)
    with pytest.raises(ValueError, match="holds points of the task 'test_sweep.poly'"):
        sweep("steady", executor="serial", store=tmp_path / "s", progress=False, load=[-0.1])
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="not empty and not a poromech sweep store"):
        sweep(poly, executor="serial", store=tmp_path / "other", progress=False, a=[1], b=1)
    with pytest.raises(ValueError, match="not a poromech sweep store"):
        load_store(tmp_path / "other")


def test_partial_files_of_a_killed_writer_are_ignored(tmp_path):
    store = Store(tmp_path, "t")
    key = point_key({"a": 1})
    (store.points / f".tmp-{key}-1-abc.part").write_bytes(b"half a file")
    again = Store(tmp_path, "t")
    assert key not in again
    assert not list(again.points.glob(".tmp-*"))


def test_stored_points_read_back_exactly(tmp_path):
    ds = sweep(
        Dynamics(times=(0.02, 0.2), cells=60),
        executor="serial",
        store=tmp_path,
        progress=False,
        model=["linear", "nonlinear-kKC"],
        flux=[0.05, 1.0],
    )
    # past q_max the porosity vanishes at the wall during the run
    failed = ds.sel(model="nonlinear-kKC", flux=1.0)
    assert failed.error.item().startswith("SolverError: solve failed at t = ")
    assert np.all(np.isnan(failed.delta))
    assert np.all(ds.error.sel(flux=0.05) == "") and np.all(ds.delta.sel(flux=0.05) > 0)
    xr.testing.assert_identical(load_store(tmp_path), ds)
    rerun = sweep(
        Dynamics(times=(0.02, 0.2), cells=60),
        executor="serial",
        store=tmp_path,
        progress=False,
        model=["linear", "nonlinear-kKC"],
        flux=[0.05, 1.0],
    )
    xr.testing.assert_identical(rerun, ds)


# --- run files ---------------------------------------------------------------------------------


def test_sweep_from_config_runs_the_table(tmp_path):
    table = {
        "task": "steady",
        "executor": "serial",
        "store": "out",
        "axes": {"model": ["linear", "nonlinear-kKC"], "load": [-0.1, -0.2], "phi0": 0.4},
        "fixed": {"problem": "consolidation"},
    }
    assert sweep_config_errors(table) == []
    ds = sweep_from_config(table, base_dir=tmp_path, progress=False)
    direct = sweep(
        "steady",
        executor="serial",
        progress=False,
        model=["linear", "nonlinear-kKC"],
        load=[-0.1, -0.2],
        phi0=0.4,
        problem="consolidation",
    )
    xr.testing.assert_identical(ds, direct)
    assert (tmp_path / "out" / "sweep.json").exists()
    table = {
        "task": "dynamics",
        "options": {"times": [0.1], "cells": 50},
        "axes": {"model": "linear", "load": [-0.1]},
    }
    ds = sweep_from_config(table, executor="serial", progress=False)
    assert ds.delta.dims == ("load", "t")


def test_sweep_from_config_reports_every_error_at_once():
    table = {
        "task": "dynamics",
        "options": {"times": [0.1], "cels": 10},
        "axes": {"modle": ["linear"], "load": ["a lot"], "permeability": ["kc"]},
        "fixed": {"load": -0.1, "flux": 0.1, "problem": "consolidation"},
        "executor": "dask",
        "workers": 0,
        "colour": "blue",
    }
    errors = sweep_config_errors(table)
    text = "\n".join(errors)
    for key in (
        "sweep.colour",
        "sweep.options.cels",
        "sweep.axes.modle",
        "sweep.axes.load",
        "sweep.axes.permeability",
        "sweep.fixed.load",
        "sweep.scheduler",
        "sweep.workers",
    ):
        assert f"{key} = " in text, key
    assert "consolidation problem takes no flux" in text
    assert "one of 'constant', 'kozeny-carman'" in text
    with pytest.raises(ValueError, match="invalid \\[sweep\\] table") as info:
        sweep_from_config(table)
    assert all(e in str(info.value) for e in errors)
    assert sweep_config_errors({"task": "steady"}) == [
        "sweep.axes = None: expected a table of the swept parameters"
    ]
    assert sweep_config_errors({"task": "steady", "axes": {"load": -0.1}}) == []
    assert sweep_config_errors("x") == ["sweep = 'x': expected a table"]


def test_config_scheduler_becomes_the_executor(client, cluster):
    table = {
        "task": "steady",
        "executor": "dask",
        "scheduler": cluster.scheduler_address,
        "axes": {"load": [-0.1, -0.2]},
    }
    assert sweep_config_errors(table) == []
    ds = sweep_from_config(table, progress=False)
    ref = steady_state(model("nonlinear-kKC"), Consolidation(np.array([-0.1, -0.2])), points=2)
    np.testing.assert_allclose(ds.delta, ref.delta, rtol=1e-12)


def test_every_parameter_is_documented():
    assert set(PARAMETERS) >= {"model", "phi0", "load", "pressure_drop", "flux", "permeability"}
    assert Steady().name == "steady"

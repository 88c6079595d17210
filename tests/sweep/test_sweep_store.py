"""The store of a sweep: its format, written as points finish, resumed, never rewritten.

Interrupted and resumed sweeps are held to the Dataset of an uninterrupted
one; a store written by hand in the documented format is read and resumed.
"""

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_sweep import USER_AXES, expected_poly, interrupt_once, poly

from poromech.models import model
from poromech.problems import Consolidation
from poromech.steady import steady_state
from poromech.sweep import (
    STORE_FORMAT,
    STORE_VERSION,
    Dynamics,
    Store,
    load_store,
    point_key,
    sweep,
)
from poromech.sweep.store import atomic_write
from poromech.sweep.tasks import evaluate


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


def test_a_point_reads_back_as_it_was_written(tmp_path):
    store = Store(tmp_path, "my.task")
    p = {"a": 2, "b": 3.5, "log": ""}
    outcome = evaluate(poly, p)
    store.write(point_key(p), p, outcome)
    again = Store(tmp_path, "my.task")
    assert point_key(p) in again and point_key({**p, "a": 1}) not in again
    back = again.read(point_key(p))
    assert back.error == "" and back.stored and set(back.outputs) == {"total", "powers", "series"}
    for name, out in outcome.outputs.items():
        assert back.outputs[name].dims == out.dims
        np.testing.assert_array_equal(back.outputs[name].data, out.data)
    side, attrs = back.outputs["series"].coords["side"]
    assert list(side) == ["left", "right"] and attrs == {}
    # the point's file carries the task, its error and its parameters
    with xr.open_dataset(tmp_path / "points" / f"{point_key(p)}.nc", engine="h5netcdf") as ds:
        assert ds.attrs["task"] == "my.task" and ds.attrs["error"] == ""
        assert json.loads(ds.attrs["parameters"]) == p
    # a failed point keeps its message
    bad = {"a": -1, "b": 1}
    store.write(point_key(bad), bad, evaluate(poly, bad))
    assert store.read(point_key(bad)).error == "ValueError: a = -1 must be >= 0"
    assert store.read(point_key(bad)).outputs == {}


def test_the_manifest_records_the_task_and_the_last_sweep(tmp_path):
    sweep(poly, executor="serial", store=tmp_path, progress=False, a=[1, 2], b=0.5)
    meta = json.loads((tmp_path / "sweep.json").read_text(encoding="utf-8"))
    assert meta == {
        "format": STORE_FORMAT,
        "version": STORE_VERSION,
        "task": "test_sweep.poly",
        "axes": {"a": [1, 2]},
        "fixed": {"b": 0.5},
    }
    assert sorted(p.name for p in (tmp_path / "points").iterdir()) == sorted(
        f"{point_key({'a': a, 'b': 0.5})}.nc" for a in (1, 2)
    )


def test_a_store_in_the_documented_format_is_read_and_resumed(tmp_path):
    # written by hand, as the format says (sweep.store's docstring), not by Store
    (tmp_path / "points").mkdir()
    manifest = {
        "format": "poromech-sweep",
        "version": 1,
        "task": "poromech.sweep.Steady()",
        "axes": {"load": [-0.1, -0.2]},
        "fixed": {},
    }
    (tmp_path / "sweep.json").write_text(json.dumps(manifest), encoding="utf-8")
    key = hashlib.sha256(b'{"load":-0.1}').hexdigest()[:24]
    point = xr.Dataset(
        {"delta": ((), 123.0), "flux": ((), 0.0), "pressure_drop": ((), 0.0)},
        attrs={"task": "poromech.sweep.Steady()", "error": "", "parameters": '{"load": -0.1}'},
    )
    point.to_netcdf(tmp_path / "points" / f"{key}.nc", engine="h5netcdf")
    partial = load_store(tmp_path)
    assert partial.delta.sel(load=-0.1).item() == 123.0
    assert partial.error.values.tolist() == ["", "not computed"]
    assert partial.delta.attrs == {} and partial["load"].attrs["units"] == "Pa"  # built-in task
    ds = sweep("steady", executor="serial", store=tmp_path, progress=False, load=[-0.1, -0.2])
    assert ds.delta.sel(load=-0.1).item() == 123.0  # taken from the store, not computed again
    ref = steady_state(model("nonlinear-kKC"), Consolidation(-0.2), points=2)
    assert ds.delta.sel(load=-0.2).item() == ref.delta


def test_atomic_write_replaces_a_file_whole(tmp_path):
    path = tmp_path / "f.json"
    atomic_write(path, b"one")
    atomic_write(path, b"two")
    assert path.read_bytes() == b"two"
    assert [p.name for p in tmp_path.iterdir()] == ["f.json"]  # no temporary file left
    with pytest.raises(OSError):
        atomic_write(tmp_path / "missing" / "f.json", b"three")
    assert [p.name for p in tmp_path.iterdir()] == ["f.json"]


def test_a_truncated_point_is_computed_again_and_shown_not_crashed(tmp_path):
    log, store = tmp_path / "log", tmp_path / "store"
    whole = sweep(
        poly, executor="serial", store=store, progress=False, a=[0, 1], b=[1, 2], log=str(log)
    )
    first = sorted((store / "points").glob("*.nc"))[0]
    first.write_bytes(first.read_bytes()[:100])  # a process killed while the disk wrote it
    shown = load_store(store)
    errors = [e for e in shown.error.values.ravel() if e]
    assert len(errors) == 1 and str(first) in errors[0] and "cannot be read" in errors[0]
    log.write_text("")
    again = sweep(
        poly, executor="serial", store=store, progress=False, a=[0, 1], b=[1, 2], log=str(log)
    )
    xr.testing.assert_identical(again, whole)
    assert len(log.read_text().splitlines()) == 1  # only the truncated point was computed again


def test_a_corrupted_manifest_names_its_file(tmp_path):
    store = tmp_path / "store"
    sweep(poly, executor="serial", store=store, progress=False, a=[0], b=[1])
    (store / "sweep.json").write_text('{"format": "poromech-sweep", "task"', encoding="utf-8")
    for call in (
        lambda: load_store(store),
        lambda: sweep(poly, store=store, progress=False, a=[0], b=[1]),
    ):
        with pytest.raises(ValueError, match=r"sweep.json'.*manifest cannot be read"):
            call()

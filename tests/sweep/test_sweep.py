"""Parameter sweeps: the driver, and the user tasks that the other sweep tests share.

The tests of the parts are in test_sweep_points.py, test_sweep_tasks.py,
test_sweep_store.py and test_sweep_executors.py; they import the user tasks
below, which worker processes import by this module's name (``test_sweep``).
"""

import os
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from poromech.models import model
from poromech.problems import Consolidation
from poromech.steady import steady_state
from poromech.sweep import (
    PARAMETERS,
    sweep,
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


# --- the driver: checks before any work, the progress bar, the Dataset ------------------------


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


def test_progress_bar_counts_the_failed_points(capsys):
    sweep(poly, executor="serial", progress=True, a=[-2, -1, 0, 1], b=1)
    err = capsys.readouterr().err
    assert "4/4" in err and "failed=2" in err


def test_the_dataset_describes_the_parameters_of_the_built_in_tasks():
    ds = sweep("steady", executor="serial", progress=False, phi0=[0.3, 0.4], load=-0.1)
    assert ds.phi0.attrs == {"units": "1", "long_name": PARAMETERS["phi0"][1]}
    assert ds["load"].attrs == {"units": "Pa", "long_name": PARAMETERS["load"][1]}
    assert ds.attrs["task"] == "poromech.sweep.Steady()" and ds.error.values.tolist() == ["", ""]
    ref = steady_state(model("nonlinear-kKC", phi0=0.3), Consolidation(-0.1), points=2)
    assert ds.delta.sel(phi0=0.3).item() == ref.delta
    # a user task's parameters carry no such attributes, even when named alike
    user = sweep(poly, executor="serial", progress=False, a=[1], b=2)
    assert user.a.attrs == {} and user.total.item() == 3.0

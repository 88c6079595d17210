"""Tasks of a sweep: the built-in tasks against the library called directly, user tasks.

The reference for every point is the library called directly (vectorised
steady states, the linear series, the closed-form relaxation times).
"""

import dataclasses

import numpy as np
import pytest
from test_sweep import STEADY_AXES, USER_AXES, collide, expected_poly, poly

from poromech.linear import linear_solution
from poromech.material import Material
from poromech.models import model
from poromech.problems import Consolidation, FluidDriven
from poromech.steady import max_values, steady_state
from poromech.sweep import TASKS, Dynamics, Outcome, Relaxation, Steady, sweep, task_key
from poromech.sweep.tasks import evaluate, resolve_task

MODELS3 = STEADY_AXES["model"]


@pytest.fixture(scope="module")
def steady_serial():
    return sweep("steady", executor="serial", progress=False, **STEADY_AXES)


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
            ref = linear_solution(model("linear", material=material), Consolidation(load), t)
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
    ref = linear_solution(model("linear", material=Material(M=2.0)), Consolidation(-0.2), [0.05])
    np.testing.assert_allclose(seconds.delta.values, ref.delta, rtol=5e-3)


def test_dynamics_sweep_on_the_engine_meets_its_tolerance_against_the_series():
    times = (0.01, 0.1, 0.5)
    task = Dynamics(times=times, method="engine", tol=1e-7)
    ds = sweep(task, executor="serial", progress=False, model="linear", load=[-0.1, -0.3])
    material = Material()
    t = np.asarray(times) * material.T_pe
    for load in (-0.1, -0.3):
        ref = linear_solution(model("linear", material=material), Consolidation(load), t)
        np.testing.assert_allclose(ds.sel(load=load).delta, ref.delta, rtol=1e-7)
    expert = sweep(
        Dynamics(times=times, method="engine", rtol=1e-9, atol=1e-11, nodes=32),
        executor="serial",
        progress=False,
        model="linear",
        load=-0.3,
    )
    ref = linear_solution(model("linear", material=material), Consolidation(-0.3), t)
    np.testing.assert_allclose(expert.delta, ref.delta, rtol=1e-8)


def test_the_dynamics_task_checks_its_method_options_when_made():
    with pytest.raises(ValueError, match="cells applies to the finite volumes only"):
        Dynamics(method="engine", cells=100)
    with pytest.raises(ValueError, match="tol applies to the engine only"):
        Dynamics(cells=100, tol=1e-6)
    with pytest.raises(ValueError, match="nodes applies to the engine only"):
        Dynamics(method="finite-volume", nodes=32)
    with pytest.raises(ValueError, match="give either tol or rtol"):
        Dynamics(method="engine", tol=1e-6, rtol=1e-5)
    with pytest.raises(ValueError, match=r"tol must lie in \[1e-10, 0.01\]"):
        Dynamics(method="engine", tol=0.5)
    with pytest.raises(ValueError, match="unknown method 'spectral'"):
        Dynamics(method="spectral")
    assert Dynamics().method == "engine" == Dynamics(tol=1e-7).method  # every entry point's
    assert Dynamics(cells=100).method == "finite-volume"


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


@dataclasses.dataclass(frozen=True)
class Scaled:
    """A user task with an option."""

    factor: float = 2.0

    def __call__(self, a):
        return {"y": self.factor * a}


class Plain:
    def __call__(self, a):
        return {"y": a}


def test_built_in_tasks_by_name():
    assert {name: task.name for name, task in TASKS.items()} == {
        "steady": "steady",
        "relaxation": "relaxation",
        "dynamics": "dynamics",
    }
    assert [type(resolve_task(name)) for name in TASKS] == [Steady, Relaxation, Dynamics]


def test_task_keys_name_the_task_and_its_options():
    # the store format: built-in tasks under "poromech.sweep.", whatever module defines them
    assert task_key(Steady()) == "poromech.sweep.Steady()"
    assert task_key(Relaxation("fit")) == "poromech.sweep.Relaxation(method='fit')"
    assert task_key(Dynamics(times=(0.5,), cells=40)).startswith(
        "poromech.sweep.Dynamics(times=(0.5,), time_scale='T_pe', cells=40, rtol="
    )
    # the finite volumes' key is the one stored before the engine's options existed
    assert task_key(Dynamics(times=(0.5,), method="finite-volume")) == (
        "poromech.sweep.Dynamics(times=(0.5,), time_scale='T_pe', cells=500, rtol=1e-06, "
        "atol=1e-08)"
    )
    assert task_key(Dynamics(times=(0.5,))) == (
        "poromech.sweep.Dynamics(times=(0.5,), time_scale='T_pe', method='engine', tol=1e-06)"
    )
    engine = {task_key(Dynamics(method="engine", **kw)) for kw in
              ({}, {"tol": 1e-8}, {"rtol": 1e-8}, {"rtol": 1e-8, "nodes": 40})}  # fmt: skip
    assert len(engine) == 4  # different settings, different stored points
    assert task_key(resolve_task("steady")) == task_key(Steady())
    assert task_key(poly) == "test_sweep.poly"
    assert task_key(Scaled(3.0)) == "test_sweep_tasks.Scaled(factor=3.0)"
    assert task_key(Plain()) == "test_sweep_tasks.Plain"
    with pytest.raises(ValueError, match="unknown task 'stedy'; the built-in tasks are: steady"):
        resolve_task("stedy")
    with pytest.raises(ValueError, match="or a callable, got 3"):
        resolve_task(3)


def test_evaluate_turns_results_and_exceptions_into_outcomes():
    ok = evaluate(poly, {"a": 2, "b": 3})
    assert ok.error == "" and ok.stored
    assert ok.outputs["total"].dims == () and ok.outputs["total"].data == 5.0
    np.testing.assert_array_equal(ok.outputs["powers"].data, [6.0, 12.0, 24.0])
    series = ok.outputs["series"]
    assert series.dims == ("side",) and list(series.coords["side"][0]) == ["left", "right"]
    assert evaluate(poly, {"a": -1, "b": 1}) == Outcome({}, "ValueError: a = -1 must be >= 0")
    for result, message in [
        ([1.0], "TypeError: a task must return a dict of outputs, got list"),
        ({"y": None}, "TypeError: output 'y' is None"),
        ({"y": "high"}, "TypeError: output 'y' must be a number or an array of numbers"),
        ({"error": 1.0}, "ValueError: output 'error' has the name of a parameter"),
    ]:
        outcome = evaluate(lambda a, r=result: r, {"a": 1})
        assert outcome.outputs == {} and outcome.error.startswith(message), outcome.error


def test_built_in_tasks_leave_out_the_imposed_load():
    by_flux = Steady()(flux=0.1, model="linear")
    assert set(by_flux) == {"delta", "pressure_drop"}
    ref = steady_state(model("linear"), FluidDriven(flux=0.1), points=2)
    assert by_flux["delta"].data == ref.delta and by_flux["pressure_drop"].data == ref.pressure_drop
    assert set(Steady()(load=-0.1)) == {"delta", "flux", "pressure_drop"}

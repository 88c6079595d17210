"""Accuracy on request: solve(..., method="engine", tol=...) and its error estimate."""

import json
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import poromech as pm
from poromech.solving import accuracy

sys.path.insert(0, str(Path(__file__).parents[1]))
from make_engine_reference import OUT, PHI0S, TIMES, cases, key, series_errors  # noqa: E402

REFERENCE = json.loads(OUT.read_text())
MODELS = list(pm.MODELS)
#: The converged engine: the truth against which the estimate is judged (the engine's own
#: limit; test_engine_solve checks that limit against the finite volumes and the series).
CONVERGED = dict(rtol=1e-11, atol=1e-13, nodes=96)


def lagrangian(model, problem, t_end, t_eval=None, **kwargs):
    return pm.solve(model, problem, t_end, t_eval, method="engine", **kwargs)


def assert_honest(solution, truth, floor=1e-12):
    """The estimate bounds the true error of every series and is within 10x of it.

    Series whose true error is at round-off (below ``floor``, e.g. an imposed one) are held
    to an estimate at round-off too.
    """
    est = solution.error
    true = series_errors(solution, truth, est.counted)
    for name, err in true.items():
        bound = float(np.max(est.relative[name], initial=0.0))
        if err > floor:
            assert err <= bound <= 10 * err, (name, bound, err)
        else:
            assert bound <= 10 * floor, (name, bound, err)


# --- arguments ----------------------------------------------------------------------------------


@pytest.mark.parametrize("tol", [0.0, -1e-6, 1e-11, 0.05, float("nan")])
def test_a_tolerance_out_of_range_is_a_clear_error(tol):
    with pytest.raises(ValueError, match="tol"):
        lagrangian(pm.model("linear"), pm.Consolidation(-0.5), 1.0, tol=tol)


@pytest.mark.parametrize("expert", [{"rtol": 1e-6}, {"atol": 1e-8}, {"nodes": 32}])
def test_tol_with_expert_settings_is_an_error_naming_them(expert):
    with pytest.raises(ValueError, match=f"either tol or {next(iter(expert))}"):
        lagrangian(pm.model("linear"), pm.Consolidation(-0.5), 1.0, tol=1e-6, **expert)


def test_tol_is_for_the_engine():
    m, problem = pm.model("linear"), pm.Consolidation(-0.5)
    with pytest.raises(ValueError, match="tol applies to the engine only"):
        pm.solve(m, problem, 1.0, tol=1e-6, method="finite-volume")
    with pytest.raises(ValueError, match="tol applies to the engine only"):
        pm.solve(m, problem, 1.0, tol=1e-6, cells=100)  # cells: the finite volumes
    assert pm.solve(m, problem, 1.0, [1.0], tol=1e-5).error.tol == 1e-5  # the default


def test_the_engine_defaults_to_tol_and_expert_settings_make_no_estimate(monkeypatch):
    # both runs on one path, solve's compiled default resolved the same way for each
    m, problem = pm.model("nonlinear-kKC"), pm.Consolidation(-0.5)
    default = lagrangian(m, problem, 1.0, TIMES)
    assert isinstance(default.error, pm.ErrorEstimate)
    assert default.error.tol == accuracy.DEFAULT_TOL and default.error.met
    assert default.error.rtol == accuracy.DEFAULT_TOL
    assert default.error.check_rtol == accuracy.DEFAULT_TOL / accuracy.CHECK_RATIO
    assert default.error.check_nodes >= accuracy.CHECK_NODES * default.error.nodes
    assert default.error.nodes == default.x.shape[1] - 1
    expert = lagrangian(m, problem, 1.0, TIMES, rtol=1e-6)
    assert expert.error is None
    # the reported run is the one the engine makes at those settings
    np.testing.assert_array_equal(default.delta, expert.delta)


# --- the estimate is honest ---------------------------------------------------------------------


def _matrix():
    for phi0 in PHI0S:
        for name in MODELS:
            for kind in cases(pm.model(name, phi0=phi0)):
                marks = () if phi0 == 0.5 else pytest.mark.slow
                yield pytest.param(name, phi0, kind, marks=marks, id=key(name, phi0, kind))


@pytest.mark.parametrize("name, phi0, kind", list(_matrix()))
def test_the_estimate_bounds_the_error_within_10x(name, phi0, kind):
    m = pm.model(name, phi0=phi0)
    problem = cases(m)[kind]
    t = np.array(TIMES) * m.material.T_pe
    sol = lagrangian(m, problem, t[-1], t)
    assert sol.error.met and sol.error.largest <= 1e-6
    assert_honest(sol, lagrangian(m, problem, t[-1], t, **CONVERGED))


@pytest.mark.parametrize(
    "problem",
    [
        pm.Consolidation(-0.5),
        pm.FluidDriven(pressure_drop=0.5),
        pm.FluidDriven(flux=0.2),
        pm.FluidDriven(flux=0.1, load=-0.1),
    ],
    ids=["consolidation", "pressure-drop", "flux", "load-and-flux"],
)
@pytest.mark.parametrize("tol", [1e-4, 1e-6, 1e-8])
def test_the_linear_model_meets_tol_against_its_series(problem, tol):
    """The series is exact: the estimate is judged against an independent solution, and at
    tol = 1e-8 the linear model matches it to 1e-8 (the issue's Must show)."""
    m = pm.model("linear")
    t = np.array(TIMES)
    sol = lagrangian(m, problem, 1.0, t, tol=tol)
    series = pm.linear_solution(m, problem, t, np.linspace(0.0, 1.0, 5))
    true = series_errors(sol, series, sol.error.counted)
    assert max(true.values()) <= tol, true
    assert_honest(sol, series)


def test_the_estimate_covers_protocols_and_displacement_control():
    m = pm.model("nonlinear-kKC")
    relaxation = pm.Consolidation(displacement=pm.RampHold(0.05, 0.1))
    protocol = pm.Protocol(pm.RampTo(displacement=0.05, over=0.1), pm.Hold(0.3), pm.Step(load=-0.2))
    t = np.linspace(0.05, 1.0, 20)
    for problem in (relaxation, protocol):
        sol = lagrangian(m, problem, 1.0, t)
        assert sol.error.met
        assert_honest(sol, lagrangian(m, problem, 1.0, t, **CONVERGED), floor=1e-10)


def test_every_step_is_estimated_when_there_are_no_output_times():
    m, problem = pm.model("nonlinear-k0"), pm.FluidDriven(pressure_drop=0.5)
    sol = lagrangian(m, problem, 1.0, tol=1e-5)
    assert sol.t.size > 10 and sol.error.delta.shape == sol.t.shape
    assert sol.error.met
    assert_honest(sol, lagrangian(m, problem, 1.0, sol.t, **CONVERGED))


# --- tightening, and a tolerance not met ------------------------------------------------------


def test_the_engine_tightens_until_the_estimate_meets_tol():
    """At tol = 1e-4, recording every step, the first run's estimate (rtol = 1e-4) misses
    (the next test shows it); the second run, ten times tighter, meets it."""
    m, problem = pm.model("nonlinear-kKC"), pm.Consolidation(-0.5)
    sol = lagrangian(m, problem, 1.0, tol=1e-4)
    assert sol.error.rounds == 2 and sol.error.rtol == pytest.approx(1e-5)
    assert sol.error.met
    truth = lagrangian(m, problem, 1.0, sol.t, **CONVERGED)
    assert max(series_errors(sol, truth, sol.error.counted).values()) <= 1e-4
    assert_honest(sol, truth)


def test_the_engine_jumps_to_the_rtol_its_estimate_points_to():
    """A late flux relative to itself needs rtol far below tol: after the first estimate the
    engine goes straight to the predicted rtol (not the check run's), and meets tol."""
    m, problem = pm.model("linear"), pm.Consolidation(-0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sol = lagrangian(m, problem, 1.0, [1.0], tol=1e-5)
    assert sol.error.rounds == 2 and sol.error.rtol < 1e-5 / accuracy.CHECK_RATIO**2
    assert sol.error.met
    series = pm.linear_solution(m, problem, [1.0], np.linspace(0.0, 1.0, 5))
    assert_honest(sol, series)


def test_a_tolerance_not_met_warns_and_keeps_the_solution(monkeypatch):
    monkeypatch.setattr(accuracy, "MAX_ROUNDS", 1)
    m, problem = pm.model("nonlinear-kKC"), pm.Consolidation(-0.5)
    with pytest.warns(pm.AccuracyWarning, match=r"tol = 0\.0001 not met after 1 round"):
        sol = lagrangian(m, problem, 1.0, tol=1e-4)
    assert sol.success and sol.t[-1] == 1.0
    assert not sol.error.met and sol.error.largest > 1e-4 and sol.error.rtol == 1e-4


def test_a_met_tolerance_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sol = lagrangian(pm.model("linear"), pm.Consolidation(-0.5), 1.0, TIMES, tol=1e-5)
    assert sol.error.met


# --- the estimate travels with the solution -----------------------------------------------------


def test_the_estimate_is_written_and_read_back(tmp_path):
    sol = lagrangian(pm.model("nonlinear-k0"), pm.FluidDriven(flux=0.2), 1.0, TIMES)
    ds = sol.to_xarray()
    np.testing.assert_array_equal(ds["delta_error"].values, sol.error.delta)
    assert ds["flux_error"].attrs["units"] == "m/s" and ds.attrs["error_tol"] == 1e-6
    path = tmp_path / "run.nc"
    sol.to_netcdf(path)
    back = pm.read_netcdf(path)
    assert back == sol and back.error == sol.error
    assert back.error.largest == sol.error.largest and back.error.nodes == sol.error.nodes
    expert = lagrangian(pm.model("nonlinear-k0"), pm.FluidDriven(flux=0.2), 1.0, TIMES, rtol=1e-6)
    assert expert != sol  # the same run, but one carries an estimate
    assert "delta_error" not in expert.to_xarray()


def test_the_estimate_is_immutable_and_shown():
    sol = lagrangian(pm.model("linear"), pm.Consolidation(-0.5), 1.0, TIMES)
    with pytest.raises(ValueError, match="read-only"):
        sol.error.delta[0] = 1.0
    assert f"{sol.error.largest:.2g}, within tol = 1e-06" in sol._repr_html_()
    assert "met=True" in repr(sol.error)


def test_the_tolerance_counts_from_1e3_t_pe_and_after_every_breakpoint():
    t = np.array([0.0, 5e-4, 1e-3, 0.2, 0.4, 0.4002, 0.4011, 0.9])
    counted = accuracy.counted_times(t, 1e-3, (0.1, 0.4))
    assert counted.tolist() == [False, False, True, True, True, False, True, True]
    # a run that ends before 1e-3 T_pe is judged at its last time
    assert accuracy.counted_times(np.array([1e-5, 2e-4]), 1e-3, ()).tolist() == [False, True]


def test_a_vanishing_series_is_measured_against_its_natural_scale():
    """Drained through both faces, a displacement-controlled sample has no pressure drop: its
    round-off is not an error of order one."""
    m = pm.model("nonlinear-kKC")
    problem = pm.Protocol(
        pm.RampTo(displacement=0.1, over=0.2), pm.Hold(2.0), pm.RampTo(load=0.0, over=0.2)
    )
    t = [2.2, 2.2 + 1e-6, 2.3, 2.4, 2.6]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sol = lagrangian(m, problem, 2.6, t)
    assert np.max(np.abs(sol.pressure_drop)) < 1e-14  # round-off
    assert sol.error.met and not sol.error.counted[1]  # (1e-6 after the switch)
    assert_honest(sol, lagrangian(m, problem, 2.6, t, **CONVERGED), floor=1e-10)


def test_outputs_all_within_fresh_layers_are_judged_at_the_last():
    m = pm.model("nonlinear-kKC")
    p = pm.Protocol(pm.Step(load=-0.3), pm.Hold(0.5), pm.Step(load=0.0), pm.Hold(0.5))
    with pytest.warns(pm.AccuracyWarning):
        sol = lagrangian(m, p, 1.0, [0.50001, 0.50002], tol=1e-6)  # 1e-5 T_pe after the step
    assert sol.error.counted.tolist() == [False, True] and not sol.error.met


def test_the_relative_estimates_are_read_only():
    sol = lagrangian(pm.model("linear"), pm.Consolidation(-0.5), 1.0, TIMES)
    with pytest.raises(ValueError, match="read-only"):
        sol.error.relative["delta"][:] = 0.0
    with pytest.raises(TypeError):
        sol.error.relative["delta"] = np.zeros(3)


def test_a_failed_check_run_keeps_the_run_made():
    m, problem = pm.model("linear"), pm.Consolidation(-0.5)
    made = lagrangian(m, problem, 1.0, TIMES, rtol=1e-6, atol=1e-8)
    calls = []

    def run(times, rtol, atol, nodes, role):
        calls.append((rtol, role))
        if len(calls) > 1:
            raise pm.SolverError("a law failed", 0.5, made, "model")
        return made

    with pytest.warns(pm.AccuracyWarning, match=r"check run .* failed at t = 0.5"):
        sol = accuracy.solve_to_tolerance(run, (16, 32), np.array(TIMES), 1e-6, 1.0)
    assert sol is made and sol.error is None and calls == [(1e-6, "run"), (1e-7, "check")]


def test_the_progress_bars_name_the_run_and_its_check(capsys):
    m, problem = pm.model("linear"), pm.Consolidation(-0.5)
    pm.solve(m, problem, 1.0, TIMES, progress=True)
    err = capsys.readouterr().err
    assert "run (rtol 1e-06)" in err and "check (rtol 1e-07)" in err

"""Smoke tests of the contender, scaling and sweep benchmarks on tiny configurations
(no timing assertions)."""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from poromech.solver import solve

# Whole processes, builds or browsers: out of the fast loop (make test-fast), in make test.
pytestmark = pytest.mark.slow

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _load(name):
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while the class is built
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def bench():
    return _load("bench_contenders")


@pytest.fixture(scope="module")
def common(bench):
    return sys.modules["_common"]


def test_dense_jacobian_bdf_matches_poromech_on_the_same_grid(bench):
    m, problem = bench.CASES[1].setup()
    cells, rtol, atol, grading, relax = 12, 1e-9, 1e-11, 6.0, 0.03
    delta, seconds, stats = bench.dense_jacobian_run(m, problem, cells, rtol, atol, grading, relax)
    ref = solve(
        m, problem, bench.T_END, bench.T_EVAL, cells=cells, rtol=rtol, atol=atol,
        grading=grading, relax=relax,
    ).delta  # fmt: skip
    assert stats["njev"] >= 1 and stats["t_reached"] == pytest.approx(bench.T_END)
    np.testing.assert_allclose(delta, ref, rtol=1e-6)


def test_runge_kutta_cap_stops_and_extrapolates(bench, common):
    m, problem = bench.CASES[0].setup()
    args = (m, problem, bench.T_END, bench.T_EVAL, 10, 1e-6, 1e-8, 6.0, 0.03)
    full = common.runge_kutta_delta(*args)
    assert full.complete and np.all(np.isfinite(full.delta))
    capped = common.runge_kutta_delta(*args, cap=0.2 * full.seconds)
    assert not capped.complete and capped.t_reached < bench.T_END
    reached = bench.T_EVAL <= capped.t_reached
    assert np.all(np.isnan(capped.delta[~reached]))
    np.testing.assert_array_equal(capped.delta[reached], full.delta[reached])
    # the steps only grow as the grid relaxes: the last-step extrapolation overestimates
    assert capped.projected_seconds > capped.seconds
    # projected with the run's own profile, the time is the full run's
    assert capped.projected_like(full) == pytest.approx(
        capped.seconds * full.seconds / full.seconds_to(capped.t_reached)
    )
    assert full.seconds_to(bench.T_END) == pytest.approx(full.seconds, rel=0.05)


def test_fipy_converges_toward_poromech(bench, common):
    pytest.importorskip("fipy")  # the benchmark extra: pip install -e ".[bench]"
    m, problem = bench.CASES[0].setup()
    ref = solve(m, problem, bench.T_END, bench.T_EVAL, cells=400, rtol=1e-9, atol=1e-11).delta
    errors = []
    for cells, per_decade in ((12, 4), (24, 8)):
        delta, seconds, steps, sweeps, stalled = bench.fipy_delta(m, problem, cells, per_decade)
        assert sweeps >= steps > 0 and stalled == 0
        errors.append(common.relative_error(delta, ref).max())
    assert errors[1] < 0.7 * errors[0] and errors[1] < 0.5


def _result(bench, error, seconds, measured=True, contender="fipy"):
    return bench.Result(contender, "x", np.full(len(bench.T_EVAL), error), seconds, measured)


def test_fipy_at_target_picks_the_fastest_pass_or_extrapolates(bench):
    runs = [_result(bench, 1e-2, 1.0), _result(bench, 2.5e-3, 4.0)]
    assert bench.fipy_at(runs, 5e-3) is runs[1]
    est = bench.fipy_at(runs, 1e-4)
    # error ~ time^-1 between the runs: 25 times smaller error, 25 times longer
    assert not est.measured and est.seconds == pytest.approx(100.0)
    assert "lower bound" in est.note
    assert bench.fipy_at(runs[:1], 1e-4) is None


def test_poromech_result_needs_its_grids_alone_to_pass(bench):
    r = _result(bench, 5e-7, 0.1, contender="poromech")
    r.spatial_error = 2e-6
    assert not r.meets(1e-6)
    r.spatial_error = 5e-7
    assert r.meets(1e-6)
    unfinished = _result(bench, 1e-7, 0.1, contender="rk45")
    unfinished.error[-1] = math.nan
    assert not unfinished.meets(1e-6)


def test_quick_case_report_and_plot(bench, tmp_path, monkeypatch):
    monkeypatch.setattr(bench, "FLOOR_BATCH", 0.002)
    # no wall-clock cap on the small RK45 runs: a loaded machine must not cut them short
    monkeypatch.setattr(bench, "QUICK_RK_CAP", math.inf)
    monkeypatch.setattr(bench, "QUICK_REFERENCE_CELLS", (10, 20, 40, 80))
    has_fipy = importlib.util.find_spec("fipy") is not None
    monkeypatch.setattr(bench, "QUICK_FIPY_RUNS", ((6, 2), (8, 3)) if has_fipy else ())
    quick = {t: (bench._s(10, 1e-5),) for t in bench.TARGETS}
    monkeypatch.setattr(bench, "QUICK_CANDIDATES", quick)
    monkeypatch.setattr(bench, "TARGETS", (1e-3, 1e-4, 1e-6))
    c = bench.run_case(bench.CASES[2], quick=True, echo=lambda _line: None)
    ref = c["reference"]
    assert ref.delta.shape == bench.T_EVAL.shape and np.all(ref.delta > 0)
    for target in bench.TARGETS:
        e = c["targets"][target]
        assert e["dense"].error.shape == bench.T_EVAL.shape
        # the same grids and semi-discretisation: RK45 and BDF agree to their tolerances,
        # rtol = 1e-5 on delta, amplified at most (4 + 1)/3 by the Richardson combination
        time_tol = 2 * 1e-5 * float(np.max(ref.delta))
        np.testing.assert_allclose(e["rk45"].error, e["dense"].error, rtol=0.05, atol=time_tol)
    results = {"cases": [c, c, c], "quick": True, "load": 0.0}
    text = bench.report(results)
    assert text.startswith("## Contenders\n") and "Ratios at 1e-6" in text
    floor = bench.report_floor(results)
    assert floor.startswith("## Floor\n")
    path = tmp_path / "wp.png"
    bench.plot_case(c, path)
    assert path.stat().st_size > 1000


def test_floor_counts_and_costs(bench, monkeypatch):
    monkeypatch.setattr(bench, "FLOOR_BATCH", 0.002)
    m, problem = bench.CASES[0].setup()
    s = bench._s(10, 1e-4)
    f = bench.floor(m, problem, s)
    assert [g["cells"] for g in f["grids"]] == [10, 20]
    for g in f["grids"]:
        assert g["counts"]["nfev"] >= g["counts"]["steps"] > 0
        assert all(v > 0 for v in g["costs"].values())
    assert 0 < f["residuals"] < f["banded"] and 0 < f["sparse"]


def test_scaling_quick():
    scaling = _load("bench_scaling")
    results = scaling.run(quick=True)
    for p in results["by_cells"] + results["by_t_end"]:
        assert p.steps > 0 and p.nfev >= p.steps and p.peak_bytes > 0
    text = scaling.report(results)
    assert text.startswith("## Scaling\n") and "| 80 |" in text
    a, b = scaling.fit_per_step(results["by_cells"])
    assert math.isfinite(a) and math.isfinite(b)


def test_sweep_report():
    sweep = _load("bench_sweep")
    r = {"points": 200, "failed": 0, "serial": 100.0, "processes": 55.0, "agree": True,
         "load": 1.0}  # fmt: skip
    text = sweep.report(r)
    assert "| serial | 1 | 100.0 | 2.00 |" in text and "1.82" in text
    r.update(processes_1=110.0, load_start=0.5)
    assert "| processes, 1 worker | 1 | 110.0 | 1.82 |" in sweep.report(r)

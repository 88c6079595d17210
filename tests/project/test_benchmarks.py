"""Smoke tests of the benchmark scripts, on tiny configurations (no timing assertions)."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from poromech.solver import solve

# Whole processes, builds or browsers: out of the fast loop (make test-fast), in make test.
pytestmark = pytest.mark.slow

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while the class is built
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def bench():
    return _load("bench_dynamics")


@pytest.fixture(scope="module")
def results(bench):
    return bench.run(quick=True)


def test_richardson_removes_the_second_order_term(bench):
    h = 0.1
    exact, a, b = 0.3, 2.0, 0.7
    coarse = exact + a * h**2 + b * h**4
    fine = exact + a * (h / 2) ** 2 + b * (h / 2) ** 4
    assert bench.richardson(coarse, fine) == pytest.approx(exact + b * h**4 * (1 / 4 - 1) / 3)


def test_reference_converges_at_second_order(results):
    ref = results["reference"]
    assert ref.orders.shape == (len(ref.cells) - 2, ref.delta.size)
    assert np.all((ref.orders > 1.8) & (ref.orders < 2.3))
    # the extrapolation is closer to the finest grid than the grids are to each other
    assert np.all(np.abs(ref.delta - ref.plain[-1]) < np.abs(ref.plain[-1] - ref.plain[-2]))


def test_runge_kutta_baseline_matches_bdf_on_the_same_grid(bench):
    cells, rtol, atol, grading, relax = 12, 1e-8, 1e-10, 6.0, 0.01
    rk = bench.runge_kutta_delta(cells, rtol, atol, grading, relax)
    m, problem = bench.case()
    bdf = solve(
        m, problem, bench.T_END, bench.T_EVAL, cells=cells, rtol=1e-10, atol=1e-12,
        grading=grading, relax=relax,
    ).delta  # fmt: skip
    assert rk.steps > 0 and rk.nfev >= 6 * rk.steps
    np.testing.assert_allclose(rk.delta, bdf, rtol=1e-6)


def test_chosen_settings_and_report(bench, results, tmp_path):
    measured = results["measured"]
    chosen = results["chosen"]
    assert chosen in measured
    passing = [m for m in measured if m.passes]
    if passing:
        assert chosen.passes and chosen.seconds == min(m.seconds for m in passing)
    for m in measured:
        assert m.error.shape == bench.T_EVAL.shape and np.all(np.isfinite(m.error))
    base = results["baseline"]
    assert [r.cells for r in base.runs] == list(chosen.settings.grids)
    # RK45 and BDF at tight tolerances on the same grids: the same spatial error
    assert base.max_error == pytest.approx(chosen.spatial_error, rel=0.02)

    shares = dict(results["profile"])
    top = [s for label, s in results["profile"] if not label.startswith(" ")]
    assert sum(top) == pytest.approx(1.0)
    assert all(0.0 <= s <= 1.0 for s in shares.values())

    text = bench.report(results)
    assert text.startswith("## Dynamics\n")
    assert chosen.settings.label() in text

    readme = tmp_path / "README.md"
    steady = "# Benchmarks\n\nIntro.\n\n## Steady states\n\n| a | b |\n\nText.\n"
    readme.write_text(steady)
    bench.write_section(text, readme)
    once = readme.read_text()
    assert once.startswith(steady) and once.endswith(text)
    bench.write_section(text, readme)  # replacing, not appending
    assert readme.read_text() == once
    readme.write_text(once + "\n## Later\n\nKept.\n")
    bench.write_section("## Dynamics\n\nNew.\n", readme)
    assert readme.read_text() == steady + "\n## Dynamics\n\nNew.\n\n## Later\n\nKept.\n"


def test_relaxation_benchmark_measures_both_methods(monkeypatch):
    relax = _load("bench_relaxation")
    monkeypatch.setattr(relax, "CASES", relax.CASES[3:5])  # nonlinear-k0: consolidation, flow
    monkeypatch.setattr(relax, "SWEEP_POINTS", 5)
    rows = relax.rows()
    assert [r["case"] for r in rows] == [
        "nonlinear-k0, consolidation -0.5",
        "nonlinear-k0, pressure drop 0.5",
    ]
    for r in rows:
        assert r["spectral_err"] < 1e-11 and r["fv_err"] < 1e-5  # both against the reference
        assert r["speedup"] > 1
    text = relax.table(rows, relax.sweeps())
    assert "| nonlinear-k0, consolidation -0.5 |" in text and text.count("points/s") == 3


def test_protocols_benchmark_finds_settings_that_meet_the_target():
    bench = _load("bench_protocols")
    label, problem, quantity = bench.CASES[2]  # relaxation, drained through both faces
    assert problem.control == "displacement"
    # a loose target on a tiny ladder and reference, to run in seconds
    bench.TARGET = 1e-3
    row = bench.case(label, problem, quantity, ladder=((20, 1e-6), (40, 1e-8)),
                     reference_cells=(100, 200))  # fmt: skip
    assert row["cells"] in (20, 40) and row["error"] <= 1e-3
    rows = [dict(row, case="creep"), dict(row, case="creep, piston only"), row]
    text = bench.table(rows, 1e-3)
    assert "| creep |" in text and "| 1.00 |" in text and "50 frequencies: 1.00 ms" in text


def test_the_start_up_benchmark_times_fresh_processes(capsys):
    startup = _load("bench_startup")
    assert startup.main(["--repeat", "1"]) == 0
    out = capsys.readouterr().out
    rows = dict(
        line.strip("|").split("|")[:2] for line in out.splitlines() if line.startswith("| ")
    )
    assert float(rows[" import poromech "]) > 0.0 and float(rows[" first solve (engine) "]) > 0.0


def test_the_accuracy_benchmark_judges_the_estimate(monkeypatch):
    bench = _load("bench_accuracy")
    rows = [bench.case("nonlinear-kKC", 0.5, "consolidation", 1e-6, repeat=1)]
    rows.append(bench.case("linear", 0.5, "flux", 1e-4, repeat=1))
    for r in rows:
        assert r["met"] and 1.0 <= r["ratio_min"] <= r["ratio_max"] <= 10.0
        assert r["t_tol"] > r["t_plain"] > 0  # the check costs a run
    text = bench.table(rows)
    assert "| 1e-06 | 1 | 1 |" in text and "| 0.0001 | 1 | 1 |" in text
    # the 10 ms target at 1e-6: the runs above it are named
    slow = dict(rows[0], t_plain=0.02)
    assert "in 1 of 1 cases." in bench.table([rows[0] | {"t_plain": 0.005}])
    assert "in 0 of 1 cases: above it, nonlinear-kKC/0.5/consolidation 20.0 ms" in bench.table(
        [slow]
    )
    # a case above the target gets its fastest run to 1e-6, judged by its true error
    monkeypatch.setattr(bench, "SCAN_RTOLS", (1e-5, 1e-6))
    monkeypatch.setattr(bench, "SCAN_NODES", (40,))
    lines = bench.fastest_lines([slow])
    assert "| nonlinear-kKC/0.5/consolidation |" in "\n".join(lines)
    best = bench.fastest("nonlinear-kKC/0.5/consolidation", repeat=1)
    assert best["error"] <= 1e-6 and best["nodes"] == 40 and best["seconds"] > 0
    assert bench.fastest_lines([rows[0] | {"t_plain": 0.005}]) == []


def test_the_engine_benchmark_times_its_contenders_in_one_process(tmp_path):
    bench = _load("bench_engine")
    m, problem = bench.case()
    ref = solve(m, problem, bench.T_END, bench.T_EVAL, method="engine",
                rtol=1e-10, atol=1e-12, nodes=48).delta  # fmt: skip
    default = bench.default_run(ref, repeat=1)
    assert default.error.max() <= 1e-6 and default.steps > 0 and default.nfev is None
    coarse = dict(cells=(20, 40), rtol=1e-4, atol=1e-6, grading=6.0, relax=0.03)
    dense = bench.dense_run(ref, coarse)
    assert 1e-6 < dense.error.max() < 1e-2 and dense.nfev > 0 and dense.seconds > 0
    engine = bench.engine_run(1e-5, 1e-7, 32, ref, repeat=1)
    scipy = bench.engine_run(1e-5, 1e-7, 32, ref, repeat=1, integrator="scipy")
    assert scipy.steps > 0 and scipy.error.max() < 1e-3 and "scipy's Radau" in scipy.label
    res = dict(engine=[engine], default=default, scipy=[scipy], fv=[dense], dense=dense)
    bench.plot(res, tmp_path / "wp.png")
    assert (tmp_path / "wp.png").stat().st_size > 1000


def test_the_kernels_benchmark_times_both_paths(capsys):
    pytest.importorskip("numba")
    bench = _load("bench_kernels")
    rows = bench.rows(repeat=1, rounds=1)
    assert [r["rtol"] for r in rows] == [3e-5, 1e-6, 1e-8, None]
    assert all(r["numpy"] > 0.0 and r["kernels"] > 0.0 and r["compiled"] > 0.0 for r in rows)
    assert all(r["delta_rel_diff"] <= 1e-12 for r in rows)  # the same solution to rounding
    split = bench.parts(repeat=1)
    assert 0.0 < split["compiled"] < split["total"] and split["steps"] > 0
    text = bench.report(rows, None, split)
    assert text.count("x |") == 4 and "us per step" in text

"""Cost of ``poromech.solve`` against the number of cells and against t_end.

The case: nonlinear-kKC consolidation under sigma'*/M = -0.5 (phi0 = 0.5,
default material) at the default tolerances and grid grading, delta(t) at the
paper's output times up to t_end.

1. cells N = 50 ... 5000 at t_end = T_pe: wall time (best of a few runs), steps
   of the integrator, residual and Jacobian evaluations, LU factorisations,
   the cost per step and per step and cell, and the peak of the memory that
   Python allocates during the run (``tracemalloc``, in a separate run);
2. t_end = 0.01 ... 100 T_pe at the default N = 500: the same;
3. the engine (``method="engine"``, solve's default) against its accuracy ``tol``
   and against t_end: wall time, the intervals it chose, the work of the run it
   reports, its estimate and its true error against the converged engine.

Run: ``python benchmarks/bench_scaling.py`` (a few minutes) and ``--write`` to
update the "Scaling" section of benchmarks/README.md; ``--quick`` for tiny
sizes.
"""

from __future__ import annotations

import argparse
import sys
import tracemalloc
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from poromech.models import model
from poromech.problems import Consolidation
from poromech.solver import solve

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common  # noqa: E402  (the helpers beside this file)

CELLS = (50, 100, 200, 500, 1000, 2000, 5000)
T_ENDS = (0.01, 0.1, 1.0, 10.0, 100.0)
DEFAULT_N = 500
QUICK_CELLS = (20, 40, 80)
QUICK_T_ENDS = (0.01, 0.1)
TOLS = (1e-4, 1e-6, 1e-8, 1e-10)
QUICK_TOLS = (1e-4, 1e-6)
#: The converged engine that judges the runs of part 3.
TRUTH = dict(method="engine", rtol=1e-12, atol=1e-14, nodes=128)


def case():
    return model("nonlinear-kKC", phi0=0.5), Consolidation(load=-0.5)


def output_times(t_end: float) -> np.ndarray:
    """The paper's output times up to t_end, and t_end."""
    return np.unique(np.append(_common.T_EVAL[_common.T_EVAL < t_end], t_end))


@dataclass(frozen=True)
class Point:
    cells: int
    t_end: float
    seconds: float
    steps: int
    nfev: int
    njev: int
    nlu: int
    peak_bytes: int

    @property
    def per_step(self) -> float:
        return self.seconds / self.steps


def measure(cells: int, t_end: float, repeat: int) -> Point:
    m, problem = case()
    t_eval = output_times(t_end)

    def once():
        return solve(m, problem, t_end, t_eval, cells=cells)

    run = once()
    seconds = _common.best_time(once, repeat)
    # the steps do not depend on the output times: count them on a run that records each
    steps = len(solve(m, problem, t_end, cells=cells).t) - 1
    tracemalloc.start()
    once()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return Point(cells, t_end, seconds, steps, run.nfev, run.njev, run.nlu, peak)


@dataclass(frozen=True)
class EnginePoint:
    tol: float
    t_end: float
    seconds: float
    nodes: int
    nfev: int
    nlu: int
    estimate: float
    error: float


def measure_engine(tol: float, t_end: float, repeat: int) -> EnginePoint:
    """solve's engine to ``tol`` (its check run included), judged against TRUTH."""
    m, problem = case()
    t_eval = output_times(t_end)

    def once():
        return solve(m, problem, t_end, t_eval, method="engine", tol=tol)

    sol = once()
    seconds = _common.best_time(once, repeat)
    truth = solve(m, problem, t_end, t_eval, **TRUTH).delta
    counted = sol.error.counted
    error = float(np.max(np.abs(sol.delta - truth)[counted] / np.abs(truth[counted])))
    estimate = float(np.max(sol.error.relative["delta"][counted]))
    return EnginePoint(tol, t_end, seconds, sol.x.shape[1] - 1, sol.nfev, sol.nlu, estimate, error)


def run(quick: bool = False) -> dict:
    cells = QUICK_CELLS if quick else CELLS
    t_ends = QUICK_T_ENDS if quick else T_ENDS
    n_default = 40 if quick else DEFAULT_N
    by_cells = [measure(n, 1.0, 1 if quick else (2 if n >= 2000 else 3)) for n in cells]
    by_t_end = [measure(n_default, t, 1 if quick else 3) for t in t_ends]
    return {
        "by_cells": by_cells,
        "by_t_end": by_t_end,
        "quick": quick,
        "load": _common.load_average(),
        "fit": fit_per_step(by_cells),
        "engine_by_tol": [
            measure_engine(tol, 1.0, 1 if quick else 3) for tol in (QUICK_TOLS if quick else TOLS)
        ],  # fmt: skip
        "engine_by_t_end": [measure_engine(1e-6, t, 1 if quick else 3) for t in t_ends],
    }


def fit_per_step(points: list[Point]) -> tuple[float, float]:
    """Least-squares fit of cost per step = a + b N [s, s per cell]."""
    n = np.array([p.cells for p in points], dtype=float)
    c = np.array([p.per_step for p in points])
    b, a = np.polyfit(n, c, 1)
    return float(a), float(b)


def _table(points: list[Point]) -> list[str]:
    lines = [
        "| cells | t_end/T_pe | time [s] | steps | rhs evals | Jacobians | LU | "
        "ms / step | us / step / cell | peak memory [MB] |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for p in points:
        lines.append(
            f"| {p.cells} | {p.t_end:g} | {p.seconds:.3f} | {p.steps} | {p.nfev} | {p.njev} "
            f"| {p.nlu} | {1e3 * p.per_step:.2f} | {1e6 * p.per_step / p.cells:.2f} "
            f"| {p.peak_bytes / 1e6:.1f} |"
        )
    return lines


def _engine_table(points: list[EnginePoint]) -> list[str]:
    lines = [
        "| tol | t_end/T_pe | time [ms] | intervals | rhs evals | LU | estimate | true error |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for p in points:
        lines.append(
            f"| {p.tol:g} | {p.t_end:g} | {1e3 * p.seconds:.1f} | {p.nodes} | {p.nfev} "
            f"| {p.nlu} | {p.estimate:.1e} | {p.error:.1e} |"
        )
    return lines


def report(results: dict) -> str:
    a, b = results["fit"]
    pts = results["by_cells"]
    big = pts[-1]
    lines = [
        "## Scaling",
        "",
        "`python benchmarks/bench_scaling.py --write` (a few minutes; part of `make bench`)",
        "times `poromech.solve` at the default tolerances and grading on nonlinear-kKC",
        "consolidation under sigma'*/M = -0.5 (phi0 = 0.5), delta(t) at the paper's output",
        "times. Time: best of 3 runs (2 from 2000 cells on); steps counted on a run that",
        "records every step (the steps do not depend on the output times); peak memory:",
        "`tracemalloc` peak of the memory Python allocated during one more run.",
        "",
        f"Measured on {_common.machine()} (2 cores); load average {results['load']:.1f}",
        "at the end of the run.",
        "",
        "**Against the number of cells** (t_end = T_pe):",
        "",
        *_table(pts),
        "",
        f"A least-squares line through the cost per step: {1e3 * a:.2f} ms + "
        f"{1e6 * b:.2f} us x N. The per-step cost is linear in N: a fixed part (scipy's BDF",
        "step in Python and the per-call overhead of numpy and SuperLU) that dominates",
        f"below about {a / b:.0f} cells, and a part proportional to N (the residual, the",
        "sparse Jacobian and its LU factorisation and solves, all O(N)); at "
        f"{big.cells} cells a step costs {1e3 * big.per_step:.1f} ms. The step count grows",
        "slowly with N (finer grids resolve the early boundary layers further, where the",
        "error control asks for smaller steps). Memory grows linearly too: the state,",
        "the sparse Jacobian (about 9 N nonzeros) and its LU factors, the BDF history",
        "(6 N), and the output fields at the output times.",
        "",
        f"**Against t_end** ({results['by_t_end'][0].cells} cells):",
        "",
        *_table(results["by_t_end"]),
        "",
        "Past about T_pe the approach to the steady state is exponential and the",
        "integrator's steps grow with t, so the cost grows only slowly (about",
        "logarithmically) with t_end.",
        "",
        "**The engine** (`method=\"engine\"`, solve's default, with the `fast` extra's",
        "compiled intervals from the first run (POROMECH_KERNELS=1): a run and its check run",
        "ten times tighter; time: best of 3, both runs; the work columns are the reported",
        "run's; the estimate is `Solution.error`'s for delta and the true error the",
        "largest relative error of delta, both over the counted outputs (from 1e-3 T_pe",
        "on), against the engine at rtol = 1e-12 on 128 intervals, itself good to about",
        "1e-12, which bounds what the last row can show). Against `tol` (t_end = T_pe):",
        "",
        *_engine_table(results["engine_by_tol"]),
        "",
        "Against t_end (tol = 1e-6):",
        "",
        *_engine_table(results["engine_by_t_end"]),
        "",
        "The engine's cost grows by about 2-3x per two decades of `tol` (more intervals",
        "and more steps of an order-5 method) and, like the finite volumes', slowly with",
        "t_end past T_pe. Its intervals do not grow with t_end: the similarity start",
        "resolves the early layers, and the profile only smooths after it.",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="update benchmarks/README.md")
    parser.add_argument("--quick", action="store_true", help="tiny sizes (a smoke test)")
    args = parser.parse_args(argv)
    results = run(quick=args.quick)
    text = report(results)
    print(text)
    if args.write:
        _common.write_section(text, "Scaling")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

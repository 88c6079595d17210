"""Many samples at once: solve_batch against the loop of solve, solve's default against its
fastest settings, a nine-sample population fit and a posterior's cost, in one process.

    python benchmarks/bench_population.py            # about 3 minutes; prints the table
    python benchmarks/bench_population.py --write    # and updates benchmarks/README.md
    python benchmarks/bench_population.py --quick    # fewer members and steps

One core for the solves (OpenBLAS held to one thread before numpy loads). The targets are
issue 25's; each line says whether it is met. Ratios are taken in the same run.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests" / "fitting"))
import _common  # noqa: E402

import poromech as pm  # noqa: E402

START, END = "<!-- population:start -->", "<!-- population:end -->"


def clock(fun):
    t0 = time.perf_counter()
    out = fun()
    return time.perf_counter() - t0, out


def batch_rows(n: int) -> list[str]:
    """n nonlinear-kKC consolidations (loads -0.1 to -1 M, phi0 0.3 to 0.8) at tol 1e-6;
    a load past half the member's limit (the stress that closes the pores, App. E) is held
    there: nearer the limit the pores at the edge close, and at 0.9 of it tol 1e-6 takes
    seconds a run (rtol down to 1e-12 on 200 intervals) or is not met."""
    rng = np.random.default_rng(0)
    loads = rng.uniform(-1.0, -0.1, n)
    phis = rng.uniform(0.3, 0.8, n)
    models = [pm.model("nonlinear-kKC", phi0=float(p)) for p in phis]
    limits = np.array([float(pm.max_values(m, 0.0).pressure_drop) for m in models])
    held = int(np.count_nonzero(-loads > 0.5 * limits))
    loads = -np.minimum(-loads, 0.5 * limits)
    problems = [pm.Consolidation(load=float(s)) for s in loads]
    t = np.geomspace(1e-3, 1.0, 7)
    pm.solve(models[0], problems[0], 1.0, t)  # (numba's first dispatch, outside the timing)
    t_batch, batch = clock(lambda: pm.solve_batch(models, problems, 1.0, t, tol=1e-6))

    def loop():
        for m, p in zip(models, problems, strict=True):
            try:
                pm.solve(m, p, 1.0, t, tol=1e-6)
            except (ValueError, pm.SolverError):
                pass

    t_loop, _ = clock(loop)
    t_two, two = clock(lambda: pm.solve_batch(models, problems, 1.0, t, tol=1e-6, workers=2))
    same = bool(np.array_equal(two.delta, batch.delta, equal_nan=True))
    failed = int(np.count_nonzero(~batch.ok))
    return [
        f"| solve_batch: {n} consolidations at tol 1e-6 ({held} loads held at half their "
        f"limit; {failed} failed) | {t_batch:.2f} s | at most {n / 1000:.2g} s (1 s per 1000) | "
        f"{'met' if t_batch <= n / 1000 else 'not met'} |",
        f"| the loop of pm.solve, same members | {t_loop:.2f} s | batch 10x faster | "
        f"{t_loop / t_batch:.2f}x: {'met' if t_loop >= 10 * t_batch else 'not met'} |",
        f"| solve_batch on two threads (workers=2; {'the same' if same else 'NOT the same'} "
        f"numbers) | {t_two:.2f} s | batch 10x the loop | {t_loop / t_two:.2f}x: "
        f"{'met' if t_loop >= 10 * t_two else 'not met'} |",
    ]


def default_rows() -> list[str]:
    m = pm.model("nonlinear-kKC")
    p = pm.Consolidation(load=-0.5)
    t = _common.T_EVAL
    pm.solve(m, p, 1.0, t)
    default = _common.best_time(lambda: pm.solve(m, p, 1.0, t), 15)
    fastest = _common.best_time(lambda: pm.solve(m, p, 1.0, t, rtol=3e-5, atol=3e-7), 15)
    est = pm.solve(m, p, 1.0, t).error
    return [
        f"| solve() at its default tol 1e-6 (estimate {est.largest:.1e}, rtol {est.rtol:g}, "
        f"N = {est.nodes}) | {1e3 * default:.1f} ms | at most 3 ms | "
        f"{'met' if default <= 3e-3 else 'not met'} |",
        f"| its fastest settings to 1e-6 (rtol 3e-5, no check run) | {1e3 * fastest:.2f} ms | "
        f"| {default / fastest:.1f}x of it |",
    ]


def population_rows() -> list[str]:
    from test_population import NAMES, make_samples

    samples, materials, _ = make_samples()
    seconds, fit = clock(
        lambda: pm.fit_population("nonlinear-kKC", samples, ["M", "k0"], material=materials)
    )
    return [
        f"| fit_population: {len(NAMES)} samples, M and k0 partially pooled "
        f"({fit.nsolves} forward solves) | {seconds:.2f} s | at most 10 s | "
        f"{'met' if seconds <= 10 else 'not met'} |"
    ]


def posterior_rows(steps: int) -> list[str]:
    mat = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
    creep = pm.Consolidation(load=-20e3, drainage="piston")
    t = np.geomspace(0.01, 3.0, 15) * mat.T_pe
    y = pm.solve(pm.model("nonlinear-kKC", material=mat), creep, t[-1], t).delta
    sigma = 0.01 * np.max(np.abs(y))
    noisy = y + sigma * np.random.default_rng(1).standard_normal(y.size)
    e = pm.Experiment(creep, t=t, delta=noisy, sigma=sigma)
    seconds, post = clock(
        lambda: pm.sample_posterior(
            "nonlinear-kKC", e, ["M", "k0"], material=mat, walkers=32, steps=steps, seed=0
        )
    )
    sampling = seconds - post.fit.time
    full = post.fit.time + sampling * 2000 / steps
    return [
        f"| sample_posterior: a creep test of 15 points, 32 walkers x {steps} steps "
        f"({post.nsolves} solves, {1e3 * sampling / post.nsolves:.2f} ms each) | "
        f"{seconds:.1f} s; 2000 steps: about {full:.0f} s | at most 60 s for 2000 steps | "
        f"{'met' if full <= 60 else 'not met'} |"
    ]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true")
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    rows = ["| what | measured | target | |", "|---|---:|---|---|"]
    for part in (
        lambda: batch_rows(100 if args.quick else 1000),
        default_rows,
        population_rows,
        lambda: posterior_rows(20 if args.quick else 100),
    ):
        rows += part()
        print(rows[-1], flush=True)
    head = f"Measured on {_common.machine()}, one core for the solves (two threads where said)."
    text = "\n".join([head, "", *rows])
    print(text)
    if args.write:
        _common.write_between(text, START, END)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

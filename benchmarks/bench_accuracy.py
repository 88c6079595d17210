"""Accuracy on request: solve(..., method="engine", tol=...) over the test matrix.

For the five models at phi0 = 0.3, 0.5 and 0.8 and the five problems of the engine's
test matrix (``tests/make_engine_reference.py``), at tol = 1e-4, 1e-6 and 1e-8, the script
solves to the tolerance and measures, in one process:

* the true error of each series (delta, q, the pressure drop, the load; relative as
  :mod:`poromech.solving.accuracy` defines it) against the converged engine (rtol = 1e-11,
  96 intervals), and whether it meets the tolerance;
* the ratio of the error estimate to the true error (target: at least 1, at most 10,
  on the largest of each case);
* the time of the solve to the tolerance against the plain run it reports (the same
  settings without the check), best of 3 (the plain run best of 5).

Usage: python benchmarks/bench_accuracy.py [--write] [--quick]
Runtime: about 2 minutes (``--quick``: phi0 = 0.5 and tol = 1e-6 only).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import poromech as pm

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))
from _common import best_time, machine, write_between  # noqa: E402, I001
from make_engine_reference import PHI0S, TIMES, cases, series_errors  # noqa: E402

README = HERE / "README.md"
START, END = "<!-- accuracy:start -->", "<!-- accuracy:end -->"
TOLS = (1e-4, 1e-6, 1e-8)
CONVERGED = dict(rtol=1e-11, atol=1e-13, nodes=96)
#: Issue 10's target: every problem of the matrix to 1e-6 in at most 10 ms.
TARGET_TOL, TARGET_TIME = 1e-6, 10e-3
#: Series whose true error is below this are at round-off (imposed): no ratio is taken.
ROUND_OFF = 1e-12


def runner(name: str, phi0: float, kind: str):
    """run(**settings): the engine on the case, at the matrix's output times."""
    m = pm.model(name, phi0=phi0)
    problem = cases(m)[kind]
    t = np.array(TIMES) * m.material.T_pe

    def run(**kw):
        return pm.solve(m, problem, t[-1], t, method="engine", **kw)

    return run


def case(name: str, phi0: float, kind: str, tol: float, repeat: int = 3) -> dict:
    run = runner(name, phi0, kind)
    sol = run(tol=tol)
    est = sol.error
    truth = run(**CONVERGED)
    true = series_errors(sol, truth, est.counted)
    ratios = [float(np.max(est.relative[k])) / e for k, e in true.items() if e > ROUND_OFF]
    plain = dict(rtol=est.rtol, atol=est.rtol / 100, nodes=est.nodes)
    return {
        "case": f"{name}/{phi0:g}/{kind}",
        "tol": tol,
        "true": max(true.values()),
        "estimate": est.largest,
        "ratio_min": min(ratios),
        "ratio_max": max(ratios),
        "met": max(true.values()) <= tol,
        "rounds": est.rounds,
        "t_tol": best_time(lambda: run(tol=tol), repeat),
        "t_plain": best_time(lambda: run(**plain), repeat + 2),
        "nodes": est.nodes,
        "rtol": est.rtol,
    }


#: The settings tried for a case's fastest run to TARGET_TOL (the engine benchmark's way of
#: finding its fastest run: each judged by its true error).
SCAN_RTOLS = (1e-5, 3e-6, 1e-6, 3e-7, 1e-7)
SCAN_NODES = (24, 32, 40, 48, 64)


def fastest(label: str, repeat: int = 5) -> dict | None:
    """The fastest settings (rtol, nodes) whose run of the case ``name/phi0/kind`` meets
    ``TARGET_TOL`` in its true error, with their time (best of ``repeat``); None if none."""
    name, phi0, kind = label.split("/")
    run = runner(name, float(phi0), kind)
    truth = run(**CONVERGED)
    counted = run(tol=TARGET_TOL).error.counted
    best = None
    for rtol in SCAN_RTOLS:
        for nodes in SCAN_NODES:
            settings = dict(rtol=rtol, atol=rtol / 100, nodes=nodes)
            try:
                error = max(series_errors(run(**settings), truth, counted).values())
            except pm.SolverError:
                continue
            if error <= TARGET_TOL:
                seconds = best_time(lambda s=settings: run(**s), repeat)
                if best is None or seconds < best["seconds"]:
                    best = dict(case=label, seconds=seconds, error=error, **settings)
    return best


def fastest_lines(results: list[dict]) -> list[str]:
    """For the cases whose plain run at TARGET_TOL is above TARGET_TIME: their fastest run."""
    slow = [r["case"] for r in results if r["tol"] == TARGET_TOL and r["t_plain"] > TARGET_TIME]
    if not slow:
        return []
    found = [fastest(c) for c in slow]
    lines = [
        "",
        f"Their fastest runs to {TARGET_TOL:g} (rtol in {SCAN_RTOLS}, N in {SCAN_NODES}, "
        "judged by the true error, best of 5, as bench_engine.py finds the engine's fastest "
        "run):",
        "",
        "| case | fastest run to 1e-6 [ms] | rtol | N | true error |",
        "|---|---:|---:|---:|---:|",
    ]
    for c, b in zip(slow, found, strict=True):
        if b is None:
            lines.append(f"| {c} | none meets it | | | |")
        else:
            lines.append(
                f"| {c} | {1e3 * b['seconds']:.1f} | {b['rtol']:g} | {b['nodes']} | "
                f"{b['error']:.1e} |"
            )
    met = sum(b is not None and b["seconds"] <= TARGET_TIME for b in found)
    lines += ["", f"{met} of these {len(slow)} reach {TARGET_TOL:g} within the target."]
    return lines


def rows(quick: bool = False) -> list[dict]:
    phi0s, tols = ((0.5,), (1e-6,)) if quick else (PHI0S, TOLS)
    return [
        case(name, phi0, kind, tol)
        for tol in tols
        for phi0 in phi0s
        for name in pm.MODELS
        for kind in cases(pm.model(name, phi0=phi0))
    ]


def table(results: list[dict]) -> str:
    from poromech.engine import kernels
    from poromech.solving.options import resolve

    path = (
        "the compiled intervals (numba, solve's default where it is installed)"
        if resolve().use_compiled() and kernels.ready()
        else "the numpy path"
    )
    lines = [
        f"Measured on {machine()}, one core, on {path}; times best of 3 (the plain run best "
        "of 5), in one process.",
        "",
        "| tol | cases | meet tol | largest true error | estimate / true error | "
        "tightened | time to tol / plain run (median, max) | time to tol [ms] (median, max) "
        "| the plain run [ms] (median, max) |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for tol in sorted({r["tol"] for r in results}, reverse=True):
        rs = [r for r in results if r["tol"] == tol]
        cost = [r["t_tol"] / r["t_plain"] for r in rs]
        lines.append(
            f"| {tol:g} | {len(rs)} | {sum(r['met'] for r in rs)} | "
            f"{max(r['true'] for r in rs):.1e} | "
            f"{min(r['ratio_min'] for r in rs):.2f} - {max(r['ratio_max'] for r in rs):.2f} | "
            f"{sum(r['rounds'] > 1 for r in rs)} | {np.median(cost):.1f}x, {max(cost):.1f}x | "
            f"{1e3 * np.median([r['t_tol'] for r in rs]):.0f}, "
            f"{1e3 * max(r['t_tol'] for r in rs):.0f} | "
            f"{1e3 * np.median([r['t_plain'] for r in rs]):.1f}, "
            f"{1e3 * max(r['t_plain'] for r in rs):.1f} |"
        )
    worst = max(results, key=lambda r: r["true"] / r["tol"])
    lines += [
        "",
        f"Closest to its tolerance: {worst['case']} at tol = {worst['tol']:g}, true error "
        f"{worst['true']:.1e}, estimate {worst['estimate']:.1e}.",
    ]
    at = [r for r in results if r["tol"] == TARGET_TOL]
    if at:
        slow = sorted((r for r in at if r["t_plain"] > TARGET_TIME), key=lambda r: -r["t_plain"])
        lines += [
            "",
            f"At tol = {TARGET_TOL:g} the plain run takes at most {1e3 * TARGET_TIME:g} ms "
            f"(issue 10's target for every problem) in {len(at) - len(slow)} of {len(at)} cases"
            + (": above it, " if slow else "."),
        ]
        if slow:
            lines[-1] += (
                ", ".join(
                    f"{r['case']} {1e3 * r['t_plain']:.1f} ms "
                    f"(N = {r['nodes']}, rtol {r['rtol']:.2g})"
                    for r in slow
                )
                + "."
            )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="update benchmarks/README.md")
    parser.add_argument("--quick", action="store_true", help="phi0 = 0.5, tol = 1e-6 only")
    args = parser.parse_args()
    results = rows(args.quick)
    text = "\n".join([table(results), *fastest_lines(results)])
    print(text)
    if args.write:
        write_between(text, START, END, README)


if __name__ == "__main__":
    main()

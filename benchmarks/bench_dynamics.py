"""Timing and accuracy of the moving-boundary dynamics (paper Sec. V.B, App. C).

The case: nonlinear-kKC consolidation under sigma'*/M = -0.5 (phi0 = 0.5, the
default material), from t = 0 to t = T_pe, with delta(t) at the paper's output
times t/T_pe = 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1. The target: delta within
1e-6 (relative) of a converged reference at every output time, in at most
0.2 s, and at least 30 times faster than the paper's method on the same target.

Measured, in one process:

1. the reference: ``poromech.solve`` at rtol 1e-11, atol 1e-13 on four grids
   (800 to 6400 cells), the observed order of convergence from each three
   successive grids, and the Richardson extrapolation (4 d_2N - d_N)/3 of the
   two finest, whose error is estimated from the next coarser extrapolation;
2. poromech: a short list of settings (plain and Richardson-extrapolated
   pairs of runs at N and 2N cells), each checked against the reference and
   timed (best of several runs, ``time.perf_counter``); the fastest that meets
   1e-6 is the chosen one, and the defaults are reported too;
3. the baseline, the paper's method: the same semi-discretisation
   (``FiniteVolume.rhs``) on the same moving grids, marched by scipy's explicit
   Runge-Kutta method RK45 (Dormand-Prince) from t = 0 to T_pe and combined
   in the same way, checked against the same reference and timed once;
4. a cProfile of poromech's run at the chosen settings, by where the time goes.

Run: ``python benchmarks/bench_dynamics.py`` (5 to 10 minutes; most of it is
the baseline) and ``--write`` to update the "Dynamics" section of
benchmarks/README.md; ``--quick`` runs everything on tiny grids (seconds, the
figures mean nothing).
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from poromech.finite_volume import DEFAULT_CELLS, DEFAULT_GRADING, DEFAULT_RELAX
from poromech.models import model
from poromech.problems import Consolidation
from poromech.solver import DEFAULT_ATOL, DEFAULT_RTOL, solve

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common  # noqa: E402  (the helpers beside this file)
from _common import (  # noqa: E402
    Reference,
    RungeKuttaRun,
    machine,
    relative_error,
    richardson,
)

#: The case of the requirement.
MODEL = "nonlinear-kKC"
PHI0 = 0.5
LOAD = -0.5
T_END = 1.0
T_EVAL = _common.T_EVAL
TARGET_ERROR = 1e-6
TARGET_TIME = 0.2
TARGET_RATIO = 30.0

#: Reference: grids and tolerances.
REFERENCE_CELLS = (800, 1600, 3200, 6400)
REFERENCE_RTOL = 1e-11
REFERENCE_ATOL = 1e-13

#: Tolerances of the baseline: its steps are stability-limited, so tight
#: tolerances cost little, and at the poromech tolerances (1e-7 and looser) its
#: own time error alone can pass 1e-6.
BASELINE_RTOL = 1e-8
BASELINE_ATOL = 1e-10

REPEAT = 5
README = _common.README


@dataclass(frozen=True)
class Settings:
    """Settings of one poromech strategy; ``extrapolate`` runs N and 2N cells."""

    cells: int = DEFAULT_CELLS
    rtol: float = DEFAULT_RTOL
    atol: float = DEFAULT_ATOL
    grading: float = DEFAULT_GRADING
    relax: float = DEFAULT_RELAX
    extrapolate: bool = False

    @property
    def grids(self) -> tuple[int, ...]:
        return (self.cells, 2 * self.cells) if self.extrapolate else (self.cells,)

    def label(self) -> str:
        cells = "+".join(str(n) for n in self.grids)
        kind = "Richardson" if self.extrapolate else "plain"
        return (
            f"{kind} N={cells} rtol={self.rtol:g} atol={self.atol:g} "
            f"b={self.grading:g} t_r={self.relax:g}"
        )


#: The settings tried; the fastest that meets the target is chosen.
CANDIDATES = (
    Settings(),
    Settings(extrapolate=True),
    Settings(cells=8000, rtol=3e-8, atol=3e-10),
    Settings(cells=100, rtol=1e-7, atol=1e-9, relax=0.05, extrapolate=True),
    Settings(cells=150, rtol=2e-7, atol=2e-9, relax=0.02, extrapolate=True),
    Settings(cells=150, rtol=1e-7, atol=1e-9, relax=0.02, extrapolate=True),
    Settings(cells=200, rtol=2e-7, atol=2e-9, relax=0.02, extrapolate=True),
    Settings(cells=200, rtol=1e-7, atol=1e-9, relax=0.02, extrapolate=True),
    Settings(cells=250, rtol=1e-7, atol=1e-9, extrapolate=True),
    Settings(cells=300, rtol=3e-8, atol=3e-10, relax=0.02, extrapolate=True),
)

#: A tiny configuration for the smoke test (``--quick``).
QUICK_REFERENCE_CELLS = (40, 80, 160, 320)
QUICK_CANDIDATES = (
    Settings(cells=20, rtol=1e-5, atol=1e-7),
    Settings(cells=20, rtol=1e-5, atol=1e-7, extrapolate=True),
)


def case():
    """The model and problem of the requirement."""
    return model(MODEL, phi0=PHI0), Consolidation(load=LOAD)


def best_time(fun, repeat: int = REPEAT) -> float:
    """Smallest wall time of one call over ``repeat`` calls [s]."""
    return _common.best_time(fun, repeat)


# ---------------------------------------------------------------- reference


def reference(cells: tuple[int, ...] = REFERENCE_CELLS) -> Reference:
    """Grid- and tolerance-converged delta(t) by Richardson extrapolation
    (see ``_common.reference``; the observed order of the remainder is about 3
    on these grids)."""
    m, problem = case()
    return _common.reference(m, problem, T_END, T_EVAL, cells, REFERENCE_RTOL, REFERENCE_ATOL)


# ---------------------------------------------------------------- poromech


#: Tolerances of the check that a strategy's grids alone meet the target.
TIGHT_RTOL = 1e-10
TIGHT_ATOL = 1e-12


def poromech_delta(settings: Settings) -> np.ndarray:
    """delta at T_EVAL with these settings (extrapolated if asked)."""
    m, problem = case()
    runs = [
        solve(
            m,
            problem,
            T_END,
            T_EVAL,
            cells=n,
            rtol=settings.rtol,
            atol=settings.atol,
            grading=settings.grading,
            relax=settings.relax,
        ).delta
        for n in settings.grids
    ]
    return richardson(*runs) if settings.extrapolate else runs[0]


@dataclass(frozen=True)
class Measured:
    settings: Settings
    error: np.ndarray  # relative error at T_EVAL
    seconds: float
    spatial_error: float  # max relative error of the same grids at tight tolerances

    @property
    def max_error(self) -> float:
        return float(self.error.max())

    @property
    def passes(self) -> bool:
        """Meets the target, and not by a cancellation of time and space errors:
        the same grids at tight tolerances meet it too."""
        return self.max_error <= TARGET_ERROR and self.spatial_error <= TARGET_ERROR


def measure(settings: Settings, ref: Reference, repeat: int = REPEAT) -> Measured:
    error = relative_error(poromech_delta(settings), ref.delta)
    tight = replace(settings, rtol=TIGHT_RTOL, atol=TIGHT_ATOL)
    spatial = float(relative_error(poromech_delta(tight), ref.delta).max())
    seconds = best_time(lambda: poromech_delta(settings), repeat)
    return Measured(settings, error, seconds, spatial)


def choose(measured: list[Measured]) -> Measured:
    """The fastest settings that meet the accuracy target (else the most accurate)."""
    passing = [m for m in measured if m.passes]
    if passing:
        return min(passing, key=lambda m: m.seconds)
    return min(measured, key=lambda m: m.max_error)


# ---------------------------------------------------------------- baseline


def runge_kutta_delta(
    cells: int, rtol: float, atol: float, grading: float, relax: float
) -> RungeKuttaRun:
    """The paper's method on the case of this benchmark (``_common.runge_kutta_delta``)."""
    m, problem = case()
    return _common.runge_kutta_delta(m, problem, T_END, T_EVAL, cells, rtol, atol, grading, relax)


@dataclass(frozen=True)
class Baseline:
    runs: tuple[RungeKuttaRun, ...]
    error: np.ndarray
    seconds: float

    @property
    def max_error(self) -> float:
        return float(self.error.max())


def baseline(settings: Settings, ref: Reference) -> Baseline:
    """RK45 on the grids of the chosen settings, combined the same way, timed once."""
    runs = tuple(
        runge_kutta_delta(n, BASELINE_RTOL, BASELINE_ATOL, settings.grading, settings.relax)
        for n in settings.grids
    )
    deltas = [r.delta for r in runs]
    delta = richardson(*deltas) if settings.extrapolate else deltas[0]
    return Baseline(runs, relative_error(delta, ref.delta), sum(r.seconds for r in runs))


# ---------------------------------------------------------------- profile

#: (label, "file:function", only calls from) of the profile's parts, by cumulative time.
PROFILE_PARTS = (
    ("FiniteVolume.rhs (residual)", "scheme.py:rhs", None),
    ("  of which Grid.geometry (cache misses)", "grid.py:geometry", "fluxes"),
    ("  of which edge_coefficient", "scheme.py:edge_coefficient", "fluxes"),
    ("FiniteVolume.jacobian", "scheme.py:jacobian", None),
    ("  of which sparse assembly (bmat)", "_construct.py:bmat", "jacobian"),
    ("LU factorisation (splu)", "linsolve.py:splu", None),
    ("LU solves (SuperLU.solve)", "~:<method 'solve' of 'SuperLU' objects>", None),
    ("output fields (_Recorder.add)", "solver.py:add", None),
)


def _cumulative(stats: pstats.Stats, pattern: str, caller: str | None = None) -> float:
    """Cumulative time of the functions matching "file:function" [s]; with
    ``caller``, only of the calls made from functions of that name."""
    file_pat, name = pattern.split(":", 1)
    total = 0.0
    for (file, _line, func), (_cc, _nc, _tt, ct, callers) in stats.stats.items():
        if func != name or not (file.endswith(file_pat) or file == file_pat):
            continue
        if caller is None:
            total += ct
        else:
            total += sum(v[3] for (_f, _l, cn), v in callers.items() if cn == caller)
    return total


def profile(settings: Settings, repeat: int = 5) -> tuple[list[tuple[str, float]], float]:
    """Shares of the run time by part: [(label, share)], and the profiled time per run."""
    poromech_delta(settings)
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(repeat):
        poromech_delta(settings)
    prof.disable()
    stats = pstats.Stats(prof)
    total = _cumulative(stats, "bench_dynamics.py:poromech_delta")
    parts = []
    for label, pattern, caller in PROFILE_PARTS:
        parts.append((label, _cumulative(stats, pattern, caller) / total))
    top = [share for label, share in parts if not label.startswith(" ")]
    parts.append(("BDF and the rest (step control, sparse algebra)", 1.0 - sum(top)))
    return parts, total / repeat


# ---------------------------------------------------------------- report


def run(quick: bool = False) -> dict:
    """Everything the report needs."""
    ref = reference(QUICK_REFERENCE_CELLS if quick else REFERENCE_CELLS)
    candidates = QUICK_CANDIDATES if quick else CANDIDATES
    repeat = 2 if quick else REPEAT
    measured = [measure(s, ref, repeat) for s in candidates]
    chosen = choose(measured)
    defaults = next((m for m in measured if m.settings == Settings()), measured[0])
    base = baseline(chosen.settings, ref)
    parts, profiled = profile(chosen.settings, repeat=2 if quick else 5)
    return {
        "reference": ref,
        "measured": measured,
        "chosen": chosen,
        "defaults": defaults,
        "baseline": base,
        "profile": parts,
        "profiled_seconds": profiled,
        "quick": quick,
        "load": os.getloadavg()[0],
    }


_fmt_errors = _common.fmt_errors


def report(results: dict) -> str:
    """The Dynamics section of benchmarks/README.md (markdown)."""
    ref: Reference = results["reference"]
    chosen: Measured = results["chosen"]
    defaults: Measured = results["defaults"]
    base: Baseline = results["baseline"]
    ratio = base.seconds / chosen.seconds
    lines = [
        "## Dynamics",
        "",
        "`python benchmarks/bench_dynamics.py` (5 to 10 minutes; `--write` updates this",
        "section) times `poromech.solve` on nonlinear-kKC consolidation under",
        f"sigma'*/M = {LOAD:g} (phi0 = {PHI0:g}, default material) to t/T_pe = {T_END:g}, with",
        "delta(t) at the paper's output times t/T_pe = "
        + ", ".join(f"{t:g}" for t in T_EVAL)
        + ".",
        f"Targets: delta within {TARGET_ERROR:g} (relative) of a converged reference at every",
        f"output time, in at most {TARGET_TIME:g} s, and at least {TARGET_RATIO:g} times faster",
        "than the paper's method (explicit Runge-Kutta on the same moving grid) on the same",
        "target.",
        "",
        f"Measured on {machine()} (2 cores); load average {results['load']:.1f} at the end",
        "of the run (other work on the machine slows both methods).",
        "",
        "**Reference.** `poromech.solve` at rtol = "
        f"{REFERENCE_RTOL:g}, atol = {REFERENCE_ATOL:g} on "
        + ", ".join(str(n) for n in ref.cells)
        + f" cells ({ref.seconds:.0f} s in all). Observed order of convergence in N from each",
        "three successive grids, per output time:",
        "",
    ]
    for k, orders in enumerate(ref.orders):
        grids = "/".join(str(n) for n in ref.cells[k : k + 3])
        lines.append(f"* {grids}: " + ", ".join(f"{o:.2f}" for o in orders))
    lines += [
        "",
        "The reference is the Richardson extrapolation of the two finest grids; its error,",
        "estimated from the next coarser extrapolation (remainder ~N^-3), is at most "
        f"{ref.uncertainty.max():.1e} (relative); the time-integration error at rtol = "
        f"{REFERENCE_RTOL:g} is below 1e-9.",
        "",
        "**poromech.** Each row is one strategy: plain, or Richardson (4 d_2N - d_N)/3 of two",
        "runs at N and 2N cells with the same settings (b = grading, t_r = relax in T_pe).",
        f"Time: best of {REPEAT} runs (both runs for Richardson). Error: the largest relative",
        'error over the seven output times; "grids alone": the same strategy at rtol =',
        f"{TIGHT_RTOL:g}, atol = {TIGHT_ATOL:g}. A strategy meets the target if both are within",
        "1e-6, so that no pass comes from time and space errors cancelling.",
        "",
        "| settings | time [s] | max error | grids alone | meets 1e-6 |",
        "|---|---:|---:|---:|:---:|",
    ]
    for m in results["measured"]:
        mark = " (chosen)" if m is chosen else (" (defaults)" if m is defaults else "")
        lines.append(
            f"| {m.settings.label()}{mark} | {m.seconds:.3f} | {m.max_error:.1e} "
            f"| {m.spatial_error:.1e} | {'yes' if m.passes else 'no'} |"
        )
    lines += [
        "",
        f"Chosen: {chosen.settings.label()}, {chosen.seconds:.3f} s, errors at the output "
        f"times {_fmt_errors(chosen.error)}.",
        f"Defaults: {defaults.seconds:.3f} s, max error {defaults.max_error:.1e}.",
        "",
        "**Baseline (the paper's method).** The same semi-discretisation (`FiniteVolume.rhs`)",
        "on the same moving grids, marched by scipy's explicit Runge-Kutta RK45",
        f"(Dormand-Prince) through `solve_ivp` at rtol = {BASELINE_RTOL:g}, atol = "
        f"{BASELINE_ATOL:g} from t = 0 to T_pe, combined the same way; run once, in this",
        "process, over the whole interval (nothing extrapolated). Its steps are held near",
        "the stability limit ~h_min^2/D of the smallest cells, so the tight tolerances",
        "cost it little (at the poromech tolerances its own time error can exceed 1e-6):",
        "",
        "| cells | time [s] | steps | rhs evaluations |",
        "|---:|---:|---:|---:|",
    ]
    for r in base.runs:
        lines.append(f"| {r.cells} | {r.seconds:.1f} | {r.steps} | {r.nfev} |")
    met_time = chosen.seconds <= TARGET_TIME
    lines += [
        "",
        f"Baseline max error {base.max_error:.1e} (errors {_fmt_errors(base.error)}),",
        f"time {base.seconds:.1f} s.",
        "",
        "| | time [s] | max error |",
        "|---|---:|---:|",
        f"| poromech, chosen settings | {chosen.seconds:.3f} | {chosen.max_error:.1e} |",
        f"| baseline, RK45 on the same grids | {base.seconds:.1f} | {base.max_error:.1e} |",
        f"| ratio baseline / poromech | {ratio:.0f} | |",
        "",
        f"The ratio target (>= {TARGET_RATIO:g}) is "
        f"{'met' if ratio >= TARGET_RATIO else 'not met'}; "
        f"the time target (<= {TARGET_TIME:g} s) is {'met' if met_time else 'not met'}.",
        "",
        f"**Profile** (cProfile, chosen settings, {results['profiled_seconds']:.2f} s per run "
        "under the profiler), share of the run time:",
        "",
        "| part | share |",
        "|---|---:|",
    ]
    for label, share in results["profile"]:
        lines.append(f"| {label.strip()} | {100 * share:.0f} % |")
    return "\n".join(lines) + "\n"


def write_section(text: str, path: Path = README) -> None:
    """Replace (or append) the Dynamics section of the README, leaving the rest."""
    _common.write_section(text, "Dynamics", path)


def print_table(results: dict) -> None:
    ref: Reference = results["reference"]
    print("reference orders:", np.round(ref.orders, 2).tolist())
    print(f"reference uncertainty (max): {ref.uncertainty.max():.1e}")
    print(f"{'settings':<72}{'time [s]':>10}{'max err':>10}{'grids':>10}")
    for m in results["measured"]:
        print(
            f"{m.settings.label():<72}{m.seconds:>10.3f}{m.max_error:>10.1e}"
            f"{m.spatial_error:>10.1e}"
        )
    chosen, base = results["chosen"], results["baseline"]
    print(f"load average during the run: {os.getloadavg()[0]:.1f}")
    print(f"chosen: {chosen.settings.label()}  {chosen.seconds:.3f} s")
    for r in base.runs:
        print(f"baseline RK45 {r.cells} cells: {r.seconds:.2f} s, {r.steps} steps")
    print(f"baseline: {base.seconds:.2f} s, max error {base.max_error:.1e}")
    print(f"ratio baseline / poromech: {base.seconds / chosen.seconds:.0f}")
    for label, share in results["profile"]:
        print(f"  {label:<50}{100 * share:>5.0f} %")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="update benchmarks/README.md")
    parser.add_argument("--quick", action="store_true", help="tiny grids (a smoke test)")
    args = parser.parse_args(argv)
    results = run(quick=args.quick)
    print_table(results)
    if args.write:
        write_section(report(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

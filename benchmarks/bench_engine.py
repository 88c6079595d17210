"""Time solve(..., method="engine") against today's finite volumes, in one process.

The problem of benchmarks/bench_dynamics.py: nonlinear-kKC consolidation under
sigma'*/M = -0.5 (phi0 = 0.5, default material) to t/T_pe = 1, delta(t) at the
paper's output times 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1. The reference is the
finite volumes' Richardson extrapolation over 800 ... 6400 cells at rtol = 1e-11
(as bench_dynamics.py). One core: OpenBLAS is held to one thread before numpy loads
(its threads cost 10x on the engine's dense 100 x 100 solves on this shared machine).

    python benchmarks/bench_engine.py            # about 2 minutes; prints the tables
    python benchmarks/bench_engine.py --write    # and updates benchmarks/README.md
    python benchmarks/bench_engine.py --quick    # coarse reference, few settings
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import cProfile  # noqa: E402
import pstats  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import scipy.integrate  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
import _common  # noqa: E402
from bench_contenders import dense_jacobian_run  # noqa: E402

import poromech as pm  # noqa: E402
from poromech.engine import driver, fast_radau, start  # noqa: E402
from poromech.engine.collocation import Collocation  # noqa: E402
from poromech.engine.formulation import Lagrangian  # noqa: E402

MODEL = "nonlinear-kKC"
LOAD = -0.5
T_END = 1.0
T_EVAL = _common.T_EVAL
TARGETS = (1e-6, 1e-8)
TARGET_TIMES = {1e-6: 2e-3, 1e-8: 10e-3}
TARGET_RATIO = 100.0
REFERENCE_CELLS = (800, 1600, 3200, 6400)
QUICK_REFERENCE_CELLS = (200, 400, 800)
REPEAT = 5
#: (rtol, atol, nodes or None for the engine's choice)
SETTINGS = (
    (1e-6, 1e-8, None),  # the defaults
    (1e-4, 1e-6, None),
    (3e-5, 3e-7, None),
    (1e-5, 1e-7, None),
    (1e-7, 1e-9, None),
    (1e-8, 1e-10, None),
    (3e-5, 3e-7, 24),
    (1e-5, 1e-7, 32),
    (1e-7, 1e-9, 48),
    (1e-8, 1e-10, 48),
)
QUICK_SETTINGS = ((1e-6, 1e-8, None), (1e-7, 1e-9, 48))
#: The same with scipy's Radau (the same method and step control, stages one at a time).
SCIPY_SETTINGS = ((1e-6, 1e-8, None), (3e-5, 3e-7, 24), (1e-5, 1e-7, 32), (1e-7, 1e-9, 48))
#: Today's finite volumes: the defaults, and the setting bench_dynamics.py chose for 1e-6.
FV_SETTINGS = (
    ("defaults", dict(method="finite-volume")),
    (
        "Richardson N=200+400 rtol=1e-8 (chosen for 1e-6)",
        dict(cells=(200, 400), rtol=1e-8, atol=1e-10),
    ),
)


#: scipy's BDF with a dense finite-difference Jacobian on today's semi-discretisation:
#: the grids and tolerances of the finite volumes' 1e-6 row (solve's grading and relaxation
#: time), so that both integrate the same semi-discretisation.
DENSE_SETTINGS = dict(cells=(200, 400), rtol=1e-8, atol=1e-10, grading=6.0, relax=0.01)
QUICK_DENSE_SETTINGS = dict(cells=(50, 100), rtol=1e-6, atol=1e-8, grading=6.0, relax=0.03)
PLOT = Path(__file__).parent / "wp_engine.png"


def case():
    m = pm.model(MODEL, phi0=0.5)
    return m, pm.Consolidation(LOAD * m.material.M)


@dataclass(frozen=True)
class Run:
    label: str
    seconds: float
    error: np.ndarray
    nfev: int | None  # None: not counted (the default's two runs)
    njev: int | None
    nlu: int | None
    nodes: int
    steps: int = 0


STEPS = [0]


class _CountingRadau(scipy.integrate.Radau):
    """scipy's Radau, counting its steps."""

    def step(self):
        STEPS[0] += 1
        return super().step()


class _CountingRadauIIA(driver.RadauIIA):
    """The engine's Radau IIA, counting its steps."""

    def step(self):
        STEPS[0] += 1
        return super().step()


def count_steps(fun) -> int:
    saved = scipy.integrate.Radau, driver.RadauIIA  # the driver imports Radau when it runs
    scipy.integrate.Radau, driver.RadauIIA = _CountingRadau, _CountingRadauIIA
    STEPS[0] = 0
    try:
        fun()
    finally:
        scipy.integrate.Radau, driver.RadauIIA = saved
    return STEPS[0]


def engine_run(rtol, atol, nodes, ref, repeat=REPEAT, integrator="numpy") -> Run:
    m, problem = case()

    def run():  # the numpy integrators (the compiled intervals: bench_kernels.py)
        if integrator == "numpy":
            return pm.solve(
                m, problem, T_END, T_EVAL, method="engine", rtol=rtol, atol=atol, nodes=nodes,
                compiled=False,
            )  # fmt: skip
        # scipy's Radau is the driver's cross-check integrator: the driver called directly
        return driver.solve_lagrangian(
            m, problem, T_END, np.asarray(T_EVAL, dtype=float), nodes=nodes, rtol=rtol,
            atol=atol, compiled=False, integrator=integrator,
        )  # fmt: skip

    sol = run()  # warm: the similarity layer is cached per model and edge value
    seconds = _common.best_time(run, repeat)
    label = f"rtol={rtol:g} atol={atol:g} N={'auto' if nodes is None else nodes}"
    if integrator != "numpy":
        label += f", {integrator}'s Radau"
    n = sol.x.shape[1] - 1
    err = _common.relative_error(sol.delta, ref)
    return Run(label, seconds, err, sol.nfev, sol.njev, sol.nlu, n, count_steps(run))


def fv_run(label, kwargs, ref, repeat=REPEAT) -> Run:
    m, problem = case()
    cells = kwargs.get("cells")
    rest = {k: v for k, v in kwargs.items() if k != "cells"}
    if isinstance(cells, tuple):
        sols = []

        def run():
            sols.clear()
            sols.extend(pm.solve(m, problem, T_END, T_EVAL, cells=n, **rest) for n in cells)
            return _common.richardson(sols[0].delta, sols[1].delta)

    else:

        def run():
            sols = [pm.solve(m, problem, T_END, T_EVAL, **kwargs)]
            run.sols = sols
            return sols[0].delta

    delta = run()
    seconds = _common.best_time(run, repeat)
    work = sols if isinstance(cells, tuple) else run.sols
    return Run(
        f"finite volumes, {label}",
        seconds,
        _common.relative_error(delta, ref),
        sum(s.nfev for s in work),
        sum(s.njev for s in work),
        sum(s.nlu for s in work),
        0,
    )


def default_run(ref, repeat=REPEAT) -> Run:
    """``solve`` with no settings: the engine to tol = 1e-6, its check run included."""
    m, problem = case()

    def run():  # on the numpy integrator, as the other rows (compiled: bench_kernels.py)
        return pm.solve(m, problem, T_END, T_EVAL, compiled=False)

    sol = run()
    seconds = _common.best_time(run, repeat)
    return Run(
        f"solve's default (tol=1e-6, with its check run; estimate {sol.error.largest:.1e})",
        seconds,
        _common.relative_error(sol.delta, ref),
        None,
        None,
        None,
        sol.x.shape[1] - 1,
        count_steps(run),  # both runs' steps
    )


def dense_run(ref, settings) -> Run:
    """scipy BDF, dense finite-difference Jacobian, on today's semi-discretisation; once."""
    m, problem = case()
    kw = {k: v for k, v in settings.items() if k != "cells"}
    runs = [dense_jacobian_run(m, problem, n, **kw) for n in settings["cells"]]
    delta = _common.richardson(runs[0][0], runs[1][0])
    cells = "+".join(map(str, settings["cells"]))
    return Run(
        f"scipy BDF, dense FD Jacobian, Richardson N={cells} rtol={kw['rtol']:g}",
        sum(r[1] for r in runs),
        _common.relative_error(delta, ref),
        *(sum(r[2][k] for r in runs) for k in ("nfev", "njev", "nlu")),
        0,
    )


def plot(res: dict, path: Path = PLOT) -> None:
    """Work-precision: the largest relative error in delta against the wall time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9.0, 4.2), dpi=90)
    groups = (
        ("engine (method='engine')", res["engine"], "o", "tab:blue"),
        ("engine, solve's default (tol=1e-6)", [res["default"]], "*", "tab:purple"),
        ("engine on scipy's Radau", res["scipy"], "s", "tab:cyan"),
        ("finite volumes (method='finite-volume')", res["fv"], "D", "tab:orange"),
        ("scipy BDF, dense FD Jacobian", [res["dense"]], "^", "tab:red"),
    )
    for label, runs, marker, color in groups:
        ax.loglog(
            [r.seconds for r in runs],
            [max(r.error.max(), 1e-12) for r in runs],
            marker,
            color=color,
            ms=7,
            ls="none",
            label=label,
        )
    for target in TARGETS:
        ax.axhline(target, color="k", lw=0.6, ls=":")
        ax.plot(TARGET_TIMES[target], target, "k+", ms=12)
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("max relative error in delta(t)")
    ax.set_title("nonlinear-kKC consolidation, sigma'*/M = -0.5 (+: the targets)", fontsize=10)
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def cold_first_call(rtol, atol) -> float:
    """A solve with the similarity layer not yet cached (the first at a new load)."""
    m, problem = case()
    start.clear_layers()
    t0 = time.perf_counter()
    pm.solve(m, problem, T_END, T_EVAL, method="engine", rtol=rtol, atol=atol)
    return time.perf_counter() - t0


def dense_outputs(ref, repeat) -> list[tuple[Run, Run]]:
    """The same runs with the outputs from the dense output instead of landings."""
    pairs = []
    for rtol, atol, nodes in ((1e-5, 1e-7, 32), (1e-7, 1e-9, 48)):
        landed = engine_run(rtol, atol, nodes, ref, repeat)
        saved = driver.MAX_LANDINGS
        driver.MAX_LANDINGS = 0
        try:
            pairs.append((landed, engine_run(rtol, atol, nodes, ref, repeat)))
        finally:
            driver.MAX_LANDINGS = saved
    return pairs


PROFILE_PARTS = (
    ("residual (Collocation.rhs, incl. wall and laws)", "collocation.py", "rhs"),
    ("Jacobian (Collocation.jacobian)", "collocation.py", "jacobian"),
    ("the laws (Lagrangian.diffusivity)", "formulation.py", "diffusivity"),
    ("LU factorisations (lu_factor)", "_decomp_lu.py", "lu_factor"),
    ("LU solves (lu_solve)", "_decomp_lu.py", "lu_solve"),
    ("the stages (Collocation.rhs_stages, incl. the laws)", "collocation.py", "rhs_stages"),
    ("Radau IIA's Newton iteration (RadauIIA._collocation)", "radau.py", "_collocation"),
    ("Radau IIA's steps (RadauIIA._step_impl)", "radau.py", "_step_impl"),
    ("the driver's step checks (solver._step)", "solver.py", "_step"),
    ("output fields (Collocation.fields)", "collocation.py", "fields"),
)


def profile(rtol, atol) -> tuple[float, list[tuple[str, float]]]:
    m, problem = case()
    pm.solve(m, problem, T_END, T_EVAL, method="engine", rtol=rtol, atol=atol)
    prof = cProfile.Profile()
    prof.enable()
    pm.solve(m, problem, T_END, T_EVAL, method="engine", rtol=rtol, atol=atol)
    prof.disable()
    stats = pstats.Stats(prof).stats
    total = max(v[3] for v in stats.values())
    shares = []
    for label, file, name in PROFILE_PARTS:
        cum = sum(v[3] for (f, _, n), v in stats.items() if f.endswith(file) and n == name)
        shares.append((label, cum / total))
    return total, shares


def floor(nodes: int, run: Run) -> dict[str, float]:
    """The arithmetic alone: one residual, one Jacobian, one pair of LUs, at the chosen N."""
    from scipy.linalg import lu_factor

    m, problem = case()
    f = Lagrangian(m)
    col = Collocation(f, nodes, "values")
    e = f.edges(problem, 0.0)
    u = 1.0 + 0.1 * np.sin(np.pi * col.cheb.X[1:-1])
    J = col.jacobian(u, e)
    from scipy.linalg import lu_solve

    U = np.stack([u, 1.001 * u, 0.999 * u])

    def stages():  # the residual of Radau's three stages in one vectorised call
        return col.rhs_stages(U, [e, e, e])

    lr, lc = lu_factor(3.6 * np.eye(len(u)) - J), lu_factor((2.7 + 1.7j) * np.eye(len(u)) - J)
    T = np.linspace(0.1, 0.9, 9).reshape(3, 3)

    def newton_iteration():  # stages, the transformed right sides, one real and one complex solve
        G = T @ stages()
        lu_solve(lr, G[0])
        lu_solve(lc, G[1] + 1j * G[2])
        return np.linalg.norm(G)

    n = 2000
    out = {}
    for name, fun in (
        ("residual", lambda: col.rhs(u, e)),
        ("Jacobian", lambda: col.jacobian(u, e)),
        ("real + complex LU", lambda: (lu_factor(J + np.eye(len(u))), lu_factor(J + 1j))),
        ("three stages, vectorised", stages),
        ("Newton iteration", newton_iteration),
    ):
        t0 = time.perf_counter()
        for _ in range(n):
            fun()
        out[name] = (time.perf_counter() - t0) / n
    out["the run's work at these costs"] = (
        run.nfev * out["residual"] + run.njev * out["Jacobian"] + run.nlu * out["real + complex LU"]
    )
    return out


def run(quick: bool = False) -> dict:
    saved, fast_radau.usable = fast_radau.usable, lambda system: False  # numpy throughout
    try:
        return _run(quick)
    finally:
        fast_radau.usable = saved


def _run(quick: bool) -> dict:
    m, problem = case()
    ref = _common.reference(
        m, problem, T_END, T_EVAL, QUICK_REFERENCE_CELLS if quick else REFERENCE_CELLS
    )
    repeat = 1 if quick else REPEAT
    tight = engine_run(1e-12, 1e-14, 64, ref.delta, repeat=1)
    engine = [engine_run(*s, ref.delta, repeat) for s in (QUICK_SETTINGS if quick else SETTINGS)]
    scipy_rows = [
        engine_run(*s, ref.delta, repeat, integrator="scipy")
        for s in (QUICK_SETTINGS if quick else SCIPY_SETTINGS)
    ]
    fv = [fv_run(label, kw, ref.delta, repeat) for label, kw in FV_SETTINGS]
    default = default_run(ref.delta, repeat)
    dense = dense_run(ref.delta, QUICK_DENSE_SETTINGS if quick else DENSE_SETTINGS)
    best = {}
    for target in TARGETS:
        ok = [r for r in engine if r.error.max() <= target]
        best[target] = min(ok, key=lambda r: r.seconds) if ok else None
    fv_ok = [r for r in fv if r.error.max() <= 1e-6]
    chosen = engine[0]  # the engine's defaults (rtol = 1e-6)
    total, shares = profile(1e-6, 1e-8)
    return dict(
        reference=ref,
        tight=tight,
        engine=engine,
        scipy=scipy_rows,
        fv=fv,
        default=default,
        dense=dense,
        best=best,
        fv_best=min(fv_ok, key=lambda r: r.seconds) if fv_ok else None,
        cold=cold_first_call(1e-6, 1e-8),
        profile=(total, shares),
        floor=floor(chosen.nodes, chosen),
        landings=dense_outputs(ref.delta, repeat),
    )


def report(res: dict) -> str:
    ref = res["reference"]
    lines = [
        '## Engine (method="engine")',
        "",
        "`python benchmarks/bench_engine.py` (about 2 minutes; `--write` updates this section)",
        'times `poromech.solve(..., method="engine")` (Chebyshev collocation in the',
        "material coordinate, Radau IIA with the dense analytic Jacobian, a similarity",
        "start) on the problem of the Dynamics section, against today's finite volumes",
        "and scipy's BDF with a dense finite-difference Jacobian on their",
        "semi-discretisation, all in the same process. One core (OPENBLAS_NUM_THREADS=1).",
        f"Targets of issue 10: 1e-6 in {TARGET_TIMES[1e-6] * 1e3:g} ms, 1e-8 in",
        f"{TARGET_TIMES[1e-8] * 1e3:g} ms, at least {TARGET_RATIO:g}x today's engine and",
        f"{TARGET_RATIO:g}x the dense-Jacobian BDF at 1e-6.",
        "",
        f"Measured on {_common.machine()}; load average {_common.load_average():.1f} at the end.",
        "",
        f"**Reference.** The finite volumes at rtol = 1e-11 on {', '.join(map(str, ref.cells))}",
        f"cells, Richardson over the two finest ({ref.seconds:.0f} s); uncertainty at most",
        f"{ref.uncertainty.max():.1e}. The engine at N = 64, rtol = 1e-12 differs from it by at",
        f"most {res['tight'].error.max():.1e} (errors {_common.fmt_errors(res['tight'].error)}).",
        "",
        "**Runs.** Time: best of 5, the similarity layer cached (the first solve at a new",
        f"load also solves the similarity ODE: {res['cold'] * 1e3:.0f} ms cold at the defaults).",
        "Error: the largest relative error in delta over the seven output times.",
        "",
        "| method, settings | N | time [ms] | max error | steps | nfev | njev | nlu |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in res["engine"] + [res["default"]] + res["scipy"] + res["fv"] + [res["dense"]]:
        lines.append(
            f"| {r.label} | {r.nodes or ''} | {r.seconds * 1e3:.1f} | {r.error.max():.1e} "
            f"| {r.steps or ''} | {_count(r.nfev)} | {_count(r.njev)} | {_count(r.nlu)} |"
        )
    lines += ["", "| target | engine: fastest run | time [ms] | target [ms] | met |"]
    lines += ["|---|---|---:|---:|:---:|"]
    for target in TARGETS:
        b = res["best"][target]
        if b is None:
            lines.append(
                f"| {target:g} | none reached it | | {TARGET_TIMES[target] * 1e3:g} | no |"
            )
        else:
            met = "yes" if b.seconds <= TARGET_TIMES[target] else "no"
            lines.append(
                f"| {target:g} | {b.label} | {b.seconds * 1e3:.1f} | "
                f"{TARGET_TIMES[target] * 1e3:g} | {met} |"
            )
    fv_best, b6, default = res["fv_best"], res["best"][1e-6], res["default"]
    lines += ["", "**Ratios at 1e-6** (the contender's time over the engine's, same process):", ""]
    lines += ["| contender | time [ms] | max error | / fastest engine run | / solve's default |"]
    lines += ["|---|---:|---:|---:|---:|"]
    for r in (fv_best, res["dense"]):
        if r is None or r.error.max() > 1e-6:
            continue
        fast = f"{r.seconds / b6.seconds:.0f}x" if b6 is not None else ""
        lines.append(
            f"| {r.label} | {r.seconds * 1e3:.0f} | {r.error.max():.1e} | {fast} "
            f"| {r.seconds / default.seconds:.0f}x |"
        )
    if b6 is not None:
        lines += [
            "",
            f"The fastest engine run that reaches 1e-6 ({b6.label}) takes "
            f"{b6.seconds * 1e3:.1f} ms;",
            "solve's default, which reaches it with its own estimate, "
            f"{default.seconds * 1e3:.1f} ms (max error {default.error.max():.1e}).",
            f"Target {TARGET_RATIO:g}x against both contenders.",
        ]
    lines += ["", f"![work-precision, the engine and its contenders]({PLOT.name})"]
    total, shares = res["profile"]
    lines += [
        "",
        f"**Profile** (cProfile, rtol = 1e-6, {total * 1e3:.0f} ms under the profiler;",
        "parts overlap: the laws are inside the residual and the Jacobian):",
        "",
        "| part | share |",
        "|---|---:|",
    ]
    lines += [f"| {label} | {share * 100:.0f} % |" for label, share in shares]
    fl = res["floor"]
    work = fl["the run's work at these costs"]
    step_us = 1e6 * (
        3 * fl["Newton iteration"]
        + fl["real + complex LU"]
        + fl["residual"]
        + 0.5 * fl["Newton iteration"]
    )
    defaults = res["engine"][0]
    lines += [
        "",
        f"**Floor** (numpy at N = {defaults.nodes}): one residual "
        f"{fl['residual'] * 1e6:.0f} us, one Jacobian {fl['Jacobian'] * 1e6:.0f} us, one real",
        f"and one complex LU {fl['real + complex LU'] * 1e6:.0f} us; the defaults' work "
        f"(nfev, njev, nlu above) costs {work * 1e3:.1f} ms",
        f"of arithmetic of the {defaults.seconds * 1e3:.1f} ms ({defaults.steps} steps); "
        "the rest is",
        "Python: the step control, the wrappers of the laws and the driver's checks.",
        "",
        "**Radau IIA of our own in numpy** (`poromech.engine.radau`, the default) against",
        "scipy's Radau (rows marked so above): the same method and step control, the",
        "three stages in one vectorised residual "
        f"({fl['three stages, vectorised'] * 1e6:.0f} us for the three), landings on the",
        "outputs without restarts. Measured on its parts: a Newton iteration",
        f"{fl['Newton iteration'] * 1e6:.0f} us, a step of three iterations, an LU pair and the",
        f"error estimate about {step_us:.0f} us; the defaults take "
        f"{defaults.seconds / max(defaults.steps, 1) * 1e6:.0f} us per step in all",
        "(the similarity start, the step checks and the outputs included).",
        "",
        "**Outputs: landings or the dense output** (same settings, max error, time):",
        "",
        "| settings | landed: error | time [ms] | dense output: error | time [ms] |",
        "|---|---:|---:|---:|---:|",
    ]
    for landed, dense in res["landings"]:
        lines.append(
            f"| {landed.label} | {landed.error.max():.1e} | {landed.seconds * 1e3:.1f} "
            f"| {dense.error.max():.1e} | {dense.seconds * 1e3:.1f} |"
        )
    if b6 is not None:
        per_step = b6.seconds / max(b6.steps, 1)
        lines += [
            "",
            "**What the targets would take.** The fastest 1e-6 run takes "
            f"{b6.steps} steps at {per_step * 1e6:.0f} us each;",
            f"{TARGET_TIMES[1e-6] * 1e3:g} ms allows {TARGET_TIMES[1e-6] / b6.steps * 1e6:.0f} us "
            "per step at that count. The arithmetic of a step at these sizes is",
            f"about {step_us:.0f} us in numpy (above), most of it the Python overhead of numpy "
            "calls on",
            "arrays of 30-50 numbers, so the targets need compiled code (the whole interval",
            "between outputs in one numba function, poromech.engine.compiled, with the fast",
            "extra: timed by benchmarks/bench_kernels.py) or markedly fewer steps (the start",
            "at t_s is already exact; the steps after it are set by the order-5 error control).",
        ]
    return "\n".join(lines) + "\n"


def _count(n: int | None) -> str:
    return "" if n is None else str(n)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="update benchmarks/README.md")
    parser.add_argument("--quick", action="store_true", help="coarse reference, few settings")
    args = parser.parse_args(argv)
    os.environ["POROMECH_KERNELS"] = "0"  # the numpy path throughout (compiled: bench_kernels)
    res = run(quick=args.quick)
    text = report(res)
    print(text)
    plot(res)
    if args.write:
        _common.write_section(text, 'Engine (method="engine")')
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

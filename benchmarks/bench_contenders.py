"""poromech against the methods and tools a user would otherwise pick.

Three problems (phi0 = 0.5, default material, t from 0 to T_pe, delta(t) at
the paper's output times t/T_pe = 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1):
nonlinear-kKC consolidation under sigma'*/M = -0.5, and nonlinear-k0 and
nonlinear-kKC fluid-driven flow under Delta p*/M = 0.5. Three accuracy
targets: 1e-3, 1e-4 and 1e-6, relative in delta(t) at every output time,
against a grid- and tolerance-converged reference (``_common.reference``).

The contenders, all in this process:

1. poromech at its defaults (one setting for all targets);
2. poromech at its fastest settings per target: a short list of plain and
   Richardson-extrapolated (N and 2N cells) settings, each checked against the
   reference, and against it again with the same grids at tight tolerances
   (no pass by a cancellation of time and space errors), then timed;
3. the paper's method: the same semi-discretisation on the same moving grid,
   marched by explicit Runge-Kutta (RK45, ``_common.runge_kutta_delta``);
4. scipy's BDF on the same semi-discretisation, the same grids and
   tolerances, with a dense finite-difference Jacobian (``jac=None``, no
   sparsity): what the paper's code (MATLAB's ode15s) does without an analytic
   Jacobian;
5. FiPy on the fixed mapped coordinate xi = (x - delta)/(L - delta), with
   time-dependent coefficients: implicit Euler steps, Picard sweeps per step,
   delta(t) from the edge condition (:func:`fipy_delta`).

Contenders 3 and 4 run on the settings that meet the target with the fewest
cells (what is cheapest for them). Every result is checked against the
reference before its time is reported. A run that takes longer than its cap
is stopped; its time is then extrapolated (stated as such in the report).

Run: ``python benchmarks/bench_contenders.py`` (10 to 20 minutes) and
``--write`` to update the "Contenders" section of benchmarks/README.md and the
work-precision plots ``benchmarks/wp_*.png``; ``--quick`` runs everything on
tiny grids (a minute; the figures mean nothing).
"""

from __future__ import annotations

import os

# One BLAS thread (set before numpy loads it): the dense LU of the dense-Jacobian
# contender is the only multi-threaded part, and on two cores shared with other
# work a second BLAS thread makes its time erratic (tens of times slower).
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, field, replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import BDF  # noqa: E402

from poromech.finite_volume import Grid, semi_discretize  # noqa: E402
from poromech.models import model  # noqa: E402
from poromech.problems import Consolidation, FluidDriven  # noqa: E402
from poromech.solver import solve  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common  # noqa: E402  (the helpers beside this file)
from _common import (  # noqa: E402
    T_EVAL,
    Reference,
    RungeKuttaRun,
    best_time,
    relative_error,
    richardson,
)
from bench_dynamics import Settings  # noqa: E402

HERE = Path(__file__).resolve().parent
PHI0 = 0.5
T_END = 1.0
TARGETS = (1e-3, 1e-4, 1e-6)
#: Ratio targets at 1e-6 (contender time / poromech time).
RATIO_TARGETS = {"rk45": 30.0, "dense": 10.0, "fipy": 10.0}
#: poromech's consolidation run at 1e-4: time target [s].
TARGET_TIME_1E4 = 0.02

REFERENCE_CELLS = (500, 1000, 2000, 4000)
REPEAT = 3
#: Tight tolerances of the grids-alone check.
TIGHT_RTOL, TIGHT_ATOL = 1e-10, 1e-12
#: Cap of one RK45 run (one grid) [s]; the rest is extrapolated.
RK_CAP = 60.0
#: The same with --quick.
QUICK_RK_CAP = 5.0
#: Cap of one dense-Jacobian BDF run [s].
DENSE_CAP = 120.0
#: Budget of the FiPy runs of one problem [s]: the list is run while it lasts.
FIPY_BUDGET = 90.0


@dataclass(frozen=True)
class Case:
    key: str
    title: str
    model_name: str
    problem: object
    plot: str

    def setup(self):
        return model(self.model_name, phi0=PHI0), self.problem


CASES = (
    Case(
        "consolidation-kKC",
        "nonlinear-kKC consolidation, sigma'*/M = -0.5",
        "nonlinear-kKC",
        Consolidation(load=-0.5),
        "wp_consolidation_kKC.png",
    ),
    Case(
        "fluid-driven-k0",
        "nonlinear-k0 fluid-driven, Delta p*/M = 0.5",
        "nonlinear-k0",
        FluidDriven(pressure_drop=0.5),
        "wp_fluid_driven_k0.png",
    ),
    Case(
        "fluid-driven-kKC",
        "nonlinear-kKC fluid-driven, Delta p*/M = 0.5",
        "nonlinear-kKC",
        FluidDriven(pressure_drop=0.5),
        "wp_fluid_driven_kKC.png",
    ),
)


def _s(cells, rtol, relax=0.03, extrapolate=True, grading=6.0):
    return Settings(
        cells=cells,
        rtol=rtol,
        atol=rtol * 1e-2,
        grading=grading,
        relax=relax,
        extrapolate=extrapolate,
    )


#: poromech's candidate settings per target; the fastest that meets it is chosen.
CANDIDATES = {
    1e-3: (
        _s(25, 1e-4),
        _s(25, 1e-5),
        _s(35, 1e-4),
        _s(150, 1e-4, extrapolate=False),
        _s(200, 1e-5, extrapolate=False),
    ),
    1e-4: (
        _s(50, 1e-5),
        _s(50, 1e-6),
        _s(70, 1e-5),
        _s(70, 1e-6),
        _s(400, 1e-6, extrapolate=False),
    ),
    1e-6: (
        _s(150, 1e-8),
        _s(200, 1e-7),
        _s(200, 1e-8),
        _s(250, 1e-8),
        _s(300, 3e-8),
    ),
}
#: FiPy runs (cells, steps per decade of time), in order of cost.
FIPY_RUNS = ((50, 10), (100, 20), (200, 40), (400, 80), (800, 160))
#: FiPy grid: fixed tanh clustering of this strength toward both edges (Grid in xi).
FIPY_GRADING = 3.0

QUICK_REFERENCE_CELLS = (20, 40, 80, 160)
QUICK_CANDIDATES = {
    1e-3: (_s(10, 1e-4), _s(20, 1e-4, extrapolate=False)),
    1e-4: (_s(10, 1e-5), _s(20, 1e-5)),
    1e-6: (_s(20, 1e-7),),
}
QUICK_FIPY_RUNS = ((10, 4), (20, 8))


# ---------------------------------------------------------------- results


@dataclass
class Result:
    """One contender's answer at one setting."""

    contender: str  # "defaults", "poromech", "rk45", "dense", "fipy"
    label: str
    error: np.ndarray  # relative error at the output times (NaN where not reached)
    seconds: float  # measured, or extrapolated when not ``measured``
    measured: bool = True
    note: str = ""
    spatial_error: float = math.nan  # poromech: the same grids at tight tolerances
    extra: dict = field(default_factory=dict)

    @property
    def max_error(self) -> float:
        e = self.error[np.isfinite(self.error)]
        return float(e.max()) if e.size else math.nan

    @property
    def reached_all(self) -> bool:
        return bool(np.all(np.isfinite(self.error)))

    def meets(self, target: float) -> bool:
        ok = self.reached_all and self.max_error <= target
        if self.contender == "poromech":
            ok = ok and self.spatial_error <= target
        return ok


# ---------------------------------------------------------------- poromech


def poromech_delta(m, problem, s: Settings) -> np.ndarray:
    """delta at the output times with these settings (extrapolated if asked)."""
    runs = [
        solve(
            m,
            problem,
            T_END,
            T_EVAL,
            cells=n,
            rtol=s.rtol,
            atol=s.atol,
            grading=s.grading,
            relax=s.relax,
        ).delta
        for n in s.grids
    ]
    return richardson(*runs) if s.extrapolate else runs[0]


def measure_poromech(m, problem, s: Settings, ref: Reference, target: float, repeat: int):
    """Error, grids-alone error (only if the error passes) and best time."""
    error = relative_error(poromech_delta(m, problem, s), ref.delta)
    spatial = math.nan
    if error.max() <= target:
        tight = replace(s, rtol=TIGHT_RTOL, atol=TIGHT_ATOL)
        spatial = float(relative_error(poromech_delta(m, problem, tight), ref.delta).max())
    seconds = best_time(lambda: poromech_delta(m, problem, s), repeat)
    return Result("poromech", s.label(), error, seconds, spatial_error=spatial)


def measure_engine(m, problem, ref: Reference, target: float, repeat: int) -> Result:
    """The engine as users run it: ``solve(..., tol=target)``, its check run included."""

    def run():
        return solve(m, problem, T_END, T_EVAL, tol=target)

    sol = run()
    seconds = best_time(run, repeat)
    label = (
        f"solve(..., tol={target:g}): {sol.x.shape[1] - 1} intervals, "
        f"estimate {sol.error.largest:.1e}"
    )
    return Result("engine", label, relative_error(sol.delta, ref.delta), seconds)


def measure_defaults(m, problem, ref: Reference, repeat: int) -> Result:
    fv = {"method": "finite-volume"}  # (the finite volumes' defaults; the engine is solve's)
    error = relative_error(solve(m, problem, T_END, T_EVAL, **fv).delta, ref.delta)
    seconds = best_time(lambda: solve(m, problem, T_END, T_EVAL, **fv), repeat)
    label = "poromech.solve defaults (N=500, rtol=1e-6, atol=1e-8)"
    return Result("defaults", label, error, seconds)


# ---------------------------------------------------------------- dense Jacobian


def dense_jacobian_run(m, problem, cells, rtol, atol, grading, relax, cap=math.inf):
    """scipy BDF on the system's residual with jac=None: a dense finite-difference
    Jacobian (N + 1 residual evaluations each) and dense LU factorisations.

    Returns (delta at the output times, NaN past a cap; seconds; stats)."""
    system = semi_discretize(m, problem, Grid(cells, grading, relax * m.material.T_pe))
    y0, atol_vec, fun = system.y0, atol * system.scale, system.fun

    t0 = time.perf_counter()
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        integrator = BDF(fun, 0.0, y0, T_END, rtol=rtol, atol=atol_vec, jac=None)
        delta = _common.march(integrator, T_EVAL, cap, t0)
    seconds = time.perf_counter() - t0
    if integrator.status == "failed":
        raise RuntimeError(f"dense-Jacobian BDF failed at {cells} cells, t = {integrator.t:g}")
    stats = {"nfev": integrator.nfev, "njev": integrator.njev, "nlu": integrator.nlu}
    stats["t_reached"] = integrator.t
    return delta, seconds, stats


def measure_dense(m, problem, s: Settings, ref: Reference, target: float) -> Result:
    """The dense-Jacobian BDF on these settings; tightened tenfold once if it misses."""
    for attempt in range(2):
        rtol, atol = s.rtol / 10.0**attempt, s.atol / 10.0**attempt
        runs = [
            dense_jacobian_run(m, problem, n, rtol, atol, s.grading, s.relax, DENSE_CAP)
            for n in s.grids
        ]
        deltas = [r[0] for r in runs]
        delta = richardson(*deltas) if s.extrapolate else deltas[0]
        seconds = sum(r[1] for r in runs)
        stats = {k: sum(r[2][k] for r in runs) for k in ("nfev", "njev", "nlu")}
        complete = all(math.isclose(r[2]["t_reached"], T_END) for r in runs)
        res = Result(
            "dense",
            replace(s, rtol=rtol, atol=atol).label(),
            relative_error(delta, ref.delta),
            seconds,
            extra=stats,
        )
        if not complete:
            t = min(r[2]["t_reached"] for r in runs)
            res.measured = False
            res.seconds = seconds * T_END / max(t, 1e-12)  # crude: linear in t
            res.note = f"stopped at the cap ({DENSE_CAP:g} s) at t = {t:.3g}; time linear in t"
            return res
        if res.meets(target):
            return res
    return res


# ---------------------------------------------------------------- the paper's method


def rk_rtol(target: float) -> tuple[float, float]:
    """RK45 tolerances: well below the target (its steps are stability-limited,
    so these cost little)."""
    rtol = min(1e-6, target * 1e-2)
    return rtol, rtol * 1e-2


def measure_rk45(m, problem, s: Settings, ref: Reference, target: float, cap: float):
    """RK45 on the grids of ``s``. The coarse grid of a Richardson pair may run
    to twice the cap; a capped fine grid is projected with the coarse run's
    time profile (``RungeKuttaRun.projected_like``)."""
    rtol, atol = rk_rtol(target)
    caps = (2.0 * cap, cap) if s.extrapolate else (cap,)
    runs: list[RungeKuttaRun] = [
        _common.runge_kutta_delta(
            m, problem, T_END, T_EVAL, n, rtol, atol, s.grading, s.relax, cap=c
        )
        for n, c in zip(s.grids, caps, strict=True)
    ]
    deltas = [r.delta for r in runs]
    delta = richardson(*deltas) if s.extrapolate else deltas[0]
    complete = all(r.complete for r in runs)
    total, parts = 0.0, []
    for r in runs:
        if r.complete:
            total += r.seconds
            parts.append(f"{r.cells} cells: {r.seconds:.1f} s measured, {r.steps} steps")
            continue
        further = [c for c in runs if c is not r and c.t_reached > r.t_reached]
        if further:
            other = further[0]
            projected = r.projected_like(other)
            how = f"projected with the {other.cells}-cell run's time profile" + (
                "" if other.complete else " (itself projected)"
            )
        else:
            projected = r.projected_seconds
            how = "extrapolated at the last step size (an overestimate: the steps grow later)"
        total += projected
        parts.append(
            f"{r.cells} cells: stopped at the cap after {r.seconds:.0f} s at t = "
            f"{r.t_reached:.3g} ({r.steps} steps), {projected:.0f} s {how}"
        )
    res = Result(
        "rk45",
        f"{s.label().split(' rtol')[0]} b={s.grading:g} t_r={s.relax:g}, RK45 rtol={rtol:g}",
        relative_error(delta, ref.delta),
        total,
        measured=complete,
        extra={"runs": runs},
    )
    if not complete:
        reached = np.isfinite(res.error)
        if reached.any():
            check = (
                f"error checked at the output times reached (t <= {T_EVAL[reached].max():g}): "
                f"max {res.max_error:.1e}"
            )
        else:
            check = (
                "no output time reached on every grid; the same grids and semi-discretisation "
                "meet the target under BDF (the dense-Jacobian row)"
            )
        res.note = "; ".join(parts) + "; " + check
    return res


# ---------------------------------------------------------------- FiPy


def fipy_delta(
    m,
    problem,
    cells: int,
    per_decade: int,
    grading: float = FIPY_GRADING,
    t_first: float = 1e-5,
    tol: float = 1e-8,
    max_sweeps: int = 30,
):
    """delta at the output times from FiPy on the mapped coordinate xi.

    With xi = (x - delta)/(L - delta), ell = L - delta and D(phi) = k sigma'_phi / mu,
    Eq. 31a with 31b-31d (dphi/dt + d/dx[phi q + (1 - phi) w] = 0, w = -D dphi/dx)
    becomes, on the fixed xi in [0, 1],

        dphi/dt = d/dxi[(1 - phi) D / ell^2 dphi/dxi] - d/dxi[u phi / ell] + phi ddelta / ell,

    u = q - (1 - xi) ddelta, the last term undoing the divergence of u. The
    porosity is imposed at both edges (the effective stress there); the edge
    moves with ddelta = w(L) - w(delta) = q - w(delta) (Eqs. 35, C8), q = w(L),
    the Darcy fluxes from the edge gradients as FiPy discretises them. Each
    implicit Euler step is swept (coefficients, ddelta and delta_new = delta +
    dt ddelta from the latest iterate) until the porosity and delta change by
    less than ``tol``. The steps grow geometrically, ``per_decade`` per decade
    from ``t_first``, through the output times. The convective fluxes through
    the edge faces, phi_b u_b / ell with the imposed phi_b, are added as sources
    of the edge cells (FiPy's own edge treatment of convection averages
    phi_b with the cell value).

    Returns (delta at the output times, seconds, steps, sweeps, steps whose
    sweeps did not converge).
    """
    os.environ.setdefault("FIPY_SOLVERS", "scipy")
    import fipy as fp

    bc = semi_discretize(m, problem, Grid(cells, grading)).boundaries(0.0)
    if bc.flux is not None:
        raise ValueError("fipy_delta handles imposed edge porosities only")
    pl, pr = bc.phi_left, bc.phi_right
    mu, L = m.material.mu, m.material.L

    def D(p):
        return m.k(p) * m.dstress(p) / mu

    t0 = time.perf_counter()
    h = np.diff(Grid(cells, grading).faces(0.0))
    lam = h[1:] / (h[:-1] + h[1:])
    mesh = fp.Grid1D(dx=h)
    xi_f = np.asarray(mesh.faceCenters[0])
    phi = fp.CellVariable(mesh=mesh, value=m.phi0, hasOld=True)
    phi.constrain(pl, mesh.facesLeft)
    phi.constrain(pr, mesh.facesRight)
    gamma = fp.FaceVariable(mesh=mesh, value=0.0)
    velocity = fp.FaceVariable(mesh=mesh, rank=1, value=0.0)
    divergence = fp.CellVariable(mesh=mesh, value=0.0)
    edge_source = fp.CellVariable(mesh=mesh, value=0.0)
    eq = (
        fp.TransientTerm()
        == fp.DiffusionTerm(coeff=gamma)
        - fp.CentralDifferenceConvectionTerm(coeff=velocity)
        + fp.ImplicitSourceTerm(coeff=divergence)
        + edge_source
    )
    n_geo = int(round(per_decade * math.log10(T_END / t_first)))
    times = np.unique(np.concatenate([[0.0], np.geomspace(t_first, T_END, n_geo + 1), T_EVAL]))
    # FiPy's default linear tolerance (1e-5 of the right-hand side, whose edge terms
    # are large on small edge cells) skips solves whose residual is small relative
    # to it, which stalls the sweeps near the steady state: ask for a full solve.
    solver = fp.LinearLUSolver(tolerance=1e-12, criterion="RHS")
    out = np.full(len(T_EVAL), np.nan)
    Dl, Dr = D(pl), D(pr)
    phi_face = np.empty(cells + 1)
    phi_face[0], phi_face[-1] = pl, pr
    source = np.zeros(cells)
    delta, sweeps, unconverged = 0.0, 0, 0
    for t_old, t_new in zip(times[:-1], times[1:], strict=True):
        dt = t_new - t_old
        phi.updateOld()
        delta_new = delta
        for _ in range(max_sweeps):
            p = np.array(phi.value)
            # Darcy fluxes at the edges from FiPy's two-point edge gradients (times ell)
            w0 = -Dl * (p[0] - pl) / (0.5 * h[0])
            wn = -Dr * (pr - p[-1]) / (0.5 * h[-1])
            ell = L - delta_new
            for _ in range(3):  # delta_new = delta + dt (wn - w0) / ell, ell = L - delta_new
                ell = L - (delta + dt * (wn - w0) / ell)
            q, ddelta = wn / ell, (wn - w0) / ell
            phi_face[1:-1] = lam * p[:-1] + (1.0 - lam) * p[1:]
            gamma.setValue((1.0 - phi_face) * D(phi_face) / ell**2)
            u = (q - (1.0 - xi_f) * ddelta) / ell
            source[0], source[-1] = pl * u[0] / h[0], -pr * u[-1] / h[-1]
            u[0] = u[-1] = 0.0
            velocity.setValue(u[np.newaxis, :])
            divergence.setValue(ddelta / ell)
            edge_source.setValue(source)
            eq.sweep(var=phi, dt=dt, solver=solver)
            sweeps += 1
            change = max(float(np.max(np.abs(np.asarray(phi.value) - p))), abs(L - ell - delta_new))
            delta_new = L - ell
            if change < tol:
                break
        else:
            unconverged += 1
        delta = delta_new
        hit = np.isclose(T_EVAL, t_new, rtol=1e-12, atol=0.0)
        out[hit] = delta
    return out, time.perf_counter() - t0, len(times) - 1, sweeps, unconverged


def measure_fipy(m, problem, ref: Reference, runs, budget: float) -> list[Result]:
    """The FiPy runs in order while the budget lasts (the next run is taken to
    cost twice the last)."""
    results = []
    spent = 0.0
    for cells, per_decade in runs:
        if results and spent + 2.0 * results[-1].seconds > budget:
            break
        delta, seconds, steps, sweeps, unconverged = fipy_delta(m, problem, cells, per_decade)
        spent += seconds
        results.append(
            Result(
                "fipy",
                f"N={cells}, {per_decade} steps/decade, b={FIPY_GRADING:g}",
                relative_error(delta, ref.delta),
                seconds,
                extra={"cells": cells, "steps": steps, "sweeps": sweeps, "stalled": unconverged},
            )
        )
    return results


def fipy_at(results: list[Result], target: float) -> Result | None:
    """FiPy's time at a target: the fastest measured run that meets it, else an
    extrapolation along the last two runs (error ~ time^-s), flagged.

    The extrapolation favours FiPy: its cost per sweep still grows with N, and
    as its first-order time error takes over, its error falls more slowly per
    doubling than between the last two runs; the time is a lower bound."""
    passing = [r for r in results if r.meets(target)]
    if passing:
        return min(passing, key=lambda r: r.seconds)
    if len(results) < 2:
        return None
    a, b = results[-2], results[-1]
    slope = math.log(a.max_error / b.max_error) / math.log(b.seconds / a.seconds)
    if not slope > 0:
        return None
    seconds = b.seconds * (b.max_error / target) ** (1.0 / slope)
    return Result(
        "fipy",
        "extrapolated",
        np.full(len(T_EVAL), target),
        seconds,
        measured=False,
        note=(
            f"not reached; its last two runs ({a.label}: {a.max_error:.1e} in "
            f"{a.seconds:.1f} s; {b.label}: {b.max_error:.1e} in {b.seconds:.1f} s) give "
            f"error ~ time^-{slope:.2f}, extrapolated to {target:g} (a lower bound)"
        ),
    )


# ---------------------------------------------------------------- the floor


#: Shortest batch of calls timed per operation of the floor [s].
FLOOR_BATCH = 0.05


def _per_call(fun, min_seconds: float | None = None) -> float:
    """Best per-call time of ``fun`` [s] over batches lasting ``min_seconds``."""
    min_seconds = FLOOR_BATCH if min_seconds is None else min_seconds
    n = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(n):
            fun()
        dt = time.perf_counter() - t0
        if dt >= min_seconds:
            break
        n *= 4
    return min(_common.best_time(lambda: [fun() for _ in range(n)], 3) / n, dt / n)


def floor_of_grid(m, problem, cells: int, s: Settings) -> dict:
    """Counts of one poromech run and the cost of its elementary operations.

    The operations are timed at the state of t = 0.01 T_pe: the residual
    (``System.fun``), the analytic Jacobian, the sparse LU (``splu``) of
    I - c J and a solve with it, and, as the least a direct solver can do, a
    LAPACK tridiagonal factorisation (``gttrf``) and solve (``gttrs``) of its
    tridiagonal part (ignoring the few dense edge columns and the edge row,
    which a bordered solve would add O(N) work for).
    """
    import scipy.linalg.lapack as lapack
    import scipy.sparse as sp
    from scipy.sparse.linalg import splu

    kw = dict(cells=cells, rtol=s.rtol, atol=s.atol, grading=s.grading, relax=s.relax)
    run = solve(m, problem, T_END, T_EVAL, **kw)
    steps = len(solve(m, problem, T_END, **kw).t) - 1
    system = semi_discretize(m, problem, Grid(cells, s.grading, s.relax * m.material.T_pe))
    t = 0.01
    at = solve(m, problem, t, [t], **kw)
    y = system.pack(t, at.phi[0, 1:-1], float(at.delta[0]))
    A = (sp.identity(cells + 1, format="csc") - 1e-3 * system.jac(t, y)).tocsc()
    lu = splu(A)
    b = np.ones(cells + 1)
    dense = A.toarray()
    dl, d, du = np.diag(dense, -1).copy(), np.diag(dense).copy(), np.diag(dense, 1).copy()
    factors = lapack.dgttrf(dl, d, du)
    costs = {
        "rhs": _per_call(lambda: system.fun(t, y)),
        "jac": _per_call(lambda: system.jac(t, y)),
        "splu": _per_call(lambda: splu(A)),
        "solve": _per_call(lambda: lu.solve(b)),
        "gttrf": _per_call(lambda: lapack.dgttrf(dl, d, du)),
        "gttrs": _per_call(lambda: lapack.dgttrs(*factors[:5], b)),
    }
    counts = {"steps": steps, "nfev": run.nfev, "njev": run.njev, "nlu": run.nlu}
    return {"cells": cells, "counts": counts, "costs": costs}


def floor(m, problem, s: Settings) -> dict:
    """The least work at these settings: the integrator's counts times the
    costs of the operations alone: residuals, factorisations and solves (one
    per residual evaluation, as in scipy's BDF Newton iteration). The analytic
    Jacobians are counted apart (``jacobians``)."""
    grids = [floor_of_grid(m, problem, n, s) for n in s.grids]
    sparse = banded = residuals = jacobians = 0.0
    for g in grids:
        c, k = g["costs"], g["counts"]
        residuals += k["nfev"] * c["rhs"]
        jacobians += k["njev"] * c["jac"]
        sparse += k["nfev"] * c["rhs"] + k["nlu"] * c["splu"] + k["nfev"] * c["solve"]
        banded += k["nfev"] * c["rhs"] + k["nlu"] * c["gttrf"] + k["nfev"] * c["gttrs"]
    # poromech's own time, measured now, next to the operations it is compared with
    seconds = best_time(lambda: poromech_delta(m, problem, s), REPEAT)
    return {
        "grids": grids,
        "seconds": seconds,
        "sparse": sparse,
        "banded": banded,
        "residuals": residuals,
        "jacobians": jacobians,
    }


def profile(m, problem, s: Settings, repeat: int = 5) -> tuple[list[tuple[str, float]], float]:
    """Shares of poromech's run time by part (cProfile), and the profiled time per run."""
    import cProfile
    import pstats

    from bench_dynamics import PROFILE_PARTS, _cumulative

    poromech_delta(m, problem, s)
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(repeat):
        poromech_delta(m, problem, s)
    prof.disable()
    stats = pstats.Stats(prof)
    total = _cumulative(stats, "bench_contenders.py:poromech_delta")
    parts = [
        (label, _cumulative(stats, pat, caller) / total) for label, pat, caller in PROFILE_PARTS
    ]
    top = [share for label, share in parts if not label.startswith(" ")]
    parts.append(("BDF and the rest (step control, sparse algebra)", 1.0 - sum(top)))
    return parts, total / repeat


# ---------------------------------------------------------------- the run


def cheapest_grids(measured: list[Result], settings: list[Settings], target: float):
    """The passing settings with the fewest cells in all (ties: the faster)."""
    passing = [(s, r) for s, r in zip(settings, measured, strict=True) if r.meets(target)]
    if not passing:
        return None
    return min(passing, key=lambda sr: (sum(sr[0].grids), sr[1].seconds))[0]


def run_case(case: Case, quick: bool = False, echo=print) -> dict:
    m, problem = case.setup()
    cells = QUICK_REFERENCE_CELLS if quick else REFERENCE_CELLS
    repeat = 1 if quick else REPEAT
    echo(f"[{case.key}] reference on {cells}")
    ref = _common.reference(m, problem, T_END, T_EVAL, cells)
    out = {"case": case, "reference": ref, "targets": {}}
    out["defaults"] = measure_defaults(m, problem, ref, repeat)
    candidates = QUICK_CANDIDATES if quick else CANDIDATES
    rk_cap = QUICK_RK_CAP if quick else RK_CAP
    for target in TARGETS:
        settings = list(candidates[target])
        echo(f"[{case.key}] target {target:g}: poromech candidates")
        measured = [measure_poromech(m, problem, s, ref, target, repeat) for s in settings]
        passing = [r for r in measured if r.meets(target)]
        chosen = min(passing, key=lambda r: r.seconds) if passing else None
        entry = {"measured": measured, "chosen": chosen, "settings": settings}
        echo(f"[{case.key}] target {target:g}: the engine")
        entry["engine"] = measure_engine(m, problem, ref, target, repeat)
        grids = cheapest_grids(measured, settings, target)
        if grids is None:  # nothing passed: the baselines run on the most accurate
            best = min(range(len(measured)), key=lambda i: measured[i].max_error)
            grids = settings[best]
        entry["baseline_settings"] = grids
        echo(f"[{case.key}] target {target:g}: dense-Jacobian BDF on {grids.label()}")
        entry["dense"] = measure_dense(m, problem, grids, ref, target)
        echo(f"[{case.key}] target {target:g}: RK45 on {grids.label()}")
        entry["rk45"] = measure_rk45(m, problem, grids, ref, target, rk_cap)
        out["targets"][target] = entry
    echo(f"[{case.key}] FiPy")
    out["fipy_runs"] = measure_fipy(
        m, problem, ref, QUICK_FIPY_RUNS if quick else FIPY_RUNS, 5.0 if quick else FIPY_BUDGET
    )
    for target in TARGETS:
        out["targets"][target]["fipy"] = fipy_at(out["fipy_runs"], target)
    echo(f"[{case.key}] floor")
    for target in TARGETS:
        e = out["targets"][target]
        e["floor"] = None if e["chosen"] is None else floor(m, problem, _settings_of(e))
    chosen = out["targets"][1e-4]["chosen"]
    out["profile"] = (
        None
        if chosen is None
        else profile(m, problem, _settings_of(out["targets"][1e-4]), 2 if quick else 5)
    )
    return out


def _settings_of(entry: dict) -> Settings:
    """The settings of the chosen poromech result of a target."""
    return entry["settings"][entry["measured"].index(entry["chosen"])]


def run(quick: bool = False, cases=CASES, echo=print) -> dict:
    """Everything the report needs."""
    results = {"cases": [run_case(c, quick, echo) for c in cases], "quick": quick}
    results["load"] = _common.load_average()
    return results


# ---------------------------------------------------------------- report

CONTENDER_NAMES = {
    "engine": "poromech's engine, tol = target",
    "defaults": "poromech, defaults",
    "poromech": "poromech, fastest settings",
    "rk45": "paper's method (RK45, moving grid)",
    "dense": "BDF, dense FD Jacobian",
    "fipy": "FiPy (mapped xi, implicit Euler)",
}


def _time(r: Result | None) -> str:
    if r is None:
        return "-"
    t = f"{r.seconds:.3g}"
    return t if r.measured else f"~{t} (extrapolated)"


def _status(r: Result | None, target: float) -> str:
    if r is None:
        return "not reached"
    if not r.measured:
        return "extrapolated"
    return "yes" if r.meets(target) else f"no ({r.max_error:.1e})"


def ratio(r: Result | None, base: Result | None) -> float:
    if r is None or base is None:
        return math.nan
    return r.seconds / base.seconds


def report(results: dict) -> str:
    lines = [
        "## Contenders",
        "",
        "`python benchmarks/bench_contenders.py --write` (10 to 20 minutes; part of `make bench`)",
        "solves three problems (phi0 = 0.5, default material, t/T_pe from 0 to 1) to three",
        "accuracy targets, 1e-3, 1e-4 and 1e-6 relative in delta(t) at the paper's output",
        "times t/T_pe = " + ", ".join(f"{t:g}" for t in T_EVAL) + ", with six contenders in",
        "one process:",
        "",
        "* **poromech's engine**: `solve(model, problem, 1, t_eval, tol=target)`, as users",
        "  run it (solve's default method, its check run and error estimate included), with",
        "  the `fast` extra's compiled intervals (numba loaded from the start,",
        "  `POROMECH_KERNELS=1`; the numpy path's times: the Engine section);",
        "* **poromech, defaults**: the finite volumes' defaults,",
        '  `solve(model, problem, 1, t_eval, method="finite-volume")`;',
        "* **poromech, fastest settings**: the finite volumes' fastest of a short list of",
        "  settings per target,",
        "  plain or Richardson (4 d_2N - d_N)/3 of N and 2N cells, that meets the target, and",
        f"  meets it too with the same grids at rtol = {TIGHT_RTOL:g} (no pass by cancelling",
        f"  errors); best of {REPEAT} runs;",
        "* **the paper's method**: the same finite-volume system (`semi_discretize`) on the",
        "  same moving grid, marched by explicit Runge-Kutta (scipy's RK45) at rtol = target/100;",
        f"  a fine-grid run past {RK_CAP:g} s is stopped and its whole time projected with",
        "  the time profile (wall time against t) of the complete coarse-grid run;",
        "* **BDF with a dense finite-difference Jacobian**: scipy's BDF on the same",
        "  semi-discretisation, grids and tolerances, `jac=None` (no sparsity): N + 1 residual",
        "  evaluations per Jacobian and dense LU, as the paper's ode15s code without a",
        "  Jacobian; tightened tenfold once if it misses the target;",
        "* **FiPy** " + _fipy_version() + ": the same equations for phi(xi, t) on the fixed",
        "  mapped coordinate xi = (x - delta)/(L - delta) (a fixed tanh-graded grid, b = "
        f"{FIPY_GRADING:g}),",
        "  with time-dependent coefficients, implicit Euler steps growing geometrically,",
        "  Picard sweeps per step until phi and delta change by < 1e-8 (a linear tolerance of",
        "  1e-12: FiPy's default 1e-5 stalls the sweeps), delta(t) from the edge condition",
        "  d delta/dt = q - w(delta) (`fipy_delta`); scipy's sparse LU inside FiPy. Runs of",
        f"  increasing size while a budget of {FIPY_BUDGET:g} s per problem lasts; a target",
        "  that none reached is extrapolated along the last two runs (error ~ time^-s).",
        "",
        "The RK45 and dense-Jacobian runs use the passing poromech settings with the fewest",
        "cells (what is cheapest for them). Every time below belongs to a result whose",
        "error was checked against the reference; an extrapolated time says so.",
        "",
        f"Measured on {_common.machine()} (2 cores); load average "
        f"{results['load']:.1f} at the end of the run: other work shared the machine, so the",
        "absolute times are inflated; the ratios are measured in the same process.",
        "",
    ]
    summary = [
        "**Ratios at 1e-6** (contender time / the finite volumes' fastest time; target in",
        "brackets):",
        "",
        "| problem | poromech [s] | RK45 (>= 30) | dense FD (>= 10) | FiPy (>= 10) |",
        "|---|---:|---:|---:|---:|",
    ]
    against_engine = [
        "**Against the engine at 1e-6** (contender time / the time of `solve(..., tol=1e-6)`,",
        "which meets it with its own estimate; the engine issue's target: 100x today's",
        "finite volumes and 100x the dense-Jacobian BDF):",
        "",
        "| problem | engine [s] | finite volumes, fastest | dense FD | RK45 | FiPy |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for c in results["cases"]:
        case, ref = c["case"], c["reference"]
        lines += [
            f"### {case.title}",
            "",
            f"Reference: Richardson extrapolation of poromech on {ref.cells[-2]} and "
            f"{ref.cells[-1]} cells at rtol = 1e-11 (grids "
            + ", ".join(map(str, ref.cells))
            + f", {ref.seconds:.0f} s); observed orders "
            + ", ".join(f"{o:.2f}" for o in (ref.orders.min(), ref.orders.max()))
            + f" (min, max); uncertainty {ref.uncertainty.max():.1e}.",
            "",
            "| target | contender | settings | time [s] | max error | meets |",
            "|---|---|---|---:|---:|:---:|",
        ]
        d = c["defaults"]
        for target in TARGETS:
            e = c["targets"][target]
            rows = [("engine", e["engine"]), ("defaults", d), ("poromech", e["chosen"])]
            rows += [("rk45", e["rk45"])]
            rows += [("dense", e["dense"]), ("fipy", e["fipy"])]
            for key, r in rows:
                label = "-" if r is None else r.label
                err = "-" if r is None or not r.measured else f"{r.max_error:.1e}"
                lines.append(
                    f"| {target:g} | {CONTENDER_NAMES[key]} | {label} | {_time(r)} | {err} "
                    f"| {_status(r, target)} |"
                )
        notes = []
        for target in TARGETS:
            e = c["targets"][target]
            for key in ("rk45", "dense", "fipy"):
                r = e[key]
                if r is not None and r.note:
                    notes.append(f"* {target:g}, {CONTENDER_NAMES[key]}: {r.note}.")
            if e["chosen"] is None:
                notes.append(f"* {target:g}: no poromech candidate met the target.")
        fipy_rows = [
            f"| {r.label} | {r.extra['steps']} | {r.extra['sweeps']} | {r.seconds:.1f} "
            f"| {r.max_error:.1e} |"
            for r in c["fipy_runs"]
        ]
        lines += [""] + notes + ([""] if notes else [])
        lines += [
            "FiPy runs (its convergence toward the reference):",
            "",
            "| FiPy run | steps | sweeps | time [s] | max error |",
            "|---|---:|---:|---:|---:|",
            *fipy_rows,
            "",
            "poromech candidates (error; grids alone at tight tolerances; best time):",
            "",
            "| target | settings | time [s] | max error | grids alone | meets |",
            "|---|---|---:|---:|---:|:---:|",
        ]
        for target in TARGETS:
            for r in c["targets"][target]["measured"]:
                lines.append(
                    f"| {target:g} | {r.label} | {r.seconds:.3f} | {r.max_error:.1e} "
                    f"| {r.spatial_error:.1e} | {'yes' if r.meets(target) else 'no'} |"
                )
        lines += ["", f"![work-precision, {case.title}]({case.plot})", ""]
        e6 = c["targets"][1e-6]
        p6 = e6["chosen"]
        cells = [
            f"{ratio(e6[k], p6):.0f}{'' if e6[k] is None or e6[k].measured else ' (extrap.)'}"
            for k in ("rk45", "dense", "fipy")
        ]
        summary.append(f"| {case.title} | {_time(p6)} | " + " | ".join(cells) + " |")
        g6 = e6["engine"]
        versus = [
            f"{ratio(r, g6):.0f}{'' if r is None or r.measured else ' (extrap.)'}"
            for r in (p6, e6["dense"], e6["rk45"], e6["fipy"])
        ]
        met = "" if g6.meets(1e-6) else f" (missed: {g6.max_error:.1e})"
        against_engine.append(f"| {case.title} | {_time(g6)}{met} | " + " | ".join(versus) + " |")
    cons = results["cases"][0]
    c4 = cons["targets"][1e-4]["chosen"]
    summary += [
        "",
        (
            f"poromech's consolidation run at 1e-4: {c4.seconds * 1e3:.0f} ms "
            f"({c4.label}); target <= {TARGET_TIME_1E4 * 1e3:.0f} ms: "
            f"{'met' if c4.seconds <= TARGET_TIME_1E4 else 'not met'} (see also Floor)."
        )
        if c4 is not None
        else "poromech's consolidation run at 1e-4: no candidate met the target.",
        "",
    ]
    summary += [*against_engine, ""]
    head = lines[: lines.index("### " + results["cases"][0]["case"].title)]
    rest = lines[len(head) :]
    return "\n".join(head + summary + rest) + "\n"


def report_floor(results: dict) -> str:
    """The Floor section: poromech's time as a multiple of the least work."""
    lines = [
        "## Floor",
        "",
        "Written by `python benchmarks/bench_contenders.py --write`. The least work of a",
        "run at each target, for poromech's chosen settings (the Contenders tables): the",
        "integrator's own counts (residual evaluations, LU factorisations, and one linear",
        "solve per residual evaluation as in scipy's BDF Newton iteration) times the cost of",
        "each operation alone, timed in a loop on the state at t = 0.01 T_pe. *Sparse floor*:",
        "the residuals, SuperLU's factorisations (`splu`) and solves, as poromech uses them.",
        "*Banded floor*: the same residuals, with LAPACK's tridiagonal `gttrf`/`gttrs` of the",
        "matrix's tridiagonal part in place of SuperLU (the least a direct solver can do; the",
        "few dense edge columns and the edge row would add O(N) work). The analytic Jacobians",
        "are not in the floors; their time at the same counts is a column of its own. What",
        "the floors leave out is the Jacobians, step control, error estimation, the BDF",
        "history and the Python between the operations. poromech's time here is measured",
        f"again (best of {REPEAT}) right after the operations, so that both see the same load.",
        "",
        "| problem | target | poromech [s] | steps | residuals | LU | Jacobians | Jacobians [s]"
        " | sparse floor [s] | banded floor [s] | x sparse floor | x banded floor |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for c in results["cases"]:
        for target in TARGETS:
            e = c["targets"][target]
            f, r = e.get("floor"), e["chosen"]
            if f is not None and r is not None:
                r = replace(r, seconds=f["seconds"])
            if f is None or r is None:
                lines.append(f"| {c['case'].title} | {target:g} | - | | | | | | | | | |")
                continue
            k = {key: sum(g["counts"][key] for g in f["grids"]) for key in f["grids"][0]["counts"]}
            lines.append(
                f"| {c['case'].title} | {target:g} | {r.seconds:.3f} | {k['steps']} | {k['nfev']} "
                f"| {k['nlu']} | {k['njev']} | {f['jacobians']:.3f} | {f['sparse']:.3f} "
                f"| {f['banded']:.3f} "
                f"| {r.seconds / f['sparse']:.1f} | {r.seconds / f['banded']:.1f} |"
            )
    cons = results["cases"][0]
    e4 = cons["targets"][1e-4]
    if e4.get("floor") is not None and e4["chosen"] is not None:
        f, r = e4["floor"], replace(e4["chosen"], seconds=e4["floor"]["seconds"])
        lines += [
            "",
            f"Cost of the operations alone, {cons['case'].title}, 1e-4 settings "
            f"({r.label}), per call [us]:",
            "",
            "| cells | residual | Jacobian | splu | SuperLU solve | gttrf | gttrs |",
            "|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for g in f["grids"]:
            c = g["costs"]
            lines.append(
                f"| {g['cells']} | {1e6 * c['rhs']:.0f} | {1e6 * c['jac']:.0f} "
                f"| {1e6 * c['splu']:.0f} | {1e6 * c['solve']:.0f} | {1e6 * c['gttrf']:.1f} "
                f"| {1e6 * c['gttrs']:.1f} |"
            )
        met_floor = r.seconds <= 5.0 * f["banded"]
        met_time = r.seconds <= TARGET_TIME_1E4
        lines += [
            "",
            f"Targets for this run: <= {TARGET_TIME_1E4 * 1e3:.0f} ms: "
            f"{'met' if met_time else 'not met'} ({r.seconds * 1e3:.0f} ms); within 5x of the "
            f"(banded) floor: {'met' if met_floor else 'not met'} "
            f"({r.seconds / f['banded']:.1f}x; {r.seconds / f['sparse']:.1f}x the sparse floor). "
            f"The residual evaluations alone take {f['residuals'] * 1e3:.0f} ms of it, the "
            f"Jacobians {f['jacobians'] * 1e3:.0f} ms.",
        ]
    if cons.get("profile") is not None:
        parts, seconds = cons["profile"]
        lines += [
            "",
            f"**Profile** (cProfile, same run, {seconds:.2f} s per run under the profiler),",
            "share of the run time:",
            "",
            "| part | share |",
            "|---|---:|",
        ]
        lines += [f"| {label.strip()} | {100 * share:.0f} % |" for label, share in parts]
    return "\n".join(lines) + "\n"


def _fipy_version() -> str:
    try:
        import fipy

        return f"{fipy.__version__}"
    except ImportError:
        return "(not installed)"


# ---------------------------------------------------------------- plots

MARKERS = {
    "engine": ("*", "tab:purple"),
    "defaults": ("s", "tab:gray"),
    "poromech": ("o", "tab:blue"),
    "rk45": ("^", "tab:red"),
    "dense": ("D", "tab:orange"),
    "fipy": ("v", "tab:green"),
}


def plot_case(c: dict, path: Path) -> None:
    """Work-precision diagram: max error in delta(t) against wall time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.6, 4.4), dpi=90)
    seen = set()

    def point(key, r, target=None):
        if r is None:
            return
        error = r.max_error if r.measured else target
        if error is None or not math.isfinite(error):
            return
        marker, color = MARKERS[key]
        label = CONTENDER_NAMES[key] if key not in seen else None
        seen.add(key)
        face = color if r.measured else "none"
        ax.loglog(r.seconds, error, marker, color=color, mfc=face, ms=7, label=label)

    fr = [r for r in c["fipy_runs"] if math.isfinite(r.max_error)]
    if fr:
        ax.loglog([r.seconds for r in fr], [r.max_error for r in fr], "-", color="tab:green", lw=1)
        for r in fr:
            point("fipy", r)
    point("defaults", c["defaults"])
    for target in TARGETS:
        e = c["targets"][target]
        for r in e["measured"]:
            if r.reached_all:
                ax.loglog(r.seconds, r.max_error, ".", color="tab:blue", alpha=0.35)
        point("poromech", e["chosen"])
        point("engine", e["engine"])
        point("rk45", e["rk45"], target)
        point("dense", e["dense"], target)
        if e["fipy"] is not None and not e["fipy"].measured:
            point("fipy", e["fipy"], target)
        ax.axhline(target, color="k", lw=0.6, ls=":")
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("max relative error in delta(t)")
    ax.set_title(c["case"].title, fontsize=10)
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    ax.text(
        1.02,
        0.02,
        "open markers: time extrapolated\n(drawn at the target)\n"
        "small dots: poromech candidates\ndotted: the targets",
        transform=ax.transAxes,
        ha="left",
        va="bottom",
        fontsize=7,
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# ---------------------------------------------------------------- main


def print_summary(results: dict) -> None:
    for c in results["cases"]:
        print(f"== {c['case'].title}")
        d = c["defaults"]
        print(f"  defaults: {d.seconds:.3f} s, max error {d.max_error:.1e}")
        for target in TARGETS:
            e = c["targets"][target]
            for key in ("poromech", "rk45", "dense", "fipy"):
                r = e["chosen"] if key == "poromech" else e[key]
                if r is None:
                    print(f"  {target:g} {key:<9} -")
                    continue
                flag = "" if r.measured else " (extrapolated)"
                print(
                    f"  {target:g} {key:<9} {r.seconds:9.3f} s{flag}  err {r.max_error:.1e}  "
                    f"{r.label}"
                )
    print(f"load average: {_common.load_average():.1f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="update the README and plots")
    parser.add_argument("--quick", action="store_true", help="tiny grids (a smoke test)")
    args = parser.parse_args(argv)
    results = run(quick=args.quick)
    print_summary(results)
    if args.write:
        _common.write_section(report(results), "Contenders")
        _common.write_section(report_floor(results), "Floor")
        for c in results["cases"]:
            plot_case(c, HERE / c["case"].plot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The finite volumes' time integration (paper Secs. IV.B, V.B, App. C): :func:`integrate`.

The method (:func:`~poromech.finite_volume.semi_discretize`) turns a model and a problem
into a stiff system of ODEs, integrated here by the method of lines with scipy's
variable-order, variable-step BDF method and the system's analytic sparse Jacobian, so
that the cost of a step grows linearly with the number of cells. Step sizes are chosen by
error control alone: the jump of the boundary values at t = 0+ is taken in steps that
start tiny and grow with the sqrt(t) boundary layers, with no tuning by the caller. The
run is restarted at every corner of the loading's histories (and at each segment of a
protocol), never across one; the shared step loop (:mod:`poromech.solving.stepping`)
records the outputs, checks every recorded state and locates failures.
"""

from __future__ import annotations

import numpy as np

from poromech.finite_volume.restart import is_grid_solution, solid_volume, state_of
from poromech.finite_volume.system import System, default_grid, semi_discretize
from poromech.problems import Protocol
from poromech.solving.checks import SOLID_TOL, StateCheckError, check_state
from poromech.solving.driver import drive, steps
from poromech.solving.options import (
    DEFAULT_CELLS,
    DEFAULT_GRADING,
    FINITE_VOLUME,
    finite_volume_tolerances,
)
from poromech.solving.record import FACE_NAMES, FIELD_NAMES, make_solution
from poromech.solving.stepping import Failure, LawNotFinite, ModelRaised, guarded

__all__ = ["FiniteVolumes", "integrate"]


#: A steady porosity below this fraction of phi0 is near a limit (the compressive limit,
#: q_max, dp_max: docs/limits.md), where the finite volumes converge at first order.
NEAR_LIMIT = 0.01


def near_limit(model, problem) -> str | None:
    """Where the steady state of a constant loading lies near a limit, in words (else
    None): its porosity somewhere below :data:`NEAR_LIMIT` of phi0."""
    from poromech.steady import steady_state

    try:
        steady = steady_state(model, problem)
    except Exception:  # no steady state (a history, a protocol, past a limit), or a law's
        return None  # own trouble: the run stands as it is, without this check
    phi = float(np.min(steady.fields.phi))
    if phi >= NEAR_LIMIT * model.phi0:
        return None
    return (
        f"the steady porosity falls to {phi:.2g} ({phi / model.phi0:.2%} of phi0), near a "
        "limit of the model"
    )


class FiniteVolumes:
    """The finite volumes as a method of :func:`poromech.solve`
    (:class:`poromech.solving.contract.Method`).

    Near a limit of the model (:func:`near_limit`) they converge at first order in the
    cells: there a run is repeated on half its cells, and an
    :class:`~poromech.solving.accuracy.AccuracyWarning` states the difference, which
    estimates the run's error at first order (measured at 0.999 dp_max, nonlinear-kKC,
    phi0 = 0.5: estimated 6.6e-3 and 3.5e-3 on 100 and 200 cells, true 7.2e-3 and
    3.7e-3; tests/project/test_findings.py)."""

    name = FINITE_VOLUME

    def run(self, model, problem, t_end, t_eval, options, initial, progress):
        solution = integrate(model, problem, t_end, t_eval, options, initial, progress)
        near = near_limit(model, problem) if solution.success and initial is None else None
        if near is not None:
            _warn_first_order(solution, near, model, problem, t_end, t_eval, options)
        return solution

    def state(self, solution, row: int = -1):
        return state_of(solution, row)

    def solid_volume(self, solution):
        return solid_volume(solution)

    def owns(self, solution) -> bool:
        return is_grid_solution(solution)


def integrate(model, problem, t_end, t_eval, options, initial=None, progress=False):
    """Integrate ``problem`` on the moving grid; arguments as the contract's ``run``
    (:mod:`poromech.solving.contract`): ``options`` holds cells, grading, relax, rtol
    and atol (None: the defaults, scaled by the solid fraction:
    :func:`~poromech.solving.options.finite_volume_tolerances`)."""
    cells = DEFAULT_CELLS if options.cells is None else options.cells
    grading = DEFAULT_GRADING if options.grading is None else options.grading
    relax = options.relax
    rtol, atol = finite_volume_tolerances(model.phi0, options.rtol, options.atol)
    cuts = sorted({t for t in problem.breakpoints if 0.0 < t < t_end})
    spans = list(zip([0.0, *cuts], [*cuts, t_end], strict=True))
    plan = problem.plan() if isinstance(problem, Protocol) else None
    first = problem
    if plan is not None:  # from rest (or the initial state): no load, the edge where it is
        first = plan.problem(*spans[0], 0.0, 0.0 if initial is None else float(initial.delta))
    grid = default_grid(model, problem, cells, grading, relax)
    system = semi_discretize(model, first, grid, initial=initial)
    # the solid volume: to round-off under load control, to the tolerance under displacement
    displaced = isinstance(problem, Protocol) or problem.control == "displacement"
    record = _Recorder(system, problem, max(SOLID_TOL, 100 * rtol) if displaced else SOLID_TOL)
    from scipy.integrate import BDF  # here, not at import: scipy.integrate is slow to import

    def march(bar):
        if t_eval is None or t_eval[0] == 0.0:  # the start, as the first span's system sees it
            record.system = system if plan is not None else system.restrict(*spans[0])
            record.add(0.0, system.y0)
        y, piece = system.y0, system
        for t0, t1 in spans:  # restarted at every corner of the histories, never across one
            if plan is None:
                piece = system.restrict(t0, t1)
            elif t0 > 0.0:  # the next segment, from the state reached
                row = piece.fields(t0, y)
                piece = system.with_problem(plan.problem(t0, t1, row["load"], row["delta"]))
            record.system = piece
            record.start(None)
            _check_start(piece, t0, y)
            integrator = BDF(
                guarded(piece.fun),
                t0,
                y,
                t1,
                rtol=rtol,
                atol=atol * system.scale,
                jac=guarded(piece.jac),
            )
            record.start(integrator)
            for _ in steps(integrator, piece, record, t_eval, t_end, bar):
                pass
            y = integrator.y

    return drive(march, record, t_end, progress)


def _warn_first_order(solution, near, model, problem, t_end, t_eval, options) -> None:
    """The AccuracyWarning of a run near a limit, with its error estimated from a run on
    half its cells (first order: the error is about their difference)."""
    import dataclasses
    import warnings

    from poromech.solving.accuracy import AccuracyWarning
    from poromech.solving.stepping import SolverError

    cells = DEFAULT_CELLS if options.cells is None else options.cells
    half = max(cells // 2, 3)
    try:
        with warnings.catch_warnings():  # (the check run's own warnings are not the run's)
            warnings.simplefilter("ignore")
            coarse = integrate(
                model, problem, t_end, solution.t, dataclasses.replace(options, cells=half)
            )
    except SolverError as exc:  # the coarser grid failed: no estimate, the run stands
        estimate = f"not estimated (a run on {half} cells failed at t = {exc.t:.4g})"
    else:
        n = min(coarse.t.size, solution.t.size)
        scale = max(float(np.max(np.abs(solution.delta))), 1e-300)
        error = float(np.max(np.abs(solution.delta[:n] - coarse.delta[:n]))) / scale
        estimate = f"{error:.1e} of its largest value (its difference from a run on {half})"
    warnings.warn(
        f"finite volumes: {near}, where they converge at first order in the cells: the "
        f"estimated error of delta on {cells} cells is {estimate}; docs/limits.md. The "
        "engine (method='engine') estimates its own error and is exact at steady state; "
        "twice the cells halve this one.",
        AccuracyWarning,
        stacklevel=4,
    )


def _check_start(system: System, t0: float, y: np.ndarray) -> None:
    """The rates at the start of a span are finite, or the run fails there, located and
    explained (a switch of a protocol no porosity at the piston can follow, a law raising)."""
    try:
        f0 = guarded(system.fun)(t0, y)
    except ModelRaised as exc:
        inner = exc.exc
        raise Failure(
            f"evaluating the model raised {type(inner).__name__}: {inner}", t0, "model"
        ) from inner
    if not np.all(np.isfinite(f0)):
        found = system.explain(t0, y)
        cause, kind = (
            found
            if found is not None
            else ("the rates of the state are not finite at the start of this span", "integration")
        )
        raise Failure(cause + " (at the start of a span of the loading)", t0, kind)


class _Recorder:
    """Collects the output times and the fields of the states there."""

    def __init__(self, system: System, problem, solid_tol: float = SOLID_TOL):
        self.system = system
        self.problem = problem
        self.solid_tol = solid_tol
        self.counts = np.zeros(3, dtype=int)  # nfev, njev, nlu of the integrators done
        self.integrator = None  # the current span's
        self.times: list[float] = []
        self.rows: list[dict[str, np.ndarray | float]] = []

    def add(self, t: float, y: np.ndarray) -> None:
        """Record the fields at t, after checking them: no result is returned unchecked."""
        try:
            row = self.system.fields(t, y)
            check_state(self.system.model, self.system.problem, row, t, self.solid_tol)
        except StateCheckError as exc:
            raise Failure(exc.cause, t, exc.kind) from None
        except LawNotFinite as exc:
            raise Failure(str(exc), t, "model") from None
        self.times.append(t)
        self.rows.append(row)

    def step(self, integrator, t_eval) -> None:
        """Record the outputs of the step just taken: all steps, or the t_eval inside it."""
        t_old, t_new = integrator.t_old, integrator.t
        if t_eval is None:
            self.add(t_new, integrator.y)
            return
        inside = t_eval[(t_eval > t_old) & (t_eval <= t_new)]
        if inside.size:
            dense = integrator.dense_output()
            for t in inside:
                self.add(float(t), dense(t) if t < t_new else integrator.y)

    def until(self, t_eval, t_old: float, t_fail: float, dense) -> None:
        """Record the outputs of a failing step that come before the failure (dense output)."""
        if t_eval is not None:
            for t in t_eval[(t_eval > t_old) & (t_eval < t_fail)]:
                self.add(float(t), dense(t))

    def start(self, integrator) -> None:
        """The integrator of the next span (None before it is made): the work of the one
        before it is added to the counts."""
        done = self.integrator
        if done is not None:
            self.counts += (done.nfev, done.njev, done.nlu)
        self.integrator = integrator

    @property
    def reached(self) -> float:
        """The time the run has reached: the current integrator's."""
        if self.integrator is not None:
            return float(self.integrator.t)
        return self.times[-1] if self.times else 0.0

    def flush(self) -> None:
        """The fields are made (and checked) as the states are recorded: nothing pending."""

    def solution(self, message: str, success: bool):
        integrator = self.integrator
        keys = FIELD_NAMES + FACE_NAMES
        n = self.system.grid.cells
        data = {k: np.array([row[k] for row in self.rows]) for k in keys} if self.rows else None
        return make_solution(
            self.system.model,
            self.problem,
            self.times,
            data,
            nodes=n + 2,
            faces=n + 1,
            success=success,
            message=message,
            nfev=int(self.counts[0] + (integrator.nfev if integrator else 0)),
            njev=int(self.counts[1] + (integrator.njev if integrator else 0)),
            nlu=int(self.counts[2] + (integrator.nlu if integrator else 0)),
            method=FINITE_VOLUME,
        )

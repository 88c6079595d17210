"""The driver: ``solve(...) -> Solution`` (paper Secs. IV.B, V.B).

``solve`` runs one of two methods. The default is the engine (``method="engine"``,
:mod:`poromech.engine`), to the accuracy ``tol`` with an error estimate
(:mod:`poromech.solving.accuracy`). The paper's finite volumes (``method="finite-volume"``, the
default when ``cells``, ``grading`` or ``relax`` is given) are integrated here: the method
(:func:`poromech.finite_volume.semi_discretize`) turns a model and a problem into a stiff
system of ODEs, integrated by the method of lines with scipy's variable-order,
variable-step BDF method and the system's analytic sparse Jacobian, so that the cost of a
step grows linearly with the number of cells. Step sizes are chosen by error control
alone: the jump of the boundary values at t = 0+ is taken in steps that start tiny and
grow with the sqrt(t) boundary layers, with no tuning by the caller. The driver also
collects the output times, shows progress, and turns a failure into a
:class:`SolverError` that says what happened, when, and keeps what was computed.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from poromech import _validate, units
from poromech.finite_volume import (
    State,
    System,
    default_grid,
    semi_discretize,
)
from poromech.models import Model
from poromech.problems import Consolidation, FluidDriven
from poromech.problems.histories import Sine
from poromech.problems.protocols import Protocol, RampTo
from poromech.results import Solution
from poromech.solving import accuracy
from poromech.solving.checks import SOLID_TOL, StateCheckError, check_continuous, check_state
from poromech.solving.options import (
    DEFAULT_ATOL,
    DEFAULT_CELLS,
    DEFAULT_GRADING,
    DEFAULT_RTOL,
    ENGINE,
    FINITE_VOLUME,
    check_geometry,
    resolve,
)
from poromech.solving.record import make_solution
from poromech.solving.stepping import (
    Failure,
    LawNotFinite,
    ModelRaised,
    SolverError,
    guarded,
    progress_bar,
    step,
)

__all__ = [
    "DEFAULT_ATOL",
    "DEFAULT_RTOL",
    "SolverError",
    "State",
    "method_options",
    "sensitivities",
    "solve",
]


def _register_methods() -> None:
    """What each method adds to its solutions (final_state, solid_volume), for the results
    (which know no method)."""
    from poromech.engine import restart as engine_restart
    from poromech.finite_volume import restart as grid_restart
    from poromech.results import register

    register(
        ENGINE,
        state=engine_restart.state_of,
        solid_volume=engine_restart.solid_volume,
        owns=engine_restart.is_engine_solution,
    )
    register(
        FINITE_VOLUME,
        state=grid_restart.state_of,
        solid_volume=grid_restart.solid_volume,
        owns=grid_restart.is_grid_solution,
    )


_register_methods()

#: The most output times solve records (checked before anything is allocated).
MAX_OUTPUT_TIMES = 100_000
Method = Literal["engine", "finite-volume"]


def solve(
    model: Model,
    problem: Consolidation | FluidDriven,
    t_end: float,
    t_eval: Sequence[float] | np.ndarray | None = None,
    *,
    cells: int | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    grading: float | None = None,
    relax: float | None = None,
    initial: State | None = None,
    progress: bool = False,
    method: Method | None = None,
    nodes: int | None = None,
    tol: float | None = None,
    compiled: bool | None = None,
) -> Solution:
    """Solve the time-dependent problem on the moving grid (paper Sec. IV.B, V.B, App. C).

    Parameters
    ----------
    model : Model
        Any model; under linear kinematics the linear model (Eq. 43a) is solved
        numerically on the fixed domain.
    problem : Consolidation or FluidDriven
        Loads may be constants (step loads at t = 0+) or functions of t.
    t_end : float or Quantity
        Final time [s] (t/T_pe with the default material), > 0; a pint
        Quantity or a string with units ("10 min") is converted.
    t_eval : array_like, optional
        Output times in [0, t_end], increasing. Default: every step taken (to a
        tolerance: the steps of the first run, at which the others are recorded).
    cells : int, optional
        Number of finite-volume cells (default 500); implies
        ``method="finite-volume"``.
    rtol, atol : float, optional
        Relative and absolute tolerance of the time integration; ``atol`` is
        in units of porosity (and of L for delta). Default: 1e-6 and 1e-8.
        Settings for experts: with the engine, ``tol`` chooses them.
    grading : float, optional
        Strength of the initial clustering of cells toward the drained edges (see
        :class:`~poromech.finite_volume.Grid`; default 6); 0 gives equal cells.
        Implies ``method="finite-volume"``, as does ``relax``.
    relax : float, optional
        Time over which the clustering relaxes toward equal cells, in drainage
        times (T_pe, or 4 T_pe when only the piston drains); ``inf`` keeps it.
        Default: 0.01 under load control, 0.1 when the piston is driven
        (displacement control, or a protocol that starts under it; see
        :func:`~poromech.finite_volume.default_grid`).
    initial : State, optional
        Start from this state instead of the relaxed one (phi = phi0, delta = 0).
    progress : bool
        Show a progress bar on the terminal.
    method : {"engine", "finite-volume"}, optional
        "engine" (the default of every entry point, :mod:`poromech.solving.options`):
        :mod:`poromech.engine` (Chebyshev collocation in the material coordinate, Radau
        IIA, similarity start), to the accuracy ``tol``; ``atol`` is in units of J there, and its
        solutions have no cells (``x_faces`` is (nt, 0)). "finite-volume": the
        paper's moving grid, the default when ``cells``, ``grading`` or ``relax`` is
        given. Either starts from an ``initial`` State of either
        (:mod:`poromech.engine.restart`).
    nodes : int, optional
        For the engine: the number N of Chebyshev intervals.
        Default: the fewest that resolve the starting profile to ``rtol``.
    tol : float, optional
        For the engine: the accuracy asked of delta(t), q, the pressure
        drop and the load, relative, from t = 1e-3 T_pe on (:mod:`poromech.solving.accuracy`).
        The engine chooses ``rtol``, ``atol`` and ``nodes`` to meet it, checks the run
        against a tighter one, and tightens until the estimate is within ``tol``; the
        estimate is ``Solution.error``. Default 1e-6 when none of ``rtol``, ``atol`` and
        ``nodes`` is given (which are the alternative: no estimate is made then).
    compiled : bool, optional
        For the engine: evaluate the shipped laws and whole intervals between outputs by
        compiled code (numba; :mod:`poromech.engine.kernels`), the same results to
        rounding. Default: True where numba is installed, unless the environment variable
        ``POROMECH_KERNELS`` is ``"0"``. Resolved once per call: the same call gives the
        same bits every time.

    Returns
    -------
    Solution

    Raises
    ------
    ValueError
        For bad arguments, or loads past the model's limits at t = 0.
    AccuracyWarning
        (a warning) If ``tol`` was not met after the last tightening.
    SolverError
        If the porosity would leave (0, 1), a time-dependent load passes the
        model's limits, a law raises, or the integration fails; ``.kind`` says
        which, ``.t`` when, and ``.partial`` holds what was computed until then.
    """
    options = resolve(
        method,
        cells=cells,
        grading=grading,
        relax=relax,
        rtol=rtol,
        atol=atol,
        nodes=nodes,
        tol=tol,
        compiled=compiled,
    )
    method, tol = options.method, options.tol
    check_geometry(problem, method)
    if initial is not None and not isinstance(initial, State):  # (either method)
        raise ValueError(
            f"initial must be a poromech.State (e.g. solution.final_state), got "
            f"{type(initial).__name__}"
        )
    cells = DEFAULT_CELLS if cells is None else cells
    grading = DEFAULT_GRADING if grading is None else grading
    t_end, t_eval, rtol, atol = _arguments(
        t_end,
        t_eval,
        DEFAULT_RTOL if rtol is None else rtol,
        DEFAULT_ATOL if atol is None else atol,
    )
    _check_reachable(model, problem, t_end)
    kernels = options.use_compiled()
    if method == ENGINE and tol is not None:
        from poromech.engine.start import NODE_CHOICES

        def run(times, rtol, atol, nodes, role):
            bar = f"{role} (rtol {rtol:.2g})" if progress else False
            return _solve_engine(
                model, problem, t_end, times, nodes, rtol, atol, initial, bar, kernels
            )

        return accuracy.solve_to_tolerance(
            run, NODE_CHOICES, t_eval, tol, model.material.T_pe, problem.breakpoints
        )
    if method == ENGINE:
        return _solve_engine(
            model, problem, t_end, t_eval, nodes, rtol, atol, initial, progress, kernels
        )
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

    bar = progress_bar(t_end) if progress else None
    y = system.y0
    integrator = None
    piece = system
    try:
        if t_eval is None or t_eval[0] == 0.0:  # the start, as the first span's system sees it
            record.system = system if plan is not None else system.restrict(*spans[0])
            record.add(0.0, system.y0)
        for t0, t1 in spans:  # restarted at every corner of the histories, never across one
            if plan is None:
                piece = system.restrict(t0, t1)
            elif t0 > 0.0:  # the next segment, from the state reached
                row = piece.fields(t0, y)
                piece = system.with_problem(plan.problem(t0, t1, row["load"], row["delta"]))
            record.system = piece
            record.count(integrator)
            integrator = None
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
            stall = _Stall(t0, t_end)
            while integrator.status == "running":
                step(integrator, piece, record, t_eval)
                stall.check(integrator, piece)
                if bar is not None:
                    bar.update(integrator.t - bar.n)
            y = integrator.y
    except Failure as exc:
        partial = record.solution(integrator, "failed: " + exc.cause, success=False)
        raise SolverError(exc.cause, exc.t, partial, exc.kind) from exc.__cause__
    except KeyboardInterrupt as exc:  # Ctrl-C: what was computed goes with the interrupt
        exc.partial = record.solution(integrator, "interrupted", success=False)
        when = 0.0 if integrator is None else integrator.t
        exc.add_note(f"solve interrupted at t = {when:.6g}")
        raise
    finally:
        if bar is not None:
            bar.close()
    return record.solution(integrator, "the integration reached t_end", success=True)


#: A run has stalled when STALL_STEPS steps advance it by less than STALL_FRACTION of t_end.
STALL_STEPS = 2000
STALL_FRACTION = 1e-9


class _Stall:
    """Stops an integration that crawls (steps ever smaller, far from any limit scipy checks)."""

    def __init__(self, t0: float, t_end: float):
        self.count, self.since, self.t_end = 0, t0, t_end

    def check(self, integrator, system) -> None:
        self.count += 1
        if self.count < STALL_STEPS:
            return
        t = integrator.t
        if t - self.since < STALL_FRACTION * self.t_end:
            found = system.explain(t, integrator.y)
            why = f"; {found[0]}" if found is not None else ""
            raise Failure(
                f"the integration stalled: {STALL_STEPS} steps advanced it by only "
                f"{t - self.since:.3g} s (last step {integrator.step_size:.3g} s){why}",
                t,
                "integration" if found is None else found[1],
            )
        self.count, self.since = 0, t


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


def _check_reachable(model: Model, problem, t_end: float) -> None:
    """An imposed displacement past what the model can hold at all: a ValueError before any
    work (checked at the corners of its history and at t_end, and at a protocol's targets)."""
    from poromech.steady import displacement_range

    if isinstance(problem, Protocol):
        values = [
            (s.value, "a RampTo target")
            for s in problem.segments
            if isinstance(s, RampTo) and s.control == "displacement"
        ]
    elif getattr(problem, "control", "load") == "displacement":
        history = problem.displacement
        times = [0.0, *(t for t in problem.breakpoints if t <= t_end), t_end]
        values = [(_validate.evaluate("displacement", history, t), f"t = {t:g} s") for t in times]
        if isinstance(history, Sine):
            values += [(history.mean + s * abs(history.amplitude), "its extremes") for s in (-1, 1)]
    else:
        return
    lo, hi = displacement_range(model)
    for value, where in values:
        if not lo <= value < hi:
            raise ValueError(
                f"displacement = {value:g} m ({where}) lies past what model {model.name!r} can "
                f"hold: the pores close at {hi:.6g} m, and the stress leaves its stable branch "
                f"below {lo:.6g} m (valid range: [{lo:.6g}, {hi:.6g}) m)"
            )


def method_options(method=None, **given) -> tuple[str, float | None]:
    """The method :func:`solve` runs for these options, and the engine's accuracy ``tol``
    (None for the finite volumes, or for the engine's expert settings): the rules of
    :func:`poromech.solving.options.resolve`, which this calls."""
    options = resolve(method, **given)
    return options.method, options.tol


def _arguments(t_end, t_eval, rtol, atol):
    """t_end and t_eval checked and in SI (a ValueError naming the bad one); rtol and atol
    as floats (checked by :func:`~poromech.solving.options.resolve`)."""
    t_end = _validate.positive("t_end", units.to_si("t_end", t_end))
    if t_eval is not None:
        t_eval = units.to_si("t_eval", t_eval)
    rtol, atol = float(rtol), float(atol)  # (checked by resolve)
    if t_eval is not None:
        t_eval = np.atleast_1d(np.asarray(_validate.finite("t_eval", t_eval), dtype=float))
        if t_eval.size == 0:
            raise ValueError("t_eval must hold at least one output time (or be None)")
        if t_eval.size > MAX_OUTPUT_TIMES:
            raise ValueError(
                f"t_eval holds {t_eval.size} times; at most {MAX_OUTPUT_TIMES} are recorded "
                f"(valid range: [1, {MAX_OUTPUT_TIMES}])"
            )
        if t_eval.ndim != 1 or not (t_eval[1:] > t_eval[:-1]).all():
            raise ValueError("t_eval must be a 1-D array of strictly increasing times")
        if t_eval[0] < 0 or t_eval[-1] > t_end:
            raise ValueError(
                f"t_eval must lie within [0, t_end] = [0, {t_end:g}], "
                f"got [{t_eval[0]:g}, {t_eval[-1]:g}]"
            )
    return t_end, t_eval, rtol, atol


def sensitivities(
    model: Model,
    problem: Consolidation | FluidDriven,
    t_end: float,
    t_eval,
    variants,
    *,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    nodes: int | None = None,
):
    """The engine's solution with the derivatives of its series to some parameters.

    Arguments as :func:`solve` with the engine; ``variants`` is a
    :class:`poromech.engine.sensitivity.Variants`, the model's neighbours in each
    parameter. The derivatives come from the forward sensitivity equations integrated with
    the state (:mod:`poromech.engine.sensitivity`).

    Returns
    -------
    (Solution, dict)
        The solution, and for each of delta, load, flux and pressure_drop an array
        (parameters, output times) of its derivatives. A SolverError carries those of
        the outputs before the failure as ``.slopes``.
    """
    resolve(ENGINE, rtol=rtol, atol=atol, nodes=nodes)
    t_end, t_eval, rtol, atol = _arguments(t_end, t_eval, rtol, atol)
    _check_reachable(model, problem, t_end)
    return _solve_engine(
        model, problem, t_end, t_eval, nodes, rtol, atol, None, False, False, variants
    )


def _solve_engine(
    model, problem, t_end, t_eval, nodes, rtol, atol, initial, progress, compiled, variants=None
):
    from poromech.engine.driver import solve_lagrangian

    if not isinstance(problem, Protocol) and problem.control == "displacement":
        # (the run's clock starts at 0 whatever the state's time: so do the histories)
        check_continuous(model, problem, 0.0 if initial is None else float(initial.delta), 0.0)
    return solve_lagrangian(
        model,
        problem,
        t_end,
        t_eval,
        nodes=nodes,
        rtol=rtol,
        atol=atol,
        progress=progress,
        variants=variants,
        initial=initial,
        compiled=compiled,
    )


class _Recorder:
    """Collects the output times and the fields of the states there."""

    def __init__(self, system: System, problem, solid_tol: float = SOLID_TOL):
        self.system = system
        self.problem = problem
        self.solid_tol = solid_tol
        self.counts = np.zeros(3, dtype=int)  # nfev, njev, nlu of the integrators done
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

    def count(self, integrator) -> None:
        """Add the evaluations of an integrator that is done."""
        if integrator is not None:
            self.counts += (integrator.nfev, integrator.njev, integrator.nlu)

    def solution(self, integrator, message: str, success: bool) -> Solution:
        keys = Solution.profile_names + Solution.series_names + Solution.face_names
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

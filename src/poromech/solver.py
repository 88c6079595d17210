"""The dispatch: ``solve(...) -> Solution`` (paper Secs. IV.B, V.B).

``solve`` checks its arguments, resolves the method and its options by the rules every
entry point shares (:func:`poromech.solving.options.resolve`) and runs the method through
the one table :data:`METHODS`, each entry a :class:`poromech.solving.contract.Method`:
the engine (``method="engine"``, the default: :mod:`poromech.engine.method`), to the
accuracy ``tol`` with an error estimate (:mod:`poromech.solving.accuracy`), and the paper's
finite volumes (``method="finite-volume"``, the default when ``cells``, ``grading`` or
``relax`` is given: :mod:`poromech.finite_volume.integrate`). A failure is a
:class:`SolverError` that says what happened, when, and keeps what was computed.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from poromech import _validate, units
from poromech.models import Model, check_model
from poromech.problems import RADIAL_PROBLEMS, Consolidation, FluidDriven, check_problem
from poromech.problems.cavity import CavityInjection, SphereConsolidation, UnconfinedCompression
from poromech.problems.filling import Filling
from poromech.problems.histories import Sine
from poromech.problems.protocols import Protocol, RampTo
from poromech.problems.swelling import FreeSwelling
from poromech.results import Solution, register
from poromech.solving.options import (
    DEFAULT_ATOL,
    DEFAULT_RTOL,
    ENGINE,
    FINITE_VOLUME,
    canonical,
    check_geometry,
    resolve,
)
from poromech.solving.state import State
from poromech.solving.stepping import SolverError

__all__ = [
    "DEFAULT_ATOL",
    "DEFAULT_RTOL",
    "SolverError",
    "State",
    "method_options",
    "sensitivities",
    "solve",
]


def _methods() -> dict:
    from poromech.engine.method import Engine
    from poromech.finite_volume.integrate import FiniteVolumes

    return {m.name: m for m in (Engine(), FiniteVolumes())}


#: The methods of :func:`solve` by name, each a :class:`poromech.solving.contract.Method`.
METHODS = _methods()
for _method in METHODS.values():  # what each adds to its solutions, for the results
    register(
        _method.name, state=_method.state, solid_volume=_method.solid_volume, owns=_method.owns
    )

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
    problem : Consolidation or FluidDriven or Protocol or Filling
        Loads may be constants (step loads at t = 0+) or functions of t. A
        :class:`~poromech.Filling` (a layer growing at a rate) runs on its own collocation
        of the growing layer (:mod:`poromech.engine.layer`), which takes ``nodes``
        (default 32), ``rtol`` and ``atol`` (default 1e-8 and 1e-10, the latter in units
        of the weight W L) and returns a :class:`~poromech.results.filling.FillingSolution`.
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
        Start from this state instead of the relaxed one (phi = phi0, delta = 0). A
        :class:`~poromech.Surcharge` under self-weight starts, without it, from the layer at
        rest under its weight (:func:`poromech.solving.state.state_at_rest`).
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
    # (the options of the time-dependent methods, which the own collocations refuse)
    refused = {"method": method, "cells": cells, "grading": grading, "relax": relax,
               "initial": initial, "tol": tol, "compiled": compiled}  # fmt: skip
    if isinstance(problem, RADIAL_PROBLEMS):
        fv = canonical(method) == FINITE_VOLUME
        if fv:  # (the second method: finite volumes of the radius, which take cells)
            refused = {**refused, "method": None, "cells": None, "nodes": nodes}
        _refuse(refused, _a(type(problem).__name__),
                "of the radius (poromech.engine.radial; or method='finite-volume' with cells)"
                if not fv else "(poromech.finite_volume.radial)")  # fmt: skip
        return _solve_radial(model, problem, t_end, t_eval, nodes=nodes, rtol=rtol, atol=atol,
                             cells=cells if fv else False)  # fmt: skip
    if isinstance(problem, Filling):
        _refuse(refused, "a Filling", "of the growing layer (poromech.engine.layer)")
        return _solve_filling(model, problem, t_end, t_eval, nodes=nodes, rtol=rtol, atol=atol,
                              progress=progress)  # fmt: skip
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
    check_model(model)
    check_problem(problem)
    check_geometry(problem, method)
    if initial is not None and not isinstance(initial, State):  # (either method)
        raise ValueError(
            f"initial must be a poromech.State (e.g. solution.final_state), got "
            f"{type(initial).__name__}"
        )
    if initial is None and getattr(problem, "at_rest", False) and problem.body_force is not None:
        # a settled layer (a Surcharge under self-weight): from rest under its weight, on
        # the engine's Chebyshev cells, or on cells much finer than the finite volumes'
        # (which read a state's cells as constant)
        from poromech.solving.state import REST_CELLS_FOR_CELLS, state_at_rest

        cells = None if method == ENGINE else REST_CELLS_FOR_CELLS
        initial = state_at_rest(model, problem.body_force, cells=cells)
    t_end, t_eval = _times(t_end, t_eval)
    _check_horizon(model, t_end)
    _check_corners(problem, t_end)
    _check_reachable(model, problem, t_end)
    return METHODS[method].run(model, problem, t_end, t_eval, options, initial, progress)


#: A Filling's default time tolerances: relative, and absolute in units of W L.
FILLING_RTOL, FILLING_ATOL = 1e-8, 1e-10
#: A radial body's: relative, and absolute in units of the displacements' size (|load| B/M,
#: or the linear pressure drop's B/M); with only rtol given, atol is RADIAL_ATOL_RATIO of it
#: (a loose rtol with the default atol spent its steps on digits it did not ask for).
RADIAL_RTOL, RADIAL_ATOL, RADIAL_ATOL_RATIO = 1e-8, 1e-10, 1e-2


def _a(name: str) -> str:
    """``name`` with its indefinite article."""
    return f"{'an' if name[0] in 'AEIOU' else 'a'} {name}"


def _refuse(refused: dict, what: str, where: str) -> None:
    """A ValueError naming the options given that a problem's own discretisation does not
    take (its collocation takes nodes, rtol and atol, ``method="engine"`` allowed; a radial
    body's finite volumes cells, rtol and atol)."""
    given = [name for name, value in refused.items() if value is not None]
    if refused["method"] == ENGINE:
        given.remove("method")
    if given:
        takes = "cells" if "nodes" in refused else "nodes"
        kind = "finite volumes" if takes == "cells" else "Chebyshev collocation"
        raise ValueError(
            f"{what} runs on its own {kind} {where}, which take{'s' if takes == 'nodes' else ''} "
            f"{takes}, rtol and atol; got {', '.join(given)}"
        )


def _solve_filling(model, problem, t_end, t_eval, *, nodes, rtol, atol, progress):
    """A :class:`~poromech.Filling` on its own collocation (:mod:`poromech.engine.layer`)."""
    check_model(model)
    from poromech.engine.layer import run_filling

    rtol = FILLING_RTOL if rtol is None else _validate.positive("rtol", rtol)
    atol = FILLING_ATOL if atol is None else _validate.positive("atol", atol)
    t_end, t_eval = _times(t_end, t_eval)
    return run_filling(model, problem, t_end, t_eval, nodes, rtol, atol, progress)


def _solve_radial(model, problem, t_end, t_eval, *, nodes, rtol, atol, cells=False):
    """A :class:`~poromech.SphereConsolidation`, an :class:`~poromech.UnconfinedCompression`
    or a :class:`~poromech.CavityInjection` at an imposed flux, on its collocation of the
    radius (:mod:`poromech.engine.radial`)."""
    name = type(problem).__name__
    if isinstance(problem, CavityInjection) and problem.imposed != "flux":
        raise ValueError(
            "a CavityInjection at an imposed pressure drop has its steady state "
            "(poromech.steady_state) and no transient yet: give its flux for pm.solve"
        )
    check_model(model)
    if not model.exact:
        raise ValueError(
            f"model {model.name!r} has linear kinematics: {_a(name)} in time takes a model with "
            "exact kinematics"
        )
    # (a ValueError naming a load past what the law carries at rest, before the run)
    from poromech.steady import radial as rest

    if isinstance(problem, SphereConsolidation):
        rest.isotropic_rest(model, problem.load)
    if isinstance(problem, FreeSwelling):
        if problem.isotropic:
            rest.isotropic_rest(model, problem.bath_pressure, "bath_pressure")
        else:
            rest.plane_rest(model, problem.bath_pressure)
    t_end, t_eval = _times(t_end, t_eval)
    if isinstance(problem, UnconfinedCompression):  # (at each corner of its history)
        for t in (t_end,) if problem.step else (*problem.breakpoints, t_end):
            value = problem.value(t)
            if problem.controlled == "load":
                if value != 0.0:
                    rest.disc_rest(model, load=value)
                continue
            try:
                rest.disc_rest(model, axial=problem.axial(t))
            except ValueError as exc:
                raise ValueError(
                    f"displacement = {value:g} m (thickness {problem.thickness:g} m) lies past "
                    f"what model {model.name!r} holds drained: {exc}"
                ) from None
    if atol is None:
        atol = RADIAL_ATOL if rtol is None else RADIAL_ATOL_RATIO * _validate.positive("rtol", rtol)
    rtol = RADIAL_RTOL if rtol is None else _validate.positive("rtol", rtol)
    atol = _validate.positive("atol", atol)
    if cells is not False:  # (the finite volumes, the second method)
        from poromech.finite_volume.radial import run_radial_fv

        if cells is not None and not (isinstance(cells, int | np.integer) and cells >= 4):
            raise ValueError(f"cells must be an integer >= 4, got {cells!r}")
        return run_radial_fv(model, problem, t_end, t_eval, cells=cells, rtol=rtol, atol=atol)
    from poromech.engine.radial import run_radial

    return run_radial(model, problem, t_end, t_eval, nodes=nodes, rtol=rtol, atol=atol)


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


#: The shortest run, in poroelastic times T_pe: the edge layers then are sqrt(t) thin, below
#: 1e-4 L, and neither method resolves them to its tolerance (measured: at 1e-9 T_pe the
#: deflection is 8-17 % off at the defaults, at 1e-12 T_pe wrong in sign or magnitude).
MIN_T_END = 1e-8


#: The most corners of the loads' histories a run takes within t_end: the integration
#: restarts at each (measured: about 3 ms a corner on the engine, a 10,001-point table
#: 27 s), so a longer table is refused, to be resampled, rather than run for minutes.
MAX_CORNERS = 10_000


def _check_corners(problem, t_end: float) -> None:
    corners = sum(1 for t in getattr(problem, "breakpoints", ()) if 0.0 < t < t_end)
    if corners > MAX_CORNERS:
        raise ValueError(
            f"the problem's load histories have {corners} corners before t_end (a table's "
            f"points), more than a run takes ({MAX_CORNERS}: the integration restarts at "
            "each); resample the table to fewer points (a few hundred describe most tests)"
        )


def _check_horizon(model: Model, t_end: float) -> None:
    """A run shorter than MIN_T_END T_pe is refused rather than answered wrongly."""
    shortest = MIN_T_END * model.material.T_pe
    if t_end < shortest:
        raise ValueError(
            f"t_end = {t_end:g} s is below {MIN_T_END:g} T_pe = {shortest:g} s, where the edge "
            "layers are thinner than the methods resolve (valid range: t_end >= "
            f"{shortest:g} s); the response so early is the similarity solution, delta "
            "growing as sqrt(t)"
        )


def _times(t_end, t_eval):
    """t_end and t_eval checked and in SI (a ValueError naming the bad one)."""
    t_end = _validate.positive("t_end", units.to_si("t_end", t_end))
    if t_eval is not None:
        t_eval = units.to_si("t_eval", t_eval)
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
    return t_end, t_eval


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
    t_end, t_eval = _times(t_end, t_eval)
    _check_horizon(model, t_end)
    _check_corners(problem, t_end)
    _check_reachable(model, problem, t_end)
    from poromech.engine.method import integrate

    return integrate(model, problem, t_end, t_eval, nodes, rtol, atol, None, False, False, variants)

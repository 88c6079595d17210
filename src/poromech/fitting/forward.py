"""The forward model of a fit: a model's response at an experiment's points, and its slopes.

:func:`evaluate` runs :func:`poromech.solve` (transient tests) or
:func:`poromech.steady_state` (steady tests) and returns the measured quantity at the data
points; a run that fails (a :class:`~poromech.SolverError`, or loads past the model's
limits) returns what it computed before failing and NaN after, with the reason.

:func:`jacobian` gives the derivatives of the response with respect to the fitted
coordinates. Three ways:

* **Exact scaling.** A parameter that changes only the material's scales for this test --
  ``k0`` and ``mu`` (the time scale T_pe = mu L^2/(k0 M) and the flux scale), ``L`` (the
  lengths and T_pe), ``M`` (the stresses) -- when no load of the test is measured in that
  scale: then the dimensionless problem does not change, and the response y = Y F(t/T_pe)
  gives d y / d ln p = a_Y y - a_T t dy/dt exactly, from the run already made (the rate of
  the deflection is the solid velocity at the free edge). This holds for constant loads
  (a creep test's step, the loads of a steady test) and the shipped laws, whose shape
  parameters are dimensionless; e.g. k0 in a creep fit, k0 and mu in a permeation fit.
* **Forward sensitivities** otherwise, for a test the engine runs
  (:func:`poromech.solver.sensitivities`): the sensitivity equations integrated with the
  state in one run for all such parameters (their explicit derivatives, of the laws at a
  fixed state, central differences over :data:`SENSITIVITY_STEP`); measured within 2e-7 of
  converged differences of whole runs (tests/engine/test_sensitivity.py).
* **Finite differences** as the fallback (runs on the finite volumes; protocols; the
  length L; a sensitivity run that fails), and for steady tests: a forward difference
  with a step matched to the accuracy of the forward model, sqrt(rtol) in the fitted
  coordinate for :func:`solve` (its error is about rtol) and :data:`STEADY_STEP` for the
  steady states (exact to rounding). Where the step's run fails the step is taken the
  other way.

The last two need runs: between fresh slopes,
:class:`~poromech.fitting.objective.Objective` may carry their columns by Broyden's update.

Every run is counted (:class:`Counter`): the number of forward solves, failures and the
time they took. A transient run can be given a budget of evaluations of the elasticity law
(:class:`Budgeted`): past it the run stops as a failure. Trial parameters far from the
data can make the time integration crawl (steps of 1e-14 s that neither fail nor end, e.g.
a step load of 2.7 M drained through the piston); the budget turns that into a poor fit
instead of a fit that never returns.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from poromech.engine.sensitivity import Variants
from poromech.fitting.experiment import inputs
from poromech.fitting.parameters import FreeParameter, apply
from poromech.problems.cavity import UnconfinedCompression
from poromech.problems.protocols import Protocol
from poromech.solver import SolverError, sensitivities, solve
from poromech.solving.options import DEFAULT_METHOD, ENGINE, canonical
from poromech.solving.stepping import ModelRaised
from poromech.steady import steady_state

__all__ = [
    "Budgeted",
    "Counter",
    "Outcome",
    "evaluate",
    "jacobian",
    "run_options",
    "scale_exponents",
]

#: Step of the finite differences of steady states, in the fitted coordinate.
STEADY_STEP = 1e-6
#: Where the model's neighbours lie for the engine's forward sensitivities, in the fitted
#: coordinate: the explicit derivatives of the laws (at a fixed state) are central
#: differences over +-this (exact to about its square).
SENSITIVITY_STEP = 1e-3
#: The scale each observable and load is measured in.
KIND = {
    "delta": "length",
    "displacement": "length",
    "load": "stress",
    "pressure_drop": "stress",
    "flux": "flux",
}
#: d ln(scale) / d ln(parameter) for the material's scales L, M, k0 M/(mu L) and T_pe.
EXPONENTS = {
    "length": {"L": 1},
    "stress": {"M": 1},
    "flux": {"k0": 1, "M": 1, "mu": -1, "L": -1},
    "time": {"mu": 1, "L": 2, "k0": -1, "M": -1},
}


@dataclass
class Counter:
    """Forward runs made, those that failed, and the time they took [s]."""

    solves: int = 0
    failures: int = 0
    seconds: float = 0.0


@dataclass(frozen=True)
class Outcome:
    """The response at the data points (NaN where a failed run did not reach), its time
    derivative where it is known (the deflection of a transient test), why a run failed,
    and the evaluations of the elasticity law it took (transient runs)."""

    values: np.ndarray
    rate: np.ndarray | None = None
    failure: str | None = None
    work: int = 0


class BudgetExceeded(RuntimeError):
    """A forward run used up its budget of law evaluations."""


class Budgeted:
    """An elasticity law that counts its evaluations and stops a run past ``budget``.

    Delegates everything to ``law``; ``stress``, ``lateral_stress``, ``dstress`` and (where
    the law has them) ``principal_stresses`` count.
    Past the budget they raise :class:`BudgetExceeded`, which :func:`poromech.solve`
    reports as a failure of the model (a :class:`~poromech.SolverError`).
    """

    def __init__(self, law, budget: int | None):
        self._law = law
        self._budget = budget
        self.used = 0
        if hasattr(law, "principal_stresses"):  # (a radial body's runs ask for these)
            self.principal_stresses = self._principal_stresses

    def _principal_stresses(self, stretches, material):
        self._spend()
        return self._law.principal_stresses(stretches, material)

    def __getattr__(self, name):
        return getattr(self._law, name)

    def __repr__(self) -> str:
        return repr(self._law)

    def _spend(self) -> None:
        self.used += 1
        if self._budget is not None and self.used > self._budget:
            raise BudgetExceeded(
                f"the run used up its budget of {self._budget} evaluations of the "
                "elasticity law (the time integration is crawling)"
            )

    def stress(self, J, material):
        self._spend()
        return self._law.stress(J, material)

    def lateral_stress(self, J, material):
        self._spend()
        return self._law.lateral_stress(J, material)

    def dstress(self, J, material):
        self._spend()
        return self._law.dstress(J, material)


def evaluate(
    model, target, solver: dict, counter: Counter | None = None, budget: int | None = None
) -> Outcome:
    """The response of ``model`` to ``target``'s problem at its points.

    ``target`` has ``problem``, ``t`` (None for a steady test), ``observed`` and ``size``
    (an :class:`~poromech.fitting.Experiment`, or a prediction's request). A transient
    run stops as a failure past ``budget`` evaluations of the elasticity law.
    """
    start = time.perf_counter()
    values = np.full(target.size, np.nan)
    rate, failure, law = None, None, None
    try:
        if target.t is None:
            state = steady_state(model, target.problem, points=2)
            values = np.broadcast_to(getattr(state, target.observed), (target.size,)).copy()
        else:
            t = target.t
            law = Budgeted(model.elasticity, budget)
            options = run_options(target.problem, solver)
            run = solve(
                model.replace(elasticity=law), target.problem, float(t[-1]), t_eval=t, **options
            )
            values = np.array(_measured(target, run), dtype=float)
            if target.observed == "delta" and not _radial(target):
                rate = np.array(run.v_s[:, 0], dtype=float)
    except SolverError as exc:
        failure = f"{exc.kind} failure at t = {exc.t:.4g} s: {exc.cause}"
        partial = exc.partial
        if partial is not None and partial.t.size:
            n = partial.t.size
            values[:n] = _measured(target, partial)
    except ModelRaised as exc:  # raised while the integrator starts (its first step size)
        failure = f"evaluating the model raised {type(exc.exc).__name__}: {exc.exc}"
    except (ValueError, ArithmeticError, BudgetExceeded) as exc:
        failure = str(exc)  # a budget spent outside the integrator's step ends here
    if failure is None and not np.all(np.isfinite(values)):
        failure = "the response came out non-finite"
    if counter is not None:
        counter.solves += 1
        counter.failures += failure is not None
        counter.seconds += time.perf_counter() - start
    return Outcome(values, rate, failure, 0 if law is None else law.used)


#: The Chebyshev intervals of a disc's forward runs unless ``solver`` gives ``nodes``: its
#: force to some 1e-4 of itself at rtol 1e-5, below a lab's noise.
RADIAL_NODES = 16


def _radial(target) -> bool:
    return isinstance(target.problem, UnconfinedCompression)


def _measured(target, run) -> np.ndarray:
    """The measured quantity of a run (a disc's from its platens: its problem says how)."""
    if _radial(target):
        return target.problem.measured(run, target.observed)
    return getattr(run, target.observed)


def run_options(problem, solver: dict) -> dict:
    """The options of :func:`poromech.solve` for one test: ``solver``'s, with the method's own
    resolution only (``nodes`` for the engine, ``cells`` for the finite volumes); a disc's
    collocation takes ``nodes`` (:data:`RADIAL_NODES` by default), ``rtol`` and ``atol``."""
    if isinstance(problem, UnconfinedCompression):
        options = {k: v for k, v in solver.items() if k in ("nodes", "rtol", "atol")}
        return {"nodes": RADIAL_NODES, **options}
    options = dict(solver)
    method = canonical(options.get("method")) or DEFAULT_METHOD
    options["method"] = method
    options.pop("cells" if method == ENGINE else "nodes", None)
    return options


def _shipped(model) -> bool:
    from poromech.laws import ELASTICITY, PERMEABILITY

    return type(model.elasticity) in ELASTICITY.values() and type(model.permeability) in (
        PERMEABILITY.values()
    )


def scale_exponents(model, target, name: str) -> tuple[float, float] | None:
    """(a_Y, a_T) such that d y / d ln(name) = a_Y y - a_T t dy/dt for this test, or None
    where the parameter changes the dimensionless problem (or the rate is not known)."""
    if name not in EXPONENTS["time"] or isinstance(target.problem, Protocol):
        return None
    if _radial(target):  # (a disc's radius and thickness need not scale with L)
        return None
    if not _shipped(model):
        return None
    steady = target.t is None
    for load, value in inputs(target.problem).items():
        if callable(value):  # a history has a time scale of its own
            return None
        if np.any(np.asarray(value) != 0) and EXPONENTS[KIND[load]].get(name, 0) != 0:
            return None
    if not steady and target.observed != "delta":
        return None
    a_y = EXPONENTS[KIND[target.observed]].get(name, 0)
    a_t = 0 if steady else EXPONENTS["time"][name]
    return float(a_y), float(a_t)


def _sensitive_columns(
    model, params, u, values, target, solver, columns, counter, budget
) -> dict[int, np.ndarray]:
    """The columns ``columns`` of d y / d u from the engine's forward sensitivities, where the
    test runs on the engine (one run for them all; none where it cannot: those are left
    to finite differences). The neighbours of the model in each parameter lie at
    +-:data:`SENSITIVITY_STEP` of its fitted coordinate, inside the bounds."""
    if target.t is None or not len(columns):
        return {}
    options = run_options(target.problem, solver)
    if _radial(target) or options.get("method") != "engine" or isinstance(target.problem, Protocol):
        return {}  # (a protocol's segments start from the state reached: not differentiated)
    plus, minus, taken = [], [], []
    h = SENSITIVITY_STEP
    for j in columns:
        p = params[j]
        lo, hi = p.fitted_bounds
        if p.name == "L" or not lo <= u[j] - h < u[j] + h <= hi:
            continue
        try:
            pair = []
            for step in (h, -h):
                trial = list(values)
                trial[j] = float(p.from_fitted(u[j] + step))
                pair.append(apply(model, params, trial))
        except ValueError:
            continue
        plus.append(pair[0])
        minus.append(pair[1])
        taken.append(int(j))
    if not taken:
        return {}
    start = time.perf_counter()
    law = Budgeted(model.elasticity, budget)
    t = target.t
    try:
        _, slopes = sensitivities(
            model.replace(elasticity=law),
            target.problem,
            float(t[-1]),
            t,
            Variants(tuple(plus), tuple(minus), h),
            **{k: v for k, v in options.items() if k in ("rtol", "atol", "nodes")},
        )
        found = {j: np.array(slopes[target.observed][i]) for i, j in enumerate(taken)}
    except (SolverError, ModelRaised, ValueError, ArithmeticError, BudgetExceeded):
        found = {}
    if counter is not None:
        counter.solves += 1
        counter.failures += not found
        counter.seconds += time.perf_counter() - start
    return {j: c for j, c in found.items() if np.all(np.isfinite(c))}


def fd_step(target, solver: dict) -> float:
    """The finite-difference step in the fitted coordinate, matched to the forward accuracy."""
    if target.t is None:
        return STEADY_STEP
    from poromech.solver import DEFAULT_RTOL

    return math.sqrt(solver.get("rtol", DEFAULT_RTOL))


def jacobian(
    model,
    params: tuple[FreeParameter, ...],
    u: np.ndarray,
    target,
    base: Outcome,
    solver: dict,
    counter: Counter | None = None,
    budget: int | None = None,
    differences: bool = True,
) -> tuple[np.ndarray, list[str], np.ndarray]:
    """d y / d u at ``u`` (the model's fitted coordinates) for one test, shape (size, p).

    ``base`` is the outcome at ``u``. Returns the matrix, notes on columns that could
    not be taken (both steps failed: the column is zero), and which columns need finite
    differences (not exact); with ``differences=False`` those are left zero, unrun.
    """
    out = np.zeros((target.size, len(params)))
    notes = []
    differenced = np.zeros(len(params), dtype=bool)
    values = [float(p.from_fitted(x)) for p, x in zip(params, u, strict=True)]
    for j, p in enumerate(params):
        exps = scale_exponents(model, target, p.name) if p.log else None
        if exps is not None and (exps[1] == 0 or base.rate is not None):
            a_y, a_t = exps
            col = a_y * base.values
            if a_t:
                col = col - a_t * target.t * base.rate
            out[:, j] = col
            continue
        differenced[j] = True
    sensitive: dict[int, np.ndarray] = {}
    if differences:
        sensitive = _sensitive_columns(
            model, params, u, values, target, solver, np.flatnonzero(differenced), counter, budget
        )
        for j, col in sensitive.items():
            out[:, j] = col
    for j, p in enumerate(params):
        if not differenced[j] or not differences or j in sensitive:
            continue
        h = fd_step(target, solver)
        lo, hi = p.fitted_bounds
        for step in (h, -h) if u[j] + h <= hi else (-h, h):
            if not lo <= u[j] + step <= hi:
                continue
            trial = list(values)
            trial[j] = float(p.from_fitted(u[j] + step))
            try:
                m = apply(model, params, trial)
            except ValueError:
                continue
            o = evaluate(m, target, solver, counter, budget)
            if o.failure is None:
                out[:, j] = (o.values - base.values) / step
                break
        else:
            notes.append(
                f"the derivative in {p.name} could not be taken for "
                f"{getattr(target, 'name', 'the test')!r}: the "
                "forward runs either side failed"
            )
    return out, notes, differenced

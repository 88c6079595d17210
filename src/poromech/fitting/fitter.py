"""``fit(model, experiments, free=...) -> FitResult``: material parameters from measured data.

The driver: it resolves the model and the experiments, finds a start where the forward
model runs, optionally searches globally, minimises the weighted residuals with
:func:`scipy.optimize.least_squares` (trust-region reflective, within the bounds, in the
fitted coordinates of :mod:`poromech.fitting.parameters`), re-estimates the noise levels
that were not given, and collects the statistics into a :class:`FitResult`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Literal

import numpy as np

from poromech.fitting.experiment import Experiment
from poromech.fitting.objective import Objective, noise_from_data
from poromech.fitting.parameters import current, free_parameters
from poromech.fitting.result import FitResult, build_result
from poromech.material import Material
from poromech.models import Model
from poromech.models import model as named_model
from poromech.solving.options import DEFAULT_METHOD

__all__ = ["FIT_SOLVER", "fit", "resolve_model", "resolve_solver"]

#: The options of :func:`poromech.solve` a fit uses unless told otherwise: the engine
#: (``method="engine"``, its nodes chosen to the tolerance) at a tolerance of 1e-5; the
#: cells serve ``method="finite-volume"``. Measured on a creep test of 150 points
#: (nonlinear-kKC, phi0 = 0.8, drained through the piston, against a run converged on 800
#: cells): the engine's deflection is within 3e-6 of its largest value, 1 % of the 3e-4 of 60
#: cells (which biased M by 0.04 and k0 by 0.2 of their standard errors at 1 % noise), in a
#: quarter of the time.
FIT_SOLVER = {"method": DEFAULT_METHOD, "rtol": 1e-5, "cells": 60}


def resolve_solver(solver: dict | None) -> dict:
    """The forward runs' options: ``solver``'s over :data:`FIT_SOLVER`; ``cells`` given
    without a ``method`` ask for the finite volumes (the method cells belong to)."""
    solver = dict(solver or {})
    if "cells" in solver and "method" not in solver:
        solver["method"] = "finite-volume"
    return {**FIT_SOLVER, **solver}


#: A local fit stops when a step lowers the cost (half the chi-square) by less than this:
#: the parameters are then within about sqrt(2 COST_TOL) = 0.1 standard errors of the
#: minimum (the cost rises by (du/se)^2/2 away from it). As least_squares' ftol it is
#: relative to the cost expected at the minimum, (N - p)/2.
COST_TOL = 5e-3
#: Stopping tolerances of least_squares on the relative step and the gradient.
XTOL = 1e-5
GTOL = 1e-8
#: The fit ends where the Gauss-Newton step of fresh slopes is below this many standard
#: errors of each parameter; at most MAX_DESCENTS local fits are made to get there.
POLISH_STEPS = 0.1
MAX_DESCENTS = 4
#: The most evaluations of the residuals per free parameter in one local fit.
MAX_NFEV_PER_PARAMETER = 40
#: The noise levels are re-estimated, and the fit redone, until the experiments' relative
#: noise levels change by less than this (in ln sigma: 20 %); weights off by that much
#: cost a weighted fit little of its efficiency, and another pass costs several runs.
REWEIGHT_RTOL = 0.2
MAX_REWEIGHTS = 4
#: The widening factors (of the log-space parameters) of the search for a start that runs.
START_FACTORS = (1.5, 2.0, 4.0, 10.0, 100.0)
#: The default range of the global search around the start: a factor of this each way.
SEARCH_SPAN = 10.0
#: Of the multi-start screening points, this many best are refined by local fits.
MULTISTART_KEEP = 3

Search = Literal["multistart", "differential-evolution"]


def resolve_model(model, material: Material | None) -> Model:
    """A Model from a name or a Model, with ``material`` (if given) as its material."""
    if isinstance(model, str):
        return named_model(model, material=material)
    if not isinstance(model, Model):
        raise ValueError(f"model must be a model name or a Model, got {model!r}")
    return model if material is None else model.replace(material=material)


def _experiments(experiments) -> tuple[Experiment, ...]:
    if isinstance(experiments, Experiment):
        experiments = (experiments,)
    experiments = tuple(experiments)
    if not experiments:
        raise ValueError("experiments must hold at least one Experiment")
    for i, e in enumerate(experiments):
        if not isinstance(e, Experiment):
            raise ValueError(f"experiments[{i}] is {e!r}, not an Experiment")
    return experiments


#: Points of the global search stage by default (``starts``).
STARTS = 16


def fit(
    model: str | Model,
    experiments: Experiment | Sequence[Experiment],
    free: Sequence[str],
    material: Material | None = None,
    bounds: dict | None = None,
    *,
    search: Search | None = None,
    starts: int = STARTS,
    seed: int | None = None,
    ci: Literal["fisher", "profile"] = "fisher",
    solver: dict | None = None,
) -> FitResult:
    """Fit a model's parameters to measured data, with their uncertainty.

    Minimises sum_i ((y_i - d_i)/sigma_i)^2 over the experiments jointly (they share the
    parameters), y being the model's response (:func:`poromech.solve` for transient
    tests, :func:`poromech.steady_state` for steady ones) and d the data, with
    :func:`scipy.optimize.least_squares`. Positive parameters (M, k0, mu, L) are fitted
    in log space.

    The Jacobian: exact for the parameters that change only the material's scales in a
    test (k0 and mu in a creep test or a permeation test, from the run already made),
    otherwise by forward finite differences with a step matched to the forward
    model's accuracy (sqrt(rtol) of the solver in the fitted coordinate; 1e-6 for the
    exact steady states). During the search the differenced columns are carried by
    Broyden's update (a run per evaluation instead of one more per parameter); at the
    end they are taken afresh, for the covariance and to confirm the minimum (the
    Gauss-Newton step from there below :data:`POLISH_STEPS` standard errors). This is
    the first version: sensitivities of the time integration itself (forward
    sensitivity equations) would replace the differences.

    A forward run that fails for trial parameters (a ramp too fast for a trial
    permeability seals the piston) counts as a poor fit and the fit carries on; when
    the start itself fails, the fit starts from the nearest point (widening by factors
    of :data:`START_FACTORS`) where the runs succeed, and says so in ``warnings``.

    Parameters
    ----------
    model : str, Model or Indenter
        One of the paper's names (:data:`poromech.MODELS`) or any Model, with the lab
        laws or user laws; or an indenter (:class:`~poromech.SphericalIndenter`,
        :class:`~poromech.ConicalIndenter`, :class:`~poromech.FlatPunch`) with an
        :class:`~poromech.IndentationTest` for the experiment and ``free`` the three of
        ``shear_modulus``, ``poisson``, ``diffusivity``: then it is
        :func:`~poromech.fit_indentation`'s fit (the small-strain master curves), which
        returns an :class:`~poromech.fitting.indentation.IndentationFit`.
    experiments : Experiment or sequence of Experiment
    free : sequence of str
        The parameters to fit: the material's (``phi0``, ``M``, ``k0``, ``mu``, ``L``,
        ``poisson``) or the laws' shape parameters (``kappa``, ``m_k``, ``beta``).
    material : Material, optional
        The starting values of the free parameters and the values of the fixed ones;
        default the model's.
    bounds : dict, optional
        ``name -> (lower, upper)``, SI or with units; ``None`` leaves a side open.
    search : {"multistart", "differential-evolution"}, optional
        A global first stage for multimodal problems, over a box of a factor
        :data:`SEARCH_SPAN` either way of the start (log-space parameters) or the
        bounds: ``"multistart"`` screens ``starts`` Sobol points and refines the best
        :data:`MULTISTART_KEEP` by local fits; ``"differential-evolution"`` runs
        :func:`scipy.optimize.differential_evolution` (``starts`` members a generation).
        Each costs many forward runs.
    starts : int
        Points of the global stage.
    seed : int, optional
        Of the global stage's random numbers.
    ci : {"fisher", "profile"}
        How ``ci95`` is found: from the Fisher information (the default, no extra runs)
        or from the profile likelihood (a fit of the other parameters at each of a few
        values of each parameter: many more runs).
    solver : dict, optional
        Options of :func:`poromech.solve` (``method``, ``rtol``, ``atol``, ``cells``,
        ``nodes``), over :data:`FIT_SOLVER` (:func:`resolve_solver`): ``cells`` without
        a ``method`` mean the finite volumes.

    Returns
    -------
    FitResult

    Raises
    ------
    ValueError
        Naming the argument: an unknown or repeated free parameter (the message lists
        the model's), bad bounds, fewer data points than free parameters plus one, an
        unknown ``search`` or ``ci``, or a start and its surroundings where every forward
        run fails.

    Examples
    --------
    A creep test measured at times ``t`` [s] (``measured``, the deflection [m]), fitted
    from a ``start`` material (see ``docs/tutorials/fitting.md``)::

        creep = pm.Experiment(pm.Consolidation(load=-20e3, drainage="piston"),
                              t=t, delta=measured)
        result = pm.fit("nonlinear-kKC", creep, free=["M", "k0"], material=start)
        print(result.report())
    """
    from poromech.analysis.indentation import Indenter

    if isinstance(model, Indenter):  # small-strain master curves, not a Model's solve
        given = {"material": material, "bounds": bounds, "search": search, "solver": solver,
                 "seed": seed, "starts": None if starts == STARTS else starts}  # fmt: skip
        return _fit_indentation(model, experiments, free, given, ci)
    started = time.perf_counter()
    model = resolve_model(model, material)
    experiments = _experiments(experiments)
    params = free_parameters(model, free, bounds)
    n, p = sum(e.size for e in experiments), len(params)
    if n <= p:
        raise ValueError(
            f"{n} data point{'s' if n != 1 else ''} for {p} free parameters: a fit needs more "
            "points than free parameters"
        )
    if search not in (None, "multistart", "differential-evolution"):
        raise ValueError(
            f"unknown search {search!r}; choose 'multistart', 'differential-evolution' or None"
        )
    if ci not in ("fisher", "profile"):
        raise ValueError(f"unknown ci {ci!r}; choose 'fisher' or 'profile'")
    options = resolve_solver(solver)
    estimated = tuple(e.sigma is None for e in experiments)
    sigma = [
        e.sigma if e.sigma is not None else np.full(e.size, _data_noise(e)) for e in experiments
    ]
    obj = Objective(model, params, experiments, sigma, options)
    u0 = np.array([float(p.to_fitted(current(model, p.name, p.owner))) for p in params])
    warnings: list[str] = []
    if search is not None:
        u0 = _global(obj, u0, search, starts, seed)
    if not obj.feasible(u0):
        u0, note = _feasible_start(obj, u0)
        warnings.append(note)
    result = _descend(obj, u0)
    for _ in range(MAX_REWEIGHTS if any(estimated) else 0):
        change = _reestimate(obj, result.x, estimated)
        if change < REWEIGHT_RTOL:
            break
        result = _descend(obj, result.x)
    if not result.success:
        warnings.append(f"the fit stopped before converging: {result.message}")
    return build_result(obj, result, estimated, warnings, ci, started)


def _data_noise(e: Experiment) -> float:
    """A first noise level of an experiment from its data alone (positive)."""
    _, x = e.abscissa
    s = noise_from_data(x, e.data)
    scale = float(np.max(np.abs(e.data))) or 1.0
    return max(s, 1e-6 * scale)


def _reestimate(obj: Objective, u, estimated) -> float:
    """Set the estimated noise levels from the residuals at u.

    Returns how much the relative weights of the experiments changed: the largest
    |ln(new/old)| about their mean over all experiments (0 for a known noise level), since
    scaling every weight alike leaves the best fit where it is.
    """
    ssr = obj.ssr(u)
    p, n = len(obj.params), obj.size
    logs = []
    for i, (e, est) in enumerate(zip(obj.experiments, estimated, strict=True)):
        if not est or not math.isfinite(ssr[i]):
            logs.append(0.0)
            continue
        dof = e.size - p * e.size / n
        scale = float(np.max(np.abs(e.data))) or 1.0
        new = max(math.sqrt(ssr[i] / dof), 1e-12 * scale)
        logs.append(math.log(new / float(obj.sigma[i][0])))
        obj.sigma[i] = np.full(e.size, new)
    logs = np.array(logs)
    return float(np.max(np.abs(logs - logs.mean())))


def _bounds(obj: Objective):
    lo = np.array([p.fitted_bounds[0] for p in obj.params])
    hi = np.array([p.fitted_bounds[1] for p in obj.params])
    return lo, hi


def _descend(obj: Objective, u0):
    """Local fits from u0 until the fresh slopes at the end confirm the minimum.

    The local fits carry the differenced slopes by Broyden's update (a run per
    evaluation, not one per parameter more); at their end the slopes are taken afresh,
    and the fit goes on from there unless the Gauss-Newton step they give is below
    :data:`POLISH_STEPS` standard errors of every parameter (bounds respected).
    """
    for _ in range(MAX_DESCENTS):
        result = _local(obj, u0, secant=True)
        if _at_minimum(obj, result.x):
            break
        u0 = result.x
    return result


def _at_minimum(obj: Objective, u) -> bool:
    from poromech.fitting.statistics import uncertainty

    J = obj.jacobian(u)
    r = obj.residuals(u)
    unc = uncertainty(J)
    step = np.linalg.lstsq(J, -r, rcond=None)[0]
    lo, hi = _bounds(obj)
    blocked = ((u <= lo + 1e-9) & (step < 0)) | ((u >= hi - 1e-9) & (step > 0))
    check = ~unc.null & ~blocked
    return bool(np.all(np.abs(step[check]) <= POLISH_STEPS * unc.stderr[check]))


def _local(obj: Objective, u0, max_nfev: int | None = None, secant: bool = False):
    """One local least-squares fit from u0.

    least_squares works on z = u - u0 (so that its relative step tolerance ``XTOL`` is
    relative to the distance travelled, not to ln k0 ~ -30), scaled by the parameters'
    typical steps (the first trust region: a factor e in log space); the result is in u.
    """
    from scipy.optimize import least_squares  # here, not at import: it is slow to import

    lo, hi = _bounds(obj)
    u0 = np.clip(np.asarray(u0, dtype=float), lo, hi)
    p = len(obj.params)
    ftol = min(max(COST_TOL / (0.5 * max(obj.size - p, 1)), 1e-12), 1e-3)
    obj.secant = secant
    try:
        res = least_squares(
            lambda z: obj.residuals(u0 + z),
            np.zeros(p),
            jac=lambda z: obj.jacobian(u0 + z),
            bounds=(lo - u0, hi - u0),
            method="trf",
            x_scale=np.array([q.typical_step for q in obj.params]),
            ftol=ftol,
            xtol=XTOL,
            gtol=GTOL,
            max_nfev=max_nfev or MAX_NFEV_PER_PARAMETER * p,
        )
    finally:
        obj.secant = False
    res.x = u0 + res.x
    return res


def _box(obj: Objective, u0, span: float):
    """The search box around u0: a factor ``span`` each way in log space, else the bounds
    (or 5 typical steps each way where a bound is open)."""
    lo, hi = _bounds(obj)
    out_lo, out_hi = np.empty_like(u0), np.empty_like(u0)
    for j, p in enumerate(obj.params):
        w = math.log(span) if p.log else 5.0 * p.typical_step
        out_lo[j] = max(lo[j], u0[j] - w)
        out_hi[j] = min(hi[j], u0[j] + w)
    return out_lo, out_hi


def _feasible_start(obj: Objective, u0):
    """The best point around u0 where every forward run succeeds, widening the search.

    At each factor of :data:`START_FACTORS` the points tried are u0 moved along each
    coordinate either way and (up to four parameters) to each corner of the box; a
    log-space parameter moves by ln(factor), another by its typical step times log2(factor).
    """
    p = len(obj.params)
    lo, hi = _bounds(obj)
    reasons = [o.failure for o in obj.outcomes(u0) if o.failure]
    directions = [s * np.eye(p)[j] for j in range(p) for s in (1.0, -1.0)]
    if 1 < p <= 4:
        directions += [np.array(c, dtype=float) * 2.0 - 1.0 for c in np.ndindex(*(2,) * p)]
    for factor in START_FACTORS:
        w = np.array(
            [math.log(factor) * (1.0 if q.log else q.typical_step / math.log(2.0))
             for q in obj.params]
        )  # fmt: skip
        best, best_cost = None, math.inf
        for d in directions:
            u = np.clip(u0 + d * w, lo, hi)
            if obj.feasible(u):
                c = obj.cost(u)
                if c < best_cost:
                    best, best_cost = u, c
        if best is not None:
            moved = ", ".join(
                f"{q.name} = {float(q.from_fitted(x)):.4g}"
                for q, x in zip(obj.params, best, strict=True)
            )
            return best, (
                f"the forward model failed at the start ({reasons[0]}); the fit started "
                f"from {moved} instead"
            )
    raise ValueError(
        f"the forward model fails at the start and around it (up to a factor "
        f"{START_FACTORS[-1]:g}): {reasons[0]}; give a start where the model runs"
    )


def _global(obj: Objective, u0, search: str, starts: int, seed):
    """The best start found by the global stage."""
    lo, hi = _box(obj, u0, SEARCH_SPAN)
    if search == "differential-evolution":
        from scipy.optimize import differential_evolution

        p = len(obj.params)
        res = differential_evolution(
            obj.cost,
            list(zip(lo, hi, strict=True)),
            popsize=max(1, -(-starts // p)),
            maxiter=20,
            tol=1e-3,
            polish=False,
            init="sobol",
            seed=seed,
            x0=np.clip(u0, lo, hi),
        )
        return res.x
    from scipy.stats import qmc

    m = max(1, math.ceil(math.log2(max(starts, 2))))
    points = qmc.scale(qmc.Sobol(len(u0), scramble=True, seed=seed).random_base2(m), lo, hi)
    points = np.vstack([np.clip(u0, lo, hi), points])
    costs = np.array([obj.cost(u) for u in points])
    best, best_cost = u0, math.inf
    for i in np.argsort(costs)[:MULTISTART_KEEP]:
        if not math.isfinite(costs[i]) or not obj.feasible(points[i]):
            continue
        res = _local(obj, points[i], max_nfev=10 * len(u0))
        if res.cost < best_cost:
            best, best_cost = res.x, res.cost
    return best


def _fit_indentation(indenter, experiments, free, given: dict, ci):
    """pm.fit with an indenter: the test's checks, then :func:`fit_indentation`; ``given``
    the other options of pm.fit (None where not given)."""
    from poromech.fitting.indentation import NAMES, IndentationTest, fit_indentation

    one = isinstance(experiments, IndentationTest)
    many = isinstance(experiments, list | tuple)
    tests = [experiments] if one else list(experiments) if many else []
    if len(tests) != 1 or not isinstance(tests[0], IndentationTest):
        raise ValueError(
            "with an indenter for the model, experiments must be one IndentationTest "
            f"(pm.IndentationTest(depth, t, force), or from_csv), got {experiments!r}"
        )
    if isinstance(free, str) or sorted(free) != sorted(NAMES):
        raise ValueError(
            f"an indentation fit fits {', '.join(NAMES)} together: free must name those "
            f"three, got {free!r}"
        )
    extra = [name for name, value in given.items() if value is not None]
    if extra or ci != "fisher":
        raise ValueError(
            f"an indentation fit takes no {', '.join(extra) or 'ci=' + repr(ci)}: its master "
            "curves need no material or solver, and its intervals are Fisher intervals"
        )
    test = tests[0]
    return fit_indentation(indenter, test.depth, test.t, test.force, sigma=test.sigma)

"""``fit_population(model, samples, free=...) -> PopulationFit``: many samples, one population.

Labs test several samples of a material (nine plugs of one joint, gels of three baths).
Each free parameter varies between samples about a population: log-normally for the
positive ones (ln p normal), normally otherwise, its mean shifted by the samples' group
covariates. The fit is empirical Bayes in three stages:

1. **Independent fits.** Each sample's own fit (:func:`poromech.fit`), its noise levels
   estimated where not given: ``PopulationFit.independent``.
2. **The population.** The coefficients (means and shifts) and the spreads of a normal
   random-effects model on those fits' coordinates and covariances, by restricted maximum
   likelihood (:mod:`poromech.fitting.hierarchy`): ``PopulationFit.population``.
3. **Shrunk fits.** Each sample fitted again with the population as its prior: a partially
   pooled parameter gets the residual (u - mean)/width beside the data's (a penalised least
   squares: the mode of its posterior given the population; its covariance the
   posterior's), the width being the spread and the uncertainty of the population's mean,
   sqrt(tau^2 + Var(mean)); a shared one is held at the population's value, as is a
   partially pooled one whose spread comes out as 0 (the samples scatter no more than their
   own errors); a per-sample one is fitted freely. The noise levels stay those of stage 1:
   ``PopulationFit.samples``.

A positive parameter (fitted as ln p) is log-normal across samples, its mean geometric and
its spread the standard deviation of ln p; a parameter fitted as its value (phi0, the
Poisson ratio, a law's shape) is normal, its spread the standard deviation of p.

With few or weak data per sample, stage 3 draws each sample's estimate toward the
population by the ratio of its own uncertainty to the spread; with good data it stays
where its own data put it. Each sample's fits are independent of the others': with a Dask
``client`` they run as one task per sample, with the same results.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from poromech.batch import connected
from poromech.fitting import hierarchy
from poromech.fitting.experiment import Experiment
from poromech.fitting.fitter import (
    _descend,
    _experiments,
    fit,
    resolve_model,
    resolve_solver,
)
from poromech.fitting.objective import Objective
from poromech.fitting.parameters import apply, current, free_parameters
from poromech.fitting.result import FitResult, build_result
from poromech.material import Material

__all__ = ["POOLINGS", "Population", "PopulationFit", "fit_population"]

#: How a free parameter is pooled across samples: ``"partial"`` (a population mean and a
#: spread, both estimated), ``"shared"`` (one value for all samples of a group) or
#: ``"per-sample"`` (each sample its own, unpooled).
POOLINGS = ("partial", "shared", "per-sample")


@dataclass(frozen=True)
class Population:
    """The population of a :class:`PopulationFit`, SI.

    Attributes
    ----------
    free : tuple of str
        The pooled parameters (partial and shared), in order.
    pooling : dict
        name -> one of :data:`POOLINGS`.
    mean, mean_ci95 : dict
        The population mean of the reference group (every sample without covariates):
        the geometric mean exp(E ln p) of a positive parameter, the mean of another; and
        its 95 % interval.
    spread, spread_ci95 : dict
        The standard deviation of ln p between samples (of p for a parameter fitted as
        its value), 0 for a shared one; and its 95 % interval (profile likelihood).
    effects, effects_ci95 : dict
        name -> {"factor=level": shift}: the factor multiplying the reference group's
        geometric mean in that group (the amount added, for a parameter fitted as its
        value), with its interval.
    groups : dict
        sample -> {factor: level}.
    deviance : float
        -2 ln of the restricted likelihood at the estimate.
    log_scale : dict
        name -> whether it is fitted as ln p (log-normal across samples).
    """

    free: tuple[str, ...]
    pooling: dict
    mean: dict
    mean_ci95: dict
    spread: dict
    spread_ci95: dict
    effects: dict
    effects_ci95: dict
    groups: dict
    deviance: float

    log_scale: dict

    def mean_of(self, name: str, sample: str) -> float:
        """The population mean of ``name`` in ``sample``'s group (SI)."""
        value = self.mean[name]
        for factor, level in self.groups.get(sample, {}).items():
            shift = self.effects[name].get(f"{factor}={level}")
            if shift is not None:
                value = value * shift if self.log_scale[name] else value + shift
        return float(value)


@dataclass(frozen=True, eq=False)
class PopulationFit:
    """The result of :func:`fit_population`.

    Attributes
    ----------
    population : Population
    samples : dict
        sample -> :class:`~poromech.FitResult`: each sample fitted with the population as
        its prior (shrunk toward it).
    independent : dict
        sample -> :class:`~poromech.FitResult`: each sample fitted alone, for comparison.
    free : tuple of str
    pooling : dict
        name -> one of :data:`POOLINGS`.
    time : float
        Of the whole fit [s].
    nsolves : int
        Forward runs of all the fits.
    inputs : dict
        What the population was estimated from (:mod:`~poromech.fitting.hierarchy`): the
        pooled parameters (``params``), the samples' coordinates ``U`` and covariances
        ``C``, the covariates ``X`` and their ``labels``, which have a ``spread``; for
        :func:`~poromech.fitting.posterior.sample_posterior` of the population.
    """

    population: Population
    samples: dict
    independent: dict
    free: tuple[str, ...]
    pooling: dict
    time: float
    nsolves: int
    inputs: dict = field(default=None, repr=False)

    def report(self, format: str = "text") -> str:
        """The population and every sample's estimates, pooled beside independent, as text
        (``"text"``) or ``"markdown"``."""
        from poromech.fitting.report import population_report

        return population_report(self, format)

    def plot(self, fig=None):
        """A forest plot: each sample's estimate with its interval, independent and pooled,
        against the population's mean and spread; an axes per free parameter."""
        from poromech.plot.fits import plot_population

        return plot_population(self, fig)

    def _repr_html_(self) -> str:
        """The report with the forest plot, for Jupyter."""
        from poromech import display

        return display.population_html(self)


def fit_population(
    model,
    samples: Mapping[str, Experiment | Sequence[Experiment]],
    free: Sequence[str],
    material: Material | Mapping[str, Material] | None = None,
    *,
    pooling: str | Mapping[str, str] = "partial",
    covariates: Mapping[str, Mapping[str, str]] | None = None,
    bounds: dict | None = None,
    solver: dict | None = None,
    client=None,
) -> PopulationFit:
    """Fit several samples at once, their free parameters drawn from a population.

    Parameters
    ----------
    model : str or Model
        As for :func:`poromech.fit`.
    samples : mapping
        sample name -> its Experiment or Experiments (fitted jointly within the sample).
    free : sequence of str
        The free parameters, as for :func:`poromech.fit`.
    material : Material or mapping of Material, optional
        One for all samples, or one per sample name (each sample's thickness, area and
        phi0); the free parameters' values are the starts. Default the model's.
    pooling : str or mapping
        One of :data:`POOLINGS` for every free parameter, or name -> pooling (the ones not
        named are ``"partial"``).
    covariates : mapping, optional
        factor -> {sample: level} (e.g. ``{"bath": {"plug1": "0.15 M", ...}}``): each
        factor's levels shift the population mean of the pooled parameters; the first level
        in sorted order (of the levels as text: "10 mM" before "9 mM") is the reference.
        Every sample needs a level of each factor.
    bounds : dict, optional
        As for :func:`poromech.fit`.
    solver : dict, optional
        As for :func:`poromech.fit`.
    client : dask.distributed.Client or str, optional
        Run each sample's fits as a task on a Dask cluster (a client, a scheduler's address
        or ``"local"``: :func:`poromech.batch.connected`): the same numbers, bit for
        bit, where the local run holds BLAS to one thread as Dask's workers do (more
        threads sum small matrix products in another order: the same to rounding).

    Returns
    -------
    PopulationFit

    Raises
    ------
    ValueError
        Naming the argument: fewer than three samples, a sample without experiments, a
        material or covariate level missing for a sample, an unknown pooling, no parameter
        left to fit per sample (every one shared), covariates that too few samples or
        samples of one level only cannot fix, before any fit; and as :func:`poromech.fit`
        raises for a sample (the message names it).
    """
    started = time.perf_counter()
    names, experiments, materials = _samples(samples, material)
    free = _free(free)
    pools = _pooling(pooling, free)
    groups, X, labels = _design(covariates, names)
    if len(names) <= X.shape[1] or np.linalg.matrix_rank(X) < X.shape[1]:
        raise ValueError(
            f"covariates: {len(names)} samples do not fix the population's mean and the "
            f"shifts of {', '.join(labels[1:])} ({X.shape[1]} coefficients): each shift "
            "needs samples of its own level, apart from the others' (and more samples than "
            "coefficients)"
        )
    options = resolve_solver(solver)
    models = [resolve_model(model, m) for m in materials]
    tasks = [
        (n, m, e, free, bounds, options) for n, m, e in zip(names, models, experiments, strict=True)
    ]
    with contextlib.ExitStack() as stack:  # (one cluster for both stages)
        dask = None if client is None else stack.enter_context(connected(client))
        independent = dict(zip(names, _map(dask, _independent, tasks), strict=True))
        params = independent[names[0]].parameters
        pooled = [j for j, p in enumerate(params) if pools[p.name] != "per-sample"]
        U = np.array([[independent[n].coordinates[j] for j in pooled] for n in names])
        C = np.array([independent[n].fitted_covariance[np.ix_(pooled, pooled)] for n in names])
        spread = [pools[params[j].name] == "partial" for j in pooled]
        hyper = hierarchy.estimate(U, C, X, spread) if pooled else None
        population = _population(params, pooled, pools, hyper, labels, groups)
        tasks = []
        for s, n in enumerate(names):
            mean = np.full(len(params), np.nan)
            width = np.full(len(params), np.inf)
            if hyper is not None:
                mean[pooled] = hyper.mean(X[s])
                width[pooled] = _prior_width(hyper, X[s])
            tasks.append((n, independent[n], params, mean, width, bounds, options))
        shrunk = dict(zip(names, _map(dask, _shrunk, tasks), strict=True))
    nsolves = sum(r.nsolves for r in (*independent.values(), *shrunk.values()))
    return PopulationFit(
        population=population,
        samples=shrunk,
        independent=independent,
        free=tuple(free),
        pooling=dict(pools),
        time=time.perf_counter() - started,
        nsolves=nsolves,
        inputs={
            "params": tuple(params[j] for j in pooled),
            "U": U,
            "C": C,
            "X": X,
            "labels": tuple(labels),
            "spread": np.array(spread, dtype=bool),
        },  # fmt: skip
    )


#: At least this many samples make a population (a spread from two is a guess).
MIN_SAMPLES = 3


def _samples(samples, material):
    if not isinstance(samples, Mapping):
        raise ValueError(
            f"samples must map each sample's name to its Experiment(s), got {type(samples)!r}"
        )
    names = [str(n) for n in samples]
    if len(names) < MIN_SAMPLES:
        raise ValueError(
            f"samples holds {len(names)} sample(s); a population fit needs at least "
            f"{MIN_SAMPLES} (fit one sample with pm.fit)"
        )
    experiments = []
    for name, value in samples.items():
        try:
            experiments.append(_experiments(value))
        except ValueError as exc:
            raise ValueError(f"samples[{name!r}]: {exc}") from None
    if material is None or isinstance(material, Material):
        materials = [material] * len(names)
    elif isinstance(material, Mapping):
        missing = [n for n in names if n not in material]
        if missing:
            raise ValueError(
                f"material has no Material for sample(s) {', '.join(map(repr, missing))}: "
                "give one Material for all samples or one for each"
            )
        materials = [material[n] for n in names]
    else:
        raise ValueError(f"material must be a Material or a mapping of them, got {material!r}")
    return names, experiments, materials


def _free(free) -> list[str]:
    if isinstance(free, str) or not free:
        raise ValueError(f"free must be a non-empty list of parameter names, got {free!r}")
    return [str(f) for f in free]


def _pooling(pooling, free) -> dict[str, str]:
    given = {f: pooling for f in free} if isinstance(pooling, str) else dict(pooling)
    unknown = sorted(set(given) - set(free))
    if unknown:
        raise ValueError(f"pooling names {', '.join(unknown)}, which are not free ({free})")
    pools = {f: given.get(f, "partial") for f in free}
    for name, kind in pools.items():
        if kind not in POOLINGS:
            raise ValueError(
                f"unknown pooling {kind!r} for {name}; choose one of {', '.join(POOLINGS)}"
            )
    if all(kind == "shared" for kind in pools.values()):
        raise ValueError(
            "every free parameter is shared: a population fit needs one partially pooled or "
            "per-sample parameter (pooling='partial' or 'per-sample' for at least one)"
        )
    return pools


def _design(covariates, names):
    """(sample -> {factor: level}, the (n, k) covariates, the k labels)."""
    groups = {n: {} for n in names}
    columns, labels = [np.ones(len(names))], ["mean"]
    for factor, levels in (covariates or {}).items():
        missing = [n for n in names if n not in levels]
        if missing:
            raise ValueError(
                f"covariates[{factor!r}] has no level for sample(s) {', '.join(map(repr, missing))}"
            )
        values = [str(levels[n]) for n in names]
        for n, v in zip(names, values, strict=True):
            groups[n][str(factor)] = v
        found = sorted(set(values))
        for level in found[1:]:  # the first is the reference
            columns.append(np.array([v == level for v in values], dtype=float))
            labels.append(f"{factor}={level}")
    return groups, np.column_stack(columns), labels


def _map(dask, function, tasks):
    """``function`` over ``tasks``, here or as one task each on a Dask client."""
    if dask is None:
        return [function(t) for t in tasks]
    return dask.gather(dask.map(function, tasks, pure=False))


def _independent(task) -> FitResult:
    name, model, experiments, free, bounds, options = task
    try:
        return fit(model, experiments, free, bounds=bounds, solver=options)
    except ValueError as exc:
        raise ValueError(f"sample {name!r}: {exc}") from None


def _shrunk(task) -> FitResult:
    """A sample fitted again with the population as the prior (see the module)."""
    name, alone, params, mean, width, bounds, options = task
    started = time.perf_counter()
    # shared (no spread, given or estimated): held at the population's value
    held = [j for j in range(len(params)) if width[j] == 0]
    fitted = [j for j in range(len(params)) if j not in held]
    model = alone.model
    if held:
        values = [float(params[j].from_fitted(mean[j])) for j in held]
        model = apply(model, tuple(params[j] for j in held), values)
    names = [params[j].name for j in fitted]
    given = {k: v for k, v in (bounds or {}).items() if k in names}
    sub = free_parameters(model, names, given)
    experiments = tuple(
        e.with_sigma(s) for e, s in zip(alone.experiments, alone.sigma, strict=True)
    )
    prior = (mean[fitted], width[fitted])  # (inf: a per-sample parameter, no prior)
    obj = Objective(model, sub, experiments, list(alone.sigma), options, prior=prior)
    u0 = np.array([float(p.to_fitted(current(model, p.name, p.owner))) for p in sub])
    result = _descend(obj, u0)
    notes = [] if result.success else [f"the fit stopped before converging: {result.message}"]
    return build_result(obj, result, (False,) * len(experiments), notes, "fisher", started)


def _prior_width(hyper, x) -> np.ndarray:
    """Each pooled parameter's prior width for a sample of covariates x: the spread and the
    uncertainty of the population's mean there, sqrt(tau^2 + x^T Cov(B_j) x); 0 where the
    spread is 0 (a shared parameter, or a spread estimated as none: held at the mean)."""
    k, p = hyper.coefficients.shape
    x = np.asarray(x, dtype=float)
    out = np.zeros(p)
    for j in range(p):
        if hyper.tau[j] > 0:
            idx = np.arange(k) * p + j  # (the coefficients of parameter j in B.ravel())
            var = x @ hyper.covariance[np.ix_(idx, idx)] @ x
            out[j] = np.sqrt(hyper.tau[j] ** 2 + max(float(var), 0.0))
    return out


def _population(params, pooled, pools, hyper, labels, groups) -> Population:
    names = tuple(params[j].name for j in pooled)
    mean, mean_ci, spread, spread_ci, effects, effects_ci = {}, {}, {}, {}, {}, {}
    log = {params[j].name: params[j].log for j in pooled}
    if hyper is not None:
        ci = hyper.coefficient_ci95()
        for i, j in enumerate(pooled):
            p = params[j]
            mean[p.name] = float(p.from_fitted(hyper.coefficients[0, i]))
            mean_ci[p.name] = tuple(float(p.from_fitted(v)) for v in ci[0, i])
            spread[p.name] = float(hyper.tau[i])
            spread_ci[p.name] = tuple(float(v) for v in hyper.tau_ci95[i])
            shift = (lambda v: float(np.exp(v))) if p.log else float
            effects[p.name] = {
                lab: shift(hyper.coefficients[c, i]) for c, lab in enumerate(labels) if c
            }
            effects_ci[p.name] = {
                lab: tuple(shift(v) for v in ci[c, i]) for c, lab in enumerate(labels) if c
            }
    return Population(
        free=names,
        pooling={n: pools[n] for n in names},
        mean=mean,
        mean_ci95=mean_ci,
        spread=spread,
        spread_ci95=spread_ci,
        effects=effects,
        effects_ci95=effects_ci,
        groups=groups,
        deviance=float("nan") if hyper is None else hyper.deviance,
        log_scale=log,
    )

"""``sample_posterior(model, experiments, free=...) -> Posterior``: Bayesian intervals by MCMC.

The posterior of the free parameters given the data, p(u | d) ~ p(d | u) p(u), sampled by
emcee's affine-invariant ensemble (Goodman & Weare 2010; Foreman-Mackey et al. 2013) in the
fitted coordinates of :mod:`poromech.fitting.parameters` (ln p for the positive parameters):

* the likelihood is Gaussian, ln p(d | u) = -chi^2/2, with the noise levels given, or
  estimated by the least-squares fit (:func:`poromech.fit`) that also starts the walkers
  (drawn about its best fit with its standard errors) and then held fixed;
* each prior is one of :class:`LogNormal`, :class:`Normal`, :class:`Uniform` (their values
  with units), on the parameter's value; a parameter without one has a flat prior in its
  fitted coordinate (log-uniform for a positive one) within its bounds;
* the forward runs of each half of the walkers (emcee's stretch move updates the ensemble
  in two halves, ``vectorize``) are one :func:`poromech.solve_batch` per transient test,
  spread over a Dask cluster with ``client=``; a steady test's are exact steady states, in
  this process; a walker whose run fails has probability zero.

The result holds the chain and, from its second half with the walkers grouped into
:data:`CHAINS` chains, ArviZ's R-hat and effective sample sizes, the posterior means and the
equal-tailed 95 % credible intervals; :meth:`Posterior.to_arviz` gives the InferenceData and
:meth:`Posterior.plot` ArviZ's pair plot. emcee and ArviZ come with the ``bayes`` extra.

Given a :class:`~poromech.fitting.population.PopulationFit`, the posterior is the
population's, hierarchical: its means, shifts and spreads with every sample's parameters,
in the normal approximation of each sample's likelihood that the population fit made.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from poromech import units
from poromech.fitting.experiment import Experiment
from poromech.fitting.fitter import _experiments, fit, resolve_model, resolve_solver
from poromech.fitting.forward import evaluate, run_options
from poromech.fitting.parameters import apply
from poromech.material import Material

__all__ = ["CHAINS", "LogNormal", "Normal", "Posterior", "Uniform", "sample_posterior"]

#: The walkers are grouped into this many chains for R-hat and the effective sample sizes.
CHAINS = 4
#: The walkers start about the fit's best fit, spread by this many of its standard errors
#: (the posterior's width where it is nearly normal: little of the chain is burn-in).
BALL = 1.0


def _si(name: str, value) -> float:
    return float(units.to_si(name, value))


@dataclass(frozen=True)
class LogNormal:
    """A log-normal prior: ln p normal about ln ``median`` with standard deviation ``sigma``."""

    median: object
    sigma: float

    def check(self, name: str) -> None:
        """A ValueError naming ``name`` unless the median (in its units) is > 0 and
        sigma > 0."""
        if not _si(name, self.median) > 0 or not float(self.sigma) > 0:
            raise ValueError(
                f"the prior of {name}: LogNormal needs a median > 0 and sigma > 0, got "
                f"median = {self.median!r}, sigma = {self.sigma!r}"
            )

    def logpdf(self, name: str, value: np.ndarray) -> np.ndarray:
        m, s = math.log(_si(name, self.median)), float(self.sigma)
        with np.errstate(divide="ignore", invalid="ignore"):
            z = (np.log(value) - m) / s
            return np.where(value > 0, -0.5 * z * z - np.log(value * s), -np.inf)


@dataclass(frozen=True)
class Normal:
    """A normal prior on the value: ``mean`` and standard deviation ``sd`` (with units)."""

    mean: object
    sd: object

    def check(self, name: str) -> None:
        """A ValueError naming ``name`` unless sd (in its units) is > 0."""
        _si(name, self.mean)
        if not _si(name, self.sd) > 0:
            raise ValueError(f"the prior of {name}: Normal needs sd > 0, got {self.sd!r}")

    def logpdf(self, name: str, value: np.ndarray) -> np.ndarray:
        z = (value - _si(name, self.mean)) / _si(name, self.sd)
        return -0.5 * z * z


@dataclass(frozen=True)
class Uniform:
    """A uniform prior on the value between ``lower`` and ``upper`` (with units)."""

    lower: object
    upper: object

    def check(self, name: str) -> None:
        """A ValueError naming ``name`` unless lower < upper (in their units)."""
        if not _si(name, self.lower) < _si(name, self.upper):
            raise ValueError(
                f"the prior of {name}: Uniform needs lower < upper, got {self.lower!r} and "
                f"{self.upper!r}"
            )

    def logpdf(self, name: str, value: np.ndarray) -> np.ndarray:
        lo, hi = _si(name, self.lower), _si(name, self.upper)
        return np.where((value >= lo) & (value <= hi), 0.0, -np.inf)


PRIORS = (LogNormal, Normal, Uniform)


@dataclass(frozen=True, eq=False)
class Posterior:
    """The result of :func:`sample_posterior`.

    Attributes
    ----------
    free : tuple of str
    chain : ndarray
        (steps, walkers, p): the values (SI) of every walker at every step.
    log_prob : ndarray
        (steps, walkers): the log posterior there (up to a constant).
    acceptance : ndarray
        (walkers,): each walker's acceptance fraction.
    mean, sd : dict
        The posterior means and standard deviations (SI) over the second half (every
        walker).
    ci95 : dict
        The equal-tailed 95 % credible interval of each parameter (SI), from the same.
    rhat, ess : dict
        ArviZ's rank-normalised R-hat and bulk effective sample size of each parameter,
        the walkers grouped into :data:`CHAINS` chains over the second half.
    fit : FitResult or PopulationFit
        The least-squares fit that started the walkers (and estimated the noise levels), or
        the population fit whose hierarchical posterior this is.
    seed : int
    time : float
        Of the whole run [s].
    nsolves : int
        Forward runs of the sampling.
    per_sample : dict or None
        For a population: each pooled parameter's draws in every sample, name -> array
        (steps // 2, walkers, samples) SI, from the second half (the samples in the order
        of ``fit.samples``).
    """

    free: tuple[str, ...]
    chain: np.ndarray
    log_prob: np.ndarray
    acceptance: np.ndarray
    mean: dict
    sd: dict
    ci95: dict
    rhat: dict
    ess: dict
    fit: object
    seed: int
    time: float
    nsolves: int
    per_sample: dict = None

    def draws(self) -> np.ndarray:
        """(chains, draws, p): the second half, walkers grouped into :data:`CHAINS` chains
        (each chain one group's walkers one after another)."""
        return _grouped(self.chain)

    def to_arviz(self):
        """The draws as an :class:`arviz.InferenceData` (posterior group; the walkers grouped
        into :data:`CHAINS` chains over the second half), with the log posterior."""
        az = _arviz()
        d = self.draws()
        lp = _grouped(self.log_prob[..., None])[..., 0]
        posterior = {name: d[..., j] for j, name in enumerate(self.free)}
        dims, coords = {}, {}
        if self.per_sample:
            coords["sample"] = list(self.fit.samples)
            for name, values in self.per_sample.items():
                posterior[name] = _chains(values)
                dims[name] = ["sample"]
        return az.from_dict(
            posterior=posterior, sample_stats={"lp": lp}, dims=dims or None, coords=coords or None
        )

    def plot(self, **kwargs):
        """ArviZ's pair plot (corner-style: each pair's draws, each marginal's density) of the
        draws in the fitted coordinates' units (SI); ``kwargs`` go to ``arviz.plot_pair``."""
        az = _arviz()
        options = dict(kind="kde", marginals=True)
        options.update(kwargs)
        axes = az.plot_pair(self.to_arviz(), **options)
        return np.ravel(axes)[0].figure

    def report(self) -> str:
        """The posterior means, standard deviations, credible intervals and diagnostics."""
        from poromech.fitting.report import format_interval, format_value

        steps, walkers, _ = self.chain.shape
        if self.per_sample is None:
            what = self.fit.model.name
        else:
            first = next(iter(self.fit.samples.values()))
            what = f"the population of {first.model.name} ({len(self.fit.samples)} samples)"
        lines = [
            f"[[Posterior of {what}: {walkers} walkers x {steps} steps, seed {self.seed}]]",
            f"    {self.nsolves} forward solves in {self.time:.3g} s; acceptance "
            f"{np.mean(self.acceptance):.2f}; statistics over the second half, the walkers in "
            f"{CHAINS} chains",
            "[[Parameters]] mean +/- sd, 95% credible interval, R-hat, ESS",
        ]
        for name in self.free:
            m, (lo, hi) = self.mean[name], self.ci95[name]
            lines.append(
                f"    {name} = {format_value(m)} +/- {format_value(self.sd[name], 3)} "
                f"{format_interval(lo, m, hi)}  R-hat {self.rhat[name]:.4f}  "
                f"ESS {self.ess[name]:.0f}"
            )
        return "\n".join(lines)


def _arviz():
    with warnings.catch_warnings():  # (its notice of a coming refactor, on import)
        warnings.simplefilter("ignore", FutureWarning)
        import arviz

    return arviz


def _grouped(chain: np.ndarray) -> np.ndarray:
    """(steps, walkers, q) -> (CHAINS, draws, q) over the second half (:func:`_chains`)."""
    return _chains(chain[chain.shape[0] // 2 :])


def _chains(half: np.ndarray) -> np.ndarray:
    """(steps, walkers, q) -> (CHAINS, draws, q): the walkers in CHAINS groups of
    consecutive ones, as many in each (up to CHAINS - 1 left out of the diagnostics where
    the walkers do not divide evenly; the means and intervals use all), each group's
    walkers one after another."""
    steps, walkers, q = half.shape
    groups = np.array_split(np.arange(walkers), CHAINS)
    size = min(len(g) for g in groups)
    out = [half[:, g[:size], :].transpose(1, 0, 2).reshape(-1, q) for g in groups]
    return np.stack(out)


def check_settings(p: int, walkers, steps, seed) -> None:
    """A ValueError naming the setting unless ``walkers`` is even and at least 2 p + 2 (emcee's
    ensemble for p free parameters), ``steps`` at least 20 and ``seed`` an integer >= 0."""
    if not (isinstance(walkers, int) and walkers >= 2 * p + 2 and walkers % 2 == 0):
        raise ValueError(
            f"walkers must be an even integer >= 2 * {p} + 2 = {2 * p + 2} (emcee's "
            f"ensemble for {p} free parameters), got {walkers!r}"
        )
    if isinstance(steps, bool) or not (isinstance(steps, int) and steps >= 20):
        raise ValueError(f"steps must be an integer >= 20, got {steps!r}")
    if isinstance(seed, bool) or not (isinstance(seed, int | np.integer) and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")


def sample_posterior(
    model,
    experiments: Experiment | Sequence[Experiment] | None = None,
    free: Sequence[str] | None = None,
    material: Material | None = None,
    *,
    priors: dict | None = None,
    walkers: int = 32,
    steps: int = 2000,
    seed: int = 0,
    bounds: dict | None = None,
    solver: dict | None = None,
    client=None,
    progress: bool = False,
    start=None,
) -> Posterior:
    """Sample the posterior of a model's free parameters given the data (emcee).

    With a :class:`~poromech.fitting.population.PopulationFit` for ``model`` (and nothing
    else but ``walkers``, ``steps``, ``seed``, ``progress``), the hierarchical posterior
    of the population instead: its means (and shifts) and spreads, with each sample's
    parameters, in the normal approximation of each sample's likelihood that the
    population fit made (no forward runs; :func:`_population_posterior`).

    Parameters
    ----------
    model, experiments, free, material, bounds, solver
        As for :func:`poromech.fit` (which runs first: its best fit starts the walkers and
        its noise levels, where not given, are used).
    priors : dict, optional
        name -> :class:`LogNormal`, :class:`Normal` or :class:`Uniform` (values with
        units); a parameter not named has a flat prior in its fitted coordinate.
    walkers : int
        emcee's walkers: even, at least twice the free parameters plus two.
    steps : int
        Steps of every walker (at least 20); the statistics use the second half.
    seed : int
        Of the walkers' start and of emcee's moves: the same seed, the same chain.
    client : dask.distributed.Client or str, optional
        Spread each step's forward runs over a Dask cluster (a client, a scheduler's
        address or ``"local"``: :func:`poromech.batch.connected`, for the whole run).
    progress : bool
        emcee's progress bar.
    start : FitResult, optional
        The least-squares fit of these experiments and free parameters to start from
        (default: made here); a fit of other data is refused.

    Returns
    -------
    Posterior

    Raises
    ------
    ValueError
        Naming the argument, before any work: too few or an odd number of walkers, too few
        steps, a seed that is not an integer >= 0, a prior for a parameter that is not
        free, of an unknown kind, with values out of range or of the wrong units; a start
        fitted to other data; as :func:`poromech.fit`.
    ImportError
        Without emcee and ArviZ (``pip install poromech[bayes]``).
    """
    started = time.perf_counter()
    try:
        import emcee
    except ImportError as exc:
        raise ImportError(
            "sample_posterior needs emcee and ArviZ: pip install 'poromech[bayes]'"
        ) from exc
    from poromech.fitting.population import PopulationFit

    if client is not None:
        from poromech.batch import check_client

        check_client(client)
    if isinstance(model, PopulationFit):
        given = {"experiments": experiments, "free": free, "material": material,
                 "priors": priors, "bounds": bounds, "solver": solver, "client": client,
                 "start": start}  # fmt: skip
        extra = [k for k, v in given.items() if v is not None]
        if extra:
            raise ValueError(
                f"the posterior of a population takes no {', '.join(extra)}: its samples' "
                "fits and the population's model give them"
            )
        if model.inputs is None or not len(model.inputs["params"]):
            raise ValueError(
                "the population has no pooled parameter (every one per-sample): its "
                "posterior is each sample's own, pm.sample_posterior of its experiments"
            )
        check_settings(_population_dims(model), walkers, steps, seed)
        return _population_posterior(emcee, model, walkers, steps, seed, progress, started)
    if experiments is None or free is None:
        raise ValueError("sample_posterior needs the experiments and the free parameters")
    free = list(free)
    p = len(free)
    check_settings(p, walkers, steps, seed)
    priors = dict(priors or {})
    for name, prior in priors.items():
        if name not in free:
            raise ValueError(f"priors names {name!r}, which is not free ({free})")
        if not isinstance(prior, PRIORS):
            raise ValueError(
                f"the prior of {name} must be a LogNormal, Normal or Uniform, got {prior!r}"
            )
        try:
            prior.check(name)
        except units.UnitsError as exc:
            raise ValueError(f"the prior of {name}: {exc}") from None
    experiments = _experiments(experiments)
    options = resolve_solver(solver)
    base = resolve_model(model, material)
    if start is None:
        start = fit(base, experiments, free, bounds=bounds, solver=options)
    elif tuple(start.free) != tuple(free) or not _same_data(start.experiments, experiments):
        raise ValueError(
            "start must be the fit of these experiments with these free parameters "
            f"({tuple(free)}); it fitted {start.free} to other data"
        )
    held = tuple(e.with_sigma(s) for e, s in zip(start.experiments, start.sigma, strict=True))
    target = _LogPosterior(start.model, start.parameters, held, priors, options, None)
    rng = np.random.default_rng(seed)
    u_hat = np.asarray(start.coordinates, dtype=float)
    cov = np.nan_to_num(np.asarray(start.fitted_covariance, dtype=float), posinf=1.0)
    scale = np.sqrt(np.clip(np.diag(cov), 1e-12, 1.0))
    u0 = u_hat + BALL * scale * rng.standard_normal((walkers, p))
    lo = np.array([q.fitted_bounds[0] for q in start.parameters])
    hi = np.array([q.fitted_bounds[1] for q in start.parameters])
    u0 = np.clip(u0, lo, hi)
    sampler = emcee.EnsembleSampler(walkers, p, target, vectorize=True)
    sampler.random_state = np.random.RandomState(seed).get_state()
    with contextlib.ExitStack() as stack:
        if client is not None:
            from poromech.batch import connected

            target.client = stack.enter_context(connected(client))
        sampler.run_mcmc(u0, steps, progress=progress)
    coords = sampler.get_chain()  # (steps, walkers, p) in the fitted coordinates
    values = np.empty_like(coords)
    for j, q in enumerate(start.parameters):
        values[..., j] = q.from_fitted(coords[..., j])
    return _posterior(free, values, sampler, start, seed, started, target.solves)


def _same_problem(a, b) -> bool:
    """Whether two problems are equal (their loads may be arrays: compared element-wise)."""
    if a is b:
        return True
    if type(a) is not type(b):
        return False
    if not dataclasses.is_dataclass(a):
        return bool(a == b)
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            if not np.array_equal(np.asarray(x), np.asarray(y)):
                return False
        elif x != y:
            return False
    return True


def _same_data(a, b) -> bool:
    return len(a) == len(b) and all(
        _same_problem(x.problem, y.problem)
        and x.observed == y.observed
        and np.array_equal(x.data, y.data)
        and (x.t is None) == (y.t is None)
        and (x.t is None or np.array_equal(x.t, y.t))
        for x, y in zip(a, b, strict=True)
    )


class _LogPosterior:
    """ln p(u | d) up to a constant for an array of walkers (rows of fitted coordinates)."""

    def __init__(self, model, params, experiments, priors, options, client):
        self.model, self.params, self.experiments = model, params, experiments
        self.priors, self.options, self.client = priors, options, client
        self.solves = 0

    def __call__(self, U: np.ndarray) -> np.ndarray:
        U = np.atleast_2d(U)
        out = np.zeros(U.shape[0])
        models = [None] * U.shape[0]
        for i, u in enumerate(U):
            out[i] = self._prior(u)
            if not np.isfinite(out[i]):
                continue
            try:
                values = [float(q.from_fitted(x)) for q, x in zip(self.params, u, strict=True)]
                models[i] = apply(self.model, self.params, values)
            except ValueError:
                out[i] = -np.inf
        alive = [i for i, m in enumerate(models) if m is not None]
        for e in self.experiments:
            if not alive:
                break
            y = self._responses(e, [models[i] for i in alive])
            r = (y - e.data) / e.sigma
            chi2 = np.sum(r * r, axis=1)
            out[alive] += np.where(np.isfinite(chi2), -0.5 * chi2, -np.inf)
        return out

    def _prior(self, u) -> float:
        total = 0.0
        for q, x in zip(self.params, u, strict=True):
            lo, hi = q.fitted_bounds
            if not lo <= x <= hi:
                return -math.inf
            prior = self.priors.get(q.name)
            if prior is not None:
                value = float(q.from_fitted(x))
                # the density of the fitted coordinate: times dvalue/du (= value in log space)
                total += float(prior.logpdf(q.name, np.array(value)))
                total += math.log(value) if q.log else 0.0
        return total

    def _responses(self, e, models) -> np.ndarray:
        """(walkers, points): the response of each model to the experiment (NaN where a run
        failed); one solve_batch for a transient test of the slab (a radial body's, which the
        batched engine does not take, one run per walker)."""
        from poromech.batch import solve_batch
        from poromech.problems import RADIAL_PROBLEMS

        self.solves += len(models)
        if e.t is None or isinstance(e.problem, RADIAL_PROBLEMS):  # (a steady test: exact)
            return np.array([evaluate(m, e, self.options).values for m in models])
        options = run_options(e.problem, self.options)
        batch = solve_batch(models, e.problem, float(e.t[-1]), e.t, client=self.client, **options)
        return np.asarray(getattr(batch, e.observed), dtype=float)


def _posterior(free, values, sampler, start, seed, started, solves) -> Posterior:
    az = _arviz()
    chain = np.asarray(values)
    grouped = _grouped(chain)
    half = chain[chain.shape[0] // 2 :].reshape(-1, len(free))  # every walker's second half
    data = {name: grouped[..., j] for j, name in enumerate(free)}
    rhat = az.rhat(az.convert_to_dataset(data))
    ess = az.ess(az.convert_to_dataset(data))
    for a in (chain,):
        a.setflags(write=False)
    lp = np.asarray(sampler.get_log_prob())
    lp.setflags(write=False)
    return Posterior(
        free=tuple(free),
        chain=chain,
        log_prob=lp,
        acceptance=np.asarray(sampler.acceptance_fraction),
        mean={n: float(half[:, j].mean()) for j, n in enumerate(free)},
        sd={n: float(half[:, j].std(ddof=1)) for j, n in enumerate(free)},
        ci95={
            n: tuple(float(v) for v in np.quantile(half[:, j], [0.025, 0.975]))
            for j, n in enumerate(free)
        },
        rhat={n: float(rhat[n]) for n in free},
        ess={n: float(ess[n]) for n in free},
        fit=start,
        seed=int(seed),
        time=time.perf_counter() - started,
        nsolves=solves,
    )


def _population_dims(fit) -> int:
    """The coordinates of a population's posterior: its coefficients and its spreads."""
    k = fit.inputs["X"].shape[1]
    return k * len(fit.inputs["params"]) + int(np.count_nonzero(fit.inputs["spread"]))


def _population_posterior(emcee, fit, walkers, steps, seed, progress, started) -> Posterior:
    """The hierarchical posterior of a population (see :func:`sample_posterior`).

    The coordinates are the coefficients B (the mean of the reference group and the
    covariates' shifts, in the fitted coordinates) and ln tau of each partially pooled
    parameter; the likelihood is the normal model of :mod:`~poromech.fitting.hierarchy`
    (each sample's fit a draw of N(B^T x_s, T + C_s)); the priors are flat in B and in tau
    (uniform on the spread, within TAU_RANGE: a flat prior in ln tau would not be proper
    near tau = 0). Each retained draw also draws every sample's parameters given it
    (:func:`~poromech.fitting.hierarchy.conditional`).
    """
    from poromech.fitting import hierarchy

    inputs = fit.inputs
    params, U, C, X = inputs["params"], inputs["U"], inputs["C"], inputs["X"]
    spread, labels = inputs["spread"], inputs["labels"]
    k, p = X.shape[1], len(params)
    free_tau = np.flatnonzero(spread)
    lo, hi = (math.log(v) for v in hierarchy.TAU_RANGE)

    def unpack(Z):
        B = Z[:, : k * p].reshape(-1, k, p)
        tau = np.zeros((Z.shape[0], p))
        tau[:, free_tau] = np.exp(Z[:, k * p :])
        return B, tau

    def log_prob(Z):
        Z = np.atleast_2d(Z)
        inside = np.all((Z[:, k * p :] >= lo) & (Z[:, k * p :] <= hi), axis=1)
        out = np.full(Z.shape[0], -np.inf)
        if inside.any():
            B, tau = unpack(Z[inside])
            # uniform in tau: the density of ln tau carries tau
            out[inside] = hierarchy.log_likelihood(B, tau, U, C, X) + np.sum(
                Z[inside, k * p :], axis=1
            )
        return out

    est = hierarchy.estimate(U, C, X, spread)
    rng = np.random.default_rng(seed)
    se = np.sqrt(np.clip(np.diag(est.covariance), 1e-12, None))
    z_tau = np.log(np.clip(est.tau[free_tau], 0.05, None))  # (a spread at 0: started at 0.05)
    z0 = np.concatenate([est.coefficients.ravel(), z_tau])
    scale = np.concatenate([se, np.full(free_tau.size, 0.3)])
    Z0 = z0 + BALL * scale * rng.standard_normal((walkers, z0.size))
    Z0[:, k * p :] = np.clip(Z0[:, k * p :], lo, hi)
    sampler = emcee.EnsembleSampler(walkers, z0.size, log_prob, vectorize=True)
    sampler.random_state = np.random.RandomState(seed).get_state()
    sampler.run_mcmc(Z0, steps, progress=progress)
    coords = sampler.get_chain()  # (steps, walkers, d)
    names, columns = [], []
    B, tau = unpack(coords.reshape(-1, coords.shape[-1]))
    for j, q in enumerate(params):
        names.append(f"mean_{q.name}")
        columns.append(q.from_fitted(B[:, 0, j]))
        for c in range(1, k):
            names.append(f"shift_{q.name}[{labels[c]}]")
            columns.append(np.exp(B[:, c, j]) if q.log else B[:, c, j])
        if spread[j]:
            names.append(f"spread_{q.name}")
            columns.append(tau[:, j])
    values = np.stack(columns, axis=-1).reshape(*coords.shape[:2], len(names))
    half = coords[coords.shape[0] // 2 :]
    Bh, th = unpack(half.reshape(-1, half.shape[-1]))
    theta = hierarchy.conditional(Bh, th, U, C, X, rng)  # (draws, samples, p)
    per_sample = {
        q.name: q.from_fitted(theta[:, :, j]).reshape(*half.shape[:2], U.shape[0])
        for j, q in enumerate(params)
    }
    post = _posterior(names, values, sampler, fit, seed, started, 0)
    return dataclasses.replace(post, per_sample=per_sample)

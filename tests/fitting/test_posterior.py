"""sample_posterior: emcee's chain against the Fisher interval where the problem is nearly
linear, its diagnostics, reproducibility, priors with units and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm

pytest.importorskip("emcee")
pytest.importorskip("arviz")

TRUE = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
FREE = ["M", "k0"]


def permeation(points: int = 8, noise: float = 0.002, seed: int = 1) -> pm.Experiment:
    """A steady permeation test (the flux at several pressure drops), exact steady states
    plus known noise: a cheap forward model, nearly linear in ln M and ln k0 at 0.2 % noise."""
    dp = np.linspace(2e3, 20e3, points)
    problem = pm.FluidDriven(pressure_drop=dp)
    flux = pm.steady_state(pm.model("nonlinear-kKC", material=TRUE), problem, points=2).flux
    sigma = noise * float(np.max(flux))
    data = flux + sigma * np.random.default_rng(seed).standard_normal(dp.size)
    return pm.Experiment(problem, flux=data, sigma=sigma, name="permeation")


@pytest.mark.slow
def test_the_posterior_agrees_with_the_fisher_interval_where_nearly_linear():
    post = pm.sample_posterior(
        "nonlinear-kKC", permeation(points=5), FREE, material=TRUE.replace(M=80e3), walkers=32,
        steps=2000, seed=0,
    )  # fmt: skip
    fit = post.fit
    draws = np.log(post.draws())  # the fitted coordinates, where the problem is near linear
    for j, name in enumerate(FREE):
        mean, sd = draws[..., j].mean(), draws[..., j].std(ddof=1)
        fisher_sd = fit.stderr[name] / fit.params[name]
        assert abs(mean - np.log(fit.params[name])) <= 0.1 * sd, name
        assert sd == pytest.approx(fisher_sd, rel=0.2), name
        assert post.rhat[name] < 1.01, name
        lo, hi = post.ci95[name]
        assert lo < fit.params[name] < hi
    assert 0.2 < np.mean(post.acceptance) < 0.9


@pytest.fixture(scope="module")
def short():
    return pm.sample_posterior(
        "nonlinear-kKC", permeation(), FREE, material=TRUE, walkers=8, steps=40, seed=3
    )


def test_a_fixed_seed_gives_the_same_chain(short):
    again = pm.sample_posterior(
        "nonlinear-kKC", permeation(), FREE, material=TRUE, walkers=8, steps=40, seed=3
    )
    assert np.array_equal(again.chain, short.chain)
    other = pm.sample_posterior(
        "nonlinear-kKC", permeation(), FREE, material=TRUE, walkers=8, steps=40, seed=4
    )
    assert not np.array_equal(other.chain, short.chain)


def test_the_result_its_arviz_data_and_plot(short):
    assert short.chain.shape == (40, 8, 2) and short.log_prob.shape == (40, 8)
    assert short.draws().shape == (4, 20 * 2, 2)
    idata = short.to_arviz()
    assert set(idata.posterior.data_vars) == {"M", "k0"}
    assert idata.posterior.sizes["chain"] == 4
    assert set(short.rhat) == set(short.ess) == set(FREE)
    assert "R-hat" in short.report() and "8 walkers x 40 steps" in short.report()
    fig = short.plot()
    assert len(fig.axes) >= 3
    assert short.nsolves == 8 * 41  # the start and every step, one batch of 8 each


def test_a_prior_with_units_moves_the_posterior():
    """A tight log-normal prior at 40 kPa (given in kPa) pulls M there from the data's 50."""
    post = pm.sample_posterior(
        "nonlinear-kKC", permeation(noise=0.02), FREE, material=TRUE, walkers=8, steps=150,
        seed=0, priors={"M": pm.LogNormal("40 kPa", 0.01)},
    )  # fmt: skip
    assert post.mean["M"] == pytest.approx(40e3, rel=0.03)
    flat = pm.Uniform("1e-16 m^2", "1e-12 m^2")
    assert np.all(flat.logpdf("k0", np.array([1e-14])) == 0.0)
    assert np.all(np.isinf(flat.logpdf("k0", np.array([1e-11]))))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(walkers=5), "walkers must be an even"),
        (dict(walkers=4), "walkers must be an even"),
        (dict(steps=5), "steps must be"),
        (dict(priors={"phi0": pm.Uniform(0.1, 0.9)}), "not free"),
        (dict(priors={"M": (1, 2)}), "LogNormal, Normal or Uniform"),
        (dict(priors={"M": pm.LogNormal("50 kPa", 0.0)}), "sigma > 0"),
        (dict(priors={"M": pm.Normal("50 kPa", "-1 kPa")}), "sd > 0"),
        (dict(priors={"k0": pm.Uniform("1e-13 m^2", "1e-15 m^2")}), "lower < upper"),
        (dict(priors={"M": pm.Normal("40 m", "1 m")}), "the prior of M"),
        (dict(seed=None), "seed must be"),
        (dict(seed=-1), "seed must be"),
        (dict(client="localhost"), "client must be"),
    ],
)
def test_bad_input_is_refused(kwargs, match, monkeypatch):
    def no_fit(*args, **kwargs):
        raise AssertionError("the fit ran before the settings were checked")

    monkeypatch.setattr("poromech.fitting.posterior.fit", no_fit)
    with pytest.raises(ValueError, match=match):
        pm.sample_posterior("nonlinear-kKC", permeation(), FREE, material=TRUE, **kwargs)


def test_the_prior_in_the_fitted_coordinate():
    """A log-normal prior on p is a normal density of u = ln p (the Jacobian dp/du = p
    taken into the density of u): ln p(u) = -(u - ln m)^2 / (2 s^2) + const."""
    from poromech.fitting.parameters import free_parameters
    from poromech.fitting.posterior import _LogPosterior

    model = pm.model("nonlinear-kKC", material=TRUE)
    params = free_parameters(model, ["M"])
    target = _LogPosterior(model, params, (), {"M": pm.LogNormal("50 kPa", 0.3)}, {}, None)
    u = np.log(np.array([20e3, 50e3, 90e3]))
    got = np.array([target._prior([x]) for x in u])
    want = -0.5 * ((u - np.log(50e3)) / 0.3) ** 2
    assert np.allclose(got - got[1], want - want[1], rtol=1e-12, atol=1e-12)
    # a uniform prior on p is a density growing as p in u
    target = _LogPosterior(model, params, (), {"M": pm.Uniform("1 kPa", "1 MPa")}, {}, None)
    got = np.array([target._prior([x]) for x in u])
    assert np.allclose(got - got[1], u - u[1], rtol=1e-12)


def test_a_start_fitted_to_other_data_is_refused():
    e = permeation()
    other = pm.fit("nonlinear-kKC", permeation(seed=2), FREE, material=TRUE)
    with pytest.raises(ValueError, match="start must be the fit of these experiments"):
        pm.sample_posterior("nonlinear-kKC", e, FREE, material=TRUE, start=other, steps=20,
                            walkers=8)  # fmt: skip


@pytest.mark.slow
def test_the_cluster_gives_the_local_chain():
    """A creep test (transient: the walkers' runs are one solve_batch per half-ensemble, here
    on a Dask LocalCluster): the same chain as the local run, bit for bit (BLAS held to one
    thread locally, as on Dask's workers)."""
    distributed = pytest.importorskip("distributed")
    threadpoolctl = pytest.importorskip("threadpoolctl")
    creep = pm.Consolidation(load=-20e3, drainage="piston")
    t = np.geomspace(0.02, 3.0, 8) * TRUE.T_pe
    y = pm.solve(pm.model("nonlinear-kKC", material=TRUE), creep, t[-1], t).delta
    sigma = 0.02 * float(np.max(y))
    noisy = y + sigma * np.random.default_rng(0).standard_normal(t.size)
    e = pm.Experiment(creep, t=t, delta=noisy, sigma=sigma)
    args = dict(material=TRUE, walkers=8, steps=20, seed=1)
    with threadpoolctl.threadpool_limits(1):  # (the fit that starts both runs, here too)
        local = pm.sample_posterior("nonlinear-kKC", e, FREE, **args)
        with distributed.Client(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as client:
            remote = pm.sample_posterior("nonlinear-kKC", e, FREE, client=client, **args)
    assert np.array_equal(remote.chain, local.chain)
    assert remote.nsolves == local.nsolves == 8 * 21


# --- the hierarchical posterior of a population -------------------------------------------


@pytest.fixture(scope="module")
def permeation_population():
    """Six samples' permeation tests (exact steady states: cheap), k0 log-normal across them
    (geometric mean 1e-14 m^2, spread 0.3), fitted with M fixed."""
    rng = np.random.default_rng(21)
    samples, materials = {}, {}
    for i in range(6):
        mat = TRUE.replace(k0=1e-14 * float(np.exp(0.3 * rng.standard_normal())))
        dp = np.linspace(2e3, 20e3, 6)
        problem = pm.FluidDriven(pressure_drop=dp)
        flux = pm.steady_state(pm.model("nonlinear-kKC", material=mat), problem, points=2).flux
        sigma = 0.05 * float(np.max(flux))
        data = flux + sigma * rng.standard_normal(dp.size)
        samples[f"s{i}"] = pm.Experiment(problem, flux=data, sigma=sigma)
        materials[f"s{i}"] = TRUE
    return pm.fit_population("nonlinear-kKC", samples, ["k0"], material=materials)


def test_the_population_posterior_agrees_with_the_population_fit(permeation_population):
    pop = permeation_population
    post = pm.sample_posterior(pop, walkers=16, steps=800, seed=0)
    assert post.free == ("mean_k0", "spread_k0") and post.nsolves == 0
    lo, hi = pop.population.mean_ci95["k0"]
    a, b = post.ci95["mean_k0"]
    # flat priors: the mean's credible interval near the REML t interval (in ln k0)
    assert lo < post.mean["mean_k0"] < hi
    assert np.log(b / a) == pytest.approx(np.log(hi / lo), rel=0.3)
    s_lo, s_hi = pop.population.spread_ci95["k0"]
    assert s_lo <= np.median(post.chain[400:, :, 1]) <= s_hi
    assert post.rhat["mean_k0"] < 1.05
    # each sample's draws given the population: between its own fit and the population
    draws = post.per_sample["k0"]
    assert draws.shape == (400, 16, 6)
    for i, name in enumerate(pop.samples):
        m = np.exp(np.mean(np.log(draws[:, :, i])))
        assert m == pytest.approx(pop.samples[name].params["k0"], rel=0.1)
    idata = post.to_arviz()
    assert idata.posterior["k0"].dims == ("chain", "draw", "sample")
    assert "population of nonlinear-kKC (6 samples)" in post.report()


def test_the_population_posterior_takes_no_data(permeation_population):
    with pytest.raises(ValueError, match="takes no experiments"):
        pm.sample_posterior(permeation_population, permeation(), walkers=8, steps=20)
    with pytest.raises(ValueError, match="walkers must be"):
        pm.sample_posterior(permeation_population, walkers=2, steps=20)

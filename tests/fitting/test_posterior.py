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
        "nonlinear-kKC", permeation(), FREE, material=TRUE.replace(M=80e3), walkers=32,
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
    ],
)
def test_bad_input_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pm.sample_posterior("nonlinear-kKC", permeation(), FREE, material=TRUE, **kwargs)

"""Population fits: the REML population against its closed forms, and recovery of a known
population from synthetic data made by another path (the finite volumes)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import ndtri, stdtrit

import poromech as pm
from poromech.fitting import hierarchy

# --- the population's estimate (numbers only) ---------------------------------------------


def test_one_parameter_equal_errors_matches_the_closed_form():
    """Equal within-sample variances c: REML's spread is tau^2 = max(0, S^2 - c), S^2 the
    sample variance (n - 1), the mean the plain mean, its error sqrt((tau^2 + c)/n)."""
    rng = np.random.default_rng(3)
    n, c = 9, 0.04
    u = 1.0 + 0.5 * rng.standard_normal(n)
    h = hierarchy.estimate(u[:, None], np.full((n, 1, 1), c), np.ones((n, 1)), [True])
    s2 = u.var(ddof=1)
    assert h.tau[0] == pytest.approx(np.sqrt(s2 - c), rel=1e-4)
    assert h.coefficients[0, 0] == pytest.approx(u.mean(), rel=1e-10)
    se = np.sqrt((h.tau[0] ** 2 + c) / n)
    assert np.sqrt(h.covariance[0, 0]) == pytest.approx(se, rel=1e-4)
    lo, hi = h.coefficient_ci95()[0, 0]
    q = stdtrit(n - 1, 0.975)
    assert (lo, hi) == pytest.approx((u.mean() - q * se, u.mean() + q * se), rel=1e-4)
    # the spread's profile interval brackets it, and -2 ln L_R rises by 3.84 at its ends
    t_lo, t_hi = h.tau_ci95[0]
    assert 0 < t_lo < h.tau[0] < t_hi
    for end in (t_lo, t_hi):
        d = hierarchy._gls([end], u[:, None], np.full((n, 1, 1), c), np.ones((n, 1)))[2]
        assert d - h.deviance == pytest.approx(hierarchy.CHI2_95, abs=1e-3)


def test_no_spread_beyond_the_errors_gives_zero():
    """Estimates that scatter less than their own errors say: no spread (tau = 0)."""
    n, c = 8, 1.0
    u = np.linspace(-0.1, 0.1, n)
    h = hierarchy.estimate(u[:, None], np.full((n, 1, 1), c), np.ones((n, 1)), [True])
    assert h.tau[0] == 0.0 and h.tau_ci95[0, 0] == 0.0 and h.tau_ci95[0, 1] > 0


def test_a_covariate_shifts_the_mean_by_the_group_means():
    """Equal errors, two groups: the coefficients are the reference group's mean and the
    difference of the groups' means (least squares)."""
    rng = np.random.default_rng(4)
    u = np.concatenate([rng.normal(0.0, 0.3, 6), rng.normal(1.0, 0.3, 6)])
    X = np.column_stack([np.ones(12), np.r_[np.zeros(6), np.ones(6)]])
    h = hierarchy.estimate(u[:, None], np.full((12, 1, 1), 0.01), X, [True])
    assert h.coefficients[0, 0] == pytest.approx(u[:6].mean(), rel=1e-8)
    assert h.coefficients[1, 0] == pytest.approx(u[6:].mean() - u[:6].mean(), rel=1e-8)


def _stacked_deviance(tau, U, C, X):
    """-2 ln L_R written out on the stacked system: every sample's coordinates in one vector,
    a block-diagonal covariance, the design of each row built entry by entry."""
    n, p = U.shape
    k = X.shape[1]
    V = np.zeros((n * p, n * p))
    A = np.zeros((n * p, k * p))
    for s in range(n):
        V[s * p : (s + 1) * p, s * p : (s + 1) * p] = np.diag(np.square(tau)) + C[s]
        for j in range(p):
            for c in range(k):
                A[s * p + j, c * p + j] = X[s, c]  # mean of parameter j: sum_c x_c B[c, j]
    y = U.ravel()
    Vi = np.linalg.inv(V)
    H = A.T @ Vi @ A
    beta = np.linalg.solve(H, A.T @ Vi @ y)
    r = y - A @ beta
    return np.linalg.slogdet(V)[1] + r @ Vi @ r + np.linalg.slogdet(H)[1], beta.reshape(k, p)


def test_two_parameters_and_a_covariate_match_the_stacked_system():
    """k = 2 coefficients, p = 2 parameters, correlated errors: the estimate's deviance and
    coefficients are those of the stacked system, and its spreads minimise that."""
    rng = np.random.default_rng(8)
    n = 10
    X = np.column_stack([np.ones(n), np.r_[np.zeros(5), np.ones(5)]])
    truth = np.array([[1.0, -2.0], [0.5, 0.3]])
    C = np.empty((n, 2, 2))
    for s in range(n):
        a, b = rng.uniform(0.05, 0.2, 2)
        rho = rng.uniform(-0.8, 0.8)
        C[s] = [[a * a, rho * a * b], [rho * a * b, b * b]]
    U = X @ truth + rng.normal(0.0, [0.3, 0.2], (n, 2))
    U += np.array([rng.multivariate_normal([0, 0], c) for c in C])
    h = hierarchy.estimate(U, C, X, [True, True])
    d, B = _stacked_deviance(h.tau, U, C, X)
    assert h.deviance == pytest.approx(d, rel=1e-10)
    assert np.allclose(h.coefficients, B, rtol=1e-10)
    for j in range(2):  # a move of either spread raises the deviance
        for factor in (0.9, 1.1):
            tau = h.tau.copy()
            tau[j] *= factor
            assert _stacked_deviance(tau, U, C, X)[0] > d


def test_a_shared_parameter_has_no_spread_and_the_precision_weighted_mean():
    """tau fixed at 0: the mean is the precision-weighted mean of the estimates."""
    u = np.array([1.0, 1.2, 0.9, 1.1])
    c = np.array([0.01, 0.04, 0.02, 0.05])
    h = hierarchy.estimate(u[:, None], c[:, None, None], np.ones((4, 1)), [False])
    w = 1 / c
    assert h.tau[0] == 0.0
    assert h.coefficients[0, 0] == pytest.approx(np.sum(w * u) / np.sum(w), rel=1e-12)
    assert h.covariance[0, 0] == pytest.approx(1 / np.sum(w), rel=1e-12)


def test_a_samples_draws_given_the_population_are_the_conjugate_normal():
    """One parameter: u_s | (mu, tau) ~ N((u/c + mu/tau^2) / (1/c + 1/tau^2), 1/(1/c +
    1/tau^2)); a parameter without spread is the population's mean itself."""
    rng = np.random.default_rng(2)
    U, C = np.array([[1.0], [3.0]]), np.array([[[0.04]], [[0.25]]])
    B = np.full((20000, 1, 1), 2.0)
    tau = np.full((20000, 1), 0.3)
    d = hierarchy.conditional(B, tau, U, C, np.ones((2, 1)), rng)
    for s, (u, c) in enumerate([(1.0, 0.04), (3.0, 0.25)]):
        var = 1 / (1 / c + 1 / 0.09)
        mean = var * (u / c + 2.0 / 0.09)
        assert d[:, s, 0].mean() == pytest.approx(mean, abs=4 * np.sqrt(var / 20000))
        assert d[:, s, 0].var() == pytest.approx(var, rel=0.05)
    held = hierarchy.conditional(B[:3], np.zeros((3, 1)), U, C, np.ones((2, 1)), rng)
    assert np.all(held == 2.0)
    # two correlated parameters, the second held at its mean m1: the first is the conjugate
    # normal of its estimate corrected for the second's, u0 - C01/C11 (u1 - m1), with the
    # conditional variance 1/Ci00
    C2 = np.array([[[0.04, 0.03], [0.03, 0.09]]])
    U2 = np.array([[1.0, 0.5]])
    B2 = np.tile(np.array([[0.8, 0.2]]), (40000, 1, 1))
    tau2 = np.tile(np.array([0.3, 0.0]), (40000, 1))
    d2 = hierarchy.conditional(B2, tau2, U2, C2, np.ones((1, 1)), rng)
    u_t = 1.0 - 0.03 / 0.09 * (0.5 - 0.2)
    c_t = 1.0 / np.linalg.inv(C2[0])[0, 0]
    var = 1 / (1 / c_t + 1 / 0.09)
    mean = var * (u_t / c_t + 0.8 / 0.09)
    assert np.all(d2[:, 0, 1] == 0.2)
    assert d2[:, 0, 0].mean() == pytest.approx(mean, abs=4 * np.sqrt(var / 40000))
    assert d2[:, 0, 0].var() == pytest.approx(var, rel=0.05)
    # the likelihood of many (B, tau) at once is the stacked one's, less its REML term
    X = np.ones((2, 1))
    ll = hierarchy.log_likelihood(B[:1], tau[:1], U, C, X)[0]
    V = C[:, 0, 0] + 0.09
    assert ll == pytest.approx(-0.5 * np.sum(np.log(V) + (U[:, 0] - 2.0) ** 2 / V), rel=1e-12)


def test_too_few_samples_for_the_coefficients():
    with pytest.raises(ValueError, match="more samples than coefficients"):
        hierarchy.estimate(np.zeros((2, 1)), np.ones((2, 1, 1)), np.ones((2, 2)), [True])


# --- recovery of a known population -------------------------------------------------------

MU = {"M": 50e3, "k0": 1e-14}
TAU = {"M": 0.2, "k0": 0.25}
CREEP = pm.Consolidation(load=-20e3, drainage="piston")
NAMES = [f"plug{i + 1}" for i in range(9)]
NOISE = 0.12  # of the largest deflection: weak data (10 points per sample)


def _material(L, **values):
    return pm.Material(phi0=0.8, M=values["M"], poisson=0.25, k0=values["k0"], mu=1e-3, L=L)


def _population_draw():
    """Nine samples from the log-normal population: ln p at the nine normal quantiles
    (i - 1/2)/9 times the spread, about ln of the geometric mean, in a random order for
    each parameter (so the samples span the population as a draw would, without the draw's
    luck in their spread)."""
    rng = np.random.default_rng(11)
    z = ndtri((np.arange(9) + 0.5) / 9)
    return {k: MU[k] * np.exp(TAU[k] * rng.permutation(z / z.std(ddof=1))) for k in MU}, rng


def make_samples(noise: float = NOISE):
    """Each sample's creep test, made by the finite volumes (200 cells), with known noise
    (``noise`` of its largest deflection); and each sample's start and true values."""
    values, rng = _population_draw()
    samples, materials, truth = {}, {}, {}
    for i, name in enumerate(NAMES):
        L = 1.0e-3 + 0.05e-3 * i
        true = {k: float(values[k][i]) for k in MU}
        model = pm.model("nonlinear-kKC", material=_material(L, **true))
        t = np.geomspace(0.02, 3.0, 10) * _material(L, **MU).T_pe
        y = pm.solve(model, CREEP, t[-1], t, method="finite-volume", cells=200).delta
        sigma = noise * np.max(np.abs(y))
        data = y + sigma * rng.standard_normal(y.size)
        samples[name] = pm.Experiment(CREEP, t=t, delta=data, sigma=sigma, name="creep")
        materials[name] = _material(L, M=2 * MU["M"], k0=0.5 * MU["k0"])  # the starts
        truth[name] = true
    return samples, materials, truth


@pytest.fixture(scope="module")
def synthetic():
    return make_samples()


@pytest.fixture(scope="module")
def population(synthetic):
    samples, materials, _ = synthetic
    return pm.fit_population("nonlinear-kKC", samples, ["M", "k0"], material=materials)


def test_the_population_is_recovered(population):
    pop = population.population
    for k in MU:
        lo, hi = pop.mean_ci95[k]
        assert lo <= MU[k] <= hi, k
        assert TAU[k] / 2 <= pop.spread[k] <= 2 * TAU[k], k
        assert pop.spread_ci95[k][0] <= TAU[k] <= pop.spread_ci95[k][1], k
        assert pop.pooling[k] == "partial"


def test_pooled_estimates_are_closer_to_the_truth_than_independent_ones(synthetic, population):
    """With weak data (each sample's errors about as large as the spread between samples),
    the pooled estimates are closer to the truth: the RMS of the log error over every
    sample's estimates (empirical Bayes lowers the total error, Stein's effect; one
    parameter in one draw may do either)."""
    _, _, truth = synthetic
    alone, pooled = [], []
    for k in MU:
        alone += [np.log(population.independent[n].params[k] / truth[n][k]) for n in NAMES]
        pooled += [np.log(population.samples[n].params[k] / truth[n][k]) for n in NAMES]
        relative = [population.independent[n].stderr[k] / truth[n][k] for n in NAMES]
        assert np.median(relative) > TAU[k] / 3, k  # weak data: errors near the spread
    assert np.sqrt(np.mean(np.square(pooled))) < 0.9 * np.sqrt(np.mean(np.square(alone)))
    for n in NAMES:  # the prior narrows each interval, and each sample keeps its material
        for k in MU:
            a, b = population.samples[n].ci95[k]
            a0, b0 = population.independent[n].ci95[k]
            assert np.log(b / a) < np.log(b0 / a0)
        assert population.samples[n].material.L == synthetic[1][n].L


def test_report_figure_and_display(population):
    text = population.report()
    assert "[[Population]]" in text and "plug9" in text and "partial" in text
    md = population.report("markdown")
    assert md.startswith("### Population fit of nonlinear-kKC to 9 samples")
    fig = population.plot()
    assert [ax.get_title() for ax in fig.axes] == ["M", "k0"]
    assert fig.axes[0].get_xscale() == "log"
    html = population._repr_html_()
    assert "<svg" in html and "Population fit" in html
    with pytest.raises(ValueError, match="format"):
        population.report("pdf")


def test_a_shared_parameter_and_a_covariate(synthetic):
    samples, materials, _ = synthetic
    bath = {n: ("0.15 M" if i < 5 else "0.015 M") for i, n in enumerate(NAMES)}
    r = pm.fit_population(
        "nonlinear-kKC",
        samples,
        ["M", "k0"],
        material=materials,
        pooling={"M": "shared"},
        covariates={"bath": bath},
    )
    pop = r.population
    assert pop.pooling == {"M": "shared", "k0": "partial"} and pop.spread["M"] == 0.0
    held = {n: r.samples[n].material.M for n in NAMES}
    by_bath = {}
    for n, value in held.items():
        by_bath.setdefault(bath[n], set()).add(value)
    # one value for all samples of a group, the group's population value
    assert all(len(v) == 1 for v in by_bath.values())
    for n in NAMES:
        assert held[n] == pytest.approx(pop.mean_of("M", n), rel=1e-12)
        assert r.samples[n].free == ("k0",)
    assert set(pop.effects["k0"]) == {"bath=0.15 M"}  # "0.015 M" sorts first: the reference
    assert "(shared)" in r.report()


@pytest.mark.slow
def test_the_cluster_gives_the_local_numbers(synthetic):
    distributed = pytest.importorskip("distributed")
    threadpoolctl = pytest.importorskip("threadpoolctl")
    samples, materials, _ = synthetic
    few = {n: samples[n] for n in NAMES[:4]}
    mats = {n: materials[n] for n in NAMES[:4]}
    # Dask's workers hold BLAS to one thread; so does the local run here (more threads sum
    # the fits' small matrix products in another order: the same numbers to rounding)
    with threadpoolctl.threadpool_limits(1):
        local = pm.fit_population("nonlinear-kKC", few, ["M", "k0"], material=mats)
    with distributed.Client(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as client:
        remote = pm.fit_population("nonlinear-kKC", few, ["M", "k0"], material=mats, client=client)
    assert remote.population.mean == local.population.mean
    assert remote.population.spread == local.population.spread
    for n in few:
        assert remote.samples[n].params == local.samples[n].params


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (dict(samples="two"), "at least 3"),
        (dict(material="missing"), "no Material for sample"),
        (dict(pooling="pooled"), "unknown pooling"),
        (dict(pooling={"phi0": "shared"}), "not free"),
        (dict(pooling="shared"), "every free parameter is shared"),
        (dict(covariates={"bath": {"plug1": "a"}}), "no level for sample"),
        (dict(free="M"), "non-empty list"),
        (dict(covariates={"bath": {n: n for n in NAMES}}), "more samples than coefficients"),
        (
            dict(
                covariates={
                    "bath": {n: str(i % 2) for i, n in enumerate(NAMES)},
                    "zone": {n: str(i % 2) for i, n in enumerate(NAMES)},
                }
            ),
            "samples of its own level",
        ),  # fmt: skip
    ],
)
def test_bad_input_is_refused(synthetic, change, match):
    samples, materials, _ = synthetic
    args = dict(samples=samples, material=materials, free=["M", "k0"])
    if change.get("samples") == "two":
        change["samples"] = {n: samples[n] for n in NAMES[:2]}
    if change.get("material") == "missing":
        change["material"] = {n: materials[n] for n in NAMES[:3]}
    args.update(change)
    samples = args.pop("samples")
    with pytest.raises(ValueError, match=match):
        pm.fit_population("nonlinear-kKC", samples, **args)

"""Fits to synthetic data: known parameters plus seeded noise are recovered within the intervals.

The data are made by poromech itself at known parameters (a cartilage-like gel: M = 50 kPa,
k0 = 1e-14 m^2, 1.2 mm thick, drained through the piston), with the same solver options as
the fits (few cells and points, so that the whole file runs in well under a minute), plus
Gaussian noise from seeded generators.
"""

import numpy as np
import pytest

import poromech as pm
from poromech.fitting.forward import evaluate, scale_exponents

TRUE = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
#: Two factors of 2 off the truth: the hard start of the issue.
START = pm.Material(phi0=0.8, M=100e3, poisson=0.25, k0=2e-14, mu=1e-3, L=1.2e-3)
SOLVER = {"method": "engine", "rtol": 1e-5}
CREEP = pm.Consolidation(load=-20e3, drainage="piston")
RELAX = pm.Consolidation(
    displacement=pm.RampHold(0.1e-3, ramp_time=1.0 * TRUE.T_pe), drainage="piston"
)
T_CREEP = np.geomspace(0.01, 3.0, 30) * TRUE.T_pe
T_RELAX = np.linspace(0.1, 4.0, 30) * TRUE.T_pe
NOISE = 0.01  # of the largest |value|


def clean(problem, t, observed, model="nonlinear-kKC", material=TRUE):
    m = pm.model(model, material=material)
    return getattr(pm.solve(m, problem, t[-1], t_eval=t, **SOLVER), observed)


def noisy(problem, t, observed, seed, sigma_given=False, **kw):
    y = clean(problem, t, observed, **kw)
    sigma = NOISE * np.max(np.abs(y))
    data = y + sigma * np.random.default_rng(seed).standard_normal(y.size)
    return pm.Experiment(
        problem, t=t, **{observed: data}, sigma=sigma if sigma_given else None, name=observed
    ), sigma


def inside(result, truth: dict) -> dict:
    return {k: result.ci95[k][0] <= v <= result.ci95[k][1] for k, v in truth.items()}


@pytest.fixture(scope="module")
def creep():
    return noisy(CREEP, T_CREEP, "delta", seed=1)


@pytest.fixture(scope="module")
def relaxation():
    return noisy(RELAX, T_RELAX, "load", seed=2, sigma_given=True)


@pytest.fixture(scope="module")
def creep_fit(creep):
    return pm.fit("nonlinear-kKC", creep[0], free=["M", "k0"], material=START, solver=SOLVER)


@pytest.fixture(scope="module")
def relaxation_fit(relaxation):
    return pm.fit("nonlinear-kKC", relaxation[0], ["M", "k0"], START, solver=SOLVER)


def test_creep_fit_from_a_factor_two_off_recovers_the_parameters(creep, creep_fit):
    r = creep_fit
    assert r.success and r.warnings == ()
    assert inside(r, {"M": TRUE.M, "k0": TRUE.k0}) == {"M": True, "k0": True}
    assert r.init == {"M": START.M, "k0": START.k0}
    # a 1 % noise on 30 points fixes M and k0 to a few percent, not to nothing
    assert 1e-4 < r.stderr["M"] / r.params["M"] < 0.05
    assert 1e-4 < r.stderr["k0"] / r.params["k0"] < 0.05
    # the noise was estimated from the residuals: close to the noise put in, redchi 1
    assert r.sigma_estimated == (True,)
    assert r.sigma[0][0] == pytest.approx(creep[1], rel=0.35)
    assert r.redchi == pytest.approx(1.0, rel=1e-6)
    # the fitted material carries the fitted values and the fixed ones
    assert r.material.M == r.params["M"] and r.material.phi0 == TRUE.phi0
    assert r.material.poisson_ratio == pytest.approx(0.25)
    # intervals of positive parameters are positive; the covariance matches the errors
    assert np.sqrt(np.diag(r.covariance)) == pytest.approx([r.stderr["M"], r.stderr["k0"]])
    assert r.correlation[0, 1] == pytest.approx(
        r.covariance[0, 1] / (r.stderr["M"] * r.stderr["k0"])
    )
    assert r.nsolves >= r.nfev and r.nfailed == 0 and 0 < r.solve_time <= r.time


def test_creep_slopes_in_k0_are_exact_from_the_run():
    """k0 only stretches the time of a creep test: its slope is t d delta/dt, no extra run."""
    e = pm.Experiment(CREEP, t=T_CREEP, delta=np.ones(T_CREEP.size))
    m = pm.model("nonlinear-kKC", material=TRUE)
    assert scale_exponents(m, e, "k0") == (0.0, -1.0)
    assert scale_exponents(m, e, "M") is None  # M changes load/M: a run is needed
    tight = {**SOLVER, "rtol": 1e-8}  # runs accurate beyond the difference step
    base = evaluate(m, e, tight)
    h = 1e-4
    bumped = evaluate(pm.model("nonlinear-kKC", material=TRUE.replace(k0=TRUE.k0 * np.exp(h))),
                      e, tight)  # fmt: skip
    np.testing.assert_allclose(
        (bumped.values - base.values) / h, T_CREEP * base.rate, rtol=2e-3, atol=1e-3 * 1e-4
    )


def test_relaxation_fit_with_known_noise(relaxation, relaxation_fit):
    r = relaxation_fit
    assert r.success and r.sigma_estimated == (False,)
    assert inside(r, {"M": TRUE.M, "k0": TRUE.k0}) == {"M": True, "k0": True}
    # with the noise known, chi-square is the sum of squares of 30 standard normals
    assert 10 < r.chisqr < 60
    assert r.aic == pytest.approx(-2 * r.loglike + 2 * 2)
    assert r.bic == pytest.approx(-2 * r.loglike + 2 * np.log(30))


def test_joint_creep_and_relaxation_fit(creep, relaxation, creep_fit, relaxation_fit):
    r = pm.fit("nonlinear-kKC", [creep[0], relaxation[0]], ["M", "k0"], START, solver=SOLVER)
    assert r.success and r.ndata == 60 and len(r.best_fit) == 2
    assert inside(r, {"M": TRUE.M, "k0": TRUE.k0}) == {"M": True, "k0": True}
    assert r.sigma_estimated == (True, False)
    # two tests know more than either alone
    for name in ("M", "k0"):
        single = min(creep_fit.stderr[name], relaxation_fit.stderr[name])
        assert r.stderr[name] < single
    parts = r.split(r.residuals)
    assert [p.size for p in parts] == [30, 30]


def test_permeation_fit_against_the_exact_regression():
    """The linear model's flux is k0 dp/(mu L): the fit of k0 is the regression through 0."""
    dp = np.linspace(1e3, 10e3, 8)
    m = pm.model("linear", material=TRUE)
    q = pm.steady_state(m, pm.FluidDriven(pressure_drop=dp)).flux
    sigma = 0.02 * q.max()
    data = q + sigma * np.random.default_rng(7).standard_normal(dp.size)
    e = pm.Experiment(pm.FluidDriven(pressure_drop=dp), flux=data, sigma=sigma)
    r = pm.fit(m, e, ["k0"], TRUE.replace(k0=3e-14, poisson=0.25), ci="profile")
    c = TRUE.mu * TRUE.L
    k_hat = c * np.sum(data * dp) / np.sum(dp * dp)
    se = c * sigma / np.sqrt(np.sum(dp * dp))
    assert r.params["k0"] == pytest.approx(k_hat, rel=1e-8)
    assert r.stderr["k0"] == pytest.approx(se, rel=1e-6)
    # linear in k0: the profile interval is exactly k_hat -+ 1.96 se
    assert r.ci_method == "profile"
    assert r.ci95["k0"] == pytest.approx((k_hat - 1.959964 * se, k_hat + 1.959964 * se), rel=1e-4)
    assert r.chisqr == pytest.approx(np.sum(((k_hat * dp / c - data) / sigma) ** 2), rel=1e-6)
    assert r.nsolves < 40  # steady states: no time integration, and cheap


def test_permeation_fit_of_a_nonlinear_model():
    dp = np.linspace(1e3, 25e3, 10)
    problem = pm.FluidDriven(pressure_drop=dp)
    q = pm.steady_state(pm.model("nonlinear-kKC", material=TRUE), problem).flux
    data = q * (1 + 0.01 * np.random.default_rng(3).standard_normal(dp.size))
    r = pm.fit("nonlinear-kKC", pm.Experiment(problem, flux=data), ["M", "k0"], START)
    assert inside(r, {"M": TRUE.M, "k0": TRUE.k0}) == {"M": True, "k0": True}
    assert r.time < 2.0


@pytest.mark.parametrize("ci", ["fisher", "profile"])
def test_a_log_space_interval_past_the_floats_range_is_unbounded(ci):
    """Hencky elasticity with a constant permeability: a permeation test's flux barely
    depends on M, whose fitted ln M runs to ~20 with an error of thousands; exp of the
    interval's ends overflows, which is an interval without an end, not a failure (and the
    profile's trial values past the floats' range are failed runs)."""
    dp = np.linspace(1e3, 25e3, 10)
    problem = pm.FluidDriven(pressure_drop=dp)
    q = pm.steady_state(pm.model("nonlinear-kKC", material=TRUE), problem).flux
    data = q * (1 + 0.01 * np.random.default_rng(1).standard_normal(dp.size))
    r = pm.fit("nonlinear-k0", pm.Experiment(problem, flux=data), ["M", "k0"], START, ci=ci)
    assert r.ci95["M"][1] == np.inf and np.isfinite(r.ci95["k0"]).all()
    assert any(w.startswith("M is poorly identified") for w in r.warnings)


def test_equilibrium_stress_strain_fit_and_an_unidentifiable_permeability():
    """At rest the permeability plays no part: k0 gets zero information and a warning."""
    strain = np.linspace(0.02, 0.2, 8)
    problem = pm.Consolidation(displacement=strain * TRUE.L)
    load = pm.steady_state(pm.model("nonlinear-kKC", material=TRUE), problem).load
    sigma = 0.01 * np.abs(load).max()
    data = load + sigma * np.random.default_rng(4).standard_normal(load.size)
    e = pm.Experiment(problem, load=data, sigma=sigma)
    r = pm.fit("nonlinear-kKC", e, ["M", "k0"], START)
    assert TRUE.M == pytest.approx(r.params["M"], rel=0.05)
    assert inside(r, {"M": TRUE.M})["M"]
    assert r.stderr["k0"] == np.inf and r.ci95["k0"] == (0.0, np.inf)
    assert any(w.startswith("k0 is not identified") for w in r.warnings)
    assert not any(w.startswith("M ") for w in r.warnings)
    # the profile likelihood says the same: flat in k0 both ways, bounded in M
    p = pm.fit("nonlinear-kKC", e, ["M", "k0"], START, ci="profile")
    assert p.ci95["k0"] == (0.0, np.inf)
    flat = [w for w in p.warnings if w.startswith("the profile of")]
    assert len(flat) == 2 and all("of k0 is flat" in w for w in flat)
    lo, hi = p.ci95["M"]
    assert lo < TRUE.M < hi
    assert lo == pytest.approx(r.ci95["M"][0], rel=0.01)  # nearly linear in M here


def test_identifiability_warning_for_poisson_from_uniaxial_creep(creep):
    """Hencky elasticity's axial stress does not involve Lambda: poisson is not identified."""
    r = pm.fit("nonlinear-kKC", creep[0], ["M", "k0", "poisson"], TRUE, solver=SOLVER)
    poisson = [w for w in r.warnings if "poisson" in w]
    assert poisson and poisson[0].startswith("poisson is not identified")
    assert not any(w.startswith(("M ", "k0 ")) for w in r.warnings)
    assert np.isfinite(r.stderr["M"]) and np.isfinite(r.stderr["k0"])
    assert r.stderr["poisson"] == np.inf and r.ci95["poisson"] == (-1.0, 0.5)
    assert inside(r, {"M": TRUE.M, "k0": TRUE.k0}) == {"M": True, "k0": True}


def test_model_choice_picks_the_generating_model():
    t = np.geomspace(0.01, 3.0, 30) * TRUE.T_pe
    problem = pm.Consolidation(load=-25e3, drainage="piston")
    y = clean(problem, t, "delta")
    data = y + 0.003 * y.max() * np.random.default_rng(11).standard_normal(y.size)
    e = pm.Experiment(problem, t=t, delta=data)
    ranking = pm.compare_models(None, e, ["M", "k0"], START, solver=SOLVER)
    assert set(ranking.names) == set(pm.MODELS)
    assert ranking.best.model.name == "nonlinear-kKC"
    assert ranking.delta[1] > 4.0  # a clear case: the next model is far less likely
    assert ranking.weights.sum() == pytest.approx(1.0) and ranking.weights[0] > 0.8
    assert ranking["linear"].model.name == "linear"
    text = ranking.report()
    assert text.splitlines()[1].split()[:2] == ["1", "nonlinear-kKC"]
    assert f"{ranking.best.aic:.2f}" in text.splitlines()[1]
    html = ranking._repr_html_()
    assert "Model comparison" in html and "preferred: nonlinear-kKC" in html
    assert ranking.report("markdown").splitlines()[2].startswith("| 1 | nonlinear-kKC |")
    by_bic = pm.compare_models(
        ["nonlinear-kKC", pm.model("linear")], e, ["M", "k0"], START, criterion="bic",
        solver=SOLVER,
    )  # fmt: skip
    assert by_bic.names == ("nonlinear-kKC", "linear") and by_bic.criterion == "bic"


def test_prediction_band_covers_the_truth(creep_fit):
    other = pm.Consolidation(load=-10e3, drainage="piston")
    t = np.geomspace(0.01, 3.0, 12) * TRUE.T_pe
    p = creep_fit.predict(other, t=t)
    truth = clean(other, t, "delta")
    assert p.observed == "delta" and p.level == 0.95
    assert np.all(p.covers(truth))
    # the band is the parameters' uncertainty: narrow, but not zero
    rel = p.stderr / p.value
    assert np.all((rel > 1e-4) & (rel < 0.05))
    np.testing.assert_allclose(p.upper - p.value, p.value - p.lower)
    # predicting a fitted test gives back the fit
    again = creep_fit.predict(creep_fit.experiments[0])
    np.testing.assert_allclose(again.value, creep_fit.best_fit[0])
    # a steady prediction: the equilibrium deflections at three loads
    s = creep_fit.predict(pm.Consolidation(load=[-5e3, -10e3, -20e3]))
    exact = pm.steady_state(pm.model("nonlinear-kKC", material=TRUE),
                            pm.Consolidation(load=[-5e3, -10e3, -20e3])).delta  # fmt: skip
    assert s.t is None and np.all(s.covers(exact))


def test_a_start_where_the_forward_model_fails_still_converges():
    """A ramp too fast for the start's permeability seals the piston: the fit moves on."""
    fast = pm.Consolidation(
        displacement=pm.RampHold(0.15e-3, ramp_time=0.5 * TRUE.T_pe), drainage="piston"
    )
    t = np.linspace(0.05, 4.0, 20) * TRUE.T_pe
    e, _ = noisy(fast, t, "load", seed=5)
    start = TRUE.replace(k0=0.05e-14, poisson=0.25)  # a twentieth: the piston seals
    assert evaluate(pm.model("nonlinear-kKC", material=start), e, SOLVER).failure is not None
    r = pm.fit("nonlinear-kKC", e, ["M", "k0"], start, solver=SOLVER)
    assert r.success and r.nfailed >= 1
    assert inside(r, {"M": TRUE.M, "k0": TRUE.k0}) == {"M": True, "k0": True}
    assert any(w.startswith("the forward model failed at the start") for w in r.warnings)


def test_a_crawling_forward_run_stops_at_its_budget():
    """A run that takes more than its budget of law evaluations is a failure, not a hang."""
    e = pm.Experiment(CREEP, t=T_CREEP, delta=np.ones(T_CREEP.size))
    m = pm.model("nonlinear-kKC", material=TRUE)
    full = evaluate(m, e, SOLVER)
    assert full.failure is None and full.work > 100
    cut = evaluate(m, e, SOLVER, budget=full.work // 2)
    assert "budget" in cut.failure and np.isnan(cut.values[-1])


def test_global_search_finds_the_fit_from_far_away(creep):
    far = START.replace(M=400e3, k0=0.2e-14, poisson=0.25)
    r = pm.fit("nonlinear-kKC", creep[0], ["M", "k0"], far, search="multistart", starts=8,
               seed=0, solver=SOLVER)  # fmt: skip
    assert inside(r, {"M": TRUE.M, "k0": TRUE.k0}) == {"M": True, "k0": True}


def test_report_figure_and_html(creep_fit):
    text = creep_fit.report()
    assert "[[Parameters]]" in text and "95% interval (fisher)" in text
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("M "))
    assert line.rstrip().endswith("Pa") and f"{creep_fit.params['M']:.5g}" in line
    assert "estimated from the residuals" in text
    md = creep_fit.report("markdown")
    assert "| parameter | value | stderr |" in md and "| k0 |" in md
    with pytest.raises(ValueError, match="unknown format"):
        creep_fit.report("latex")
    html = creep_fit._repr_html_()
    assert "Fit of nonlinear-kKC" in html and "<b>k0</b>" in html and "<svg" in html
    fig = creep_fit.plot()
    top, bottom = fig.axes
    # in units of the data's size (0.1 mm: um), the time logarithmic over its 2.5 decades
    assert top.get_ylabel() == "delta [µm]" and bottom.get_xlabel() == "t [s]"
    assert top.get_xscale() == "log"
    np.testing.assert_allclose(top.lines[0].get_ydata(), 1e6 * creep_fit.experiments[0].data)
    np.testing.assert_allclose(bottom.lines[0].get_ydata(), creep_fit.residuals)
    pm.plot.close(fig)


def test_a_lab_law_shape_parameter_is_fitted_like_any_other():
    """Holmes-Mow permeability's exponent kappa from a permeation test and its compression,
    locally and with a global first stage."""
    from poromech.laws import HolmesMowPermeability, NeoHookean

    m = pm.Model(TRUE, NeoHookean(), HolmesMowPermeability(kappa=2.0, m_k=1.5), name="gel")
    problem = pm.FluidDriven(pressure_drop=np.linspace(1e3, 30e3, 12))
    state = pm.steady_state(m, problem)
    rng = np.random.default_rng(8)
    flux = pm.Experiment(problem, flux=state.flux * (1 + 0.005 * rng.standard_normal(12)))
    delta = pm.Experiment(problem, delta=state.delta * (1 + 0.005 * rng.standard_normal(12)))
    start = m.replace(material=START, permeability=HolmesMowPermeability(kappa=1.0, m_k=1.5))
    truth = {"M": TRUE.M, "k0": TRUE.k0, "kappa": 2.0}
    r = pm.fit(start, [flux, delta], ["M", "k0", "kappa"])
    assert r.model.name == "gel" and r.model.permeability.kappa == r.params["kappa"]
    assert all(inside(r, truth).values())
    g = pm.fit(start, [flux, delta], ["M", "k0", "kappa"], search="differential-evolution",
               starts=9, seed=1)  # fmt: skip
    assert all(inside(g, truth).values()) and g.nsolves > r.nsolves

"""Unconfined compression tests in pm.fit (an Experiment of a pm.UnconfinedCompression):
a disc's force relaxation gives back M, Poisson's ratio and k0 with intervals; a confined
creep alone cannot fix Poisson's ratio (its axial stress is M's alone), and a joint fit
with a disc's creep of the same material fixes all three, the truth inside the 95 %
intervals (the classical way to identify Poisson's ratio); and bad tests are refused.
The data are the forward model's with noise, the starts some 15 % off."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm

TRUTH = {"M": 1.0, "poisson": 0.25, "k0": 1.0}


def disc_model(M, poisson, k0):
    return pm.model("nonlinear-kKC", material=pm.Material(phi0=0.5, M=M, poisson=poisson, k0=k0))


START = disc_model(1.15, 0.21, 0.85)
DISC = pm.UnconfinedCompression(displacement=pm.RampHold(0.005, 0.05), thickness=0.1)
T = np.concatenate([np.linspace(0.01, 0.05, 4), np.geomspace(0.07, 1.5, 14)])


def noisy(values, level, seed):
    rng = np.random.default_rng(seed)
    sigma = level * np.max(np.abs(values))
    return values + sigma * rng.normal(size=values.size), sigma


def assert_recovers(fit, names):
    assert fit.success
    for name in names:
        lo, hi = fit.ci95[name]
        assert lo < TRUTH[name] < hi, (name, fit.ci95[name])


@pytest.mark.slow  # (some thirty forward runs of the disc: 3-6 s)
def test_a_relaxation_gives_back_m_poisson_and_k0_with_intervals():
    run = pm.solve(disc_model(**TRUTH), DISC, T[-1], T, nodes=24, rtol=1e-9)
    data, sigma = noisy(DISC.measured(run, "load"), 2e-3, 3)
    test = pm.Experiment(DISC, T, load=data)  # (the noise estimated)
    fit = pm.fit(START, test, free=["M", "poisson", "k0"])
    assert_recovers(fit, TRUTH)
    assert fit.sigma[0][0] == pytest.approx(sigma, rel=0.5)
    assert "unconfined compression load" in fit.report()


@pytest.mark.slow  # (a disc's creep and a confined creep: 4-8 s)
def test_a_joint_fit_with_confined_compression_fixes_poisson_s_ratio():
    truth = disc_model(**TRUTH)
    confined = pm.Consolidation(load=-0.1)
    tc = np.geomspace(0.02, 2.0, 20)
    delta, sc = noisy(pm.solve(truth, confined, tc[-1], tc).delta, 5e-3, 4)
    confined_test = pm.Experiment(confined, tc, delta=delta, sigma=sc)
    alone = pm.fit(START, confined_test, free=["M", "poisson", "k0"])
    assert any("poisson" in w for w in alone.warnings), alone.warnings
    creep = pm.UnconfinedCompression(load=-0.05, thickness=0.1)
    td = np.geomspace(0.01, 3.0, 20)
    run = pm.solve(truth, creep, td[-1], td, nodes=24, rtol=1e-9)
    delta_d, sd = noisy(creep.measured(run, "delta"), 5e-3, 5)
    disc_test = pm.Experiment(creep, td, delta=delta_d, sigma=sd)
    joint = pm.fit(START, [confined_test, disc_test], free=["M", "poisson", "k0"])
    assert_recovers(joint, TRUTH)
    assert not any("poisson" in w for w in joint.warnings), joint.warnings


def test_bad_unconfined_tests_are_refused_naming_what():
    with pytest.raises(ValueError, match="delta is imposed by the problem"):
        pm.Experiment(DISC, T, delta=T)
    creep = pm.UnconfinedCompression(load=-0.05, thickness=0.1)
    with pytest.raises(ValueError, match="load is imposed by the problem"):
        pm.Experiment(creep, T, load=T)
    with pytest.raises(ValueError, match="unconfined compression test is transient"):
        pm.Experiment(DISC, load=[1.0, 2.0])
    run = pm.solve(disc_model(**TRUTH), DISC, 0.1, [0.05, 0.1], nodes=12, rtol=1e-5)
    with pytest.raises(ValueError, match="measures delta or load, not 'flux'"):
        DISC.measured(run, "flux")
    # a disc's measured displacement and load are its platens': h (1 - lambda_z), F / (pi b^2)
    np.testing.assert_allclose(DISC.measured(run, "delta"), 0.005, rtol=1e-12)
    np.testing.assert_allclose(DISC.measured(run, "load"), run.force / np.pi, rtol=1e-15)


def test_a_disc_s_force_in_a_csv_file_its_prediction_and_its_posterior(tmp_path):
    """The rest of the fitting machinery takes discs too (found probing: the prediction
    refused a disc's problem, and the posterior asked the slab's batched engine for it): a
    CSV file's force [mN] is read as the load over the section with area = pi b^2; a fit's
    prediction of a creep carries a band; a short posterior chain runs, one run per
    walker, and stays near the truth."""
    truth = disc_model(**TRUTH)
    t = np.geomspace(0.01, 1.5, 10)
    run = pm.solve(truth, DISC, t[-1], t, nodes=12, rtol=1e-7)
    path = tmp_path / "disc.csv"
    rows = [f"{float(ti)!r},{float(Fi) * 1e3!r}\n" for ti, Fi in zip(t, run.force, strict=True)]
    path.write_text("time (s),force [mN]\n" + "".join(rows))
    test = pm.Experiment.from_csv(path, DISC, area=np.pi * 1.0**2, sigma=1e-4)
    np.testing.assert_allclose(test.data, DISC.measured(run, "load"), rtol=1e-12)
    solver = {"nodes": 12, "rtol": 1e-6}
    fit = pm.fit(disc_model(1.0, 0.25, 0.9), test, free=["k0"], solver=solver)
    assert fit.params["k0"] == pytest.approx(1.0, rel=1e-3)
    creep = pm.UnconfinedCompression(load=-0.05, thickness=0.1)
    prediction = fit.predict(creep, np.array([0.1, 1.0]), observed="delta")
    assert np.all(prediction.lower < prediction.value) and np.all(
        prediction.value < prediction.upper
    )
    post = pm.sample_posterior(fit.model, test, ["k0"], walkers=4, steps=20, seed=1,
                               solver={"nodes": 8, "rtol": 1e-4})  # fmt: skip
    assert np.all(np.abs(np.asarray(post.chain)[-1] / 1.0 - 1.0) < 0.05)


def test_a_disc_s_forward_run_spends_its_budget_of_law_evaluations():
    """Found in review: the fits' guard against crawling runs counted the slab's law calls
    only, so a disc's runs spent none of their budget; its principal stresses count now,
    and a run past its budget stops as a failure."""
    from poromech.fitting.forward import evaluate

    test = pm.Experiment(DISC, T, load=np.ones(T.size))
    done = evaluate(disc_model(**TRUTH), test, {"nodes": 8, "rtol": 1e-5})
    assert done.failure is None and done.work > 1000
    starved = evaluate(disc_model(**TRUTH), test, {"nodes": 8, "rtol": 1e-5}, budget=100)
    assert starved.failure is not None and "budget" in starved.failure

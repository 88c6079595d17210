"""A fit that cannot describe its data says so (finding 3 of the lab-data issue): with M
held at twice its truth, fitting k0 alone gave a reduced chi-square of 1536, "converged",
and no warning."""

import numpy as np
import pytest

import poromech as pm
from poromech.fitting.statistics import RUNS_MIN_POINTS, runs_test

TRUE = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
SOLVER = {"method": "engine", "rtol": 1e-5}
CREEP = pm.Consolidation(load=-20e3, drainage="piston")
T = np.geomspace(0.01, 3.0, 40) * TRUE.T_pe


def data(sigma_given: bool, seed=3):
    y = pm.solve(pm.model("nonlinear-kKC", material=TRUE), CREEP, T[-1], T, **SOLVER).delta
    sigma = 0.01 * np.max(np.abs(y))
    noisy = y + sigma * np.random.default_rng(seed).standard_normal(y.size)
    return pm.Experiment(CREEP, T, delta=noisy, sigma=sigma if sigma_given else None, name="creep")


def lack(result):
    return [w for w in result.warnings if w.startswith("lack of fit")]


@pytest.mark.parametrize("sigma_given", [True, False])
def test_a_parameter_held_wrong_is_a_lack_of_fit(sigma_given):
    wrong = TRUE.replace(M=2 * TRUE.M)
    result = pm.fit("nonlinear-kKC", data(sigma_given), free=["k0"], material=wrong, solver=SOLVER)
    found = lack(result)
    assert found, result.warnings
    if sigma_given:
        assert any("chi-square" in w and "degrees of freedom" in w for w in found)
    assert any("residuals of creep are systematic" in w for w in found)


@pytest.mark.parametrize("sigma_given", [True, False])
def test_the_true_model_is_no_lack_of_fit(sigma_given):
    result = pm.fit("nonlinear-kKC", data(sigma_given), free=["M", "k0"], material=TRUE,
                    solver=SOLVER)  # fmt: skip
    assert result.success and lack(result) == []


def test_the_runs_test_against_its_definition():
    assert runs_test(np.ones(RUNS_MIN_POINTS - 1))[0] is None
    r = np.array([1.0, -1.0] * 20)  # alternating: the most runs
    z, runs, expected = runs_test(r)
    assert runs == 40 and expected == pytest.approx(21.0) and z > 4
    r = np.array([1.0] * 20 + [-1.0] * 20)  # two runs: systematic
    z, runs, _ = runs_test(r)
    # n1 = n2 = 20: mean 21, variance 2*20*20*(800-40)/(40^2*39) = 9.744
    assert runs == 2 and z == pytest.approx((2 - 21) / np.sqrt(608000 / 62400), rel=1e-12)
    noise = np.random.default_rng(0).standard_normal((200, 50))
    zs = np.array([runs_test(row)[0] for row in noise])
    assert abs(np.mean(zs)) < 0.3 and 0.8 < np.std(zs) < 1.2  # about N(0, 1) for noise

"""Poroelastic relaxation indentation: the master curves (Hu, Zhao, Vlassak & Suo 2010;
Lai & Hu 2017), the force they give, and fits that recover a synthetic gel."""

import math

import numpy as np
import pytest

import poromech as pm
from poromech.analysis.indentation import MASTER_CURVES

# A hydrogel: G = 10 kPa, nu = 0.3, D = 1e-9 m^2/s.
G, NU, D = 1e4, 0.3, 1e-9
INDENTERS = {
    "sphere": (pm.SphericalIndenter("1 mm"), 50e-6),
    "cone": (pm.ConicalIndenter(70.3), 30e-6),
    "flat punch": (pm.FlatPunch("0.5 mm"), 20e-6),
}


def test_the_published_master_curves():
    """The coefficients as printed (Hu et al. 2010, Eqs. for the cone and the sphere; Lai &
    Hu 2017 for the flat punch), each curve written out here."""
    tau = np.array([0.0, 0.01, 0.1, 1.0, 10.0])

    def sphere(x):
        return 0.491 * np.exp(-0.908 * np.sqrt(x)) + 0.509 * np.exp(-1.679 * x)

    def cone(x):
        return 0.493 * np.exp(-0.822 * np.sqrt(x)) + 0.507 * np.exp(-1.348 * x)

    def punch(x):
        first = 0.242 * np.exp(-3.13 * x) + 0.536 * np.exp(-1.71 * np.sqrt(x))
        return first - 0.043 * np.exp(-12.8 * x ** (1 / 3)) + 0.266 * np.exp(-0.892 * x**0.25)

    for name, curve in (("sphere", sphere), ("cone", cone), ("flat punch", punch)):
        indenter = INDENTERS[name][0]
        np.testing.assert_allclose(indenter.relaxation(tau), curve(tau), rtol=1e-15)
        assert indenter.relaxation(0.0) == pytest.approx(1.0, abs=1.5e-3)  # 3 digits printed
        assert indenter.relaxation(1e6) == pytest.approx(0.0, abs=1e-6)
        assert np.all(np.diff(indenter.relaxation(np.geomspace(1e-4, 1e3, 200))) < 0)
    assert set(MASTER_CURVES) == set(INDENTERS)


@pytest.mark.parametrize("name", list(INDENTERS))
def test_the_force_s_ends_are_the_undrained_and_drained_responses(name):
    indenter, h = INDENTERS[name]
    a = indenter.contact_radius(h)
    f = pm.indentation_force(indenter, h, [0.0, 1e9], G, NU, D)
    factor = {"sphere": 16 / 3, "cone": 4.0, "flat punch": 8.0}[name]
    g0 = indenter.relaxation(0.0)
    f0 = factor * G * h * a
    assert f[0] == pytest.approx(f0 / (2 * (1 - NU)) + (f0 - f0 / (2 * (1 - NU))) * g0, rel=1e-14)
    assert f[0] / f[1] == pytest.approx(2 * (1 - NU), rel=2e-3)  # F(0)/F(inf) = 2 (1 - nu)
    if name == "sphere":  # F(0) = 16/3 G R^1/2 h^3/2 (Hertz, undrained)
        assert f0 == pytest.approx(16 / 3 * G * math.sqrt(1e-3) * h**1.5, rel=1e-14)


def test_the_time_scale_is_a_squared_over_d():
    indenter, h = INDENTERS["sphere"]
    a2 = indenter.contact_radius(h) ** 2
    t = np.array([0.1, 1.0]) * a2 / D
    slow = pm.indentation_force(indenter, h, 4 * t, G, NU, D / 4)
    np.testing.assert_allclose(slow, pm.indentation_force(indenter, h, t, G, NU, D), rtol=1e-14)


REALISATIONS = 30
#: Of 30 realisations, a 95 % interval misses the truth more than 6 times with a chance of
#: about 1e-4 (binomial): fewer hits than this fail.
MIN_HITS = 24


@pytest.mark.parametrize("name", list(INDENTERS))
@pytest.mark.parametrize("sigma_given", [True, False])
def test_a_synthetic_relaxation_is_recovered_with_the_truth_inside(name, sigma_given):
    indenter, h = INDENTERS[name]
    a = indenter.contact_radius(h)
    t = np.geomspace(1e-3, 30.0, 80) * a**2 / D
    clean = pm.indentation_force(indenter, h, t, G, NU, D)
    sigma = 0.005 * clean[0]
    truth = {"shear_modulus": G, "poisson": NU, "diffusivity": D}
    hits = dict.fromkeys(truth, 0)
    for seed in range(REALISATIONS):
        force = clean + sigma * np.random.default_rng(seed).standard_normal(t.size)
        fit = pm.fit_indentation(indenter, h, t, force, sigma=sigma if sigma_given else None)
        assert fit.success and not [w for w in fit.warnings if "relaxation" in w], fit.warnings
        for key, value in truth.items():
            lo, hi = fit.ci95[key]
            hits[key] += lo <= value <= hi
            assert abs(fit.params[key] - value) < 5 * fit.stderr[key], (key, seed)
    assert min(hits.values()) >= MIN_HITS, hits
    exact = pm.fit_indentation(indenter, h, t, clean, sigma=sigma)  # no noise: the truth
    for key, value in truth.items():
        assert exact.params[key] == pytest.approx(value, rel=1e-8)
    k = exact.permeability("1 mPa s")  # D = 2 (1 - nu) / (1 - 2 nu) G k / mu, inverted
    assert pm.analysis.indentation.diffusivity(G, NU, k, 1e-3) == pytest.approx(D, rel=1e-8)


def test_a_test_too_short_to_relax_is_said_to_fix_little():
    indenter, h = INDENTERS["sphere"]
    a = indenter.contact_radius(h)
    t = np.linspace(0.0, 0.05, 30) * a**2 / D
    force = pm.indentation_force(indenter, h, t, G, NU, D) * (1 + 1e-4 * np.sin(np.arange(30)))
    fit = pm.fit_indentation(indenter, h, t, force)
    assert any("before most of the relaxation" in w for w in fit.warnings)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: pm.SphericalIndenter(-1.0), "radius must be"),
        (lambda: pm.ConicalIndenter(95.0), r"half_angle must lie in \(0, 90\)"),
        (lambda: pm.indentation_force("sphere", 1e-5, [0.0], G, NU, D), "indenter must be"),
        (lambda: pm.indentation_force(pm.FlatPunch(1e-3), -1e-5, [0.0], G, NU, D), "depth"),
        (lambda: pm.indentation_force(pm.FlatPunch(1e-3), 1e-5, [0.0], G, 0.5, D), "poisson"),
        (lambda: pm.indentation_force(pm.FlatPunch(1e-3), 1e-5, [-1.0], G, NU, D), "t must"),
        (lambda: pm.fit_indentation(pm.FlatPunch(1e-3), 1e-5, [0, 1, 2], [1, 1, 1]), "at least 4"),
        (
            lambda: pm.fit_indentation(pm.FlatPunch(1e-3), 1e-5, [0, 1, 2, 3], [1, 1, -1, 1]),
            "force must be > 0",
        ),  # fmt: skip
        (
            lambda: pm.fit_indentation(pm.FlatPunch(1e-3), 1e-5, [0, 2, 1, 3], [1, 1, 1, 1]),
            "strictly increasing",
        ),  # fmt: skip
    ],
)
def test_bad_input_names_the_argument(call, message):
    with pytest.raises(ValueError, match=message):
        call()

"""Laws asked for principal stresses from principal stretches (the 3-D seam).

Each shipped law's uniaxial restriction, stretches (J, 1, 1), is the curve the methods use
today, to round-off; the hyperelastic ones are the derivatives of their strain energies,
sigma_i = (lambda_i / J) dW/dlambda_i, checked by central differences of W written here;
all are isotropic (permuted stretches, permuted stresses).
"""

import numpy as np
import pytest

import poromech as pm
from poromech.laws import Hencky, HolmesMowElasticity, LinearElastic, NeoHookean
from poromech.laws.principal import principal_stresses, uniaxial
from poromech.problems import SLAB

MATERIALS = [pm.Material(phi0=0.5), pm.Material(phi0=0.3, M=2.0, Lambda=0.8)]
LAWS = [LinearElastic(), Hencky(), NeoHookean(), HolmesMowElasticity(0.3)]
J = np.concatenate([np.linspace(0.3, 0.99, 20), np.linspace(1.0, 2.6, 20)])


def lame(material):
    return material.Lambda, 0.5 * (material.M - material.Lambda)


def energy(law, lam, material):
    """The strain energy per reference volume, W(lambda_1, lambda_2, lambda_3)."""
    Lam, G = lame(material)
    J = np.prod(lam, axis=0)
    if isinstance(law, Hencky):
        eps = np.log(lam)
        return 0.5 * Lam * eps.sum(axis=0) ** 2 + G * (eps**2).sum(axis=0)
    if isinstance(law, NeoHookean):
        return 0.5 * G * ((lam**2).sum(axis=0) - 3) - G * np.log(J) + 0.5 * Lam * np.log(J) ** 2
    B = lam**2
    I1, I2 = B.sum(axis=0), 0.5 * (B.sum(axis=0) ** 2 - (B**2).sum(axis=0))
    M, beta = material.M, law.beta
    Q = beta / M * ((2 * G - Lam) * (I1 - 3) + Lam * (I2 - 3)) - beta * np.log(J**2)
    return M / (4 * beta) * (np.exp(Q) - 1)


@pytest.mark.parametrize("material", MATERIALS, ids=["default", "stiff"])
@pytest.mark.parametrize("law", LAWS, ids=lambda law: type(law).__name__)
def test_the_uniaxial_restriction_is_the_law_of_today(law, material):
    s = principal_stresses(law, uniaxial(J), material)
    ulps = dict(rtol=1e-14, atol=1e-15 * material.M)  # a few units of rounding
    np.testing.assert_allclose(s[0], law.stress(J, material), **ulps)
    for i in (1, 2):
        np.testing.assert_allclose(s[i], law.lateral_stress(J, material), **ulps)


@pytest.mark.parametrize("material", MATERIALS, ids=["default", "stiff"])
@pytest.mark.parametrize("law", LAWS[1:], ids=lambda law: type(law).__name__)
def test_the_hyperelastic_laws_are_the_derivatives_of_their_energies(law, material):
    rng = np.random.default_rng(3)
    lam = rng.uniform(0.6, 1.6, size=(3, 25))
    s = principal_stresses(law, lam, material)
    J = np.prod(lam, axis=0)
    h = 1e-6
    for i in range(3):
        up, down = lam.copy(), lam.copy()
        up[i] *= 1 + h
        down[i] *= 1 - h
        # lambda_i dW/dlambda_i by a central difference in ln lambda_i
        dW = (energy(law, up, material) - energy(law, down, material)) / (
            np.log1p(h) - np.log1p(-h)
        )
        np.testing.assert_allclose(s[i], dW / J, rtol=1e-7, atol=1e-9 * material.M)


@pytest.mark.parametrize("law", LAWS, ids=lambda law: type(law).__name__)
def test_the_laws_are_isotropic(law):
    lam = np.array([[0.7, 1.3], [1.2, 0.9], [1.05, 1.1]])
    s = principal_stresses(law, lam, MATERIALS[1])
    turned = principal_stresses(law, lam[[2, 0, 1]], MATERIALS[1])
    np.testing.assert_allclose(turned, s[[2, 0, 1]], rtol=1e-14, atol=1e-15)


def test_a_law_with_only_its_curve_says_so_off_the_slab():
    class Curve:  # a user's law: the uniaxial curve only
        def stress(self, J, material):
            return material.M * (J - 1)

        def lateral_stress(self, J, material):
            return material.Lambda * (J - 1)

        def dstress(self, J, material):
            return material.M + 0 * J

    law, mat = Curve(), pm.Material()
    s = principal_stresses(law, SLAB.stretches(np.array([0.8, 1.2])), mat)
    np.testing.assert_allclose(s[0], [-0.2, 0.2])
    with pytest.raises(ValueError, match="Curve gives its uniaxial curve only"):
        principal_stresses(law, np.array([1.1, 1.1, 1.0]), mat)
    with pytest.raises(ValueError, match="three positive principal stretches"):
        principal_stresses(law, np.array([1.1, 1.0]), mat)


def test_the_problems_are_slabs_and_a_method_refuses_another_geometry(monkeypatch):
    problem = pm.Consolidation(-0.1)
    assert problem.geometry is SLAB and SLAB.metric == 0
    np.testing.assert_array_equal(SLAB.stretches(0.9), [0.9, 1.0, 1.0])

    class Sphere:
        metric, name = 2, "sphere"

        def stretches(self, J):
            return np.cbrt(J) * np.ones(3)

    monkeypatch.setattr(pm.Consolidation, "geometry", Sphere())
    with pytest.raises(ValueError, match="solves the slab only, not the sphere"):
        pm.solve(pm.model("linear"), problem, 1.0)

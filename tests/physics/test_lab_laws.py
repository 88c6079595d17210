"""The laws labs fit: neo-Hookean and Holmes-Mow elasticity, Lai-Mow and Holmes-Mow permeability.

Each check is independent of the code it tests: the stresses against the principal
Cauchy stresses of the laws' 3-D strain energies, differentiated by complex steps;
the derivatives against finite differences; the steady states against scipy's
adaptive quadrature of the paper's integrals (Eqs. D1-D7, App. D) and a root
finder; the dynamics, through the generic finite-volume path, against those
steady states at late times and the conservation of solid volume (Eq. 41).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import poromech as pm
from poromech.laws import (
    ELASTICITY,
    PERMEABILITY,
    Exponential,
    HolmesMowElasticity,
    HolmesMowPermeability,
    NeoHookean,
    elasticity_law,
    law_name,
    permeability_law,
)
from poromech.models import Model, model_from_parts

MATERIALS = [
    pm.Material(phi0=0.4, M=2.0, k0=0.5, mu=1.5, L=3.0),  # poisson 0.25
    pm.Material(phi0=0.7, M=3e4, poisson=0.45, k0=1e-15, mu=1e-3, L=2e-3),
    pm.Material(phi0=0.2, M=1.0, poisson=-0.3),
    pm.Material(phi0=0.5, M=1.0, Lambda=0.0),
]
ELASTIC_LAWS = [
    NeoHookean(),
    HolmesMowElasticity(),
    HolmesMowElasticity(beta=0.0),
    HolmesMowElasticity(beta=2.0),
]
PERMEABILITY_LAWS = [
    Exponential(),
    Exponential(m_k=0.0),
    Exponential(m_k=6.0),
    HolmesMowPermeability(),
    HolmesMowPermeability(kappa=0.5, m_k=4.0),
    HolmesMowPermeability(kappa=0.0, m_k=0.0),
]
#: The material of the steady-state and dynamics tests (not the default one, so that
#: every scale matters).
MAT = MATERIALS[0]


# --- the laws' 3-D strain energies, written independently ---------------------------------------


def energy(law, stretches, material):
    """Strain energy per unit reference volume [Pa] at principal stretches (may be complex)."""
    l1, l2, l3 = stretches
    M, lam = material.M, material.Lambda
    G = 0.5 * (M - lam)  # shear modulus: M = Lambda + 2 G
    I1 = l1**2 + l2**2 + l3**2
    I2 = (l1 * l2) ** 2 + (l2 * l3) ** 2 + (l3 * l1) ** 2
    J = l1 * l2 * l3
    if isinstance(law, NeoHookean):  # Bonet & Wood (2008), Sec. 6.4.3
        return 0.5 * G * (I1 - 3) - G * np.log(J) + 0.5 * lam * np.log(J) ** 2
    q = ((2 * G - lam) * (I1 - 3) + lam * (I2 - 3)) / M - np.log(J**2)  # Q / beta
    b = law.beta  # Holmes & Mow (1990)
    if b == 0:
        return M / 4 * q  # the limit of (M / 4 beta)(e^Q - 1) as beta -> 0
    return M / (4 * b) * (np.exp(b * q) - 1)


def principal_cauchy(law, J, material, axis):
    """sigma_i = (lambda_i / J) dW/dlambda_i at stretches (J, 1, 1), by a complex step."""
    h = 1e-30
    stretches = [J + 0j, 1.0 + 0j, 1.0 + 0j]
    stretches[axis] += 1j * h
    dW = np.imag(energy(law, stretches, material)) / h
    return (J if axis == 0 else 1.0) / J * dW


# --- the laws: stresses, derivatives, the relaxed state -----------------------------------------


@pytest.mark.parametrize("law", ELASTIC_LAWS, ids=repr)
@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: f"nu={m.poisson_ratio:.2f}")
def test_stresses_are_those_of_the_strain_energy(law, mat):
    J = np.array([0.3, 0.6, 0.95, 1.0, 1.05, 1.5, 2.5])
    axial = np.array([principal_cauchy(law, j, mat, 0) for j in J])
    lateral = np.array([principal_cauchy(law, j, mat, 1) for j in J])
    lateral_z = np.array([principal_cauchy(law, j, mat, 2) for j in J])
    scale = mat.M + np.max(np.abs(axial))
    np.testing.assert_allclose(law.stress(J, mat), axial, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(law.lateral_stress(J, mat), lateral, rtol=0, atol=1e-13 * scale)
    np.testing.assert_array_equal(lateral, lateral_z)


@pytest.mark.parametrize("law", ELASTIC_LAWS, ids=repr)
@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: f"nu={m.poisson_ratio:.2f}")
def test_stress_vanishes_at_rest_with_slope_M(law, mat):
    """The paper's convention: M is the oedometric modulus, the slope at J = 1."""
    assert law.stress(1.0, mat) == 0.0 and law.lateral_stress(1.0, mat) == 0.0
    assert law.dstress(1.0, mat) == pytest.approx(mat.M, rel=1e-14)
    h = 1e-6
    slope = (law.stress(1 + h, mat) - law.stress(1 - h, mat)) / (2 * h)
    assert slope == pytest.approx(mat.M, rel=1e-8)
    # the lateral stress linearises to Lambda (J - 1), as in linear elasticity (Eq. 44)
    lateral = (law.lateral_stress(1 + h, mat) - law.lateral_stress(1 - h, mat)) / (2 * h)
    assert lateral == pytest.approx(mat.Lambda, rel=1e-8, abs=1e-12 * mat.M)


@pytest.mark.parametrize("law", ELASTIC_LAWS, ids=repr)
@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: f"nu={m.poisson_ratio:.2f}")
def test_stiffness_is_the_derivative_of_the_stress(law, mat):
    J = np.geomspace(0.05, 4.0, 41)
    h = 1e-6 * J
    fd = (law.stress(J + h, mat) - law.stress(J - h, mat)) / (2 * h)
    d = law.dstress(J, mat)
    np.testing.assert_allclose(d, fd, rtol=1e-7, atol=1e-9 * mat.M)


@pytest.mark.parametrize("law", PERMEABILITY_LAWS, ids=repr)
@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: f"phi0={m.phi0}")
def test_permeability_is_k0_at_rest_and_dk_its_derivative(law, mat):
    assert law.k(mat.phi0, mat) == pytest.approx(mat.k0, rel=1e-15)
    phi = np.linspace(0.02, 0.95, 48)
    h = 1e-7
    fd = (law.k(phi + h, mat) - law.k(phi - h, mat)) / (2 * h)
    np.testing.assert_allclose(law.dk(phi, mat), fd, rtol=1e-6)
    assert np.all(law.k(phi, mat) > 0)


@pytest.mark.parametrize("law", PERMEABILITY_LAWS, ids=repr)
@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: f"phi0={m.phi0}")
def test_permeability_laws_as_published_in_the_volume_ratio(law, mat):
    """k written in J (Lai & Mow 1980; Holmes & Mow 1990), through J = (1 - phi0)/(1 - phi)."""
    phi = np.linspace(0.01, 0.9, 30)
    J = (1 - mat.phi0) / (1 - phi)
    if isinstance(law, Exponential):
        expected = mat.k0 * np.exp(law.m_k * (J - 1))
    else:
        phi_s = 1 - mat.phi0  # the relaxed solid fraction
        expected = (
            mat.k0 * ((J - phi_s) / (1 - phi_s)) ** law.kappa * np.exp(law.m_k * (J**2 - 1) / 2)
        )
    np.testing.assert_allclose(law.k(phi, mat), expected, rtol=1e-12)


def test_holmes_mow_permeability_closes_with_the_pores():
    mat = MATERIALS[0]
    assert HolmesMowPermeability().k(0.0, mat) == 0.0  # like Kozeny-Carman (Eq. 12)
    assert HolmesMowPermeability().dk(0.0, mat) == 0.0  # kappa = 2: k ~ phi^2
    assert HolmesMowPermeability(kappa=1.0).dk(0.0, mat) > 0
    assert HolmesMowPermeability(kappa=0.0, m_k=0.0).k(0.0, mat) == mat.k0  # constant
    k_closed = Exponential().k(0.0, mat)  # the exponential law stays open
    assert k_closed == pytest.approx(mat.k0 * math.exp(-1.5 * mat.phi0), rel=1e-15)


@pytest.mark.parametrize("beta", [0.0, 0.25, 1.0, 3.0])
def test_holmes_mow_stress_increases_everywhere(beta):
    law = HolmesMowElasticity(beta=beta)
    for mat in MATERIALS:
        J = np.geomspace(1e-3, 8.0, 2001)
        assert np.all(law.dstress(J, mat) > 0)
        assert np.all(np.diff(law.stress(J, mat)) > 0)
        m = Model(mat, law, pm.Constant())
        assert m.tension_limit_J > 8.0  # no tensile limit, up to where the stress overflows


def test_neo_hookean_stress_increases_on_its_stable_branch():
    law = NeoHookean()
    J = np.geomspace(1e-3, 1e3, 4001)
    for nu in (0.0, 0.25, 0.45, 0.48):  # increasing everywhere
        mat = pm.Material(poisson=nu)
        assert np.all(law.dstress(J, mat) > 0), nu
        assert np.all(np.diff(law.stress(J, mat)) > 0), nu
    # Near incompressibility it turns over in tension; the model finds the branch's end.
    mat = pm.Material(poisson=0.495)
    m = Model(mat, law, pm.Constant())
    J_top = m.tension_limit_J
    assert 1.5 < J_top < 100
    branch = np.geomspace(1e-3, J_top, 2001)
    assert np.all(law.dstress(branch, mat) > 0)
    assert np.any(law.dstress(np.geomspace(J_top, 1e3, 2001), mat) < 0)
    # A negative Poisson ratio turns it over in strong compression (J < 0.31 at nu = -0.5).
    mat = pm.Material(poisson=-0.5)
    assert law.dstress(0.25, mat) < 0 < law.dstress(0.35, mat)


# --- construction, registries, names ------------------------------------------------------------


@pytest.mark.parametrize(
    ("cls", "name", "what"),
    [
        (HolmesMowElasticity, "beta", "exponential stiffening coefficient"),
        (Exponential, "m_k", "strain-dependence coefficient"),
        (HolmesMowPermeability, "kappa", "power-law exponent"),
        (HolmesMowPermeability, "m_k", "exponential strain-dependence coefficient"),
    ],
)
@pytest.mark.parametrize("value", [-0.5, -1e-300, float("nan"), float("inf"), True, "2", None, 1j])
def test_shape_parameters_out_of_range_are_refused_naming_them(cls, name, what, value):
    with pytest.raises(ValueError) as err:
        cls(**{name: value})
    text = str(err.value)
    assert text.startswith(f"{cls.__name__}: the {what} {name} [-] ")
    assert repr(value) in text
    assert f"(valid range: {name} >= 0)" in text


def test_shape_parameters_are_stored_as_floats():
    law = HolmesMowPermeability(kappa=np.float32(2.0), m_k=1)
    assert law == HolmesMowPermeability(kappa=2.0, m_k=1.0) and isinstance(law.m_k, float)
    assert repr(law) == "HolmesMowPermeability(kappa=2.0, m_k=1.0)"
    assert HolmesMowElasticity(beta=0) == HolmesMowElasticity(beta=0.0)


def test_the_laws_are_registered_by_name_with_their_defaults():
    assert elasticity_law("neo-hookean") == NeoHookean()
    assert elasticity_law("holmes-mow") == HolmesMowElasticity(beta=0.25)
    assert permeability_law("exponential") == Exponential(m_k=1.5)
    assert permeability_law("holmes-mow") == HolmesMowPermeability(kappa=2.0, m_k=1.5)
    assert ELASTICITY["holmes-mow"] is HolmesMowElasticity
    assert PERMEABILITY["holmes-mow"] is HolmesMowPermeability
    for law in (NeoHookean(), HolmesMowElasticity()):
        assert isinstance(law, pm.Elasticity)
    for law in (Exponential(), HolmesMowPermeability()):
        assert isinstance(law, pm.Permeability)
    labels = [law.label for law in (NeoHookean(), HolmesMowElasticity(), Exponential())]
    assert labels == ["neo-Hookean", "Holmes-Mow", "exponential (Lai-Mow)"]


def test_law_name_only_for_the_law_its_name_builds():
    """A name with other shape parameters would rebuild another law: no name then."""
    assert law_name(HolmesMowPermeability()) == "holmes-mow"
    assert law_name(HolmesMowElasticity()) == "holmes-mow"
    assert law_name(HolmesMowPermeability(kappa=3.0)) is None
    assert law_name(Exponential(m_k=2.0)) is None
    m = model_from_parts("holmes-mow", "holmes-mow", "exact", MAT)
    assert m.parts == ("holmes-mow", "holmes-mow", "exact") and m.spec is None
    tuned = m.replace(permeability=HolmesMowPermeability(kappa=3.0))
    assert tuned.parts == ("holmes-mow", None, "exact")


def test_run_files_take_the_laws_by_name():
    from poromech import config

    text = (
        '[model]\nelasticity = "holmes-mow"\npermeability = "exponential"\n'
        '[problem]\ntype = "consolidation"\nload = -0.2\n'
    )
    study = config.loads(text)
    assert study.model.elasticity == HolmesMowElasticity()
    assert study.model.permeability == Exponential()
    assert 'elasticity = "holmes-mow"' in config.dumps(study)


def test_the_laws_shape_parameters_by_name():
    from poromech.laws import law_parameters, registered_name, split_law_parameters

    assert law_parameters(HolmesMowPermeability) == {"kappa": 2.0, "m_k": 1.5}
    assert law_parameters(HolmesMowElasticity(beta=0.5)) == {"beta": 0.5}
    assert law_parameters(pm.Hencky()) == {} and law_parameters(object()) == {}
    assert elasticity_law("holmes-mow", beta=0.5) == HolmesMowElasticity(beta=0.5)
    assert permeability_law("holmes-mow", kappa=3.0) == HolmesMowPermeability(kappa=3.0)
    assert registered_name(HolmesMowPermeability(kappa=3.0)) == "holmes-mow"
    assert registered_name(object()) is None
    with pytest.raises(ValueError, match="has no parameter 'betta'; its parameters are: beta$"):
        elasticity_law("holmes-mow", betta=0.5)
    with pytest.raises(ValueError, match="'hencky' has no parameter 'beta'; it has no shape"):
        elasticity_law("hencky", beta=0.5)
    with pytest.raises(
        ValueError, match=r"kappa \[-\] is -1.0, out of range .valid range: kappa >= 0"
    ):
        permeability_law("holmes-mow", kappa=-1.0)
    assert split_law_parameters("holmes-mow", "exponential", {"beta": 1, "m_k": 2}) == (
        {"beta": 1},
        {"m_k": 2},
    )
    with pytest.raises(ValueError, match="kappa is a parameter of the holmes-mow permeability law"):
        split_law_parameters("hencky", "kozeny-carman", {"kappa": 1.0})
    with pytest.raises(ValueError, match=r"their parameters are: beta \(holmes-mow elasticity\)"):
        split_law_parameters("holmes-mow", "constant", {"m_k": 1.0})


def test_a_model_from_parts_takes_the_laws_shape_parameters():
    m = model_from_parts(
        "holmes-mow", "holmes-mow", "exact", MAT, parameters={"beta": 0.5, "m_k": 0.0}
    )
    assert m.elasticity == HolmesMowElasticity(beta=0.5)
    assert m.permeability == HolmesMowPermeability(kappa=2.0, m_k=0.0)
    assert m.name == "custom" and m.parts == (None, None, "exact")
    with pytest.raises(ValueError, match="unknown law parameter 'kappa' for the hencky"):
        model_from_parts("hencky", "kozeny-carman", "exact", MAT, parameters={"kappa": 1.0})


def test_run_files_set_the_laws_shape_parameters():
    from poromech import config

    text = (
        '[model]\nelasticity = "holmes-mow"\npermeability = "holmes-mow"\nbeta = 0.5\n'
        'kappa = "3"\n[problem]\ntype = "consolidation"\nload = -0.2\n'
    )
    study = config.loads(text)
    assert study.model.elasticity == HolmesMowElasticity(beta=0.5)
    assert study.model.permeability == HolmesMowPermeability(kappa=3.0, m_k=1.5)
    written = config.dumps(study)  # every shape parameter resolved, and read back
    assert "beta = 0.5\nkappa = 3.0\nm_k = 1.5\n" in written
    assert config.loads(written) == study
    bad = {
        "beta = -1": ("model.beta", "out of range (valid range: beta >= 0)"),
        "betta = 1": ("model.betta", "did you mean 'beta'?"),
        "m_k = 1\nkappa = 1\npermeability = 'kozeny-carman'": (
            "model.m_k",
            "m_k is a parameter of the exponential permeability law and the holmes-mow",
        ),
        "beta = 'stiff'": ("model.beta", "expected a number"),
    }
    for lines, (key, expected) in bad.items():
        with pytest.raises(config.RunFileError) as err:
            config.loads(f'[model]\nelasticity = "holmes-mow"\n{lines}\n[problem]\nload = -0.2\n')
        issue = err.value.errors[0]
        assert (issue.key, expected in issue.expected) == (key, True), issue
    with pytest.raises(config.RunFileError, match="model.kappa = 1: unknown law parameter"):
        config.loads('[model]\nname = "linear"\nkappa = 1\n[problem]\nload = -0.2\n')


# --- steady states against quadrature of the paper's integrals ----------------------------------

QUAD = {"epsabs": 0.0, "epsrel": 1e-13, "limit": 200}


class Reference:
    """Steady states by scipy's quad of Eq. D1 and brentq, from the laws' stress and k alone."""

    def __init__(self, model):
        self.m = model
        self.mat = model.material

    def J_of_stress(self, s):
        law, mat = self.m.elasticity, self.mat
        lo, hi = (1 - mat.phi0, 1.0) if s <= 0 else (1.0, 1.25)
        while law.stress(hi, mat) < s:  # a bracket in tension, short of the tensile limit
            lo, hi = hi, 1.25 * hi
        return brentq(lambda J: law.stress(J, mat) - s, lo, hi, xtol=1e-15, rtol=1e-15)

    def phi_of_stress(self, s):
        return 1 - (1 - self.mat.phi0) / self.J_of_stress(s)

    def dsigma_dphi(self, phi):
        """d sigma'/d phi = (d sigma'/dJ) dJ/dphi, dJ/dphi = (1 - phi0)/(1 - phi)^2."""
        mat = self.mat
        J = (1 - mat.phi0) / (1 - phi)
        return self.m.elasticity.dstress(J, mat) * (1 - mat.phi0) / (1 - phi) ** 2

    def G1(self, a, b):
        """k0 M [I1(b) - I1(a)] = int_a^b k dsigma'/dphi dphi (Eq. D1a)."""
        f = lambda phi: self.m.permeability.k(phi, self.mat) * self.dsigma_dphi(phi)  # noqa: E731
        return quad(f, a, b, **QUAD)[0]

    def G2(self, a, b):
        """k0 M [I2(b) - I2(a)] (Eq. D1b)."""
        phi0 = self.mat.phi0

        def f(phi):
            k = self.m.permeability.k(phi, self.mat)
            return (phi - phi0) / (1 - phi0) * k * self.dsigma_dphi(phi)

        return quad(f, a, b, **QUAD)[0]

    def state(self, load, pressure_drop=None, flux=None):
        """(delta, q, dp, phi at the edge and the wall) of Eqs. D5-D6."""
        mat = self.mat
        phi_d = self.phi_of_stress(load)
        if pressure_drop is not None:
            phi_l = self.phi_of_stress(load - pressure_drop)
            q = (self.G2(phi_d, phi_l) - self.G1(phi_d, phi_l)) / (mat.mu * mat.L)  # Eq. D5
            dp = pressure_drop
        else:
            q = flux

            def residual(phi):
                return self.G2(phi_d, phi) - self.G1(phi_d, phi) - mat.mu * q * mat.L

            phi_l = brentq(residual, 1e-9, phi_d, xtol=1e-15, rtol=1e-15)
            dp = load - self.m.elasticity.stress((1 - mat.phi0) / (1 - phi_l), mat)
        delta = self.G2(phi_d, phi_l) / (mat.mu * q)  # Eq. D6
        return delta, q, dp, phi_d, phi_l


STEADY_MODELS = {
    "neo-hookean/exponential": model_from_parts("neo-hookean", "exponential", "exact", MAT),
    "holmes-mow/holmes-mow": model_from_parts("holmes-mow", "holmes-mow", "exact", MAT),
    "hencky/holmes-mow": model_from_parts("hencky", "holmes-mow", "exact", MAT),
    "holmes-mow/exponential": model_from_parts("holmes-mow", "exponential", "exact", MAT),
    "neo-hookean/kozeny-carman": model_from_parts("neo-hookean", "kozeny-carman", "exact", MAT),
    "linear/exponential": model_from_parts("linear", "exponential", "exact", MAT),
    "tuned holmes-mow": Model(
        MAT, HolmesMowElasticity(beta=1.0), HolmesMowPermeability(kappa=0.5, m_k=4.0)
    ),
}
FLUID_DRIVEN = {
    "compressive drop": {"pressure_drop": 0.6, "load": -0.2},
    "tensile drop": {"pressure_drop": -0.4, "load": 0.1},
    "flux": {"flux": 0.01},
    "flux under load": {"flux": 0.005, "load": -0.3},
}


@pytest.mark.parametrize("key", STEADY_MODELS)
@pytest.mark.parametrize("case", FLUID_DRIVEN)
def test_fluid_driven_steady_state_equals_quadrature(key, case):
    m = STEADY_MODELS[key]
    mat = m.material
    loads = FLUID_DRIVEN[case]
    state = pm.steady_state(m, pm.FluidDriven(**loads), points=21)
    ref = Reference(m)
    delta, q, dp, phi_d, phi_l = ref.state(
        loads.get("load", 0.0), loads.get("pressure_drop"), loads.get("flux")
    )
    L, tol = mat.L, 1e-8
    assert state.delta == pytest.approx(delta, rel=tol)
    assert state.flux == pytest.approx(q, rel=tol)
    assert state.pressure_drop == pytest.approx(dp, rel=tol, abs=tol * mat.M)
    f = state.fields
    assert f.phi[0] == pytest.approx(phi_d, abs=tol) and f.phi[-1] == pytest.approx(phi_l, abs=tol)
    # Eq. D3: -mu q (x - delta) = G1(phi(delta), phi(x)); Eq. D4: u = delta - G2(...)/(mu q).
    x = np.array([state.delta - ref.G1(phi_d, p) / (mat.mu * q) for p in f.phi])
    u = np.array([state.delta - ref.G2(phi_d, p) / (mat.mu * q) for p in f.phi])
    np.testing.assert_allclose(f.x, x, rtol=0, atol=tol * L)
    np.testing.assert_allclose(f.u_s, u, rtol=0, atol=tol * L)
    # the stresses from the laws, and the pressure from the stress (Eq. D7)
    np.testing.assert_allclose(f.sigma_xx, m.elasticity.stress(f.J, mat), rtol=0, atol=1e-14)
    np.testing.assert_allclose(f.sigma_yy, m.elasticity.lateral_stress(f.J, mat), atol=1e-14)
    np.testing.assert_allclose(f.p, f.sigma_xx - (loads.get("load", 0.0) - dp), atol=tol)

    # the length and the solid volume (Eq. 41): dx = -k (dsigma'/dphi) dphi / (mu q) (Eq. D2)
    def along(g):
        def f(phi):
            return g(phi) * m.permeability.k(phi, mat) * ref.dsigma_dphi(phi)

        return -quad(f, phi_d, phi_l, **QUAD)[0] / (mat.mu * state.flux)

    assert along(lambda phi: 1.0) == pytest.approx(L - state.delta, rel=tol)
    assert along(lambda phi: 1.0 - phi) == pytest.approx((1 - mat.phi0) * L, rel=tol)


@pytest.mark.parametrize("key", STEADY_MODELS)
@pytest.mark.parametrize("load", [-0.6, -0.1, 0.3])
def test_consolidation_steady_state_is_uniform_at_the_load(key, load):
    m = STEADY_MODELS[key]
    mat = m.material
    state = pm.steady_state(m, pm.Consolidation(load), points=11)
    J = Reference(m).J_of_stress(load)
    assert state.delta == pytest.approx(mat.L * (1 - J), rel=1e-12, abs=1e-14)  # Eqs. 52-53
    np.testing.assert_allclose(state.fields.J, J, rtol=1e-13)
    np.testing.assert_allclose(state.fields.sigma_xx, load, atol=1e-13)
    np.testing.assert_allclose(state.fields.sigma_yy, m.elasticity.lateral_stress(J, mat))
    np.testing.assert_allclose(state.fields.p, 0.0, atol=1e-13)


@pytest.mark.parametrize("key", [k for k in STEADY_MODELS if k != "tuned holmes-mow"])
def test_max_values_equal_quadrature(key):
    """Eqs. E1-E3: the porosity vanishes at the wall (integrands smooth up to phi = 0)."""
    m = STEADY_MODELS[key]
    mat = m.material
    load = -0.1
    ref = Reference(m)
    phi_d = ref.phi_of_stress(load)
    g1, g2 = ref.G1(phi_d, 0.0), ref.G2(phi_d, 0.0)
    limits = pm.max_values(m, load)
    assert limits.pressure_drop == pytest.approx(
        load - m.elasticity.stress(1 - mat.phi0, mat), rel=1e-12
    )
    assert limits.flux == pytest.approx((g2 - g1) / (mat.mu * mat.L), rel=1e-8)
    assert limits.delta == pytest.approx(mat.L * g2 / (g2 - g1), rel=1e-8)


# --- dynamics through the generic finite-volume path --------------------------------------------

DYNAMICS = {
    "neo-hookean/exponential, compressed": (
        model_from_parts("neo-hookean", "exponential", "exact", MAT),
        pm.Consolidation(-0.6),
    ),
    "holmes-mow/holmes-mow, compressed": (
        model_from_parts("holmes-mow", "holmes-mow", "exact", MAT),
        pm.Consolidation(-0.6),
    ),
    "tuned holmes-mow, stretched": (STEADY_MODELS["tuned holmes-mow"], pm.Consolidation(0.4)),
}


@pytest.mark.parametrize("key", DYNAMICS)
def test_consolidation_run_ends_at_the_steady_state(key):
    m, problem = DYNAMICS[key]
    mat = m.material
    t_end = 25 * pm.relaxation_time(m, problem)
    sol = pm.solve(m, problem, t_end, [0.01 * t_end, 0.1 * t_end, t_end], rtol=1e-9, atol=1e-11)
    J = Reference(m).J_of_stress(problem.load)
    delta = mat.L * (1 - J)  # the uniform state (Eqs. 52-53), independently of steady_state
    assert abs(sol.delta[0]) < abs(sol.delta[1]) < abs(sol.delta[-1])  # creeps toward it
    assert sol.delta[-1] == pytest.approx(delta, rel=1e-7)
    np.testing.assert_allclose(sol.phi[-1], 1 - (1 - mat.phi0) / J, atol=1e-8)
    solid = (1 - mat.phi0) * mat.L
    assert np.max(np.abs(sol.solid_volume() - solid)) < 1e-13 * solid  # Eq. 41


def test_fluid_driven_run_ends_at_the_steady_state():
    m = STEADY_MODELS["hencky/holmes-mow"]
    problem = pm.FluidDriven(pressure_drop=0.6, load=-0.2)
    t_end = 25 * pm.relaxation_time(m, problem)
    sol = pm.solve(m, problem, t_end, [t_end], cells=200, rtol=1e-9, atol=1e-11)
    delta, q, *_ = Reference(m).state(-0.2, pressure_drop=0.6)
    assert sol.delta[-1] == pytest.approx(delta, rel=2e-5)  # the scheme's error at 200 cells
    assert sol.flux[-1] == pytest.approx(q, rel=2e-5)
    solid = (1 - MAT.phi0) * MAT.L
    assert np.max(np.abs(sol.solid_volume() - solid)) < 1e-13 * solid


# --- known limits of the steady states (the core's), kept visible -------------------------------


@pytest.mark.xfail(
    strict=True,
    raises=(FloatingPointError, ValueError),
    reason="the largest tensile steady flux is integrated up to the end of the stable branch, "
    "J = 1e6 or where the law overflows, for laws that stiffen without limit",
)
def test_tensile_imposed_flux_with_a_law_that_stiffens_without_limit():
    m = STEADY_MODELS["holmes-mow/holmes-mow"]
    by_drop = pm.steady_state(m, pm.FluidDriven(pressure_drop=-0.4, load=0.1))
    by_flux = pm.steady_state(m, pm.FluidDriven(flux=by_drop.flux, load=0.1))
    assert by_flux.pressure_drop == pytest.approx(-0.4, rel=1e-8)


@pytest.mark.xfail(
    strict=True,
    reason="the fixed Gauss-Legendre rule of the maximum values meets the phi^kappa "
    "endpoint singularity of the Holmes-Mow permeability at phi = 0 for kappa < 1",
)
def test_max_values_with_a_holmes_mow_exponent_below_one():
    m = STEADY_MODELS["tuned holmes-mow"]  # kappa = 0.5
    mat = m.material
    ref = Reference(m)
    phi_d = ref.phi_of_stress(-0.1)
    g1, g2 = ref.G1(phi_d, 0.0), ref.G2(phi_d, 0.0)
    assert pm.max_values(m, -0.1).flux == pytest.approx((g2 - g1) / (mat.mu * mat.L), rel=1e-8)


def test_a_sweep_refuses_laws_whose_shape_parameters_it_would_drop():
    from poromech import config

    text = (
        '[model]\nelasticity = "holmes-mow"\nbeta = 0.5\n[problem]\nload = -0.2\n'
        '[sweep]\ntask = "steady"\n[sweep.axes]\nload = [-0.1, -0.2]\n'
    )
    with pytest.raises(config.RunFileError, match="this .model. sets beta = 0.5: drop them"):
        config.loads(text)

"""Laws, the registries by name, and the one owner of every physical parameter."""

from dataclasses import dataclass, fields

import numpy as np
import pytest

import poromech as pm
from poromech.laws import (
    ELASTICITY,
    PERMEABILITY,
    elasticity_law,
    law_name,
    permeability_law,
)
from poromech.models import MATERIAL_PARAMETERS, MODELS, model_from_parts


def test_shipped_laws_hold_no_parameter_the_material_owns():
    shape = (
        {
            "holmes-mow": {"beta"},
            "log-void-ratio": {"Cc"},
            "power-void-ratio": {"B"},
            "recompression-void-ratio": {"Cc", "Cr", "ratio"},
        },
        {
            "exponential": {"m_k"},
            "holmes-mow": {"kappa", "m_k"},
            "log-conductivity": {"Ck"},
            "power-conductivity": {"D"},
        },
    )
    for registry, own in zip((ELASTICITY, PERMEABILITY), shape, strict=True):
        for name, cls in registry.items():
            names = {f.name for f in fields(cls)}
            assert names == own.get(name, set()), name  # only the law's own shape parameters
            assert not names & set(MATERIAL_PARAMETERS)
            with pytest.raises(TypeError):
                cls(**{p: 1.0 for p in MATERIAL_PARAMETERS})  # M, k0 ... cannot be given to a law
            if not names:
                with pytest.raises(TypeError):
                    cls(1.0)


def test_a_user_law_carrying_a_material_parameter_is_refused():
    """Regression: a law's own M beside the material's gave two answers (0.1 and 0.2)."""

    @dataclass(frozen=True)
    class OwnModulus:
        M: float = 2.0

        def stress(self, J, material):
            return self.M * (1 - 1 / np.asarray(J))

        def lateral_stress(self, J, material):
            return 0 * np.asarray(J)

        def dstress(self, J, material):
            return self.M / np.asarray(J) ** 2

    with pytest.raises(ValueError, match="carries M, which the Material owns"):
        pm.Model(pm.Material(M=1.0), OwnModulus(), pm.Constant(), "linear")

    @dataclass(frozen=True)
    class OwnK:
        k0: float = 1.0
        phi0: float = 0.5

        def k(self, phi, material):
            return self.k0 + 0 * np.asarray(phi)

        def dk(self, phi, material):
            return 0 * np.asarray(phi)

    with pytest.raises(ValueError, match="carries phi0, k0"):
        pm.Model(pm.Material(), pm.Hencky(), OwnK())
    assert "poisson" in MATERIAL_PARAMETERS and "mu" in MATERIAL_PARAMETERS


def test_the_material_is_the_one_source_of_the_moduli():
    """Every path reads M from the material: steady state and dynamics agree on delta*."""
    mat = pm.Material(M=2.0)
    m = pm.Model(mat, pm.LinearElastic(), pm.Constant(), "linear")
    problem = pm.Consolidation(load=-0.2)
    steady = pm.steady_state(m, problem)
    assert steady.delta == pytest.approx(0.1, rel=1e-12)  # delta* = -load L / M (Eq. 54)
    sol = pm.solve(m, problem, t_end=3.0, t_eval=[3.0], cells=40)
    assert sol.delta[-1] == pytest.approx(0.1, rel=1e-6)


def test_laws_are_evaluated_with_the_material():
    mat = pm.Material(phi0=0.3, M=5.0, poisson=0.2, k0=2.0)
    J = np.array([0.8, 1.0, 1.5])
    np.testing.assert_allclose(pm.Hencky().stress(J, mat), 5.0 * np.log(J) / J)
    np.testing.assert_allclose(pm.Hencky().lateral_stress(J, mat), mat.Lambda * np.log(J) / J)
    np.testing.assert_allclose(pm.LinearElastic().J_of_stress(-1.0, mat), 1 / 1.2)
    assert pm.Hencky().max_stress(mat) == pytest.approx(5.0 / np.e)
    assert pm.KozenyCarman().k(0.3, mat) == pytest.approx(2.0)  # k(phi0) = k0 (Eq. 12)
    assert pm.Constant().k(0.1, mat) == 2.0


def test_law_registry_by_name():
    assert set(ELASTICITY) == {
        "linear",
        "hencky",
        "neo-hookean",
        "holmes-mow",
        "log-void-ratio",
        "power-void-ratio",
        "recompression-void-ratio",
    }
    assert set(PERMEABILITY) == {
        "constant", "kozeny-carman", "exponential", "holmes-mow", "log-conductivity",
        "power-conductivity",
    }  # fmt: skip
    assert elasticity_law("hencky") == pm.Hencky()
    assert permeability_law("kozeny-carman") == pm.KozenyCarman()
    assert law_name(pm.Hencky()) == "hencky" and law_name(object()) is None
    with pytest.raises(ValueError, match="valid names are: linear, hencky, neo-hookean, holmes"):
        elasticity_law("neo")
    with pytest.raises(ValueError, match="valid names are: constant, kozeny-carman, exponential"):
        permeability_law("darcy")


def test_the_five_models_are_specs_of_registered_parts():
    assert list(MODELS) == [
        "linear",
        "nonlinear-k0",
        "nonlinear-kKC",
        "intermediate-k0",
        "intermediate-kKC",
    ]
    for name, spec in MODELS.items():
        m = pm.model(name)
        assert m.name == name and m.parts == spec.parts and m.spec is spec
        assert model_from_parts(*spec.parts) == m
    custom = model_from_parts("hencky", "constant", "linear")
    assert custom.name == "custom" and custom.spec is None
    with pytest.raises(ValueError, match="valid names are"):
        pm.model("nonlinear")
    with pytest.raises(ValueError, match="unknown elasticity law 'neo'"):
        model_from_parts("neo", "constant", "exact")


def test_the_problems_by_name():
    from poromech.problems import PROBLEMS

    assert PROBLEMS == {"consolidation": pm.Consolidation, "fluid-driven": pm.FluidDriven}
    assert pm.Consolidation(-0.1).name == "consolidation"
    ramp = pm.FluidDriven(pressure_drop=lambda t: 0.5 * t, load=-0.1)
    assert ramp.held_at(0.4) == pm.FluidDriven(pressure_drop=0.2, load=-0.1)


@pytest.mark.parametrize(
    "kwargs",
    [dict(mu=1e300, L=1e200, k0=1e-300), dict(k0=1e-300, M=1e-300), dict(mu=1e-300, L=1e-300)],
)
def test_materials_whose_scales_overflow_are_refused(kwargs):
    with pytest.raises(ValueError, match="T_pe = .* is not a positive finite number"):
        pm.Material(**kwargs)


def test_limit_messages_print_enough_digits_not_to_contradict_themselves():
    from poromech._validate import distinct

    assert distinct(0.36787944217, 1 / np.e) == ("0.367879442", "0.367879441")
    assert distinct(0.5, 1 / np.e) == ("0.5", "0.367879")
    m = pm.model("nonlinear-k0")
    with pytest.raises(ValueError) as info:
        pm.steady_state(m, pm.Consolidation(1 / np.e * (1 + 1e-9)))
    assert "stress 0.367879442 beyond the largest tensile stress 0.367879441" in str(info.value)

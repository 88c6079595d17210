"""The void-ratio laws of soils: derivatives, inverses, and the geotechnical curves they are
the increments of (poromech.laws.soil, poromech.soil)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import poromech as pm
from poromech.laws import LogPermeability, LogVoidRatio, PowerPermeability, PowerVoidRatio

MATERIAL = pm.Material(phi0=0.6, M=2.5e5, k0=3e-15, mu=1e-3, L=2.0)
J = np.linspace(0.45, 2.5, 41)  # (1 - phi0 = 0.4: the pores close below)
PHI = 1.0 - (1.0 - MATERIAL.phi0) / J


def _fd(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


@pytest.mark.parametrize("law", [LogVoidRatio(Cc=0.8), PowerVoidRatio(B=-0.3)], ids=repr)
def test_the_compression_laws_vanish_at_the_start_with_slope_M_and_invert(law):
    assert law.stress(1.0, MATERIAL) == pytest.approx(0.0, abs=1e-9 * MATERIAL.M)
    assert law.dstress(1.0, MATERIAL) == pytest.approx(MATERIAL.M, rel=1e-14)
    h = 1e-6
    fd = _fd(lambda x: law.stress(x, MATERIAL), J, h)
    np.testing.assert_allclose(law.dstress(J, MATERIAL), fd, rtol=1e-6)
    assert np.all(np.diff(law.stress(J, MATERIAL)) > 0)
    s = law.stress(J, MATERIAL)
    np.testing.assert_allclose(law.J_of_stress(s, MATERIAL), J, rtol=1e-12)
    # the lateral stress: the moduli's ratio of the axial one
    ratio = MATERIAL.Lambda / MATERIAL.M
    np.testing.assert_allclose(law.lateral_stress(J, MATERIAL), ratio * s, rtol=1e-14)
    top = law.max_stress(MATERIAL)
    assert law.stress(1e6, MATERIAL) == pytest.approx(top, rel=1e-3)
    with pytest.raises(ValueError, match="largest tensile stress"):
        law.J_of_stress(top, MATERIAL)


@pytest.mark.parametrize("law", [LogPermeability(Ck=0.7), PowerPermeability(D=3.5)], ids=repr)
def test_the_conductivity_laws_are_k0_at_the_start_and_their_derivatives(law):
    assert law.k(MATERIAL.phi0, MATERIAL) == pytest.approx(MATERIAL.k0, rel=1e-14)
    fd = _fd(lambda x: law.k(x, MATERIAL), PHI, 1e-7)
    np.testing.assert_allclose(law.dk(PHI, MATERIAL), fd, rtol=1e-6)


def _soil(compression, conductivity, stress=50e3):
    return pm.soil_model(compression, conductivity, stress, 3.0)


CURVES = [
    (
        pm.LogCompression(Cc=0.9, e_ref=2.1, sigma_ref=20e3),
        pm.LogConductivity(K_ref=3e-9, e_ref=2.5, Ck=0.8),
    ),
    (
        pm.PowerCompression(A=9.0, B=-0.15, Z=2e3),
        pm.PowerConductivity(C=4e-10, D=4.2),
    ),
]


@pytest.mark.parametrize(("compression", "conductivity"), CURVES)
def test_the_soil_model_is_the_curves_increments_from_its_initial_state(compression, conductivity):
    stress = 50e3
    soil = _soil(compression, conductivity, stress)
    mat = soil.material
    e0 = compression.void_ratio(stress)
    assert mat.phi0 == pytest.approx(e0 / (1 + e0), rel=1e-15) and mat.L == 3.0
    # the laws against the curves written here: e = (1 + e0) J - 1, compression positive
    e = (1 + e0) * J - 1
    if isinstance(compression, pm.LogCompression):
        sigma = compression.sigma_ref * 10 ** ((compression.e_ref - e) / compression.Cc)
        K = conductivity.K_ref * 10 ** ((e - conductivity.e_ref) / conductivity.Ck)
    else:
        sigma = (e / compression.A) ** (1 / compression.B) - compression.Z
        K = conductivity.C * e**conductivity.D
    np.testing.assert_allclose(soil.elasticity.stress(J, mat), -(sigma - stress), rtol=1e-9,
                               atol=1e-9 * stress)  # fmt: skip
    phi = e / (1 + e)
    k = K * pm.soil.WATER_VISCOSITY / pm.soil.WATER_UNIT_WEIGHT
    np.testing.assert_allclose(soil.permeability.k(phi, mat), k, rtol=1e-12)
    # M, the tangent constrained modulus there: d sigma'/d(-strain) by differences
    h = 1e-4 * stress
    de = compression.void_ratio(stress + h) - compression.void_ratio(stress - h)
    assert mat.M == pytest.approx(-(2 * h) / (de / (1 + e0)), rel=1e-7)
    assert compression.stress(compression.void_ratio(stress)) == pytest.approx(stress)


def test_the_hydraulic_conductivity_converts_with_the_fluid():
    k = pm.soil.permeability_of_conductivity(1e-9, unit_weight_water="9.81 kN/m^3")
    assert k == pytest.approx(1e-9 * 1e-3 / 9.81e3)
    assert pm.soil.permeability_of_conductivity("1e-7 cm/s") == pytest.approx(k)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: pm.LogCompression(Cc=0.0, e_ref=2.0, sigma_ref=1e4), "Cc"),
        (lambda: pm.LogCompression(Cc=0.5, e_ref=-1.0, sigma_ref=1e4), "e_ref"),
        (lambda: pm.LogCompression(Cc=0.5, e_ref=2.0, sigma_ref="-3 kPa"), "sigma_ref"),
        (lambda: pm.PowerCompression(A=2.0, B=0.2), "B < 0"),
        (lambda: pm.PowerCompression(A=2.0, B=-0.2, Z=-1.0), "Z"),
        (lambda: pm.LogConductivity(K_ref=0.0, e_ref=2.0, Ck=0.5), "K_ref"),
        (lambda: pm.PowerConductivity(C=1e-9, D=-1.0), "D"),
        (lambda: PowerVoidRatio(B=0.0), "B"),
        (lambda: LogVoidRatio(Cc=float("nan")), "Cc"),
        (lambda: LogPermeability(Ck=-2.0), "Ck"),
        # a stress past the line's e = 0 (sigma_ref 10^(e_ref/Cc) = 1e4 * 10^4 Pa)
        (
            lambda: _soil(pm.LogCompression(0.5, 2.0, 1e4), CURVES[0][1], stress=2e8),
            "void ratio",
        ),
        (lambda: _soil(*CURVES[0], stress=0.0), "stress must be a positive"),
        (lambda: _soil(CURVES[0][1], CURVES[0][1]), "compression must be"),
        (lambda: _soil(CURVES[0][0], CURVES[0][0]), "conductivity must be"),
        (lambda: pm.Surcharge(initial=-1.0, final=2e4), "initial"),
        (lambda: pm.Surcharge(initial=1e4, final=2e4, drainage="bottom"), "top"),
        (lambda: pm.Surcharge(final=2e4), "needs its initial"),
    ],
)
def test_bad_soils_are_refused_naming_the_parameter(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_a_surcharge_s_load_and_weight_are_made_from_it():
    import dataclasses

    s = pm.Surcharge(initial=4e4, final=4.4e5, specific_gravity=2.78)
    assert s.body_force == pm.SelfWeight(1.78 * 9.81e3)
    changed = dataclasses.replace(s, final=3e4, specific_gravity=2.5)
    assert changed.load == 1e4 and changed.body_force == pm.SelfWeight(1.5 * 9.81e3)
    assert pm.Surcharge(initial=4e4, final=5e4, specific_gravity=1.0).body_force is None
    with pytest.raises(TypeError):
        pm.Surcharge(initial=1e4, final=2e4, load=-5.0)  # (the load is the surcharge's)
    # a power-law soil solves (its pores never close: no compressive limit) to its rest
    soil = pm.soil_model(pm.PowerCompression(A=5.0, B=-0.2), pm.PowerConductivity(C=1e-8, D=4),
                         40e3, 1.0)  # fmt: skip
    loaded = pm.Surcharge(initial=40e3, final=80e3)
    final = pm.steady_state(soil, loaded).delta
    # e = A sigma^B: the layer's solids times the change of e, exactly
    e0, e1 = 5.0 * 40e3**-0.2, 5.0 * 80e3**-0.2
    assert final == pytest.approx(1.0 * (e0 - e1) / (1 + e0), rel=1e-10)
    run = pm.solve(soil, loaded, 50 * soil.material.T_pe, [50 * soil.material.T_pe])
    assert run.settlement[-1] == pytest.approx(final, rel=1e-6)
    # its exponent is fitted below 0
    from poromech.fitting.parameters import free_parameters

    (B,) = free_parameters(soil, ["B"])
    assert (B.lower, B.upper) == (-np.inf, 0.0)


def test_a_surcharge_is_the_consolidation_of_its_change():
    s = pm.Surcharge(initial="40 kPa", final=440e3, drainage="top")
    assert isinstance(s, pm.Consolidation)
    assert s.load == -400e3 and s.drainage == "piston" and s.control == "load"
    assert repr(s) == "Surcharge(initial=40000.0, final=440000.0, drainage='top')"
    assert eval(repr(s), {"Surcharge": pm.Surcharge}) == s
    assert s.held_at(1.0) == s  # (a copy through dataclasses.replace stays itself)
    assert math.isclose(pm.Surcharge(initial=1e4, final=5e3).load, 5e3)  # unloading

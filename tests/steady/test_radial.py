"""Steady injection from the cavity of a hollow cylinder or sphere (poromech.steady.radial):
the linear theory's closed form at small loads (derived here), the two methods against each
other at large deformation, the edge conditions, and the bad inputs."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

import poromech as pm

GEOMETRIES = {
    "cylinder": pm.Cylinder(inner=0.25, outer=1.0),
    "sphere": pm.Sphere(inner=0.25, outer=1.0),
}


def linear_theory(geometry, outer: str, dp: float, material, R):
    """Small-strain poroelasticity: with the displacement u and the volumetric strain
    e = r^-a (r^a u)', equilibrium M e' = p' gives e = p/M + c1, so
    u = r^-a [int_A^r rho^a p / M d rho + c1 r^(a+1)/(a+1) + c2], with the steady pressure
    ln(B/r)/ln(B/A) (a = 1) or (1/r - 1/B)/(1/A - 1/B) (a = 2) of the drop; sigma'_r =
    M u' + a Lambda u / r vanishes at A and at a free B (u = 0 at a fixed one). Returns u at
    R and the flux per unit of the cavity's area, k0 dp / (mu A^a int_A^B rho^-a d rho)."""
    a, A, B = geometry.metric, geometry.inner, geometry.outer
    M, Lam = material.M, material.Lambda
    if a == 1:
        p = lambda r: dp * np.log(B / r) / np.log(B / A)  # noqa: E731
    else:
        p = lambda r: dp * (1 / r - 1 / B) / (1 / A - 1 / B)  # noqa: E731

    def parts(r):
        """(u, sigma'_r) of each of the three terms: the pressure's, c1's and c2's."""
        integral = quad(lambda rho: rho**a * p(rho) / M, A, r, epsabs=0, epsrel=1e-13)[0]
        u = np.array([integral, r ** (a + 1) / (a + 1), 1.0]) / r**a
        du = np.array([p(r) / M, 1.0, 0.0]) - a * u / r  # u' = e - a u / r
        return u, M * du + a * Lam * u / r

    u_A, s_A = parts(A)
    u_B, s_B = parts(B)
    far = u_B if outer == "fixed" else s_B
    c = np.linalg.solve(np.array([s_A[1:], far[1:]]), -np.array([s_A[0], far[0]]))
    u = np.array([parts(r)[0] @ np.array([1.0, *c]) for r in R])
    flux = material.k0 * dp / (material.mu * A**a * quad(lambda r: r**-a, A, B)[0])
    return u, flux


@pytest.mark.parametrize("name", list(GEOMETRIES))
@pytest.mark.parametrize("outer", ["free", "fixed"])
@pytest.mark.parametrize("method", ["collocation", "bvp"])
def test_small_injections_follow_the_linear_theory(name, outer, method):
    geometry = GEOMETRIES[name]
    model = pm.model("nonlinear-kKC", phi0=0.5)
    dp = 1e-6 * model.material.M
    state = pm.steady_state(
        model, pm.CavityInjection(geometry=geometry, pressure_drop=dp, outer=outer), 9,
        method=method,
    )  # fmt: skip
    u, flux = linear_theory(geometry, outer, dp, model.material, state.R)
    # (the corrections of large deformation are of the order of the strains, 1e-6)
    assert np.max(np.abs(state.u - u)) < 1e-4 * np.max(np.abs(u))
    assert state.flux == pytest.approx(flux, rel=1e-4)
    assert state.pressure_drop == pytest.approx(dp, rel=1e-9)


@pytest.mark.parametrize("name", list(GEOMETRIES))
@pytest.mark.parametrize("outer", ["free", "fixed"])
def test_the_two_methods_agree_at_large_deformation(name, outer):
    model = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.CavityInjection(geometry=GEOMETRIES[name], pressure_drop=0.15, outer=outer)
    spectral = pm.steady_state(model, problem, 21)
    bvp = pm.steady_state(model, problem, 21, method="bvp")
    assert spectral.method == "collocation" and bvp.method == "bvp"
    assert np.max(np.abs(spectral.r - bvp.r)) < 1e-6 * GEOMETRIES[name].outer
    assert np.max(np.abs(spectral.p - bvp.p)) < 1e-6 * model.material.M
    assert spectral.flux == pytest.approx(bvp.flux, rel=1e-6)
    # large indeed: the porosity moves by more than 0.02 somewhere
    assert np.max(np.abs(spectral.phi - 0.5)) > 0.02
    # the edge conditions and the kinematics (J = lambda_r lambda_theta^a)
    a = GEOMETRIES[name].metric
    for state in (spectral, bvp):
        assert abs(state.sigma_r[0]) < 1e-9 and state.p[-1] == pytest.approx(0.0, abs=1e-9)
        far = state.r[-1] - state.R[-1] if outer == "fixed" else state.sigma_r[-1]
        assert abs(far) < 1e-9
        np.testing.assert_allclose(state.J, state.lambda_r * state.lambda_theta**a, rtol=1e-14)


def test_an_imposed_flux_gives_back_the_pressure_drop():
    model = pm.model("nonlinear-kKC", phi0=0.5)
    geometry = GEOMETRIES["cylinder"]
    driven = pm.steady_state(
        model, pm.CavityInjection(geometry=geometry, pressure_drop=0.15, outer="fixed")
    )
    for method in ("collocation", "bvp"):
        fed = pm.steady_state(
            model,
            pm.CavityInjection(geometry=geometry, flux=driven.flux, outer="fixed"),
            method=method,
        )
        assert fed.pressure_drop == pytest.approx(0.15, rel=1e-7)
        assert np.max(np.abs(fed.r - driven.r)) < 1e-7


def test_injection_past_what_the_law_carries_has_no_steady_state():
    """Hencky's tensile stress peaks at J = e: a free tube inflated past it has no steady
    state, and both methods say so rather than return one."""
    model = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.CavityInjection(geometry=GEOMETRIES["cylinder"], pressure_drop=0.3)
    for method in ("collocation", "bvp"):
        with pytest.raises(ValueError, match="no steady state found for the cylinder"):
            pm.steady_state(model, problem, method=method)


@pytest.mark.parametrize("name", ["cylinder", "sphere"])
def test_a_steady_state_never_has_a_porosity_outside_0_1(name):
    """A tube or shell held outside and injected at 3 M compacts toward the outer surface
    (the porosity there some 0.02): the collocation's Newton iteration once converged on
    a root of the discrete equations with a porosity of -0.8, a state no material has.
    Trials with closed pores are refused now, the steady state found is physical, and the
    flux still rises with the pressure drop, toward the largest flux."""
    model = pm.model("nonlinear-kKC", phi0=0.5)
    states = [
        pm.steady_state(model, pm.CavityInjection(geometry=GEOMETRIES[name], pressure_drop=dp,
                                                  outer="fixed"))
        for dp in (1.0, 3.0)
    ]  # fmt: skip
    assert all(np.all((s.phi > 0) & (s.phi < 1)) for s in states)
    assert states[1].phi.min() < 0.05  # (strongly compacted)
    assert states[1].flux > states[0].flux


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: pm.Cylinder(inner=1.0, outer=1.0), "outer/inner = 1 .* must exceed 1"),
        (lambda: pm.Sphere(inner=2.0, outer=1.0), "outer/inner = 0.5"),
        (lambda: pm.Sphere(inner=-0.1, outer=1.0), "inner radius must be >= 0"),
        (lambda: pm.Cylinder(outer=0.0), "outer"),
        (
            lambda: pm.CavityInjection(geometry=pm.Sphere(outer=1.0), pressure_drop=1.0),
            "needs a hollow sphere",
        ),
        (
            lambda: pm.CavityInjection(geometry=GEOMETRIES["sphere"]),
            "exactly one of pressure_drop",
        ),
        (
            lambda: pm.CavityInjection(geometry=GEOMETRIES["sphere"], flux=1.0, pressure_drop=1.0),
            "exactly one of pressure_drop",
        ),
        (
            lambda: pm.CavityInjection(geometry=GEOMETRIES["sphere"], flux=1.0, outer="held"),
            "unknown outer condition 'held'",
        ),
        (
            lambda: pm.CavityInjection(geometry=pm.problems.SLAB, flux=1.0),
            "Cylinder or poromech.Sphere",
        ),
    ],
)
def test_bad_geometries_and_injections_are_refused(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_what_the_radial_steady_states_do_not_take_is_refused():
    problem = pm.CavityInjection(geometry=GEOMETRIES["sphere"], pressure_drop=0.1)
    with pytest.raises(ValueError, match="linear kinematics"):
        pm.steady_state(pm.model("linear", phi0=0.5), problem)
    with pytest.raises(ValueError, match="unknown method 'closed'"):
        pm.steady_state(pm.model("nonlinear-kKC", phi0=0.5), problem, method="closed")
    # in time, a flux only (a pressure drop is a constraint the transient does not take yet)
    with pytest.raises(ValueError, match="imposed pressure drop has its steady state"):
        pm.solve(pm.model("nonlinear-kKC", phi0=0.5), problem, 1.0)

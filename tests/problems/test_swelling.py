"""Free swelling and drying of a solid sphere or cylinder after a step of the pressure of
the fluid at its surface (pm.FreeSwelling, on poromech.engine.radial): the linear theory's
kinetics of the surface, its Laplace transform derived and inverted here; the exact
uniform rest at large swelling and drying; the fluid taken in is the volume gained; the
slowest modes; and bad input."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.optimize import brentq
from scipy.special import j0, j1

import poromech as pm
from poromech.laws.principal import principal_stresses

MODEL = pm.model("nonlinear-kKC", phi0=0.5)
MAT = MODEL.material
G = 0.5 * (MAT.M - MAT.Lambda)
C = MAT.k0 * MAT.M / MAT.mu
SPHERE, ROD = pm.Sphere(outer=1.0), pm.Cylinder(outer=1.0)


def linear_surface(t, pressure, metric):
    """The surface's displacement u(b, t) of the linear theory after a step of the surface's
    effective stress, by Talbot's inversion (mpmath). With e the dilatation, equilibrium
    gives M de/dr = dp/dr, so p = M (e - e(b)), and de/dt = c lap(e). In Laplace space
    (q = sqrt(s/c), x = q b): a sphere has e = A sinh(qr)/(qr), u = A (qr cosh qr - sinh qr)
    / (q^3 r^2), and sigma'_r(b) = M e(b) - 4 G u(b)/b; a cylinder in plane strain has
    e = A I0(qr), u = A I1(qr)/q, and sigma'_r(b) = M e(b) - 2 G u(b)/b. The surface
    carries the step, sigma'_r(b) = pressure / s, which fixes A."""
    b = 1.0

    def surface(s):
        x = b * mpmath.sqrt(s / C)
        if metric == 2:
            e, u = mpmath.sinh(x) / x, b * (x * mpmath.cosh(x) - mpmath.sinh(x)) / x**3
            stress = MAT.M * e - 4 * G * u / b
        else:
            e, u = mpmath.besseli(0, x), b * mpmath.besseli(1, x) / x
            stress = MAT.M * e - 2 * G * u / b
        return pressure / s * u / stress

    return np.array([float(mpmath.invertlaplace(surface, ti, method="talbot")) for ti in t])


@pytest.mark.parametrize("geometry", [SPHERE, ROD], ids=["sphere", "cylinder"])
def test_a_small_swelling_follows_the_linear_theory(geometry):
    """At a step of 1e-5 M the surface's displacement against the linear theory's (above),
    to 1e-4 of its drained value: the isotropic strain pressure/(3 K) of the sphere, the
    plane strain's pressure/(2 (Lambda + G)) of the cylinder held at its length."""
    pressure = 1e-5 * MAT.M
    t = np.array([0.005, 0.02, 0.1, 0.3, 1.0])
    problem = pm.FreeSwelling(geometry=geometry, bath_pressure=pressure, axial="fixed"
                              if geometry is ROD else "free")  # fmt: skip
    run = pm.solve(MODEL, problem, 30.0, [*t, 30.0])
    assert run.success
    K = MAT.Lambda + 2 * G / 3
    drained = pressure / (3 * K) if geometry is SPHERE else pressure / (2 * (MAT.Lambda + G))
    u = run.radius - 1.0
    assert u[-1] == pytest.approx(drained, rel=1e-4)
    exact = linear_surface(t, pressure, geometry.metric)
    assert np.all(np.diff(exact) > 0) and exact[0] < 0.5 * drained  # (it swells from 0)
    np.testing.assert_allclose(u[:-1], exact, atol=1e-4 * drained)


def stresses(lateral, axial):
    return principal_stresses(MODEL.elasticity, np.array([[lateral], [lateral], [axial]]),
                              MAT)[:, 0]  # fmt: skip


@pytest.mark.parametrize("pressure", [0.15, -0.4])
@pytest.mark.parametrize(
    "geometry, axial", [(SPHERE, "free"), (ROD, "free"), (ROD, "fixed")],
    ids=["sphere", "free-cylinder", "held-cylinder"],
)  # fmt: skip
def test_large_swelling_and_drying_settle_on_the_exact_rest(geometry, axial, pressure):
    """At rest every effective principal stress is the surface's (a sphere, a cylinder free
    to lengthen: isotropic; held: the radial and hoop ones, lambda_z = 1), found here."""
    problem = pm.FreeSwelling(geometry=geometry, bath_pressure=pressure, axial=axial)
    run = pm.solve(MODEL, problem, 80.0, [0.1, 80.0])  # (the slowest: tau 3)
    assert run.success
    if axial == "free":
        stretch = brentq(lambda s: stresses(s, s)[0] - pressure, 0.6, 1.39, xtol=1e-15)
        lam_z = stretch if geometry is ROD else 1.0
    else:
        stretch = brentq(lambda s: stresses(s, 1.0)[0] - pressure, 0.6, 1.39, xtol=1e-15)
        lam_z = 1.0
    assert abs(stretch - 1.0) > 0.1  # large deformation
    assert run.radius[-1] == pytest.approx(stretch, rel=1e-8)
    assert run.lambda_z[-1] == pytest.approx(lam_z, rel=1e-8)
    np.testing.assert_allclose(run.sigma_theta[-1], pressure, rtol=1e-7)
    np.testing.assert_allclose(run.p[-1], 0.0, atol=1e-8 * abs(pressure))


@pytest.mark.parametrize("geometry", [SPHERE, ROD], ids=["sphere", "free-cylinder"])
def test_the_fluid_taken_in_is_the_volume_gained(geometry):
    """The body's volume (a cylinder's per unit reference length, pi r_B^2 lambda_z) gained
    against the time integral of the fluid in through its surface, minus the outflow over
    the current surface (Simpson's rule on times clustered at the start), from t = 1e-3:
    earlier the layer the fluid has reached, some sqrt(c t) deep, is thinner than the
    points near the surface resolve (from 1e-6 the balance is off by 2e-3 on 32 points,
    5e-4 on 48; from 1e-3 by 3e-6 on 32, 5e-8 on 48)."""
    problem = pm.FreeSwelling(geometry=geometry, bath_pressure=0.15)
    t = np.geomspace(1e-3, 3.0, 401)
    run = pm.solve(MODEL, problem, t[-1], t)
    r, lam_z = run.radius, run.lambda_z
    if geometry is SPHERE:
        volume, area = 4 / 3 * np.pi * r**3, 4 * np.pi * r**2
    else:
        volume, area = np.pi * r**2 * lam_z, 2 * np.pi * r * lam_z
    gained = volume - volume[0]
    taken = -simpson(area * run.outflow, x=run.t)
    assert gained[-1] > 0.2 * volume[0]  # large swelling
    assert taken == pytest.approx(gained[-1], rel=1e-5)


def test_the_slowest_modes_are_the_linear_theory_s():
    """The sphere's are Cryer's (the same linear problem: M xi^2 sin xi + 4 G (xi cos xi -
    sin xi) = 0, the poles of the transform above at x = i xi); the held cylinder's the
    roots of M J0(beta) = 2 G J1(beta)/beta."""
    small = 1e-5 * MAT.M
    xi = brentq(lambda x: MAT.M * x**2 * np.sin(x) + 4 * G * (x * np.cos(x) - np.sin(x)), 2, 3)
    beta = brentq(lambda x: MAT.M * j0(x) - 2 * G * j1(x) / x, 1.0, 2.4)
    sphere = pm.relaxation_time(MODEL, pm.FreeSwelling(geometry=SPHERE, bath_pressure=small))
    rod = pm.relaxation_time(
        MODEL, pm.FreeSwelling(geometry=ROD, bath_pressure=small, axial="fixed")
    )
    assert sphere * C * xi**2 == pytest.approx(1.0, abs=3e-4)
    assert rod * C * beta**2 == pytest.approx(1.0, abs=3e-4)


def test_bad_swelling_is_refused_naming_the_parameter():
    with pytest.raises(ValueError, match="solid sphere"):
        pm.FreeSwelling(geometry=pm.Sphere(inner=0.2, outer=1.0), bath_pressure=0.1)
    with pytest.raises(ValueError, match="bath_pressure must be a finite, nonzero"):
        pm.FreeSwelling(geometry=SPHERE, bath_pressure=0.0)
    with pytest.raises(ValueError, match='axial = "free" only'):
        pm.FreeSwelling(geometry=SPHERE, bath_pressure=0.1, axial="fixed")
    with pytest.raises(ValueError, match="unknown axial condition 'loose'"):
        pm.FreeSwelling(geometry=ROD, bath_pressure=0.1, axial="loose")
    with pytest.raises(ValueError, match="geometry must be"):
        pm.FreeSwelling(geometry="slab", bath_pressure=0.1)
    # Hencky's isotropic tension peaks: a swelling past it has no rest, named before the run
    with pytest.raises(ValueError, match=r"bath_pressure = 0.5 Pa lies past .* isotropic"):
        pm.solve(MODEL, pm.FreeSwelling(geometry=SPHERE, bath_pressure=0.5), 1.0)
    with pytest.raises(ValueError, match=r"bath_pressure = 2 Pa lies past .* plane-strain"):
        pm.solve(MODEL, pm.FreeSwelling(geometry=ROD, bath_pressure=2.0, axial="fixed"), 1.0)


def test_what_is_not_a_number_is_named_not_a_type_error():
    """Found probing as a hostile user: None or a list where a number goes came back as a
    TypeError from float(); each is now a ValueError naming the parameter, and a disc's
    measurement refuses a run of another body."""
    tube = pm.Cylinder(inner=0.2, outer=1.0)
    for make, match in (
        (lambda: pm.FreeSwelling(geometry=SPHERE, bath_pressure=None), "bath_pressure must"),
        (lambda: pm.SphereConsolidation(load=None), "load must be a finite"),
        (lambda: pm.UnconfinedCompression(load=-1.0, thickness=None), "thickness must be"),
        (lambda: pm.UnconfinedCompression(load=[1, 2], thickness=0.1), r"load must .* \[1, 2\]"),
        (lambda: pm.CavityInjection(geometry=tube, flux=[1]), r"flux must be finite, got \[1\]"),
    ):
        with pytest.raises(ValueError, match=match):
            make()
    sphere = pm.solve(MODEL, pm.SphereConsolidation(load=-0.1), 0.1, [0.1], nodes=8)
    disc = pm.UnconfinedCompression(load=-0.05, thickness=0.1)
    with pytest.raises(ValueError, match="the run is of a sphere .* not of this disc"):
        disc.measured(sphere, "delta")


def test_a_rod_s_axial_force_is_its_rest_s_and_zero_when_free():
    """The axial force is the total stress's, the bath's pressure included (found in
    review: it was the effective stress's over the bath's datum): a free rod carries none
    at any time, and a held one at rest carries (sigma'_z - bath) over its section, found
    here at the plane-strain rest."""
    pressure = -0.3
    free = pm.solve(MODEL, pm.FreeSwelling(geometry=ROD, bath_pressure=pressure), 5.0,
                    [0.05, 5.0])  # fmt: skip
    np.testing.assert_allclose(free.force, 0.0, atol=1e-9)
    held = pm.solve(MODEL, pm.FreeSwelling(geometry=ROD, bath_pressure=pressure, axial="fixed"),
                    80.0, [80.0])  # fmt: skip
    stretch = brentq(lambda s: stresses(s, 1.0)[0] - pressure, 0.6, 1.39, xtol=1e-15)
    expected = (stresses(stretch, 1.0)[2] - pressure) * np.pi * stretch**2
    assert held.force[-1] == pytest.approx(expected, rel=1e-8)
    sphere = pm.solve(MODEL, pm.FreeSwelling(geometry=SPHERE, bath_pressure=0.1), 0.1, [0.1])
    assert np.isnan(sphere.force).all()  # (a sphere has no axial direction)

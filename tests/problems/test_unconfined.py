"""Unconfined compression of a disc between frictionless, impermeable platens (Armstrong,
Lai & Mow 1984) on the radial collocation (poromech.engine.radial): the linear theory's
instantaneous-to-equilibrium force ratio, its equilibrium force and its slowest rate (the
first root of J1(x) = (1 - nu)/(1 - 2 nu) x J0(x), found here), and at large strain the
exact equilibrium of a ramp-and-hold."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import j0, j1

import poromech as pm
from poromech.laws.principal import principal_stresses


def elastic_constants(material):
    """(G, nu, E) of the material's Lame parameters."""
    G = 0.5 * (material.M - material.Lambda)
    nu = material.Lambda / (2 * (material.Lambda + G))
    return G, nu, 2 * G * (1 + nu)


def test_a_small_step_follows_armstrong_lai_and_mow():
    model = pm.model("nonlinear-kKC", phi0=0.5)
    mat = model.material
    G, nu, E = elastic_constants(mat)
    strain, h = 1e-5, 0.1
    t = np.concatenate([[1e-8], np.linspace(0.6, 1.0, 5), [30.0]])
    run = pm.solve(model, pm.UnconfinedCompression(displacement=strain * h, thickness=h), t[-1], t)
    assert run.success
    area = np.pi * mat.L**2
    # at equilibrium the drained disc carries E strain over its area (negative: compression)
    assert run.force[-1] == pytest.approx(-E * strain * area, rel=1e-4)
    # at once, undrained (the volume kept): 3 G strain, so the ratio is 3 / (2 (1 + nu))
    assert run.force[0] / run.force[-1] == pytest.approx(3 / (2 * (1 + nu)), rel=1e-3)
    # the slowest rate: c alpha_1^2 / b^2, c = k0 M / mu, alpha_1 the first root of ALM's
    # J1(x) = (1 - nu)/(1 - 2 nu) x J0(x)
    alpha = brentq(lambda x: j1(x) - (1 - nu) / (1 - 2 * nu) * x * j0(x), 1.0, 3.8)
    rate = -np.diff(np.log(np.abs(run.force[1:-1] - run.force[-1]))) / np.diff(run.t[1:-1])
    expected = alpha**2 * mat.k0 * mat.M / (mat.mu * mat.L**2)
    np.testing.assert_allclose(rate, expected, rtol=1e-4)


def test_a_large_ramp_and_hold_settles_on_the_exact_equilibrium():
    model = pm.model("nonlinear-kKC", phi0=0.5)
    mat = model.material
    h = 0.1
    problem = pm.UnconfinedCompression(displacement=pm.RampHold(0.15 * h, 0.2), thickness=h)
    run = pm.solve(model, problem, 30.0, [0.1, 0.2, 1.0, 30.0])
    assert run.success
    # at rest the disc is in uniaxial stress: sigma'_r = sigma'_theta = 0 at a uniform
    # lateral stretch l, and the platens carry sigma'_z over the section pi (l b)^2
    axial = 0.85

    def lateral(stretch):
        lam = np.array([[stretch], [stretch], [axial]])
        return principal_stresses(model.elasticity, lam, mat)[0, 0]

    stretch = brentq(lateral, 0.9, 1.5, xtol=1e-15)
    lam = np.array([[stretch], [stretch], [axial]])
    sigma_z = principal_stresses(model.elasticity, lam, mat)[2, 0]
    assert run.r[-1, -1] == pytest.approx(stretch * mat.L, rel=1e-9)
    assert run.force[-1] == pytest.approx(sigma_z * np.pi * (stretch * mat.L) ** 2, rel=1e-8)
    # the peak reaction at the ramp's end exceeds the equilibrium's (stress relaxation)
    assert abs(run.force[1]) > abs(run.force[-1])
    axial_at = np.array([1 - 0.15 * 0.1 / 0.2, 0.85, 0.85, 0.85])[:, None]  # (the ramp's)
    np.testing.assert_allclose(run.J, run.lambda_r * run.lambda_theta * axial_at, rtol=1e-14)


def test_bad_discs_are_refused_naming_the_parameter():
    with pytest.raises(ValueError, match="thickness must be a positive length"):
        pm.UnconfinedCompression(displacement=0.01, thickness=0.0)
    with pytest.raises(ValueError, match="closes the disc"):
        pm.UnconfinedCompression(displacement=0.2, thickness=0.1)
    with pytest.raises(ValueError, match="starts at 0"):
        pm.UnconfinedCompression(displacement=lambda t: 0.01 + 0 * t, thickness=0.1)
    with pytest.raises(ValueError, match="finite and nonzero"):
        pm.UnconfinedCompression(displacement=0.0, thickness=0.1)


def linear_creep(t, load, material, radius):
    """The linear theory's axial strain of a disc under a step of the platens' load (over
    its section) at t = 0+, by Talbot's inversion (mpmath) of its Laplace transform,
    derived here as Armstrong, Lai & Mow derive the relaxation: with e the dilatation,
    M de/dr = dp/dr and de/dt = c (1/r)(r e')' (c = k0 M / mu), so e = A I0(x r/b) and
    u = A b I1(x r/b)/x - eps r/2 (x = b sqrt(s/c)); the free side, sigma'_r(b) = 0, gives
    A = G eps / (M I0 - 2 G I1/x), and the force over the section,
    F/(pi b^2) = 2 G eps + A (M I0 - 4 G I1/x), a modulus E(s) that is 3 G at once and
    E drained. Under a load, eps(s) = load / (s E(s))."""
    import mpmath

    G = 0.5 * (material.M - material.Lambda)
    M, c = material.M, material.k0 * material.M / material.mu

    def strain(s):
        x = radius * mpmath.sqrt(s / c)
        i0, i1 = mpmath.besseli(0, x), mpmath.besseli(1, x)
        modulus = G * (2 + (M * i0 - 4 * G * i1 / x) / (M * i0 - 2 * G * i1 / x))
        return load / (s * modulus)

    return np.array([float(mpmath.invertlaplace(strain, ti, method="talbot")) for ti in t])


def test_a_small_creep_follows_the_linear_theory():
    """A step of load at a strain of 1e-5: the axial strain 1 - lambda_z against the linear
    theory's creep (its Laplace transform derived and inverted above), from 3 G's at once
    to E's drained, to 1e-4 of the drained strain; and the platens' force, read from the
    pressure, equal to the load."""
    model = pm.model("nonlinear-kKC", phi0=0.5)
    mat = model.material
    G, nu, E = elastic_constants(mat)
    load = -1e-5 * mat.M
    t = np.array([0.01, 0.05, 0.2, 0.5, 1.0, 2.0, 30.0])
    run = pm.solve(model, pm.UnconfinedCompression(load=load, thickness=0.1), t[-1], t)
    assert run.success
    strain = run.lambda_z - 1.0
    drained = load / E
    assert strain[-1] == pytest.approx(drained, rel=1e-4)
    exact = linear_creep(t[:-1], load, mat, mat.L)
    assert abs(load / (3 * G)) < abs(exact[0]) < abs(drained)  # (from 3 G's toward E's)
    np.testing.assert_allclose(strain[:-1], exact, atol=1e-4 * abs(drained))
    np.testing.assert_allclose(run.force, load * np.pi * mat.L**2, rtol=1e-6)


def test_a_large_creep_settles_on_the_exact_rest_and_keeps_the_fluid_balance():
    """A load of 0.1 M ramped over 0.2 and held: the platens carry it at every output (the
    force read from the pressure), the disc settles on the exact uniaxial-stress rest
    (found here: sigma'_r = sigma'_theta = 0 and sigma'_z l^2 = load), and the volume the
    disc loses, pi h (B^2 - lambda_z r_B^2), is the fluid out through its side, the time
    integral of 2 pi r_B h lambda_z w (Simpson's rule on each piece of the history, on
    times that cluster at its corners, where the flux starts like sqrt(t): 241 even times
    give 6e-4, these 4e-6)."""
    from scipy.integrate import simpson

    model = pm.model("nonlinear-kKC", phi0=0.5)
    mat = model.material
    load, h = -0.1 * mat.M, 0.1
    history = pm.RampHold(load, 0.2)
    ramp, hold = np.geomspace(1e-6, 0.2, 200), 0.2 + np.geomspace(1e-6, 5.8, 200)
    t = np.concatenate([[0.0], ramp, hold])
    run = pm.solve(model, pm.UnconfinedCompression(load=history, thickness=h), t[-1], t)
    assert run.success
    target = np.array([history(ti) for ti in t]) * np.pi * mat.L**2
    np.testing.assert_allclose(run.force, target, atol=1e-7 * abs(target[-1]))

    def stresses(lateral, axial):
        return principal_stresses(model.elasticity, np.array([[lateral], [lateral], [axial]]),
                                  mat)[:, 0]  # fmt: skip

    def rest(axial):
        lateral = brentq(lambda s: stresses(s, axial)[0], 0.9, 1.5, xtol=1e-15)
        return stresses(lateral, axial)[2] * lateral**2 - load, lateral

    axial = brentq(lambda a: rest(a)[0], 0.7, 0.99, xtol=1e-15)
    assert run.lambda_z[-1] == pytest.approx(axial, rel=1e-8)
    assert run.r[-1, -1] == pytest.approx(rest(axial)[1] * mat.L, rel=1e-8)
    volume = np.pi * h * run.lambda_z * run.radius**2
    out = 2.0 * np.pi * run.radius * h * run.lambda_z * run.outflow
    assert volume[0] - volume[-1] > 0.05 * volume[0]  # large deformation
    corner = ramp.size + 1
    expelled = simpson(out[:corner], x=t[:corner]) + simpson(out[corner - 1 :], x=t[corner - 1 :])
    assert expelled == pytest.approx(volume[0] - volume[-1], rel=2e-5)


def test_creep_and_relaxation_need_one_of_displacement_and_load():
    with pytest.raises(ValueError, match="exactly one of displacement"):
        pm.UnconfinedCompression(thickness=0.1)
    with pytest.raises(ValueError, match="exactly one of displacement"):
        pm.UnconfinedCompression(displacement=0.01, load=-1.0, thickness=0.1)
    with pytest.raises(ValueError, match="load must be finite and nonzero"):
        pm.UnconfinedCompression(load=0.0, thickness=0.1)
    with pytest.raises(ValueError, match="load history starts at 0.5 Pa"):
        pm.UnconfinedCompression(load=lambda t: 0.5 + 0 * t, thickness=0.1)


def test_a_load_past_what_the_disc_carries_is_refused_before_the_run():
    """Hencky's uniaxial stress peaks in tension, and in compression the pores close: a load
    past either is named with its valid range, before any step is taken."""
    model = pm.model("nonlinear-kKC", phi0=0.5)
    for load, kind in ((2.0, "tension"), (-50.0, "compression")):
        problem = pm.UnconfinedCompression(load=load * model.material.M, thickness=0.1)
        with pytest.raises(ValueError, match=f"carries in uniaxial {kind}.*valid range: load"):
            pm.solve(model, problem, 1.0)
    ramp = pm.UnconfinedCompression(load=pm.RampHold(2.0, 0.5), thickness=0.1)
    with pytest.raises(ValueError, match="load = 2 Pa lies past"):
        pm.solve(model, ramp, 1.0)


def test_the_disc_s_dynamic_modulus_is_the_linear_theory_s_and_a_simulation_s():
    """pm.disc_modulus: its closed form is the transform above at s = i omega (3 G at high
    frequency, E drained at low), and a simulated dynamic test of the full problem (a sine
    stroke of strain 1e-4, the first harmonic over the last period) measures it to 1e-6:
    the first harmonic's correction is of the stroke's square."""
    import mpmath

    model = pm.model("nonlinear-kKC", phi0=0.5)
    mat = model.material
    G, nu, E = elastic_constants(mat)
    omega = np.array([0.1, 1.0, 10.0])
    closed = pm.disc_modulus(model, omega)
    c = mat.k0 * mat.M / mat.mu
    for w, value in zip(omega, closed.modulus, strict=True):
        x = mat.L * mpmath.sqrt(1j * w / c)
        i0, i1 = mpmath.besseli(0, x), mpmath.besseli(1, x)
        exact = G * (2 + (mat.M * i0 - 4 * G * i1 / x) / (mat.M * i0 - 2 * G * i1 / x))
        assert abs(value - complex(exact)) < 1e-12
    ends = pm.disc_modulus(model, [1e-8, 1e8]).modulus
    assert ends[0].real == pytest.approx(E, rel=1e-7)
    assert ends[1].real == pytest.approx(3 * G, rel=1e-3)
    assert np.all(closed.loss > 0) and np.all(np.diff(closed.storage) > 0)
    simulated = pm.disc_modulus(model, omega, method="simulation")
    np.testing.assert_allclose(simulated.modulus, closed.modulus, rtol=1e-6)
    with pytest.raises(ValueError, match="amplitude must lie in"):
        pm.disc_modulus(model, 1.0, amplitude=0.7)
    with pytest.raises(ValueError, match="unknown method 'fft'"):
        pm.disc_modulus(model, 1.0, method="fft")


def test_a_displacement_past_the_drained_rest_and_a_history_in_the_wrong_unit_are_refused():
    """Found in review: a disc squeezed to 10 % of its height ran on with a negative
    porosity (its drained rest has closed pores); it is refused before the run, naming the
    displacement. A RampHold given in Pa as a displacement was taken as metres."""
    model = pm.model("nonlinear-kKC", phi0=0.5)
    with pytest.raises(ValueError, match=r"displacement = 0.09 m .* the pores close"):
        pm.solve(model, pm.UnconfinedCompression(displacement=0.09, thickness=0.1), 1.0)
    with pytest.raises(ValueError, match="has a peak in Pa"):
        pm.UnconfinedCompression(displacement=pm.RampHold("-5 kPa", "2 s"), thickness=0.1)
    with pytest.raises(ValueError, match="has a peak in m"):
        pm.UnconfinedCompression(load=pm.RampHold("0.1 mm", "2 s"), thickness=0.1)


def test_an_incremental_stress_relaxation_settles_on_each_step_s_rest():
    """The cartilage lab's protocol: steps of 5 % strain, each ramped over 0.1 and held for
    8 (some thirty of the disc's relaxation times), as one Table of the displacement; at
    the end of each hold the disc is at the exact uniaxial-stress rest of that strain
    (found here), its force that rest's, and the peak at each ramp's end above it."""
    model = pm.model("nonlinear-kKC", phi0=0.5)
    mat = model.material
    points = [(0.0, 0.0)]
    for k in range(1, 4):
        points += [(8.0 * (k - 1) + 0.1, 0.005 * k), (8.0 * k, 0.005 * k)]
    table = pm.Table(tuple(p[0] for p in points), tuple(p[1] for p in points))
    disc = pm.UnconfinedCompression(displacement=table, thickness=0.1)
    peaks, ends = np.array([0.1, 8.1, 16.1]), np.array([8.0, 16.0, 24.0])
    run = pm.solve(model, disc, 24.0, np.sort(np.concatenate([peaks, ends])))
    assert run.success
    for k, end in enumerate(ends):
        axial = 1.0 - 0.05 * (k + 1)

        def lateral(s, axial=axial):
            return principal_stresses(model.elasticity, np.array([[s], [s], [axial]]), mat)

        side = brentq(lambda s: lateral(s)[0, 0], 0.9, 1.5, xtol=1e-15)
        i, j = int(np.flatnonzero(run.t == end)[0]), int(np.flatnonzero(run.t == peaks[k])[0])
        assert run.lambda_z[i] == pytest.approx(axial, rel=1e-12)
        assert run.radius[i] == pytest.approx(side * mat.L, rel=1e-8)
        rest = lateral(side)[2, 0] * np.pi * (side * mat.L) ** 2
        assert run.force[i] == pytest.approx(rest, rel=1e-7)
        assert abs(run.force[j]) > abs(run.force[i])  # (it relaxes from the ramp's end)

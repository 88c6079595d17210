"""The relaxation times of the radial bodies (pm.relaxation_time: the slowest eigenvalue of
the radial collocation at the final state) against the linear theory's slowest modes
(Cryer's first root, Armstrong, Lai & Mow's alpha_1, each found here) and against the late
decay of a transient run."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import j0, j1

import poromech as pm

MODEL = pm.model("nonlinear-kKC", phi0=0.5)
MAT = MODEL.material
G = 0.5 * (MAT.M - MAT.Lambda)
NU = MAT.Lambda / (2 * (MAT.Lambda + G))
C = MAT.k0 * MAT.M / MAT.mu


def test_the_sphere_s_relaxation_time_is_cryer_s_slowest_mode():
    # Cryer's roots: M xi^2 sin xi + 4 G (xi cos xi - sin xi) = 0 (test_sphere.py's series)
    xi = brentq(lambda x: MAT.M * x**2 * np.sin(x) + 4 * G * (x * np.cos(x) - np.sin(x)), 2, 3)
    tau = pm.relaxation_time(MODEL, pm.SphereConsolidation(load=-1e-5 * MAT.M))
    # (at a strain of 1e-5: the permeability's change shifts it by some 4e-5)
    assert tau * C * xi**2 / MAT.L**2 == pytest.approx(1.0, abs=3e-4)


def test_the_disc_s_relaxation_time_is_armstrong_lai_and_mow_s():
    alpha = brentq(lambda x: j1(x) - (1 - NU) / (1 - 2 * NU) * x * j0(x), 1.0, 3.8)
    disc = pm.UnconfinedCompression(displacement=1e-6, thickness=0.1)
    tau = pm.relaxation_time(MODEL, disc)
    assert tau * C * alpha**2 / MAT.L**2 == pytest.approx(1.0, abs=3e-4)


def test_the_creeping_disc_s_relaxation_time_is_the_linear_creep_s_slowest_mode():
    """Under a load the slowest mode is the creep's: the first zero of the disc's modulus
    E(s) (test_unconfined.py's Laplace transform) on s = -c beta^2 / b^2, where
    I0 -> J0 and I1/x -> J1(beta)/beta: 3 M J0(beta) = 8 G J1(beta)/beta. It is slower
    than the relaxation's (a load lets the disc's height move with the fluid)."""
    beta = brentq(lambda x: 3 * MAT.M * j0(x) - 8 * G * j1(x) / x, 0.5, 3.0)
    alpha = brentq(lambda x: j1(x) - (1 - NU) / (1 - 2 * NU) * x * j0(x), 1.0, 3.8)
    assert beta < alpha
    tau = pm.relaxation_time(MODEL, pm.UnconfinedCompression(load=-1e-5 * MAT.M, thickness=0.1))
    assert tau * C * beta**2 / MAT.L**2 == pytest.approx(1.0, abs=3e-4)


def test_the_cavity_s_relaxation_time_is_its_transient_s_late_decay():
    tube = pm.Cylinder(inner=0.25, outer=1.0)
    flux = pm.steady_state(
        MODEL, pm.CavityInjection(geometry=tube, pressure_drop=0.1, outer="fixed")
    ).flux
    problem = pm.CavityInjection(geometry=tube, flux=flux, outer="fixed")
    tau = pm.relaxation_time(MODEL, problem)
    t = np.array([0.8, 1.2])
    run = pm.solve(MODEL, problem, t[-1], t, rtol=1e-10, atol=1e-12)
    gap = 0.1 - run.centre_pressure  # (the steady drop less the cavity's pressure)
    rate = -np.diff(np.log(gap))[0] / np.diff(t)[0]
    assert rate * tau == pytest.approx(1.0, rel=1e-4)


def test_what_the_radial_relaxation_times_do_not_take_is_refused():
    with pytest.raises(ValueError, match="slowest eigenvalue"):
        pm.relaxation_time(MODEL, pm.SphereConsolidation(load=-0.1), method="fit")
    shell = pm.CavityInjection(geometry=pm.Sphere(inner=0.25, outer=1.0), pressure_drop=0.1)
    with pytest.raises(ValueError, match="takes its flux"):
        pm.relaxation_time(MODEL, shell)

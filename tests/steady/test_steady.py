"""Tests of the exact steady states and maximum values (paper Secs. IV.A, V.A, Apps. D-F).

Each test compares two independent computations: closed forms (App. F) against
quadrature of Eq. D1, the paper's explicit formulas (Eqs. 52-53, 57-61, 62-66)
against the general procedure, conservation of solid volume (Eq. 41), the
steady equation (Eq. D2) checked by finite differences, or limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.special import lambertw

from poromech.laws.elasticity import Hencky, NeoHookean
from poromech.laws.permeability import Constant, KozenyCarman
from poromech.material import Material
from poromech.models import Model, model
from poromech.problems import Consolidation, FluidDriven
from poromech.steady import CLOSED_FORMS, closed_form, max_values, steady_state
from user_laws import ExponentialPermeability

EXACT = ("nonlinear-k0", "nonlinear-kKC", "intermediate-k0", "intermediate-kKC")
ALL = ("linear", *EXACT)
FIELDS = ("x", "X", "phi", "J", "u_s", "sigma_xx", "sigma_yy", "p")


# --- laws without closed forms -----------------------------------------------------------------
# The shipped neo-Hookean law (no J_of_stress, so poromech inverts it numerically) and a
# user-defined law the library does not ship: an exponential in the Eulerian strain.


def user_models(phi0=0.4):
    mat = Material(phi0=phi0, M=2.0, k0=0.5, mu=1.5, L=3.0)
    return {
        "neo-exp": Model(mat, NeoHookean(), ExponentialPermeability(2.0), name="a"),
        "neo-kc": Model(mat, NeoHookean(), KozenyCarman(), name="b"),
        "hencky-exp": Model(mat, Hencky(), ExponentialPermeability(-1.5), name="c"),
    }


# --- helpers ------------------------------------------------------------------------------------


def assert_states_close(a, b, rtol):
    """Every scalar and field of two states agree to rtol relative to their scale."""
    for name in ("delta", "flux", "pressure_drop"):
        va, vb = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        np.testing.assert_allclose(
            va, vb, rtol=0, atol=rtol * (1 + np.max(np.abs(vb))), err_msg=name
        )
    for name in FIELDS:
        va, vb = getattr(a.fields, name), getattr(b.fields, name)
        np.testing.assert_allclose(
            va, vb, rtol=0, atol=rtol * (1 + np.max(np.abs(vb))), err_msg=name
        )


def drives(m, loads, fractions):
    """Pressure drops, shaped (len(fractions), len(loads)): fractions of dp_max (> 0) and,
    for negative fractions, tensile drops kept within the elasticity law's tensile range."""
    dp_max = np.asarray(max_values(m, loads).pressure_drop)
    f = np.asarray(fractions, dtype=float)[:, None]
    M = m.material.M
    tension = f * (0.3 * M - loads)  # keeps load - dp below 0.3 M (Hencky carries M/e)
    return np.where(f > 0, f * dp_max, tension)


LOADS = np.array([-0.4, -0.1, 0.0, 0.1, 0.2])
FRACTIONS = (-0.9, -0.3, 0.05, 0.4, 0.8)


# --- closed forms against quadrature ------------------------------------------------------------


@pytest.mark.parametrize("name", EXACT)
@pytest.mark.parametrize(
    ("phi0", "loads", "rtol"),
    # The closed forms lose digits to cancellation in nearly uniform states and at small
    # porosity, the more so for Kozeny-Carman at small phi0 (by a factor of order 1/phi0^3);
    # quadrature does not. With phi0 = 0.3 the loads keep the porosity above 0.15.
    [(0.5, LOADS, 1e-10), (0.3, np.array([-0.2, -0.1, 0.0, 0.1, 0.2]), 1e-9)],
)
def test_closed_forms_equal_quadrature_pressure_drop(name, phi0, loads, rtol):
    m = model(name, phi0=phi0)
    problem = FluidDriven(pressure_drop=drives(m, loads, FRACTIONS), load=loads)
    a = steady_state(m, problem, points=41, method="closed")
    b = steady_state(m, problem, points=41, method="quadrature")
    assert_states_close(a, b, rtol)


@pytest.mark.parametrize("name", EXACT)
def test_closed_forms_equal_quadrature_flux(name):
    m = model(name, phi0=0.5)
    dp = drives(m, LOADS, FRACTIONS)
    q = steady_state(m, FluidDriven(pressure_drop=dp, load=LOADS), points=2).flux
    problem = FluidDriven(flux=q, load=LOADS)
    a = steady_state(m, problem, points=41, method="closed")
    b = steady_state(m, problem, points=41, method="quadrature")
    assert_states_close(a, b, 1e-10)
    np.testing.assert_allclose(a.pressure_drop, dp, rtol=0, atol=1e-10)


@pytest.mark.parametrize("name", EXACT)
def test_max_values_closed_equal_quadrature(name):
    m = model(name, phi0=0.4)
    a = max_values(m, LOADS, method="closed")
    b = max_values(m, LOADS, method="quadrature")
    for field in ("flux", "pressure_drop", "delta"):
        np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=1e-10)


def test_closed_form_registry():
    assert len(CLOSED_FORMS) == 4
    assert closed_form(model("nonlinear-kKC")) is CLOSED_FORMS[(Hencky, KozenyCarman)]
    assert closed_form(model("linear")) is None
    m = model("nonlinear-kKC", phi0=0.5)
    assert closed_form(m.replace(permeability=Constant())) is CLOSED_FORMS[(Hencky, Constant)]
    assert closed_form(user_models()["neo-kc"]) is None
    with pytest.raises(ValueError, match="method='closed'"):
        steady_state(user_models()["neo-kc"], FluidDriven(pressure_drop=0.2), method="closed")


def test_auto_keeps_accuracy_for_nearly_uniform_states():
    """Tiny pressure drops: auto must agree with quadrature (closed forms cancel there)."""
    dp = np.array([1e-9, 1e-7, 1e-5, 1e-3, 0.3])
    for name in EXACT:
        m = model(name, phi0=0.5)
        a = steady_state(m, FluidDriven(pressure_drop=dp), points=11)
        b = steady_state(m, FluidDriven(pressure_drop=dp), points=11, method="quadrature")
        np.testing.assert_allclose(a.delta, b.delta, rtol=1e-11)
        np.testing.assert_allclose(a.flux, b.flux, rtol=1e-11)
        lin = steady_state(model("linear", phi0=0.5), FluidDriven(pressure_drop=dp[:2]), points=2)
        np.testing.assert_allclose(a.delta[:2], lin.delta, rtol=1e-6)


# --- the paper's numbers and explicit formulas --------------------------------------------------


@pytest.mark.parametrize(
    ("name", "delta"), [("linear", 0.25), ("nonlinear-k0", 0.181), ("nonlinear-kKC", 0.127)]
)
def test_paper_deflections(name, delta):
    """Fig. 10 caption: delta*/L = 0.25, 0.181, 0.127 at Delta p/M = 0.5, phi0 = 0.5."""
    state = steady_state(model(name, phi0=0.5), FluidDriven(pressure_drop=0.5))
    assert round(state.delta, 3) == delta


@pytest.mark.parametrize("load", [-0.3, 0.0, 0.2])
def test_nonlinear_k0_explicit_formulas(load):
    """Eqs. 57-61 (generalised to a load at the free edge) against the general procedure."""
    dp = 0.4
    state = steady_state(model("nonlinear-k0", phi0=0.5), FluidDriven(pressure_drop=dp, load=load))

    def J_of(s):  # Eq. 38/59 through the Lambert W function
        return float(np.exp(-lambertw(-s, 0).real)) if s != 0 else 1.0

    def I2(J):  # Eq. F5
        return 0.25 / J**2 + (1.0 / J - 0.5 / J**2) * math.log(J)

    JL, Jd = J_of(load - dp), J_of(load)
    q = I2(JL) - I2(Jd) - (math.log(JL) / JL - load)  # Eq. D5 (Eq. 57 for load = 0)
    if load == 0.0:
        eq57 = 0.25 * (1 / JL**2 - 1) - 0.5 / JL * math.log(JL) / JL
        assert q == pytest.approx(eq57, rel=1e-13)
    assert state.flux == pytest.approx(q, rel=1e-12)
    assert state.delta == pytest.approx(1 - dp / q, rel=1e-12)  # Eq. 58
    x = state.fields.x
    sigma = load - q * (x - state.delta)  # linear stress, constant permeability
    J = np.array([J_of(s) for s in sigma])  # Eq. 59
    np.testing.assert_allclose(state.fields.J, J, rtol=1e-12)
    np.testing.assert_allclose(state.fields.phi, 1 - 0.5 / J, rtol=1e-12)  # Eq. 60
    u = state.delta - (np.array([I2(j) for j in J]) - I2(Jd)) / q  # Eq. 61
    np.testing.assert_allclose(state.fields.u_s, u, atol=1e-12)


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("load", [-0.5, -0.1, 0.25])
def test_consolidation_is_uniform(name, load):
    """Eqs. 52-54: uniform porosity, linear displacement, delta = L (1 - J*)."""
    mat = Material(phi0=0.4, M=2.0, L=1.5, k0=0.7, mu=0.3)
    m = model(name, material=mat)
    state = steady_state(m, Consolidation(load), points=7)
    f = state.fields
    s = load / mat.M
    if name == "linear":
        delta = -mat.L * s  # Eq. 54
    elif m.elasticity.__class__ is Hencky:
        delta = mat.L * (1 + lambertw(-s, 0).real / s)  # Eq. 53: J* = -W(-s)/s
    else:
        delta = mat.L * (1 - 1 / (1 - s))
    assert state.delta == pytest.approx(delta, rel=1e-12)
    assert state.flux == 0.0 and state.pressure_drop == 0.0
    np.testing.assert_allclose(f.sigma_xx, load, rtol=1e-12)
    np.testing.assert_allclose(f.p, 0.0, atol=1e-14)
    np.testing.assert_allclose(f.phi, f.phi[0], rtol=1e-14)
    np.testing.assert_allclose(np.diff(f.u_s, 2), 0.0, atol=1e-14)
    assert f.u_s[-1] == pytest.approx(0.0, abs=1e-15)
    assert f.X[0] == pytest.approx(0.0, abs=1e-14) and f.X[-1] == pytest.approx(mat.L)


def test_zero_pressure_drop_elementwise():
    m = model("nonlinear-kKC", phi0=0.5)
    loads = np.array([-0.2, 0.1])
    state = steady_state(m, FluidDriven(pressure_drop=np.array([[0.0], [0.3]]), load=loads))
    uniform = steady_state(m, Consolidation(loads))
    np.testing.assert_allclose(state.delta[0], uniform.delta, rtol=1e-14)
    np.testing.assert_array_equal(state.flux[0], 0.0)
    for name in FIELDS:
        np.testing.assert_allclose(getattr(state.fields, name)[0], getattr(uniform.fields, name))
    assert np.all(state.flux[1] > 0)


@pytest.mark.parametrize("load", [-0.2, 0.0, 0.3])
@pytest.mark.parametrize("imposed", ["pressure_drop", "flux"])
def test_linear_model_formulas(load, imposed):
    """Eqs. 62-66 with a load: BCs, dsigma/dX = -Delta p/L, du/dX = sigma'/M, q = k0 dp/(mu L)."""
    mat = Material(phi0=0.3, M=3.0, k0=0.2, mu=2.0, L=2.0)
    m = model("linear", material=mat)
    dp = 0.6
    q = mat.k0 * dp / (mat.mu * mat.L)
    problem = FluidDriven(load=load, **{imposed: dp if imposed == "pressure_drop" else q})
    state = steady_state(m, problem, points=201)
    f = state.fields
    assert state.flux == pytest.approx(q, rel=1e-14)
    assert state.pressure_drop == pytest.approx(dp, rel=1e-14)
    assert state.delta == pytest.approx(mat.L * (dp / 2 - load) / mat.M, rel=1e-14)
    np.testing.assert_allclose(f.X, np.linspace(0, mat.L, 201), atol=1e-15)
    np.testing.assert_allclose(f.x, f.X + f.u_s, atol=1e-15)
    assert f.sigma_xx[0] == pytest.approx(load) and f.sigma_xx[-1] == pytest.approx(load - dp)
    assert f.u_s[0] == pytest.approx(state.delta) and f.u_s[-1] == pytest.approx(0, abs=1e-15)
    assert f.p[0] == pytest.approx(dp) and f.p[-1] == pytest.approx(0, abs=1e-15)
    du = np.gradient(f.u_s, f.X)
    np.testing.assert_allclose(du[1:-1], f.sigma_xx[1:-1] / mat.M, atol=1e-12)
    np.testing.assert_allclose(f.phi, 0.3 + 0.7 * f.sigma_xx / mat.M, atol=1e-14)  # Eq. 48
    np.testing.assert_allclose(f.sigma_yy, mat.Lambda * f.sigma_xx / mat.M, atol=1e-14)


# --- flux and pressure drop give the same state -------------------------------------------------


@pytest.mark.parametrize("name", ALL)
def test_imposed_flux_reproduces_pressure_drop_state(name):
    mat = Material(phi0=0.45, M=1.7, k0=0.4, mu=0.8, L=2.5)
    m = model(name, material=mat)
    loads = np.array([-0.3 * mat.M, 0.0, 0.15 * mat.M])
    dp = np.array([[-0.2], [0.1], [0.45]]) * mat.M
    by_dp = steady_state(m, FluidDriven(pressure_drop=dp, load=loads), points=31)
    by_q = steady_state(m, FluidDriven(flux=by_dp.flux, load=loads), points=31)
    assert_states_close(by_q, by_dp, 1e-10)


# --- conservation of solid volume (Eq. 41) ------------------------------------------------------


def _gauss_points(n=100):
    """Gauss-Legendre nodes and weights on [0, 1]; enough of them to resolve the steep
    porosity near the wall as the pressure drop approaches dp_max (Kozeny-Carman)."""
    t, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (t + 1), 0.5 * w


@pytest.mark.parametrize("name", EXACT)
@pytest.mark.parametrize("imposed", ["pressure_drop", "flux"])
def test_solid_volume_is_conserved(name, imposed):
    mat = Material(phi0=0.35, M=2.0, k0=3.0, mu=0.5, L=0.7)
    m = model(name, material=mat)
    s, w = _gauss_points()
    loads = np.array([-0.3, 0.0, 0.2]) * mat.M
    # Closer to dp_max the porosity has a boundary layer at the wall that 100 Gauss nodes
    # no longer resolve to 1e-12 with Kozeny-Carman permeability.
    dp = drives(m, loads, (-0.5, 0.3, 0.6))
    if imposed == "flux":
        q = steady_state(m, FluidDriven(pressure_drop=dp, load=loads), points=2).flux
        problem = FluidDriven(flux=q, load=loads)
    else:
        problem = FluidDriven(pressure_drop=dp, load=loads)
    state = steady_state(m, problem, points=s)
    length = mat.L - state.delta
    volume = length * np.sum(w * (1 - state.fields.phi), axis=-1)
    np.testing.assert_allclose(volume, (1 - mat.phi0) * mat.L, rtol=1e-12)


def test_solid_volume_user_laws():
    s, w = _gauss_points()
    for m in user_models().values():
        mat = m.material
        for problem in (
            FluidDriven(pressure_drop=0.5, load=-0.2),
            FluidDriven(flux=0.02, load=0.1),
            FluidDriven(pressure_drop=-0.3, load=0.1),
        ):
            state = steady_state(m, problem, points=s)
            volume = (mat.L - state.delta) * np.sum(w * (1 - state.fields.phi))
            assert volume == pytest.approx((1 - mat.phi0) * mat.L, rel=1e-12)


# --- small loads: the nonlinear models approach the linear one -----------------------------------


@pytest.mark.parametrize("name", EXACT)
@pytest.mark.parametrize("kind", ["consolidation", "pressure_drop", "flux"])
def test_small_loads_approach_linear_model(name, kind):
    """Relative difference to the linear model proportional to the load (slope 1 in log-log)."""
    eps = np.logspace(-5, -2, 7)
    problem = {
        "consolidation": Consolidation(-eps),
        "pressure_drop": FluidDriven(pressure_drop=eps),
        "flux": FluidDriven(flux=eps),
    }[kind]
    exact = steady_state(model(name, phi0=0.5), problem, points=2)
    linear = steady_state(model("linear", phi0=0.5), problem, points=2)
    rel = np.abs(exact.delta / linear.delta - 1)
    slope = np.polyfit(np.log(eps), np.log(rel), 1)[0]
    assert slope == pytest.approx(1.0, abs=0.02)
    if kind != "consolidation":
        other = "flux" if kind == "pressure_drop" else "pressure_drop"
        rel = np.abs(getattr(exact, other) / getattr(linear, other) - 1)
        slope = np.polyfit(np.log(eps), np.log(rel), 1)[0]
        assert slope == pytest.approx(1.0, abs=0.02)


# --- user-defined laws --------------------------------------------------------------------------


@pytest.mark.parametrize("key", ["neo-exp", "neo-kc", "hencky-exp"])
@pytest.mark.parametrize(
    "problem",
    [
        FluidDriven(pressure_drop=0.4, load=-0.3),
        FluidDriven(pressure_drop=-0.4, load=0.1),
        FluidDriven(flux=0.015),
        FluidDriven(flux=-0.05, load=-0.1),
    ],
)
def test_user_laws_satisfy_steady_equation(key, problem):
    m = user_models()[key]
    mat = m.material
    state = steady_state(m, problem, points=801)
    f = state.fields
    q, dp, load = state.flux, state.pressure_drop, problem.load
    # Eq. D2 by central differences: dsigma'/dx = -mu q / k(phi).
    ds = np.diff(f.sigma_xx) / np.diff(f.x)
    phi_mid = m.phi_of_J(np.sqrt(f.J[1:] * f.J[:-1]))
    np.testing.assert_allclose(ds, -mat.mu * q / m.k(phi_mid), rtol=2e-5)
    # Eq. 30 by central differences: du/dx = (phi - phi0)/(1 - phi0).
    du = np.diff(f.u_s) / np.diff(f.x)
    mid = 0.5 * (f.phi[1:] + f.phi[:-1])
    np.testing.assert_allclose(du, (mid - mat.phi0) / (1 - mat.phi0), atol=2e-5)
    # Boundary conditions (Eqs. 34, 36, 37) and the law at every point.
    assert f.x[0] == pytest.approx(state.delta) and f.x[-1] == pytest.approx(mat.L)
    assert f.u_s[0] == pytest.approx(state.delta, abs=1e-13)
    assert f.u_s[-1] == pytest.approx(0.0, abs=1e-13)
    assert f.sigma_xx[0] == pytest.approx(load, abs=1e-13)
    assert f.sigma_xx[-1] == pytest.approx(load - dp, abs=1e-13)
    assert f.p[0] == pytest.approx(dp, abs=1e-13) and f.p[-1] == pytest.approx(0.0, abs=1e-13)
    np.testing.assert_allclose(f.sigma_xx, m.stress_of_J(f.J), atol=1e-14)
    np.testing.assert_allclose(f.sigma_yy, m.lateral_stress_of_J(f.J), atol=1e-14)
    np.testing.assert_allclose(f.X, f.x - f.u_s)


def test_user_laws_closed_method_refused_and_auto_is_quadrature():
    m = user_models()["neo-exp"]
    with pytest.raises(ValueError, match="closed form"):
        steady_state(m, FluidDriven(pressure_drop=0.3), method="closed")
    a = steady_state(m, FluidDriven(pressure_drop=0.3), method="auto")
    b = steady_state(m, FluidDriven(pressure_drop=0.3), method="quadrature")
    assert_states_close(a, b, 0.0)


def test_dimensional_material_scales_like_the_paper():
    """With SI parameters, delta/L and mu q L/(k0 M) depend only on dp/M and load/M."""
    si = Material(phi0=0.3, M=1e4, poisson=0.2, k0=1e-12, mu=1e-3, L=5e-3)
    unit = Material(phi0=0.3)
    for name in ALL:
        a = steady_state(model(name, material=si), FluidDriven(pressure_drop=0.3e4, load=-1e3))
        b = steady_state(model(name, material=unit), FluidDriven(pressure_drop=0.3, load=-0.1))
        assert a.delta / si.L == pytest.approx(b.delta, rel=1e-12)
        assert a.flux / si.flux_scale == pytest.approx(b.flux, rel=1e-12)
        np.testing.assert_allclose(a.fields.phi, b.fields.phi, rtol=1e-12)
        np.testing.assert_allclose(a.fields.p / si.M, b.fields.p, atol=1e-12)


# --- vectorisation ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", [*ALL, "user"])
@pytest.mark.parametrize("imposed", ["pressure_drop", "flux"])
def test_vectorised_equals_loop(name, imposed):
    m = user_models(0.5)["neo-kc"] if name == "user" else model(name, phi0=0.5)
    loads = np.array([-0.2, 0.05])
    drive = np.array([[0.1], [0.4], [-0.1]]) * (0.05 if imposed == "flux" else 1.0)
    problem = FluidDriven(load=loads, **{imposed: drive})
    vec = steady_state(m, problem, points=9)
    assert vec.delta.shape == (3, 2) and vec.fields.phi.shape == (3, 2, 9)
    for i in range(3):
        for j in range(2):
            one = steady_state(m, FluidDriven(load=loads[j], **{imposed: drive[i, 0]}), points=9)
            assert isinstance(one.delta, float)
            for field in ("delta", "flux", "pressure_drop", "load"):
                assert getattr(vec, field)[i, j] == pytest.approx(getattr(one, field), abs=1e-13)
            for field in FIELDS:
                np.testing.assert_allclose(
                    getattr(vec.fields, field)[i, j], getattr(one.fields, field), atol=1e-13
                )


def test_results_are_read_only():
    state = steady_state(model("nonlinear-k0"), FluidDriven(pressure_drop=[0.1, 0.2]))
    with pytest.raises(ValueError):
        state.fields.phi[0, 0] = 0.0
    with pytest.raises(ValueError):
        state.delta[0] = 0.0


def test_points_as_fractions():
    m = model("nonlinear-kKC")
    s = np.array([0.0, 0.25, 1.0])
    state = steady_state(m, FluidDriven(pressure_drop=0.4), points=s)
    np.testing.assert_allclose(state.fields.x, state.delta + s * (1 - state.delta))
    full = steady_state(m, FluidDriven(pressure_drop=0.4), points=5)
    np.testing.assert_allclose(state.fields.phi[1], full.fields.phi[1], rtol=1e-13)


# --- maximum values (App. E) --------------------------------------------------------------------


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("load", [-0.3, 0.0, 0.2])
def test_max_values_are_the_limit_of_steady_states(name, load):
    m = model(name, phi0=0.4)
    mv = max_values(m, load)
    # The porosity vanishes at the wall at the maximum pressure drop (Eq. E2).
    if m.exact:
        assert float(m.stress(0.0)) == pytest.approx(load - mv.pressure_drop, abs=1e-14)
    else:
        assert 0.4 + 0.6 * (load - mv.pressure_drop) == pytest.approx(0.0, abs=1e-14)
    eps = 1e-7
    state = steady_state(m, FluidDriven(pressure_drop=mv.pressure_drop * (1 - eps), load=load))
    assert 0 < state.fields.phi[-1] < 1e-5
    assert state.flux == pytest.approx(mv.flux, rel=1e-4)
    assert state.delta == pytest.approx(mv.delta, rel=1e-4)
    # Near q_max the flux is flat in phi(L) (k(0) = 0 for Kozeny-Carman): a looser bound.
    by_flux = steady_state(m, FluidDriven(flux=mv.flux * (1 - 1e-9), load=load))
    assert by_flux.fields.phi[-1] < 1e-2
    assert by_flux.pressure_drop == pytest.approx(mv.pressure_drop, rel=1e-2)
    with pytest.raises(ValueError, match="pressure_drop") as err:
        steady_state(m, FluidDriven(pressure_drop=mv.pressure_drop * 1.01, load=load))
    assert f"{mv.pressure_drop:g}" in str(err.value)
    with pytest.raises(ValueError, match="flux") as err:
        steady_state(m, FluidDriven(flux=mv.flux * 1.01, load=load))
    assert f"{mv.flux:g}" in str(err.value)


def test_max_values_vectorised():
    m = model("intermediate-kKC", phi0=0.5)
    loads = np.array([[-0.3, 0.0], [0.1, 0.4]])
    mv = max_values(m, loads)
    assert mv.flux.shape == (2, 2)
    for idx in np.ndindex(2, 2):
        one = max_values(m, loads[idx])
        assert mv.flux[idx] == pytest.approx(one.flux, rel=1e-14)
        assert mv.delta[idx] == pytest.approx(one.delta, rel=1e-14)


# --- bad input ----------------------------------------------------------------------------------


def test_bad_porosity():
    with pytest.raises(ValueError, match="phi0"):
        steady_state(model("nonlinear-k0", phi0=1.2), Consolidation(-0.1))
    with pytest.raises(ValueError, match="phi0"):
        model("nonlinear-kKC", phi0=0.0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, [0.1, np.nan]])
def test_non_finite_loads(bad):
    with pytest.raises(ValueError, match="pressure_drop"):
        steady_state(model("nonlinear-k0"), FluidDriven(pressure_drop=bad))
    with pytest.raises(ValueError, match="load"):
        steady_state(model("nonlinear-k0"), Consolidation(bad))
    with pytest.raises(ValueError, match="load"):
        max_values(model("nonlinear-k0"), bad)


@pytest.mark.parametrize(
    ("name", "load"),
    [
        ("nonlinear-k0", 0.5),  # Hencky carries at most M/e in tension
        ("nonlinear-kKC", -1.5),  # compression beyond phi = 0 (sigma'(0) = 2 ln(1/2))
        ("intermediate-k0", 1.0),  # linear elasticity: stress < M
        ("intermediate-kKC", -1.0),  # phi = 0 at sigma' = -M phi0/(1 - phi0)
        ("linear", -1.0),
        ("linear", 1.0),
    ],
)
def test_loads_past_the_limits(name, load):
    m = model(name, phi0=0.5)
    for problem in (Consolidation(load), FluidDriven(pressure_drop=0.0, load=load)):
        with pytest.raises(ValueError, match="load") as err:
            steady_state(m, problem)
        assert "valid range" in str(err.value) and f"{load:g}" in str(err.value)
    with pytest.raises(ValueError, match="load"):
        max_values(m, load)


@pytest.mark.parametrize("name", ALL)
def test_tension_at_the_wall_past_the_limit(name):
    m = model(name, phi0=0.5)
    with pytest.raises(ValueError, match="pressure_drop"):
        steady_state(m, FluidDriven(pressure_drop=-1.5, load=0.0))


def test_callable_loads_refused():
    m = model("nonlinear-k0")
    for problem, name in (
        (Consolidation(lambda t: -0.1), "load"),
        (FluidDriven(pressure_drop=lambda t: 0.1), "pressure_drop"),
        (FluidDriven(flux=lambda t: 0.1), "flux"),
        (FluidDriven(pressure_drop=0.1, load=lambda t: 0.0), "load"),
    ):
        with pytest.raises(ValueError, match=f"{name} is a function of time.*constant"):
            steady_state(m, problem)
    with pytest.raises(ValueError, match="load"):
        max_values(m, lambda t: 0.0)


@pytest.mark.parametrize("points", [1, 0, True, [1.5], [[0.0, 1.0]], [], "x"])
def test_bad_points(points):
    with pytest.raises(ValueError, match="points"):
        steady_state(model("nonlinear-k0"), FluidDriven(pressure_drop=0.1), points=points)


def test_bad_method_model_problem():
    with pytest.raises(ValueError, match="method"):
        steady_state(model("nonlinear-k0"), Consolidation(-0.1), method="exact")
    with pytest.raises(ValueError, match="model"):
        steady_state("nonlinear-k0", Consolidation(-0.1))
    with pytest.raises(ValueError, match="problem"):
        steady_state(model("nonlinear-k0"), -0.1)


def test_negative_flux_past_the_tensile_limit():
    m = model("nonlinear-k0", phi0=0.5)
    with pytest.raises(ValueError, match="flux") as err:
        steady_state(m, FluidDriven(flux=-10.0))
    assert "valid range" in str(err.value)


# --- thorough sweeps ----------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("phi0", [0.05, 0.2, 0.5, 0.8, 0.95])
@pytest.mark.parametrize("name", EXACT)
def test_closed_equal_quadrature_sweep(name, phi0):
    m = model(name, phi0=phi0)
    s_min = float(m.stress(0.0))
    loads = np.array([0.9, 0.5, 0.1]) * s_min
    loads = np.append(loads, [0.0, 0.25])
    dp = drives(m, loads, (-0.8, 0.2, 0.6, 0.95))
    problem = FluidDriven(pressure_drop=dp, load=loads)
    a = steady_state(m, problem, points=21)
    b = steady_state(m, problem, points=21, method="quadrature")
    assert_states_close(a, b, 1e-11)
    q = FluidDriven(flux=b.flux, load=loads)
    assert_states_close(steady_state(m, q, points=21), b, 1e-9)
    s, w = _gauss_points(160)
    c = steady_state(m, FluidDriven(pressure_drop=dp[1:3, 1:], load=loads[1:]), points=s)
    volume = (1 - c.delta) * np.sum(w * (1 - c.fields.phi), axis=-1)
    np.testing.assert_allclose(volume, 1 - phi0, rtol=1e-10)


@pytest.mark.parametrize(
    "k, fragment",
    [
        (lambda phi: np.where(phi < 0.45, -1.0, 1.0), "k = -1 m^2"),
        (lambda phi: np.where(phi < 0.45, np.nan, 1.0), "k = nan m^2"),
    ],
    ids=["negative", "nan"],
)
def test_user_laws_are_checked_where_they_are_used(k, fragment):
    @dataclass(frozen=True)
    class Odd:
        def k(self, phi, material):
            return k(np.asarray(phi, dtype=float))

        def dk(self, phi, material):
            return 0 * np.asarray(phi)

    m = Model(Material(), Hencky(), Odd(), name="odd")
    for call in (
        lambda: steady_state(m, FluidDriven(pressure_drop=0.3)),
        lambda: max_values(m),
    ):
        with pytest.raises(ValueError) as info:
            call()
        assert fragment in str(info.value) and "Odd()" in str(info.value)


def test_laws_unstable_or_wrong_at_the_relaxed_state_are_refused():
    @dataclass(frozen=True)
    class Softening:  # increasing only for J < 0.9: unstable at rest
        def stress(self, J, material):
            J = np.asarray(J, dtype=float)
            return -((J - 0.9) ** 2) + 0.01

        def lateral_stress(self, J, material):
            return 0 * np.asarray(J)

        def dstress(self, J, material):
            return -2 * (np.asarray(J, dtype=float) - 0.9)

    with pytest.raises(
        ValueError, match=r"not stable at the relaxed state: d sigma'/dJ at J = 1 is -0.2"
    ):
        Model(Material(), Softening(), Constant(), name="soft")

    @dataclass(frozen=True)
    class Prestressed(Softening):
        def stress(self, J, material):
            return np.asarray(J, dtype=float)  # 1 Pa at J = 1

        def dstress(self, J, material):
            return np.ones_like(np.asarray(J, dtype=float))

    with pytest.raises(ValueError, match="gives a stress 1 Pa at the relaxed state"):
        Model(Material(), Prestressed(), Constant())

    @dataclass(frozen=True)
    class Closed:
        def k(self, phi, material):
            return 0 * np.asarray(phi)

        dk = k

    with pytest.raises(ValueError, match="gives k = 0 m\\^2 at the relaxed porosity 0.5"):
        Model(Material(), Hencky(), Closed())

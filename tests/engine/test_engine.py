"""The engine's parts on their own: the Lagrangian formulation and the Chebyshev operators."""

import numpy as np
import pytest

import poromech as pm
from poromech.engine import Lagrangian
from poromech.engine.chebyshev import Chebyshev

MODELS = list(pm.MODELS)


# --- Chebyshev collocation ------------------------------------------------------------------------


def test_chebyshev_differentiates_and_integrates_spectrally():
    c = Chebyshev(24, 2.0)
    X = c.X
    assert X[0] == 0.0 and X[-1] == pytest.approx(2.0) and np.all(np.diff(X) > 0)
    f = np.exp(np.sin(X))
    np.testing.assert_allclose(c.D1 @ f, np.cos(X) * f, atol=1e-11)
    np.testing.assert_allclose(c.D2 @ f, (np.cos(X) ** 2 - np.sin(X)) * f, atol=1e-9)
    assert c.weights @ np.cos(X) == pytest.approx(np.sin(2.0), abs=1e-14)
    assert Chebyshev(7, 1.0).weights @ Chebyshev(7, 1.0).X ** 5 == pytest.approx(1 / 6, abs=1e-15)
    with pytest.raises(ValueError, match="an integer >= 2"):
        Chebyshev(1, 1.0)


def test_chebyshev_error_falls_exponentially_with_the_nodes():
    errors = []
    for n in (4, 6, 8):  # exp(3X): still far from round-off at these sizes
        c = Chebyshev(n, 1.0)
        errors.append(np.max(np.abs(c.D1 @ np.exp(3 * c.X) - 3 * np.exp(3 * c.X))))
    assert errors[1] < 0.05 * errors[0] and errors[2] < 0.05 * errors[1], errors


# --- the formulation ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", MODELS)
def test_the_variable_is_j_or_the_linearised_j(name):
    m = pm.model(name, phi0=0.3)
    f = Lagrangian(m)
    phi = np.array([0.1, 0.3, 0.6])
    v = f.v_of_phi(phi)
    np.testing.assert_allclose(f.phi_of_v(v), phi, rtol=1e-15)
    expected = m.J_of_phi(phi) if m.exact else 1 + (phi - 0.3) / 0.7
    np.testing.assert_allclose(v, expected, rtol=1e-15)


def test_diffusivity_of_hencky_with_constant_permeability():
    """D = k0 M (1 - ln J)/(mu J^3), written out from Eq. 32, and its derivative."""
    mat = pm.Material(M=3.0, k0=2.0, mu=0.5)
    f = Lagrangian(pm.model("nonlinear-k0", material=mat))
    J = np.array([0.6, 1.0, 1.7])
    D0 = 2.0 * 3.0 / 0.5
    np.testing.assert_allclose(f.diffusivity(J), D0 * (1 - np.log(J)) / J**3, rtol=1e-14)
    np.testing.assert_allclose(f.ddiffusivity(J), D0 * (3 * np.log(J) - 4) / J**4, rtol=1e-8)
    linear = Lagrangian(pm.model("linear", material=mat))
    np.testing.assert_allclose(linear.diffusivity(np.array([0.8, 1.2])), D0, rtol=1e-14)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize(
    "problem",
    [pm.FluidDriven(pressure_drop=0.4), pm.FluidDriven(flux=0.08, load=-0.1)],
    ids=["pressure-drop", "flux"],
)
def test_the_steady_state_has_a_uniform_darcy_flux(name, problem):
    """At rest (v_s = 0) the Darcy flux -D(v) dv/dX is q* everywhere (Eq. D2 in X)."""
    m = pm.model(name, phi0=0.5)
    f = Lagrangian(m)
    s = pm.steady_state(m, problem, points=4001)
    X, v = s.fields.X, f.v_of_phi(s.fields.phi)
    w = f.darcy(v[1:-1], (v[2:] - v[:-2]) / (X[2:] - X[:-2]))
    np.testing.assert_allclose(w, s.flux, rtol=2e-6)
    # delta* = integral of (1 - v) dX, by the trapezoidal rule
    delta = np.sum(0.5 * ((1 - v[1:]) + (1 - v[:-1])) * np.diff(X))
    assert delta == pytest.approx(s.delta, rel=1e-6)


def test_edges_from_the_loads():
    m = pm.model("nonlinear-kKC", phi0=0.5)
    f = Lagrangian(m)
    e = f.edges(pm.FluidDriven(pressure_drop=0.3, load=-0.1), 0.0)
    assert e.v_left == pytest.approx(float(m.J_of_stress(-0.1)))
    assert e.v_right == pytest.approx(float(m.J_of_stress(-0.4))) and e.flux is None
    assert f.pressure_drop(-0.1, e.v_right) == pytest.approx(0.3)
    ramp = f.edges(pm.FluidDriven(flux=lambda t: 0.1 * t), 2.0)
    assert ramp.v_left == 1.0 and ramp.v_right is None and ramp.flux == pytest.approx(0.2)
    with pytest.raises(ValueError, match="load"):
        f.edges(pm.Consolidation(-2.0), 0.0)


# --- the slowest mode: relaxation times ----------------------------------------------------------

PROBLEMS = {
    "consolidation": pm.Consolidation(-0.5),
    "pressure": pm.FluidDriven(pressure_drop=0.5),
    "flux": pm.FluidDriven(flux=0.2),
    "tension": pm.Consolidation(0.2),
    "loaded flow": pm.FluidDriven(pressure_drop=0.3, load=-0.2),
}


def test_linear_relaxation_times_are_exact():
    m = pm.model("linear", material=pm.Material(M=2.0, k0=3.0, L=1.5))
    T = m.material.T_pe
    assert pm.relaxation_time(m, pm.Consolidation(-0.3)) == pytest.approx(T / np.pi**2, rel=1e-12)
    flux = pm.relaxation_time(m, pm.FluidDriven(flux=0.1))
    assert flux == pytest.approx(4 * T / np.pi**2, rel=1e-12)


def test_the_steady_profile_has_the_uniform_flux_of_the_steady_state():
    from poromech.engine.modes import steady_profile

    m = pm.model("nonlinear-kKC", phi0=0.4)
    f = Lagrangian(m)
    s = pm.steady_state(m, pm.FluidDriven(pressure_drop=0.3), points=2)
    va, vb = f.v_of_phi(s.fields.phi)
    c = Chebyshev(40, 1.0)
    v = steady_profile(f, va, vb, c.X)
    assert v[0] == pytest.approx(va) and v[-1] == pytest.approx(vb, rel=1e-13)
    np.testing.assert_allclose(f.darcy(v, c.D1 @ v), s.flux, rtol=1e-8)
    assert c.weights @ (1 - v) == pytest.approx(s.delta, rel=1e-10)  # delta* (Eq. D6)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("kind", list(PROBLEMS))
def test_spectral_relaxation_time_converges_and_matches_the_finite_volumes(name, kind):
    from poromech.engine.modes import slowest_rate

    m, problem = pm.model(name, phi0=0.5), PROBLEMS[kind]
    if name == "nonlinear-k0" and kind == "tension":
        problem = pm.Consolidation(0.1)
    tau = pm.relaxation_time(m, problem)
    f = Lagrangian(m)
    v = f.v_of_phi(pm.steady_state(m, problem, points=2).fields.phi)
    fine = 1 / slowest_rate(f, v[0], v[-1], problem.imposed == "flux", nodes=96)
    assert tau == pytest.approx(fine, rel=1e-11)  # converged at the default nodes
    fv = pm.relaxation_time(m, problem, method="eigenvalue")  # second order, extrapolated
    assert fv == pytest.approx(tau, rel=2e-5)


def test_consolidation_relaxation_time_is_the_uniform_states_diffusion_time():
    """A uniform steady state: tau = (L - delta*)^2 / (pi^2 D(phi*)) with D of Eq. 31a."""
    for name in MODELS:
        m = pm.model(name, phi0=0.3)
        s = pm.steady_state(m, pm.Consolidation(-0.4), points=2)
        phi = float(s.fields.phi[0])
        length = 1.0 - float(s.delta) if m.exact else 1.0
        D = (1 - phi) * m.k(phi) * m.dstress(phi) if m.exact else 1.0
        expected = length**2 / (np.pi**2 * float(D))
        assert pm.relaxation_time(m, pm.Consolidation(-0.4)) == pytest.approx(expected, rel=1e-11)


def test_relaxation_time_rejects_what_it_cannot_do():
    m = pm.model("nonlinear-kKC")
    with pytest.raises(ValueError, match="valid methods are: 'spectral', 'eigenvalue', 'fit'"):
        pm.relaxation_time(m, pm.Consolidation(-0.1), method="guess")
    with pytest.raises(ValueError, match="constant loads"):
        pm.relaxation_time(m, pm.Consolidation(lambda t: -0.1))
    with pytest.raises(ValueError, match="scalar loads"):
        pm.relaxation_time(m, pm.Consolidation(np.array([-0.1, -0.2])))


# --- the collocation's edges --------------------------------------------------------------------


@pytest.mark.parametrize("name", MODELS)
def test_the_potential_s_range_holds_every_value_on_the_stable_branch(name):
    # an edge under a flux is open while its potential lies inside G's range: that range must
    # hold G of every v on the stable branch, up to J = 1e6 where a law has no tension limit
    from poromech.engine.collocation import Collocation

    m = pm.model(name, material=pm.Material(phi0=0.8))
    col = Collocation(Lagrangian(m), 16, "wall flux")
    (lo, hi), (g_lo, g_hi) = col._bounds, col._potential_bounds
    inside = np.concatenate(
        [
            1.0 - (1.0 - lo) * np.geomspace(1e-6, 0.999, 30),
            1.0 + (hi - 1.0) * np.geomspace(1e-9, 0.999, 60),
        ]
    )
    g = np.array([float(col.f.potential(v)) for v in inside if v < 3.0])  # the fixed rule holds
    assert np.all((g_lo < g) & (g < g_hi))
    # and the edge value under a flux is G's inverse there: to rounding in G, and in v as far
    # as G's slope D allows (it vanishes as the pores close under Kozeny-Carman)
    back = col.inverse_potential(g)
    np.testing.assert_allclose(col.f.potential(back), g, rtol=1e-13, atol=1e-22)
    v = inside[inside < 3.0]
    conditioned = 1e-13 * np.abs(g) / col.f.diffusivity(v)  # a G to rounding, in v
    assert np.all(np.abs(back - v) <= conditioned + 1e-12 * np.abs(v))


@pytest.mark.parametrize("kind", ["values", "wall flux", "fluxes", "tied"])
def test_the_eliminated_edges_meet_their_conditions(kind):
    # the potentials at the edges: the imposed values, or exactly the imposed fluxes
    from poromech.engine.collocation import Collocation
    from poromech.engine.formulation import Edges

    m = pm.model("nonlinear-kKC", material=pm.Material(phi0=0.5))
    col = Collocation(Lagrangian(m), 20, kind)
    u = 1.0 - 0.2 * np.sin(np.pi * col.cheb.X[1:-1]) ** 2
    e = {
        "values": Edges(0.8, 0.9, None),
        "wall flux": Edges(0.8, None, 0.3),
        "fluxes": Edges(None, None, 0.0, rate=0.2),
        "tied": Edges(None, None, None, rate=0.2),
    }[kind]
    v = col.full(u, e)
    g = col.f.potential(v)
    w = -(col.cheb.D1 @ g)  # the flux of the potential at all the nodes
    np.testing.assert_allclose(col.fluxes(u, e), w, rtol=0, atol=1e-12)
    np.testing.assert_allclose(col.rhs(u, e), -(col.cheb.D1 @ w)[1:-1], rtol=1e-9, atol=1e-12)
    if kind == "values":
        assert (v[0], v[-1]) == (0.8, 0.9)
    if kind == "wall flux":
        assert v[0] == 0.8 and w[-1] == pytest.approx(0.3, abs=1e-12)
    if kind == "fluxes":
        assert w[-1] == pytest.approx(0.0, abs=1e-12) and w[0] == pytest.approx(-0.2, abs=1e-12)
    if kind == "tied":
        assert v[0] == pytest.approx(v[-1], rel=1e-14)
        assert w[-1] - w[0] == pytest.approx(0.2, abs=1e-12)
    # the Jacobian is the residual's derivative (central differences)
    h = 1e-6
    fd = np.column_stack(
        [(col.rhs(u + h * ei, e) - col.rhs(u - h * ei, e)) / (2 * h) for ei in np.eye(u.size)]
    )
    np.testing.assert_allclose(col.jacobian(u, e), fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())


# --- the potential's rule -------------------------------------------------------------------------


def test_the_cheaper_potential_rule_is_taken_only_where_it_holds_to_the_tolerance():
    from poromech.engine.formulation import CHEAP_POINTS, CHEAP_TOL, potential_points

    m = pm.model("nonlinear-kKC", phi0=0.5)
    f = Lagrangian(m)
    lo = float(f.v_of_stress(-0.9))  # near the closing pores: the rule's error shows
    v = np.linspace(lo, 1.0, 401)
    exact = f.potential(v)
    error = np.max(np.abs(f.potential(v, CHEAP_POINTS) - exact)) / np.max(np.abs(exact))
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
        points = potential_points(f, lo, 1.0, rtol)
        assert points == (CHEAP_POINTS if error <= CHEAP_TOL * rtol else 16)
    assert potential_points(f, lo, 1.0, 1e-6) == CHEAP_POINTS  # both rules occur above
    assert potential_points(f, lo, 1.0, 1e-8) == 16
    assert potential_points(f, 1.0, 1.0, 1e-6) == 16  # no range: the default


def test_a_run_on_the_cheaper_rule_agrees_with_the_default_rule(monkeypatch):
    from poromech.engine import driver, memo

    m, problem = pm.model("nonlinear-kKC", phi0=0.5), pm.Consolidation(-0.9)
    t = np.array([1e-3, 1e-2, 0.1, 1.0])
    f = memo.formulation(m)
    e0 = memo.initial_edges(f, problem)
    assert driver._points(f, problem, e0, 1e-6) == 8
    # a flux at the wall, or loads that change in time: the range is not known, the default
    flux = pm.FluidDriven(flux=0.05)
    assert driver._points(f, flux, memo.initial_edges(f, flux), 1e-6) == 16
    ramp = pm.Consolidation(lambda s: -0.9 * min(s, 1.0))
    assert driver._points(f, ramp, f.edges(ramp, 0.0), 1e-6) == 16
    kw = dict(method="engine", rtol=1e-6, atol=1e-8, nodes=48)
    cheap = pm.solve(m, problem, 1.0, t, **kw)
    monkeypatch.setattr(driver, "_points", lambda *args: 16)
    default = pm.solve(m, problem, 1.0, t, **kw)
    difference = np.max(np.abs(cheap.delta / default.delta - 1))
    assert 0.0 < difference < 1e-3 * 1e-6  # a different rule, CHEAP_TOL * rtol at most

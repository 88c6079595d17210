"""The linear model's analytic solutions (poromech.linear).

Each check compares the solution with something computed independently of
it: the other series representation, finite differences of the solution
(the PDE, Darcy's law), Gauss quadrature (the displacement), the paper's
series transcribed from Eqs. 55 and 67, closed-form limits at short and long
times, and the same problem in other units.
"""

import math

import numpy as np
import pytest

from poromech.linear import (
    SWITCH_TIME,
    _boundary_data,
    _strain,
    _wall_strain_range,
    linear_solution,
)
from poromech.material import Material
from poromech.models import model
from poromech.problems import Consolidation, FluidDriven

PHI0 = 0.5
MAT = Material(phi0=PHI0)


def lin(phi0, material=None):
    """The paper's linear model at relaxed porosity phi0."""
    return model("linear", phi0=phi0, material=material)


CASES = {
    "consolidation": Consolidation(-0.4),
    "consolidation-tension": Consolidation(0.3),
    "pressure-drop": FluidDriven(pressure_drop=0.5),
    "pressure-drop-loaded": FluidDriven(pressure_drop=0.3, load=-0.2),
    "flux": FluidDriven(flux=0.5),
    "flux-loaded": FluidDriven(flux=0.3, load=0.2),
}
DIRICHLET = ["consolidation", "consolidation-tension", "pressure-drop", "pressure-drop-loaded"]
NEUMANN = ["flux", "flux-loaded"]

# Times on both sides of the switch between the two representations.
TIMES = np.array([1e-3, 0.01, 0.3 * SWITCH_TIME, 0.99 * SWITCH_TIME, 1.01 * SWITCH_TIME, 0.3, 1.0])


def _data(name):
    return _boundary_data(CASES[name], PHI0, MAT.M, MAT.flux_scale)


def _wall_strain(name):
    """Dirichlet value at x = L in units of the strain (phi - phi0)/(1 - phi0)."""
    p = CASES[name]
    return p.load - p.pressure_drop


def _steady_delta(name):
    """Linear steady deflection (Eq. 54 and Sec. V.A), in units of L."""
    p = CASES[name]
    if isinstance(p, Consolidation):
        return -p.load
    dp = p.pressure_drop if p.imposed == "pressure_drop" else p.flux
    return dp / 2 - p.load


@pytest.mark.parametrize("name", list(CASES))
def test_short_time_and_fourier_series_agree_in_overlap(name):
    kind, a, c = _data(name)
    tau = np.geomspace(5e-3, 1.0, 30)
    xi = np.concatenate([[0.0, 1e-6, 1e-3], np.linspace(0.01, 0.99, 99), [1 - 1e-3, 1.0]])
    short = _strain(kind, a, c, tau, xi, method="short")
    fourier = _strain(kind, a, c, tau, xi, method="fourier")
    for f_short, f_fourier in zip(short, fourier, strict=True):
        assert np.max(np.abs(f_short - f_fourier)) < 1e-10
    # The automatic choice is continuous across the switch time.
    sol = linear_solution(lin(PHI0), CASES[name], [np.nextafter(SWITCH_TIME, 0), SWITCH_TIME], xi)
    assert np.max(np.abs(np.diff(sol.phi, axis=0))) < 1e-10
    assert np.max(np.abs(np.diff(sol.u_s, axis=0))) < 1e-10


def _d1(f, h, axis):
    """Fourth-order central first difference of samples f[..., -2h..2h, ...]."""
    f = np.moveaxis(f, axis, 0)
    return (f[0] - 8 * f[1] + 8 * f[3] - f[4]) / (12 * h)


def _d2(f, h, axis):
    """Fourth-order central second difference."""
    f = np.moveaxis(f, axis, 0)
    return (-f[0] + 16 * f[1] - 30 * f[2] + 16 * f[3] - f[4]) / (12 * h * h)


@pytest.mark.parametrize("name", list(CASES))
def test_solution_satisfies_the_diffusion_equation(name):
    # Eq. 43a with Eq. 48, dimensionless: d phi/dt = d^2 phi/dx^2.
    x = np.linspace(0.02, 0.98, 25)
    hx = 2e-3
    offsets = np.arange(-2, 3)
    for t in TIMES:
        ht = 1e-3 * t
        sol_t = linear_solution(lin(PHI0), CASES[name], t + ht * offsets, x)
        sol_x = linear_solution(
            lin(PHI0), CASES[name], t, (x[None, :] + hx * offsets[:, None]).ravel()
        )
        phi_x = sol_x.phi[0].reshape(5, x.size)
        phi_t = _d1(sol_t.phi, ht, axis=0)
        phi_xx = _d2(phi_x, hx, axis=0)
        scale = max(1.0, np.max(np.abs(phi_xx)))
        assert np.max(np.abs(phi_t - phi_xx)) < 1e-6 * scale, t


@pytest.mark.parametrize("name", list(CASES))
def test_solid_velocity_obeys_darcy_with_the_computed_flux(name):
    # v_s = du_s/dt = q + (k0/mu) dp/dx (Eq. 31c linearised, Eq. 43b): ties u_s,
    # flux and the stress field together; checked by finite differences.
    x = np.linspace(0.0, 1.0, 21)
    for t in TIMES:
        ht = 1e-3 * t
        sol_t = linear_solution(lin(PHI0), CASES[name], t + ht * np.arange(-2, 3), x)
        v_s = _d1(sol_t.u_s, ht, axis=0)
        kind, a, c = _data(name)
        w_x = _strain(kind, a, c, np.array([t]), x).w_x[0]
        sol = linear_solution(lin(PHI0), CASES[name], t, x)
        assert np.max(np.abs(v_s - (sol.flux[0] + w_x))) < 1e-7 * max(1.0, abs(sol.flux[0]))
        # The termwise gradient matches a difference of sigma_xx (interior points).
        xi = x[2:-2]
        hx = 1e-4
        s = linear_solution(
            lin(PHI0), CASES[name], t, (xi[None, :] + hx * np.arange(-2, 3)[:, None]).ravel()
        )
        grad = _d1(s.sigma_xx[0].reshape(5, xi.size), hx, axis=0)
        assert np.max(np.abs(grad - w_x[2:-2])) < 1e-7 * max(1.0, np.max(np.abs(w_x)))


@pytest.mark.parametrize("name", list(CASES))
def test_boundary_conditions_at_all_times(name):
    p = CASES[name]
    t = np.concatenate([[0.0, 1e-300, 1e-12, 1e-6], TIMES, [5.0, 50.0]])
    x = np.linspace(0.0, 1.0, 11)
    sol = linear_solution(lin(PHI0), p, t, x)
    assert np.max(np.abs(sol.phi[:, 0] - (PHI0 + (1 - PHI0) * p.load))) < 1e-12
    assert np.max(np.abs(sol.sigma_xx[:, 0] - p.load)) < 1e-12
    assert np.all(sol.u_s[:, -1] == 0.0)
    assert np.all(sol.p[:, -1] == 0.0)
    assert np.max(np.abs(sol.p[:, 0] - sol.pressure_drop)) < 1e-12
    assert np.all(sol.delta == sol.u_s[:, 0])
    if name in DIRICHLET:
        phi_wall = PHI0 + (1 - PHI0) * _wall_strain(name)
        assert np.max(np.abs(sol.phi[:, -1] - phi_wall)) < 1e-12
        assert np.all(sol.pressure_drop == p.pressure_drop)
    else:
        assert np.max(np.abs(sol.flux - p.flux)) < 1e-12
        # Eq. 49 as a one-sided difference of the porosity at x = L (t > 0).
        h = 1e-4
        xs = 1.0 - h * np.arange(5)[::-1]
        s = linear_solution(lin(PHI0), p, TIMES, xs)
        dphi = (3 * s.phi[:, 0] - 16 * s.phi[:, 1] + 36 * s.phi[:, 2] - 48 * s.phi[:, 3]) / (12 * h)
        dphi += 25 * s.phi[:, 4] / (12 * h)
        assert np.max(np.abs(-dphi / (1 - PHI0) - p.flux)) < 1e-6


@pytest.mark.parametrize("name", list(CASES))
def test_initial_condition(name):
    p = CASES[name]
    x = np.linspace(0.0, 1.0, 101)
    interior = (x >= 0.01) & (x <= 0.99)
    sol = linear_solution(lin(PHI0), p, [0.0, 1e-12, 1e-8], x)
    assert np.all(sol.phi[0, 1:-1] == PHI0)
    assert np.all(sol.u_s[0] == 0.0) and sol.delta[0] == 0.0
    assert np.max(np.abs(sol.phi[1:, interior] - PHI0)) < 1e-12
    assert sol.phi[0, 0] == PHI0 + (1 - PHI0) * p.load
    if name in DIRICHLET:
        assert sol.phi[0, -1] == PHI0 + (1 - PHI0) * _wall_strain(name)
        # The undrained response: the pore pressure carries the load inside.
        assert np.max(np.abs(sol.p[0, 1:-1] - (p.pressure_drop - p.load))) < 1e-15
    else:
        assert sol.phi[0, -1] == PHI0
        assert sol.pressure_drop[0] == p.load


@pytest.mark.parametrize("name", list(CASES))
def test_short_time_asymptotics(name):
    # Boundary layers of width sqrt(t): int_0^inf erfc(x/2 sqrt(t)) dx = 2 sqrt(t/pi); at a
    # Dirichlet wall the strain gradient is -j/sqrt(pi t); under a flux q the wall strain
    # is -2 q sqrt(t/pi). Corrections are O(exp(-1/t)).
    p = CASES[name]
    t = np.geomspace(1e-12, 1e-3, 10)
    sol = linear_solution(lin(PHI0), p, t, [0.0, 1.0])
    root = np.sqrt(t / np.pi)
    if name in DIRICHLET:
        b = _wall_strain(name)
        np.testing.assert_allclose(sol.delta, -2 * (p.load + b) * root, rtol=1e-12, atol=0)
        np.testing.assert_allclose(sol.flux, -b / np.sqrt(np.pi * t), rtol=1e-10, atol=0)
    else:
        # int_0^1 of the wall layer -2 q sqrt(t) ierfc((1 - x)/(2 sqrt(t))) is -4 q t i2erfc(0).
        np.testing.assert_allclose(sol.delta, -2 * p.load * root + p.flux * t, rtol=1e-12, atol=0)
        np.testing.assert_allclose(sol.pressure_drop, p.load + 2 * p.flux * root, rtol=1e-12)


@pytest.mark.parametrize("name", list(CASES))
def test_deflection_relaxes_to_linear_steady_state(name):
    p = CASES[name]
    d_star = _steady_delta(name)
    if name in DIRICHLET:
        t1, t2, tau_expected = 0.5, 1.0, 1 / math.pi**2
    else:
        t1, t2, tau_expected = 2.0, 4.0, 4 / math.pi**2
    sol = linear_solution(lin(PHI0), p, [t1, t2, 60.0], [0.0])
    assert abs(sol.delta[2] - d_star) < 1e-12
    gap = np.abs(sol.delta[:2] - d_star)
    tau_measured = (t2 - t1) / math.log(gap[0] / gap[1])
    assert tau_measured == pytest.approx(tau_expected, rel=1e-6)


@pytest.mark.parametrize("load", [0.0, -0.15, 0.1])
def test_imposed_flux_and_pressure_drop_reach_the_same_steady_state(load):
    mat = Material(phi0=0.5, M=5e3, k0=2e-12, mu=1e-3, L=0.01)
    dp = 0.4 * mat.M
    q = mat.k0 * dp / (mat.mu * mat.L)
    t = [40 * mat.T_pe, 80 * mat.T_pe]
    x = np.linspace(0, mat.L, 21)
    by_dp = linear_solution(lin(0.5, mat), FluidDriven(pressure_drop=dp, load=load * mat.M), t, x)
    by_q = linear_solution(lin(0.5, mat), FluidDriven(flux=q, load=load * mat.M), t, x)
    np.testing.assert_allclose(by_q.phi, by_dp.phi, rtol=0, atol=1e-12)
    for field, scale in [("u_s", mat.L), ("sigma_xx", mat.M), ("p", mat.M), ("delta", mat.L)]:
        diff = (getattr(by_q, field) - getattr(by_dp, field)) / scale
        assert np.max(np.abs(diff)) < 1e-12, field
    np.testing.assert_allclose(by_dp.flux, q, rtol=1e-12)
    np.testing.assert_allclose(by_q.pressure_drop, dp, rtol=1e-12)
    assert by_q.delta[0] / mat.L == pytest.approx(0.4 / 2 - load, abs=1e-12)


@pytest.mark.parametrize("name", list(CASES))
def test_displacement_is_the_integral_of_the_strain(name):
    # u_s(x) = -int_x^L (phi - phi0)/(1 - phi0) dx' (Eq. 46), by Gauss-Legendre quadrature.
    p = CASES[name]
    targets = np.array([0.0, 0.1, 0.37, 0.8, 0.95])
    nodes, weights = np.polynomial.legendre.leggauss(80)
    half = 0.5 * (1 - targets)[:, None]
    pts = (targets[:, None] + half * (nodes[None, :] + 1)).ravel()
    t = [2e-3, 0.02, 0.2, 1.0]
    sol = linear_solution(lin(PHI0), p, t, pts)
    ref = linear_solution(lin(PHI0), p, t, targets)
    strain = ((sol.phi - PHI0) / (1 - PHI0)).reshape(len(t), targets.size, nodes.size)
    integral = np.sum(weights * strain, axis=-1) * half[:, 0]
    assert np.max(np.abs(-integral - ref.u_s)) < 1e-12


def _paper_series(name, t, x, terms=400):
    """Eqs. 55 (consolidation) and 67 (pressure drop, no load) transcribed from the paper."""
    n = np.arange(1, terms + 1)[:, None, None]
    t = np.asarray(t)[None, :, None]
    x = np.asarray(x)[None, None, :]
    e = np.exp(-((n * np.pi) ** 2) * t)
    if name == "consolidation":
        w_star = CASES[name].load
        c = 2 / (n * np.pi) * (1 + (-1.0) ** (n + 1)) * e
        phi = PHI0 + (1 - PHI0) * w_star * (1 - np.sum(c * np.sin(n * np.pi * x), axis=0))
        bracket = ((-1.0) ** n - np.cos(n * np.pi * x)) / (n * np.pi)
        u_s = -w_star * (1 - x[0] + np.sum(c * bracket, axis=0))
    else:
        w_star = -CASES[name].pressure_drop
        c = 2 / (n * np.pi) * (-1.0) ** n * e
        phi = PHI0 + (1 - PHI0) * w_star * (x[0] + np.sum(c * np.sin(n * np.pi * x), axis=0))
        bracket = ((-1.0) ** n - np.cos(n * np.pi * x)) / (n * np.pi)
        u_s = -w_star * (0.5 * (1 - x[0] ** 2) - np.sum(c * bracket, axis=0))
    return phi, u_s


@pytest.mark.parametrize("name", ["consolidation", "pressure-drop"])
def test_matches_the_papers_series(name):
    t = [0.01, 0.04, 0.1, 0.5]
    x = np.linspace(0, 1, 41)
    phi, u_s = _paper_series(name, t, x)
    sol = linear_solution(lin(PHI0), CASES[name], t, x)
    assert np.max(np.abs(sol.phi - phi)) < 1e-12
    assert np.max(np.abs(sol.u_s - u_s)) < 1e-12


@pytest.mark.parametrize("name", list(CASES))
def test_dimensional_solution_is_the_rescaled_dimensionless_one(name):
    mat = Material(phi0=0.4, M=2e4, k0=3e-13, mu=1e-3, L=4e-3)
    p = CASES[name]
    if isinstance(p, Consolidation):
        dim = Consolidation(p.load * mat.M)
    elif p.imposed == "pressure_drop":
        dim = FluidDriven(pressure_drop=p.pressure_drop * mat.M, load=p.load * mat.M)
    else:
        dim = FluidDriven(flux=p.flux * mat.flux_scale, load=p.load * mat.M)
    t = np.array([0.0, 1e-4, 0.01, 0.04, 0.06, 0.5, 2.0])
    x = np.linspace(0, 1, 11)
    ref = linear_solution(lin(0.4), p, t, x)
    sol = linear_solution(lin(0.4, mat), dim, t * mat.T_pe, x * mat.L)
    assert sol.model.material == mat.replace(phi0=0.4) and ref.model.phi0 == 0.4
    np.testing.assert_allclose(sol.t / mat.T_pe, ref.t, rtol=1e-14)
    np.testing.assert_allclose(sol.X / mat.L, ref.X, rtol=1e-14)
    np.testing.assert_allclose(sol.x / mat.L, ref.x, rtol=0, atol=1e-13)
    np.testing.assert_allclose(sol.phi, ref.phi, rtol=0, atol=1e-13)
    for field, scale in [
        ("u_s", mat.L),
        ("sigma_xx", mat.M),
        ("p", mat.M),
        ("delta", mat.L),
        ("pressure_drop", mat.M),
    ]:
        np.testing.assert_allclose(getattr(sol, field) / scale, getattr(ref, field), atol=1e-13)
    # The flux under an imposed pressure is infinite at t = 0 in both.
    np.testing.assert_allclose(sol.flux / mat.flux_scale, ref.flux, rtol=1e-12, atol=1e-13)


def test_the_model_s_linearised_stiffness_and_permeability_are_used():
    """M and k0 are the model's (here through the material): one owner of each parameter."""
    stiff = lin(0.2, Material(M=2.0, k0=3.0))
    soft = lin(0.2)
    t = np.array([0.05, 0.4])
    a = linear_solution(stiff, Consolidation(-0.2), t * soft.material.T_pe / 6.0, 0.5)
    b = linear_solution(soft, Consolidation(-0.1), t, 0.5)
    np.testing.assert_allclose(a.delta, b.delta, rtol=1e-13)  # delta ~ load/M at t k0 M
    np.testing.assert_allclose(a.phi, b.phi, rtol=1e-13)


def test_only_linear_kinematics_is_accepted():
    with pytest.raises(ValueError, match="exact kinematics; use poromech.solve"):
        linear_solution(model("nonlinear-k0"), Consolidation(-0.1), 0.1)
    with pytest.raises(ValueError, match="model must be a poromech Model"):
        linear_solution("linear", Consolidation(-0.1), 0.1)


def test_same_fields_as_solve_on_the_lagrangian_coordinate():
    from poromech.results import Solution

    sol = linear_solution(lin(PHI0), FluidDriven(pressure_drop=0.4), [0.0, 0.1, 1.0])
    assert isinstance(sol, Solution) and sol.X.shape == (3, 101)
    np.testing.assert_array_equal(sol.X[0], np.linspace(0.0, 1.0, 101))
    np.testing.assert_allclose(sol.x, sol.X + sol.u_s, rtol=0, atol=1e-15)
    np.testing.assert_allclose(sol.J, (1 - PHI0) / (1 - sol.phi), rtol=1e-14)
    np.testing.assert_allclose(sol.sigma_yy, MAT.Lambda * sol.sigma_xx / MAT.M, atol=1e-15)
    q = sol.phi * sol.v_f + (1 - sol.phi) * sol.v_s  # uniform total flux (Eq. 31)
    np.testing.assert_allclose(q[1:], np.broadcast_to(sol.flux[1:, None], (2, 101)), atol=1e-12)
    np.testing.assert_allclose(sol.v_s[1:, -1], 0.0, atol=1e-12)  # the wall does not move
    assert sol.x_faces.shape == (3, 0) and sol.cells == 0 and sol.nfev == 0
    with pytest.raises(ValueError, match="no cell states"):
        _ = sol.final_state


def test_shapes_and_read_only_results():
    sol = linear_solution(lin(PHI0), FluidDriven(pressure_drop=0.2), 0.1, 0.5)
    assert sol.phi.shape == sol.u_s.shape == sol.p.shape == sol.sigma_xx.shape == (1, 1)
    sol = linear_solution(
        lin(PHI0), FluidDriven(flux=0.2), np.linspace(0, 1, 7), np.linspace(0, 1, 5)
    )
    assert sol.phi.shape == (7, 5) and sol.delta.shape == sol.flux.shape == (7,)
    assert sol.pressure_drop.shape == (7,)
    with pytest.raises(ValueError):
        sol.phi[0, 0] = 1.0


def test_transient_porosity_check_matches_dense_sampling():
    # Under an imposed flux the wall strain can overshoot its steady value; the
    # validated range must contain every value the solution takes.
    a, Q = 0.6, 0.5
    lo, hi = _wall_strain_range(a, Q)
    tau = np.concatenate([np.geomspace(1e-6, 0.05, 200), np.linspace(0.05, 0.5, 20000)])
    w = _strain("neumann", a, Q, tau, np.linspace(0, 1, 51)).w
    assert lo <= w.min() + 1e-15 and w.max() <= hi + 1e-15
    assert w.min() - lo < 1e-9
    assert lo < a - Q  # the overshoot is real here (a > 2Q/pi)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"t": -1e-3}, r"t must be >= 0 \(valid range: \[0, inf\)\), got min\(t\) = -0.001"),
        ({"t": float("nan")}, "t must be finite"),
        ({"t": [0.1, float("inf")]}, "t must be finite"),
        ({"t": [[0.1]]}, "t must be a number or a 1-D array"),
        ({"X": [-0.1, 0.5]}, r"X must lie in \[0, L\] = \[0, 1\], got values in \[-0.1, 0.5\]"),
        ({"X": 1.5}, r"X must lie in \[0, L\]"),
        ({"problem": Consolidation(lambda t: -0.1)}, "constant loads"),
        ({"problem": FluidDriven(flux=lambda t: 0.1)}, "constant loads"),
        ({"problem": Consolidation(np.array([-0.1, -0.2]))}, "scalar load"),
        ({"problem": Consolidation(-1.0)}, r"load = -1 .* valid range for load: \(-1, 1\)"),
        ({"problem": Consolidation(1.0)}, r"load = 1 .* outside \(0, 1\)"),
        ({"problem": FluidDriven(pressure_drop=2.0)}, r"pressure_drop = 2 .* \(-1, 1\)"),
        ({"problem": FluidDriven(flux=2.5)}, r"flux = 2.5 .* valid range for flux: \(-1, 1\)"),
        ({"problem": FluidDriven(flux=1.0, load=0.9), "model": lin(0.1)}, "flux = 1 .* transient"),
        ({"problem": 3.0}, "problem must be a Consolidation or a FluidDriven"),
    ],
)
def test_bad_input_raises_value_error(kwargs, match):
    args = {"model": lin(PHI0), "problem": Consolidation(-0.1), "t": 0.1, "X": 0.5}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        linear_solution(**args)


def test_x_range_uses_the_material_length():
    mat = Material(phi0=PHI0, L=2.0)
    linear_solution(lin(PHI0, mat), Consolidation(-0.1), 0.1, [0.0, 2.0])
    with pytest.raises(ValueError, match=r"\[0, L\] = \[0, 2\]"):
        linear_solution(lin(PHI0, mat), Consolidation(-0.1), 0.1, 2.5)

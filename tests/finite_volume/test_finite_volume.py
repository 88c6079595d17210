"""The finite-volume method on its own: the grid, the stencils and their measured orders.

The face fluxes of the scheme are compared with the exact Darcy flux of a smooth
porosity profile whose cell averages are known in closed form, so that the
order of the interior stencil and of the edge stencil are measured apart, on
equal and on graded cells.
"""

import numpy as np
import pytest

import poromech as pm
from poromech.finite_volume import Boundary, FiniteVolume, Grid, semi_discretize
from poromech.finite_volume.grid import _edge_stencil

# phi(x) = A + B sin(K x): smooth, inside (0, 1), with closed-form cell averages
A, B, K = 0.5, 0.08, 2.3
DELTA = 0.1  # the free edge; the cells span [DELTA, L = 1]


def phi_exact(x):
    return A + B * np.sin(K * x)


def dphi_exact(x):
    return B * K * np.cos(K * x)


def cell_averages(xf):
    return A - B * np.diff(np.cos(K * xf)) / (K * np.diff(xf))


def order(h, err):
    """Slope of log(err) against log(h) (least squares)."""
    return np.polyfit(np.log(h), np.log(err), 1)[0]


# --- the grid ------------------------------------------------------------------------------------


def test_grid_faces_span_the_unit_interval_and_relax_to_equal_cells():
    g = Grid(40, grading=5.0, relax=0.01)
    for t in (0.0, 0.01, 1.0):
        f = g.faces(t)
        assert f[0] == 0.0 and f[-1] == 1.0 and np.all(np.diff(f) > 0)
    h0, h1 = np.diff(g.faces(0.0)), np.diff(g.faces(1e6))
    assert h0[0] < 0.3 * h0[20]  # clustered toward the edges at the start
    np.testing.assert_allclose(h1, 1 / 40, rtol=2e-3)  # nearly equal cells late
    np.testing.assert_allclose(np.diff(Grid(8, grading=0.0).faces(0.3)), 1 / 8, rtol=1e-14)


def test_grid_face_rates_are_the_time_derivative_of_the_faces():
    g = Grid(16, grading=4.0, relax=0.05)
    t, dt = 0.02, 1e-6
    fd = (g.faces(t + dt) - g.faces(t - dt))[1:-1] / (2 * dt)
    np.testing.assert_allclose(g.geometry(t).rates, fd, rtol=1e-7, atol=1e-9)


def test_grid_rejects_bad_parameters():
    for kwargs, match in (
        ({"cells": 2}, "cells must be an integer >= 3"),
        ({"cells": 4.0}, "cells must be an integer"),
        ({"grading": -1.0}, "grading must be >= 0"),
        ({"relax": 0.0}, "relax must be > 0"),
    ):
        with pytest.raises(ValueError, match=match):
            Grid(**kwargs)


def test_edge_stencil_is_exact_for_quadratics():
    rng = np.random.default_rng(3)
    for _ in range(5):
        h1, h2 = rng.uniform(0.1, 1.0, 2)
        b, a, c = rng.normal(size=3)
        a1, a2 = _edge_stencil(h1, h2)

        def avg(z0, z1, b=b, a=a, c=c):  # average of b + a z + c z^2 over [z0, z1]
            return b + a * (z0 + z1) / 2 + c * (z1**3 - z0**3) / (3 * (z1 - z0))

        slope = a1 * (avg(0, h1) - b) + a2 * (avg(h1, h1 + h2) - b)
        assert slope == pytest.approx(a, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("ratio", [1.0, 1.3])
def test_edge_stencil_is_second_order(ratio):
    h = 0.2 / 2.0 ** np.arange(6)
    err = []
    for h1 in h:
        h2 = ratio * h1
        a1, a2 = _edge_stencil(h1, h2)
        m1 = (np.exp(h1) - 1) / h1  # averages of exp(z)
        m2 = (np.exp(h1 + h2) - np.exp(h1)) / h2
        err.append(abs(a1 * (m1 - 1) + a2 * (m2 - 1) - 1.0))  # d/dz exp at 0 is 1
    assert 1.9 < order(h, err) < 2.2


# --- the scheme's fluxes -------------------------------------------------------------------------


def flux_errors(model, cells, grading):
    """Max errors of the interior face fluxes and of the free-edge flux against the exact ones."""
    grid = Grid(cells, grading=grading)
    fv = FiniteVolume(model, grid)
    g = grid.geometry(0.0)
    L = model.material.L
    xf = DELTA + (L - DELTA) * g.faces
    y = fv.pack(0.0, cell_averages(xf), DELTA)
    bc = Boundary(float(phi_exact(DELTA)), float(phi_exact(L)), None)
    fx = fv.fluxes(0.0, y, bc)

    def darcy(x):
        pairs = zip(phi_exact(x), dphi_exact(x), strict=True)
        return np.array([-fv.edge_coefficient(p) * d for p, d in pairs])

    interior = np.max(np.abs(fx.w_face - darcy(xf[1:-1])))
    left = abs(fx.w_left - darcy(np.array([DELTA]))[0])
    right = abs(fx.w_right - darcy(np.array([L]))[0])
    return interior, left, right, (L - DELTA) / cells


@pytest.mark.parametrize("name", ["nonlinear-kKC", "intermediate-k0"])
@pytest.mark.parametrize("grading", [0.0, 3.0])
def test_interior_and_edge_fluxes_are_second_order(name, grading):
    model = pm.model(name, phi0=0.5)
    rows = np.array([flux_errors(model, n, grading) for n in (20, 40, 80, 160)])
    interior, left, right, h = rows.T
    assert 1.85 < order(h, interior) < 2.3, interior
    assert 1.85 < order(h, left) < 2.3, left
    assert 1.85 < order(h, right) < 2.3, right
    assert interior[-1] < 1e-4 and left[-1] < 1e-4


# --- the semi-discrete system --------------------------------------------------------------------


@pytest.mark.parametrize("name", ["nonlinear-k0", "nonlinear-kKC", "intermediate-kKC"])
@pytest.mark.parametrize(
    "problem", [pm.Consolidation(-0.3), pm.FluidDriven(pressure_drop=0.4), pm.FluidDriven(flux=0.2)]
)
def test_system_conserves_the_solid_volume_exactly(name, problem):
    """d/dt [(L - delta) - sum c_i] = 0 for any state (Eq. 41): a linear invariant."""
    system = semi_discretize(pm.model(name), problem, Grid(30, 4.0, 0.05))
    rng = np.random.default_rng(0)
    y = system.pack(0.01, 0.5 + 0.05 * rng.standard_normal(30), 0.05)
    f = system.fun(0.01, y)
    assert abs(-f[-1] - np.sum(f[:-1])) < 1e-13 * np.max(np.abs(f))
    J = system.jac(0.01, y).toarray()
    np.testing.assert_allclose(-J[-1] - J[:-1].sum(axis=0), 0.0, atol=1e-11 * np.abs(J).max())


def test_system_starts_relaxed_and_scales_its_tolerances():
    m = pm.model("nonlinear-kKC", material=pm.Material(L=2.0))
    system = semi_discretize(m, pm.Consolidation(-0.2), Grid(10, 0.0))
    np.testing.assert_allclose(system.porosity(0.0, system.y0), m.phi0)
    assert system.y0[-1] == 0.0 and system.size == 11
    np.testing.assert_allclose(system.scale, np.append(np.full(10, 0.2), 2.0))
    with pytest.raises(ValueError, match="read-only"):
        system.y0[0] = 1.0


def test_system_refuses_loads_past_the_limits_at_the_start():
    with pytest.raises(ValueError, match="load"):
        semi_discretize(pm.model("nonlinear-k0"), pm.Consolidation(0.5))


def test_system_fields_of_the_relaxed_state():
    m = pm.model("linear")
    system = semi_discretize(m, pm.Consolidation(-0.2), Grid(10, 0.0))
    f = system.fields(0.0, system.y0)
    np.testing.assert_allclose(f["X"], np.concatenate([[0.0], (np.arange(10) + 0.5) / 10, [1.0]]))
    np.testing.assert_allclose(f["u_s"], 0.0, atol=1e-15)
    assert f["phi"][0] == pytest.approx(m.phi_of_stress(-0.2))  # the edge takes the load


def test_a_grid_too_large_is_refused_before_anything_is_allocated():
    from poromech.finite_volume import MAX_CELLS

    with pytest.raises(ValueError, match=rf"cells must be at most {MAX_CELLS}"):
        Grid(100_000_000)
    with pytest.raises(ValueError, match=rf"cells must be an integer in \[3, {MAX_CELLS}\]"):
        pm.solve(pm.model("linear"), pm.Consolidation(-0.1), 1.0, cells=10**8)


@pytest.mark.parametrize("grading", [0.0, 3.0])
def test_the_kirchhoff_edge_flux_is_second_order_too(grading, monkeypatch):
    """Near a limit of the laws the edge flux comes from the Kirchhoff potential: forced here
    on a smooth state, it converges at second order like the classic stencil."""
    from poromech.finite_volume import scheme

    monkeypatch.setattr(scheme, "KIRCHHOFF_RATIO", np.inf)  # every edge through G
    model = pm.model("nonlinear-kKC", phi0=0.5)
    rows = np.array([flux_errors(model, n, grading) for n in (20, 40, 80, 160)])
    interior, left, right, h = rows.T
    assert 1.85 < order(h, left) < 2.3, left
    assert 1.85 < order(h, right) < 2.3, right


def test_the_kirchhoff_edge_gradient_has_exact_derivatives():
    fv = FiniteVolume(pm.model("nonlinear-kKC", phi0=0.5), Grid(10))
    args = [[0.02], [0.05], [0.09], [0.01], [0.012]]  # an edge where the pores nearly close
    grad, d1, d2 = fv.edge_gradient(*args)
    eps = 1e-7
    for i, d in ((1, d1), (2, d2)):
        up, down = [list(a) for a in args], [list(a) for a in args]
        up[i][0] += eps
        down[i][0] -= eps
        fd = (fv.edge_gradient(*up)[0] - fv.edge_gradient(*down)[0]) / (2 * eps)
        assert d[0] == pytest.approx(fd[0], rel=1e-6)

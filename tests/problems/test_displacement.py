"""Drainage through the piston only, and displacement control (stress relaxation).

The references are independent of the code paths they check:
- a sample drained through the piston only is half of a sample twice as long
  drained through both faces (in the material coordinate the problem is symmetric
  about the middle, where no fluid crosses);
- at rest the state is uniform, and the load that holds a displacement is the
  exact steady state's;
- a displacement-controlled run that follows the delta(t) of a load-controlled
  run must need that load.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import poromech as pm
from poromech.finite_volume import DEFAULT_RELAX, DEFAULT_RELAX_DRIVEN, Grid, default_grid
from poromech.finite_volume.edges import bracket
from poromech.problems import Consolidation, FluidDriven
from poromech.problems.histories import RampHold, Table


def _model(name="nonlinear-kKC", L=1.0):
    return pm.model(name, material=pm.Material(phi0=0.5, L=L))


# --- drainage through the piston only --------------------------------------------------------


def test_piston_drainage_is_the_fluid_driven_problem_with_no_flux():
    m = _model()
    t = [0.01, 0.1, 1.0]
    a = pm.solve(m, Consolidation(-0.5, drainage="piston"), 1.0, t_eval=t)
    b = pm.solve(m, FluidDriven(flux=0.0, load=-0.5), 1.0, t_eval=t)
    np.testing.assert_allclose(a.delta, b.delta, rtol=1e-12)
    np.testing.assert_allclose(a.pressure_drop, b.pressure_drop, rtol=1e-12, atol=1e-14)
    assert np.all(a.flux == 0.0)


@pytest.mark.parametrize("method", ["finite-volume", "engine"])
def test_piston_drainage_is_half_of_a_sample_twice_as_long(method):
    # J_t = (D J_X)_X with J(0) = J(2L) = J* is symmetric about X = L: no flux there
    short, long_ = _model(L=1.0), _model(L=2.0)
    t = np.array([0.01, 0.1, 0.5, 2.0])
    half = pm.solve(short, Consolidation(-0.5, drainage="piston"), 2.0, t_eval=t, method=method)
    both = pm.solve(long_, Consolidation(-0.5), 2.0, t_eval=t, method=method)
    np.testing.assert_allclose(half.delta, 0.5 * both.delta, rtol=2e-4)
    # and it drains more slowly than the same sample drained through both faces
    fast = pm.solve(short, Consolidation(-0.5), 2.0, t_eval=t, method=method)
    assert np.all(half.delta[:-1] < fast.delta[:-1])


def test_piston_drainage_steady_state_is_consolidation_s():
    m = _model()
    a = pm.steady_state(m, Consolidation(-0.4, drainage="piston"))
    b = pm.steady_state(m, Consolidation(-0.4))
    assert a.delta == pytest.approx(b.delta, rel=1e-14)


# --- displacement control -----------------------------------------------------------------------


def test_the_engine_honours_the_displacement_from_1e3_t_pe_after_each_corner():
    """The engine imposes the rate; its delta (the integral of 1 - J) follows the history to
    1e-9 L once the layer of a corner is 1e-3 T_pe old (right after it: 5e-7 L)."""
    m = _model()
    corners = (0.0, 0.05, 0.3, 0.4)
    history = Table(corners, (0.0, 0.05, 0.05, 0.12))
    t = np.linspace(0.0, 1.0, 201)
    sol = pm.solve(m, Consolidation(displacement=history), 1.0, t)
    error = np.abs(sol.delta - np.array([history(s) for s in t]))
    young = np.zeros(t.size, bool)
    for c in corners:
        young |= (t > c) & (t < c + 1e-3 * m.material.T_pe)
    assert np.max(error[~young]) < 1e-9 and np.max(error) < 5e-7


METHODS = ["finite-volume", "engine"]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", ["nonlinear-kKC", "nonlinear-k0", "linear"])
@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_relaxation_ends_at_the_load_that_holds_the_displacement(name, drainage, method):
    m = _model(name)
    history = RampHold(0.1, ramp_time=0.2)
    problem = Consolidation(displacement=history, drainage=drainage)
    sol = pm.solve(m, problem, 6.0, t_eval=[0.1, 0.2, 6.0], method=method)
    exact = pm.steady_state(m, Consolidation(displacement=0.1))
    assert sol.load[-1] == pytest.approx(float(exact.load), rel=1e-5)
    # the reaction overshoots the equilibrium load during the ramp, then relaxes
    assert sol.load[1] < sol.load[-1] < 0.0
    assert float(exact.delta) == pytest.approx(0.1, rel=1e-12)


def test_the_imposed_displacement_is_honoured_and_the_solid_conserved():
    m = _model()
    history = Table((0.0, 0.05, 0.3, 0.4), (0.0, 0.05, 0.05, 0.12))
    sol = pm.solve(m, Consolidation(displacement=history), 1.0, method="finite-volume")
    expected = np.array([history(t) for t in sol.t])
    np.testing.assert_allclose(sol.delta, expected, rtol=0, atol=1e-12)
    L, phi0 = m.material.L, m.phi0
    fluid = np.sum(np.diff(sol.x_faces, axis=1) * _cell_porosity(sol), axis=1)
    np.testing.assert_allclose((L - sol.delta) - fluid, (1 - phi0) * L, rtol=0, atol=1e-10)


@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_the_engine_honours_the_imposed_displacement_to_its_tolerance(drainage):
    # delta is the integral of 1 - J over the nodes, not a variable of its own: it follows
    # the imposed history as far as the collocation conserves the solid's volume. Each
    # corner of the history starts a fresh layer at the edges (the flux there jumps), which
    # the nodes resolve after about 1e-3 T_pe; from then on delta is within 1e-9 L at any
    # integration tolerance (measured: 2e-10 to 5e-10 L). (Through the piston alone, twice
    # this displacement seals the piston at t = 0.388, as the finite volumes find too.)
    m = _model()
    top = 0.12 if drainage == "both" else 0.06
    history = Table((0.0, 0.05, 0.3, 0.4), (0.0, top / 2.4, top / 2.4, top))
    problem = Consolidation(displacement=history, drainage=drainage)
    for rtol in (1e-6, 1e-9):
        sol = pm.solve(m, problem, 1.0, method="engine", rtol=rtol)
        since = np.min([np.where(sol.t >= c, sol.t - c, np.inf) for c in history.times], axis=0)
        late = since >= 1e-3 * m.material.T_pe
        assert late.sum() > 50
        expected = np.array([history(t) for t in sol.t[late]])
        np.testing.assert_allclose(sol.delta[late], expected, rtol=0, atol=1e-9 * m.material.L)


def _cell_porosity(sol):
    # cell averages from the fluid volumes: the profile's interior nodes are the cell centres
    return sol.phi[:, 1:-1]


@pytest.mark.parametrize("method", METHODS)
def test_displacement_control_needs_the_load_a_load_controlled_run_took(method):
    m = _model()
    t = np.linspace(0.0, 0.6, 601)
    creep = pm.solve(m, Consolidation(pm.Ramp(0.0, -0.4, 0.3)), 0.6, t_eval=t, rtol=1e-9)
    spline = CubicSpline(t, creep.delta)
    relax = pm.solve(
        m,
        Consolidation(displacement=lambda s: float(spline(s))),
        0.6,
        t_eval=t[1:],
        rtol=1e-9,
        method=method,
    )
    check = (t[1:] > 0.02) & (np.abs(t[1:] - 0.3) > 0.02)  # away from the start and the corner
    np.testing.assert_allclose(relax.load[check], creep.load[1:][check], rtol=0, atol=2e-3)


def test_relaxation_converges_at_second_order_in_space():
    m = _model()
    problem = Consolidation(displacement=RampHold(0.1, ramp_time=0.1))
    loads = [
        pm.solve(m, problem, 0.1, t_eval=[0.1], cells=n, rtol=1e-10, atol=1e-12).load[0]
        for n in (25, 50, 100)
    ]
    e1, e2 = abs(loads[0] - loads[1]), abs(loads[1] - loads[2])
    assert 2.0**1.5 < e1 / e2 < 2.0**2.7


@pytest.mark.parametrize("method", METHODS)
def test_piston_drained_relaxation_is_half_of_a_sample_twice_as_long(method):
    short, long_ = _model(L=1.0), _model(L=2.0)
    t = np.array([0.1, 0.3, 1.0])
    piston = Consolidation(displacement=RampHold(0.05, 0.3), drainage="piston")
    half = pm.solve(short, piston, 1.0, t_eval=t, method=method)
    both = pm.solve(
        long_, Consolidation(displacement=RampHold(0.1, 0.3)), 1.0, t_eval=t, method=method
    )
    np.testing.assert_allclose(half.load, both.load, rtol=2e-3 if method != "engine" else 1e-6)


@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_relaxation_of_either_drainage_converges_at_second_order_in_space(drainage):
    m = _model()
    ramp = RampHold(0.1, ramp_time=0.1) if drainage == "both" else RampHold(0.05, ramp_time=0.1)
    problem = Consolidation(displacement=ramp, drainage=drainage)
    loads = [
        pm.solve(m, problem, 0.2, t_eval=[0.2], cells=n, rtol=1e-10, atol=1e-12).load[0]
        for n in (25, 50, 100)
    ]
    e1, e2 = abs(loads[0] - loads[1]), abs(loads[1] - loads[2])
    assert 2.0**1.5 < e1 / e2 < 2.0**2.7


# --- the discretisation under displacement control --------------------------------------------


def test_cells_cluster_toward_the_piston_alone_when_only_it_drains():
    # the one-sided map is the lower half of the two-sided one, stretched over the sample
    one, two = Grid(20, 6.0, 0.3, sides="piston"), Grid(40, 6.0, 0.3)
    for t in (0.0, 0.1, 2.0):
        np.testing.assert_allclose(one.faces(t), 2.0 * two.faces(t)[:21], rtol=1e-14, atol=1e-15)
    m = _model()
    T = m.material.T_pe
    assert default_grid(m, Consolidation(-0.2), 10) == Grid(10, relax=DEFAULT_RELAX * T)
    piston = Consolidation(displacement=RampHold(0.1, 0.2), drainage="piston")
    assert default_grid(m, piston, 10) == Grid(
        10, relax=4 * DEFAULT_RELAX_DRIVEN * T, sides="piston"
    )
    assert default_grid(m, FluidDriven(flux=0.0, load=-0.2), 10).sides == "piston"
    assert default_grid(m, FluidDriven(flux=0.1), 10).sides == "both"
    with pytest.raises(ValueError, match="sides must be one of both, piston"):
        Grid(10, sides="wall")


def _state(system, t=0.05):
    rng = np.random.default_rng(4)
    n = system.grid.cells
    phi = 0.45 + 0.03 * np.linspace(0, 1, n) ** 2 + 1e-3 * rng.standard_normal(n)
    return system.pack(t, phi, system.problem.at(t).displacement)


@pytest.mark.parametrize("name", ["nonlinear-kKC", "intermediate-k0", "linear"])
@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_the_jacobian_under_displacement_control_is_the_residual_s_derivative(name, drainage):
    problem = Consolidation(displacement=RampHold(0.05, 0.1), drainage=drainage)
    system = pm.semi_discretize(_model(name), problem, Grid(12, 4.0, 0.05))
    y = _state(system)
    J = system.jac(0.05, y).toarray()
    fd = np.zeros_like(J)
    for j in range(y.size - 1):  # delta is imposed: its column is not a variable
        h = 1e-6 * max(abs(y[j]), 1e-3)
        up, down = y.copy(), y.copy()
        up[j] += h
        down[j] -= h
        fd[:, j] = (system.fun(0.05, up) - system.fun(0.05, down)) / (2 * h)
    np.testing.assert_allclose(J, fd, rtol=0, atol=2e-5 * np.abs(fd).max())


def test_the_imposed_edge_flux_is_the_one_the_piston_s_porosity_gives():
    # with an impermeable wall the residual takes w = q - d delta/dt at the free edge; the
    # piston's porosity, solved for, gives the same residual through the edge stencil
    problem = Consolidation(displacement=RampHold(0.05, 0.1), drainage="piston")
    system = pm.semi_discretize(_model(), problem, Grid(12, 4.0, 0.05))
    y = _state(system)
    driving, solved = system.driving(0.05, y), system.boundary(0.05, y)
    assert driving.w_left is not None and np.isnan(driving.phi_left)
    assert 0.0 < solved.phi_left < 1.0 and solved.w_left is None
    np.testing.assert_allclose(
        system.scheme.rhs(0.05, y, driving),
        system.scheme.rhs(0.05, y, solved),
        rtol=0,
        atol=1e-10 * np.abs(system.fun(0.05, y)).max(),
    )


def test_a_hold_after_a_fast_ramp_is_not_taken_for_a_sealed_piston():
    # at the end of a fast ramp the piston's porosity jumps to the one of no flux; a search
    # over the whole stable range missed it (the excess is not monotone near phi = 0) and
    # reported a seal at the corner. Converged runs agree that the pores stay open.
    gel = pm.Material(phi0=0.8, M=25e3, poisson=0.25, k0=0.4e-14, mu=1e-3, L=1.2e-3)
    ramp_time = 0.5 * gel.replace(k0=1e-14).T_pe
    problem = Consolidation(displacement=RampHold(0.15e-3, ramp_time), drainage="piston")
    m = pm.model("nonlinear-kKC", material=gel)
    t = np.array([0.5, 1.0, 1.01, 2.0, 8.0]) * ramp_time
    coarse = pm.solve(m, problem, t[-1], t_eval=t, cells=30, rtol=1e-5)
    fine = pm.solve(m, problem, t[-1], t_eval=t, cells=200, rtol=1e-7)
    np.testing.assert_allclose(coarse.load, fine.load, rtol=5e-3)
    assert np.all(fine.phi[:, 0] > 0.6)


def test_the_piston_s_root_is_bracketed_outward_from_the_warm_start():
    def excess(pb):  # decreasing near its root at 0.67, not near the bound
        return 0.67 - pb if pb > 0.01 else -1.0

    lo, hi = 1e-12, 0.9
    assert excess(lo) * excess(hi) > 0  # the whole range brackets nothing
    a, b = bracket(excess, 0.8, lo, hi)
    assert a < 0.67 < b and b - a < 0.2
    a, b = bracket(excess, 0.3, lo, hi)
    assert a < 0.67 < b
    assert bracket(lambda pb: -1.0, 0.5, lo, hi) is None


# --- errors -------------------------------------------------------------------------------------


def test_consolidation_takes_exactly_one_of_load_and_displacement():
    with pytest.raises(ValueError, match="exactly one of load and displacement"):
        Consolidation()
    with pytest.raises(ValueError, match="exactly one of load and displacement"):
        Consolidation(-0.5, displacement=0.1)
    with pytest.raises(ValueError, match="unknown drainage 'top'.*both, piston"):
        Consolidation(-0.5, drainage="top")


@pytest.mark.parametrize("method", METHODS)
def test_a_displacement_that_jumps_at_the_start_is_refused(method):
    with pytest.raises(ValueError, match="cannot be displaced instantly.*RampHold"):
        pm.solve(_model(), Consolidation(displacement=0.1), 1.0, method=method)


@pytest.mark.parametrize("method", METHODS)
def test_a_displacement_past_the_pores_closing_is_refused_before_any_work(method):
    m = _model()
    with pytest.raises(ValueError, match=r"displacement = 0.8 m \(t = 8 s\).*valid range"):
        pm.solve(m, Consolidation(displacement=pm.Ramp(0.0, 0.8, 8.0)), 8.0, method=method)
    with pytest.raises(ValueError, match="a RampTo target"):
        pm.solve(m, pm.Protocol(pm.RampTo(displacement=0.55, over=1.0)), 1.0)


def test_a_displacement_that_passes_the_limit_between_checks_is_a_located_failure():
    # a plain function of time is checked at 0 and t_end only: the pass is found in the run
    m = _model()
    slow = Consolidation(displacement=lambda t: 0.6 * np.sin(np.pi * t / 80.0))
    with pytest.raises(pm.SolverError) as err:
        pm.solve(m, slow, 80.0)
    crossing = 80.0 / np.pi * np.arcsin(0.5 / 0.6)  # where delta reaches phi0 L = 0.5
    assert err.value.kind in ("load", "porosity")
    assert err.value.t <= crossing * (1 + 1e-5)
    assert err.value.partial.t.size > 0


@pytest.mark.parametrize("method", METHODS)
def test_a_ramp_too_fast_seals_the_piston_with_its_own_message(method):
    m = _model()
    problem = Consolidation(displacement=RampHold(0.1, 0.05), drainage="piston")
    with pytest.raises(pm.SolverError, match="pores at the piston") as err:
        pm.solve(m, problem, 1.0, method=method)
    assert err.value.kind == "porosity"
    assert err.value.partial.load[-1] < -0.5


def test_steady_displacement_outside_the_range_is_refused():
    with pytest.raises(ValueError, match=r"displacement = 0.6 m.*valid range"):
        pm.steady_state(_model(), Consolidation(displacement=0.6))


@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_the_engine_s_relaxation_is_the_converged_finite_volumes(drainage):
    # the reference: finite volumes on 400 and 800 cells, Richardson-extrapolated (second order)
    m = _model()
    problem = Consolidation(displacement=RampHold(0.05, ramp_time=0.3), drainage=drainage)
    t = np.array([0.05, 0.2, 0.3, 0.5, 1.0, 2.0])
    fine = [
        pm.solve(m, problem, 2.0, t_eval=t, cells=n, rtol=1e-10, atol=1e-12).load
        for n in (400, 800)
    ]
    reference = (4.0 * fine[1] - fine[0]) / 3.0
    assert np.max(np.abs(fine[1] - reference)) > 1e-7  # the extrapolation matters at this scale
    run = pm.solve(m, problem, 2.0, t_eval=t, method="engine", rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(run.load, reference, rtol=0, atol=1e-6 * np.max(np.abs(reference)))


@pytest.mark.parametrize("method", METHODS)
def test_a_20_percent_ramp_over_half_a_poroelastic_time_seals_the_piston_near_039(method):
    # nonlinear-kKC, phi0 = 0.5, impermeable wall: the piston seals itself at about 0.39 T_pe
    m = _model()
    problem = Consolidation(displacement=RampHold(0.2, 0.5), drainage="piston")
    with pytest.raises(pm.SolverError, match="pores at the piston") as err:
        pm.solve(m, problem, 1.0, method=method)
    assert err.value.kind == "porosity"
    assert err.value.t == pytest.approx(0.39, abs=0.01)
    assert err.value.partial.t[-1] <= err.value.t


class _Stiffening:
    """A user law: sigma' = M (J - 1/J)/2, zero and slope M at J = 1."""

    def stress(self, J, material):
        return 0.5 * material.M * (J - 1.0 / J)

    def lateral_stress(self, J, material):
        return 0.0 * J

    def dstress(self, J, material):
        return 0.5 * material.M * (1.0 + 1.0 / J**2)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", [*pm.MODELS, "user law"])
def test_displacement_control_serves_every_model_and_user_laws(name, method):
    material = pm.Material(phi0=0.5)
    if name == "user law":
        m = pm.Model(material, _Stiffening(), pm.KozenyCarman(), kinematics="exact", name="user")
    else:
        m = pm.model(name, material=material)
    problem = Consolidation(displacement=RampHold(0.08, 0.3), drainage="piston")
    resolution = {"cells": 80} if method == "finite-volume" else {}
    run = pm.solve(m, problem, 12.0, t_eval=[0.3, 12.0], method=method, **resolution)
    held = pm.steady_state(m, Consolidation(displacement=0.08))
    assert run.load[-1] == pytest.approx(float(held.load), rel=1e-6)
    assert run.load[0] < run.load[-1] < 0.0
    if m.exact and method == "finite-volume":  # (the engine's is (1 - phi0) L identically)
        np.testing.assert_allclose(run.solid_volume(), 0.5, rtol=0, atol=1e-9)

"""Restarts of the engine: Solution.final_state and solve(..., method="engine", initial=...)."""

import sys
from pathlib import Path

import numpy as np
import pytest

import poromech as pm
from poromech.engine import Lagrangian
from poromech.engine.restart import initial_profile

sys.path.insert(0, str(Path(__file__).parents[1]))
from make_engine_reference import series_errors  # noqa: E402

TIGHT = dict(rtol=1e-9, atol=1e-11)
T = np.array([0.01, 0.1, 0.5, 1.0])


def lagrangian(model, problem, t_end, t_eval=None, **kwargs):
    return pm.solve(model, problem, t_end, t_eval, method="engine", **kwargs)


@pytest.fixture(scope="module")
def kkc():
    return pm.model("nonlinear-kKC")


@pytest.fixture(scope="module")
def crept(kkc):
    """Creep under -0.3 M to T_pe on the engine."""
    return lagrangian(kkc, pm.Consolidation(-0.3), 1.0, [1.0], **TIGHT)


@pytest.fixture(scope="module")
def recovery(kkc, crept):
    """The same creep and its recovery as one protocol on the engine (the reference), on
    the creep's nodes (left to itself, the protocol takes more, for the later step)."""
    p = pm.Protocol(pm.Step(load=-0.3), pm.Hold(1.0), pm.Step(load=0.0), pm.Hold(1.0))
    return lagrangian(kkc, p, 2.0, 1.0 + T, nodes=crept.x.shape[1] - 1, **TIGHT)


def test_an_engine_state_has_the_exact_cell_averages(kkc, crept):
    state = crept.final_state
    assert state.phi.shape == (crept.x.shape[1] - 1,) and state.t == 1.0
    assert state.delta == crept.delta[-1]
    x = state.delta + state.faces * (1.0 - state.delta)
    np.testing.assert_allclose(x, crept.x[-1], rtol=0, atol=1e-15)
    solid = np.sum((1.0 - state.phi) * np.diff(x))
    assert solid == pytest.approx((1.0 - kkc.phi0) * kkc.material.L, rel=1e-14)


def test_the_profile_comes_back_from_the_engine_state(kkc, crept):
    n, v = initial_profile(Lagrangian(kkc), crept.final_state, None, (16, 32), 1e-6)
    assert n == crept.x.shape[1] - 1  # its own nodes
    np.testing.assert_allclose(v, crept.J[-1], rtol=1e-9)


def test_recovery_from_the_final_state_is_the_protocol(kkc, crept, recovery):
    run = lagrangian(kkc, pm.Consolidation(0.0), 1.0, T, initial=crept.final_state, **TIGHT)
    np.testing.assert_allclose(run.delta, recovery.delta, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(run.flux, recovery.flux, rtol=1e-9, atol=1e-12)


def test_continuing_the_same_load_is_one_run(kkc, crept):
    more = lagrangian(kkc, pm.Consolidation(-0.3), 1.0, T, initial=crept.final_state, **TIGHT)
    once = lagrangian(kkc, pm.Consolidation(-0.3), 2.0, 1.0 + T, **TIGHT)
    np.testing.assert_allclose(more.delta, once.delta, rtol=1e-12)


def test_the_methods_start_from_each_others_states(kkc, crept, recovery):
    """Either method from either's state: within the finite volumes' own error of the
    engine's protocol (their grid at 400 cells: a few 1e-6 of the largest delta)."""
    scale = float(crept.delta[-1])
    fv = pm.solve(kkc, pm.Consolidation(-0.3), 1.0, [1.0], cells=400, **TIGHT)
    from_fv = lagrangian(kkc, pm.Consolidation(0.0), 1.0, T, initial=fv.final_state, **TIGHT)
    np.testing.assert_allclose(from_fv.delta, recovery.delta, rtol=0, atol=1e-6 * scale)
    fv_from_engine = pm.solve(
        kkc, pm.Consolidation(0.0), 1.0, T, initial=crept.final_state, cells=400,
        relax=np.inf, grading=0.0, **TIGHT,
    )  # fmt: skip
    np.testing.assert_allclose(fv_from_engine.delta, recovery.delta, rtol=0, atol=3e-6 * scale)


def test_the_linear_model_restarts_on_its_own_nodes():
    m = pm.model("linear")
    first = lagrangian(m, pm.FluidDriven(pressure_drop=0.4), 0.5, [0.5], **TIGHT)
    more = lagrangian(
        m, pm.FluidDriven(pressure_drop=0.4), 0.5, [0.5], initial=first.final_state, **TIGHT
    )
    series = pm.linear_solution(m, pm.FluidDriven(pressure_drop=0.4), [1.0], np.linspace(0, 1, 3))
    assert more.delta[-1] == pytest.approx(float(series.delta[-1]), rel=1e-9)


def test_a_displacement_history_starts_where_the_state_is(kkc, crept):
    d0 = float(crept.delta[-1])
    held = pm.Consolidation(displacement=pm.Ramp(d0, d0, 0.5))
    run = lagrangian(kkc, held, 1.0, [1.0], initial=crept.final_state, rtol=1e-8, atol=1e-10)
    exact = pm.steady_state(kkc, pm.Consolidation(displacement=d0))
    assert run.load[-1] == pytest.approx(float(exact.load), rel=1e-5)
    with pytest.raises(ValueError, match="cannot be\\s+displaced instantly"):
        lagrangian(kkc, pm.Consolidation(displacement=0.0), 1.0, initial=crept.final_state)


def test_a_state_of_another_material_is_refused(crept):
    other = pm.model("nonlinear-kKC", material=pm.Material(L=2.0))
    with pytest.raises(ValueError, match="solid volume"):
        lagrangian(other, pm.Consolidation(0.0), 1.0, initial=crept.final_state)
    state = crept.final_state
    bad = pm.State(phi=np.full(state.phi.size, 1.5), delta=0.0, faces=state.faces)
    with pytest.raises(ValueError, match=r"initial.phi must lie in \(0, 1\)"):
        lagrangian(pm.model("nonlinear-kKC"), pm.Consolidation(0.0), 1.0, initial=bad)


def test_a_restart_to_a_tolerance_is_estimated(kkc, crept):
    state = crept.final_state
    run = lagrangian(kkc, pm.Consolidation(0.0), 1.0, T, initial=state)
    assert run.error.met
    converged = lagrangian(
        kkc, pm.Consolidation(0.0), 1.0, T, initial=state, rtol=1e-11, atol=1e-13, nodes=96
    )
    true = series_errors(run, converged, run.error.counted)
    for name, err in true.items():
        assert err <= np.max(run.error.relative[name], initial=0.0) <= 1e-6


def test_an_analytic_solution_has_no_state():
    series = pm.linear_solution(pm.model("linear"), pm.Consolidation(-0.5), [0.5], [0.0, 1.0])
    with pytest.raises(ValueError, match="analytic"):
        _ = series.final_state


def test_a_state_is_checked_before_any_work(kkc, crept):
    state = crept.final_state
    for method in ("engine", "finite-volume"):
        with pytest.raises(ValueError, match="initial must be a poromech.State"):
            pm.solve(kkc, pm.Consolidation(0.0), 1.0, initial=crept, method=method)
    half = pm.State(phi=state.phi, delta=state.delta, faces=0.5 * state.faces)
    with pytest.raises(ValueError, match="initial.faces must increase strictly from 0 to 1"):
        lagrangian(kkc, pm.Consolidation(0.0), 1.0, initial=half)
    m = pm.model("linear")
    moved = pm.State(phi=np.full(10, m.phi0), delta=0.3, faces=np.linspace(0.0, 1.0, 11))
    with pytest.raises(ValueError, match="initial.delta = 0.3 m does not match"):
        lagrangian(m, pm.Consolidation(0.0), 1.0, initial=moved)


def test_a_history_starts_on_the_run_s_clock(kkc, crept):
    """The run starts at t = 0 whatever the state's time: a ramp from 0 does not start at
    the state's delta, on either method."""
    ramp = pm.Consolidation(displacement=pm.Ramp(0.0, 0.21, 1.0))
    for method in ("engine", "finite-volume"):
        with pytest.raises(ValueError, match="cannot be\\s+displaced instantly"):
            pm.solve(kkc, ramp, 0.5, [0.5], method=method, initial=crept.final_state)


def test_the_cell_averages_are_the_integrals_of_the_profile(kkc, crept):
    """Each interval's mean porosity over x is int phi dx / dx = int (J - (1 - phi0)) dX / dx,
    here from the Clenshaw-Curtis integral of the engine's J."""
    from poromech.engine.chebyshev import to_wall

    state = crept.final_state
    n = crept.x.shape[1] - 1
    tail = to_wall(n, 1.0) @ (crept.J[-1] - (1.0 - kkc.phi0))
    pore = -np.diff(tail)  # int over each interval in X
    np.testing.assert_allclose(state.phi, pore / np.diff(crept.x[-1]), rtol=1e-8)


def test_the_start_of_a_restart_shows_the_state(kkc, crept):
    """At t = 0 the row holds the state's delta and displacement, as the finite volumes'
    does; the new load acts at 0+."""
    state = crept.final_state
    run = lagrangian(kkc, pm.Consolidation(0.0), 0.5, [0.0, 0.5], initial=state, **TIGHT)
    assert run.delta[0] == pytest.approx(state.delta, rel=1e-13)
    np.testing.assert_allclose(run.x[0], crept.x[-1], rtol=0, atol=1e-13)
    fv = pm.solve(kkc, pm.Consolidation(0.0), 0.5, [0.0], initial=state, cells=len(state.phi))
    assert fv.delta[0] == state.delta and run.load[0] == fv.load[0] == 0.0

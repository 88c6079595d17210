"""Near the physical limits: computed and converging, or refused with the library's error.

Each limit of issue 11 (the largest steady flux, the largest pressure drop, the
compressive limit where the porosity and the Kozeny-Carman permeability vanish at
an edge, Hencky's tensile limit M/e) with both methods, against references that
do not share their discretisation: the exact steady states (``steady_state``) at
late times, and, during the transients, the finite volumes extrapolated over
three grids with the order measured on them against the Lagrangian engine (the
Kirchhoff-flux collocation) on two node counts. docs/limits.md gives the
decisions and the numbers measured here.
"""

import math

import numpy as np
import pytest

import poromech as pm
from poromech import cli

KC = pm.model("nonlinear-kKC")  # phi0 = 0.5, Hencky with Kozeny-Carman
HENCKY_K0 = pm.model("nonlinear-k0")  # Hencky with constant permeability: tension to M/e
TIGHT = {"rtol": 1e-9, "atol": 1e-11}


def richardson(values):
    """(extrapolated value, measured order) from runs on grids refined twice by 2."""
    f0, f1, f2 = (float(v) for v in values)
    order = math.log2(abs((f1 - f0) / (f2 - f1)))
    return f2 + (f2 - f1) / (2.0**order - 1.0), order


def finite_volumes(model, problem, t_end, t_eval, cells, **kw):
    return [pm.solve(model, problem, t_end, t_eval, cells=n, **TIGHT, **kw) for n in cells]


def lagrangian(model, problem, t_end, t_eval=None, **kw):
    return pm.solve(model, problem, t_end, t_eval, method="engine", **kw)


# --- the largest steady flux (Eq. E1) -----------------------------------------------------------


def test_near_the_largest_steady_flux_both_methods_converge_to_the_exact_steady_state():
    """0.99 q_max (nonlinear-kKC), once Delta p = -0.368 against 0.866 (a wall porosity on
    Hencky's tensile branch). Late times against the exact steady state: the finite volumes
    converge at second order (measured 1.8 over 200, 400, 800 cells); the engine's Kirchhoff
    fluxes make its steady state exact at the nodes (Delta p to 5e-11 at any N). During the
    transient, the finite volumes extrapolated with their measured order against the engine."""
    problem = pm.FluidDriven(flux=0.99 * pm.max_values(KC).flux)
    exact = pm.steady_state(KC, problem)
    t_end = 25 * pm.relaxation_time(KC, problem)
    t = [3.0, t_end]
    runs = finite_volumes(KC, problem, t_end, t, (200, 400, 800))
    late = [abs(r.pressure_drop[-1] / exact.pressure_drop - 1) for r in runs]
    orders = np.log2(np.array(late[:-1]) / np.array(late[1:]))
    assert np.all((orders > 1.6) & (orders < 2.3)), orders
    assert late[-1] < 1e-4
    for r in runs:
        assert 0 < r.phi[-1, -1] < KC.phi0  # the wall on the compressive branch
    engine = [lagrangian(KC, problem, t_end, t, nodes=n, **TIGHT) for n in (32, 64)]
    for e in engine:
        assert e.pressure_drop[-1] == pytest.approx(exact.pressure_drop, rel=1e-9)
    assert engine[1].delta[-1] == pytest.approx(exact.delta, rel=1e-10)
    assert engine[0].pressure_drop[0] == pytest.approx(engine[1].pressure_drop[0], rel=1e-6)
    ref, order = richardson([r.pressure_drop[0] for r in runs])
    assert 1.6 < order < 2.3
    assert engine[1].pressure_drop[0] == pytest.approx(ref, rel=1e-5)


@pytest.mark.parametrize("name", ["intermediate-kKC", "linear", "nonlinear-k0"])
def test_near_the_largest_steady_flux_every_model_reaches_its_steady_state(name):
    """0.99 q_max: intermediate-kKC once returned NaN with success; both methods, defaults
    (the finite volumes on 200 cells), finite and at the exact steady state at late times."""
    m = pm.model(name)
    problem = pm.FluidDriven(flux=0.99 * pm.max_values(m).flux)
    exact = pm.steady_state(m, problem).pressure_drop
    t_end = 25 * pm.relaxation_time(m, problem)
    grid = pm.solve(m, problem, t_end, [t_end], cells=200)
    engine = lagrangian(m, problem, t_end, [t_end])
    for sol in (grid, engine):
        assert np.isfinite(sol.pressure_drop[-1]) and 0 < sol.phi[-1].min()
    assert grid.pressure_drop[-1] == pytest.approx(exact, rel=2e-3)
    assert engine.pressure_drop[-1] == pytest.approx(exact, rel=1e-6)


@pytest.mark.parametrize(
    "name, factor, method, options",
    [
        ("nonlinear-kKC", 1.0005, "finite-volume", {}),  # the default cells
        ("nonlinear-kKC", 1.001, "finite-volume", {"cells": 100}),
        ("nonlinear-kKC", 1.001, "engine", {}),
        ("intermediate-kKC", 1.001, "engine", {}),
        ("linear", 1.001, "finite-volume", {"cells": 100}),  # once Delta p = nan, exit 0
        ("linear", 1.001, "engine", {}),
    ],
)
def test_just_past_the_largest_steady_flux_the_wall_closes(name, factor, method, options):
    """Refused: no steady state exists, and the porosity at the wall reaches zero in a finite
    time; the run stops there with a SolverError naming the limit, the partial solution kept."""
    m = pm.model(name)
    problem = pm.FluidDriven(flux=factor * pm.max_values(m).flux)
    t_end = 75 * pm.relaxation_time(m, pm.FluidDriven(flux=0.99 * pm.max_values(m).flux))
    with pytest.raises(pm.SolverError) as info:
        pm.solve(m, problem, t_end, method=method, **options)
    err = info.value
    assert err.kind == "porosity" and "largest steady flux, Eq. E1" in err.cause
    part = err.partial
    assert not part.success and 0 < part.t[-1] <= err.t < t_end
    for name in ("pressure_drop", "delta", "phi"):
        assert np.all(np.isfinite(getattr(part, name)))
    assert 0 < part.phi[-1, -1] < 0.1  # the wall was closing when it stopped


def test_the_time_the_wall_closes_converges_in_both_methods():
    """At 1.001 q_max the closing time converges slowly (a singularity forms at the wall): the
    finite volumes at first order (measured 0.93 over 400, 800, 1600 cells: 5.104, 5.187,
    5.230), the engine to 5.243, 5.266 at 32, 64 nodes; both tend to 5.27."""
    problem = pm.FluidDriven(flux=1.001 * pm.max_values(KC).flux)
    times = []
    for n in (400, 800, 1600):
        with pytest.raises(pm.SolverError) as info:
            pm.solve(KC, problem, 60.0, [60.0], cells=n, **TIGHT)
        times.append(info.value.t)
    ref, order = richardson(times)
    assert 0.7 < order < 1.3
    with pytest.raises(pm.SolverError) as info:
        lagrangian(KC, problem, 60.0, [60.0], nodes=64, **TIGHT)
    assert info.value.t == pytest.approx(ref, rel=5e-3)
    assert abs(info.value.t - ref) < abs(times[-1] - ref)


def test_the_command_line_just_past_the_largest_steady_flux(capsys, tmp_path):
    """`poromech run --model nonlinear-kKC --flux 0.2455 --cells 20` (1.0009 q_max) once
    printed Delta p = -0.367879: to t = 1 it is the transient (no steady state, said so), and
    to t = 10 the wall closes, in one line, with the partial solution written."""
    argv = ["run", "--model", "nonlinear-kKC", "--flux", "0.2455", "--cells", "20"]
    assert cli.main([*argv, "--out", str(tmp_path / "a.nc")]) == 0
    out = " ".join(capsys.readouterr().out.split())
    engine = lagrangian(KC, pm.FluidDriven(flux=0.2455), 1.0, [1.0]).pressure_drop[-1]
    assert "This loading has no steady state" in out
    shown = float(out.split("Delta p = ")[1].split(" Pa")[0])
    assert shown == pytest.approx(engine, rel=5e-3)  # 20 cells: 0.34 %
    code = cli.main([*argv, "--t-end", "10", "--out", str(tmp_path / "b.nc")])
    err = capsys.readouterr().err
    assert code == 1 and len(err.strip().splitlines()) == 1
    assert "largest steady flux, Eq. E1" in err and (tmp_path / "b.partial.nc").exists()


# --- the largest pressure drop (Eq. E2) ---------------------------------------------------------


@pytest.mark.slow
def test_near_the_largest_pressure_drop_both_methods_converge():
    """0.99 dp_max (nonlinear-kKC): the wall porosity 0.0041, where the permeability nearly
    vanishes. The finite volumes converge at first order there (measured 0.99 over 400, 800,
    1600 cells; 7e-4 at the default 500); the engine's steady flux is exact at the nodes. During
    the transient, the finite volumes extrapolated with their measured order (still rising
    toward 1: the extrapolation is good to about 2e-5) against the engine."""
    problem = pm.FluidDriven(pressure_drop=0.99 * pm.max_values(KC).pressure_drop)
    exact = pm.steady_state(KC, problem)
    t_end = 25 * pm.relaxation_time(KC, problem)
    t = [0.5, t_end]
    runs = finite_volumes(KC, problem, t_end, t, (400, 800, 1600))
    late = [abs(r.flux[-1] / exact.flux - 1) for r in runs]
    orders = np.log2(np.array(late[:-1]) / np.array(late[1:]))
    assert np.all((orders > 0.8) & (orders < 1.3)), orders
    assert late[-1] < 5e-4
    engine = [lagrangian(KC, problem, t_end, t, nodes=n, **TIGHT) for n in (64, 96)]
    assert engine[1].flux[-1] == pytest.approx(exact.flux, rel=1e-9)
    assert engine[1].delta[-1] == pytest.approx(exact.delta, rel=2e-5)
    assert engine[0].delta[0] == pytest.approx(engine[1].delta[0], rel=1e-5)
    ref, order = richardson([r.delta[0] for r in runs])
    assert 0.8 < order < 1.3
    assert engine[1].delta[0] == pytest.approx(ref, rel=3e-5)


@pytest.mark.parametrize("method", ["finite-volume", "engine"])
@pytest.mark.parametrize("factor", [1.0, 1.001])
def test_at_the_largest_pressure_drop_the_run_is_refused(method, factor):
    dp_max = pm.max_values(KC).pressure_drop
    with pytest.raises(ValueError, match=r"largest pressure drop .* dp_max = 1\.38629 Pa.*E2"):
        pm.solve(KC, pm.FluidDriven(pressure_drop=factor * dp_max), 1.0, method=method)


@pytest.mark.parametrize("method", ["finite-volume", "engine"])
def test_a_pressure_drop_that_grows_past_its_limit_stops_there(method):
    dp_max = pm.max_values(KC).pressure_drop
    problem = pm.FluidDriven(pressure_drop=lambda t: dp_max * (0.5 + t))
    with pytest.raises(pm.SolverError) as info:
        pm.solve(KC, problem, 1.0, method=method)
    err = info.value
    assert err.kind == "load" and "largest pressure drop" in err.cause
    assert err.t == pytest.approx(0.5, rel=1e-8) and err.partial.t[-1] < 0.5


# --- the compressive limit: the porosity and the permeability vanish at the free edge ------------


@pytest.mark.slow
def test_consolidation_near_the_compressive_limit_converges_in_both_methods():
    """Kozeny-Carman at sigma'*/M = -1.38, phi0 = 0.5 (the pores close at -ln 4 = -1.3863;
    the edge porosity 0.0019, its diffusivity 1.7e-7 of the relaxed one). delta(2 T_pe) once
    grew with the cells, 6e-6 at 20 to 6e-4 at 2000, against 0.4165. The finite volumes
    converge at first order (the edge flux from the Kirchhoff potential; measured 1.0 over
    400, 800, 1600 cells), the engine to 0.416523, 0.416516 at 32 and 64 nodes."""
    m, problem = pm.model("nonlinear-kKC", phi0=0.5), pm.Consolidation(-1.38)
    runs = finite_volumes(m, problem, 2.0, [2.0], (400, 800, 1600))
    ref, order = richardson([r.delta[-1] for r in runs])
    assert 0.8 < order < 1.3
    engine = [lagrangian(m, problem, 2.0, [2.0], nodes=n, **TIGHT).delta[-1] for n in (32, 64)]
    assert engine[0] == pytest.approx(engine[1], rel=5e-5)
    assert engine[1] == pytest.approx(ref, rel=2e-5)
    coarse = pm.solve(m, problem, 2.0, [2.0], cells=20).delta[-1]
    assert coarse == pytest.approx(ref, rel=1e-2)  # 20 cells: 0.7 % (was 1e-5 of it)
    assert ref < pm.steady_state(m, problem).delta


@pytest.mark.parametrize("method", ["finite-volume", "engine"])
@pytest.mark.parametrize("load", [-math.log(4.0), -1.4])
def test_at_the_compressive_limit_the_run_is_refused(method, load):
    m = pm.model("nonlinear-kKC", phi0=0.5)
    with pytest.raises(ValueError, match=r"load = .* porosity out of \(0, 1\).* -1\.38629"):
        pm.solve(m, pm.Consolidation(load), 1.0, method=method)


@pytest.mark.parametrize("method", ["finite-volume", "engine"])
def test_a_compression_that_grows_past_the_limit_stops_there(method):
    m = pm.model("nonlinear-kKC", phi0=0.5)
    with pytest.raises(pm.SolverError) as info:
        pm.solve(m, pm.Consolidation(lambda t: -t), 2.0, method=method)
    err = info.value
    assert err.kind == "load" and "porosity" in err.cause
    assert err.t == pytest.approx(math.log(4.0), rel=1e-8)
    assert err.partial.t.size and err.partial.t[-1] < err.t


# --- the tensile limit: Hencky's stiffness vanishes at sigma' = M/e ------------------------------


@pytest.mark.slow
@pytest.mark.parametrize(
    "fraction, fv_order",
    [(0.99, (1.5, 2.2)), (1 - 2.0**-52, (0.8, 1.2))],  # the last: one float below M/e
)
def test_tension_up_to_the_limit_converges_in_both_methods(fraction, fv_order):
    """Hencky (constant k) under tension up to M/e: the edge diffusivity 0.010 of the relaxed
    one at 0.99 M/e, 1e-8 a float below M/e. The finite volumes converge at second order, then
    at first right at the limit (measured 1.9 and 0.96 over 400, 800, 1600 cells), the engine
    spectrally, then algebraically (-0.8083521, -0.8083471 at 64, 128 nodes)."""
    load = fraction * HENCKY_K0.max_stress
    assert load < HENCKY_K0.max_stress
    problem = pm.Consolidation(load)
    runs = finite_volumes(HENCKY_K0, problem, 1.0, [1.0], (400, 800, 1600))
    ref, order = richardson([r.delta[-1] for r in runs])
    assert fv_order[0] < order < fv_order[1]
    engine = [lagrangian(HENCKY_K0, problem, 1.0, [1.0], nodes=n, **TIGHT) for n in (32, 64)]
    assert engine[1].delta[-1] == pytest.approx(ref, rel=2e-5)
    assert engine[0].delta[-1] == pytest.approx(engine[1].delta[-1], rel=5e-5)
    assert engine[1].delta[-1] < -0.78  # stretched, not frozen at delta = 0


@pytest.mark.parametrize("method", ["finite-volume", "engine"])
def test_tension_exactly_at_the_limit_is_refused(method):
    """At M/e the stiffness vanishes at the free edge, which then never moves: once accepted
    with delta = 0 at all times; now a ValueError naming the tensile stress and the range."""
    with pytest.raises(ValueError) as info:
        pm.solve(HENCKY_K0, pm.Consolidation(1 / math.e), 1.0, method=method)
    message = str(info.value)
    assert "largest tensile stress 0.36787944117144233 Pa of Hencky" in message
    assert "valid range: effective stress < 0.36787944117144233 Pa" in message
    with pytest.raises(ValueError, match="exceeds the largest tensile stress"):
        pm.solve(HENCKY_K0, pm.Consolidation(0.37), 1.0, method=method)


@pytest.mark.parametrize("method", ["finite-volume", "engine"])
def test_a_tension_that_reaches_the_limit_stops_there(method):
    limit = HENCKY_K0.max_stress
    problem = pm.Consolidation(lambda t: min(0.2 + t, limit))
    with pytest.raises(pm.SolverError) as info:
        pm.solve(HENCKY_K0, problem, 1.0, method=method)
    err = info.value
    assert err.kind == "load" and "largest tensile stress" in err.cause
    assert err.t == pytest.approx(limit - 0.2, rel=1e-8)
    assert err.partial.t[-1] < err.t and np.all(err.partial.delta[1:] < 0)


# --- tolerances and values that are not numbers ------------------------------------------------


@pytest.mark.parametrize("method", ["finite-volume", "engine"])
def test_tolerances_past_the_range_are_refused_and_the_loosest_keeps_the_sign(method):
    """rtol >= 1 once gave delta of the wrong sign: refused; rtol = 0.1, the loosest accepted,
    still gives the compression within a few per cent of a tight run."""
    problem = pm.Consolidation(-0.2)
    for rtol in (0.5, 1.0, 2.0):
        with pytest.raises(ValueError, match=r"rtol must lie in \[1e-13, 0.1\]"):
            pm.solve(HENCKY_K0, problem, 1.0, rtol=rtol, method=method)
    loose = pm.solve(HENCKY_K0, problem, 1.0, [1.0], rtol=0.1, method=method).delta[-1]
    tight = lagrangian(HENCKY_K0, problem, 1.0, [1.0], **TIGHT).delta[-1]
    assert 0 < loose == pytest.approx(tight, rel=0.05)


def test_the_maximum_values_of_a_law_that_gives_nan_name_the_law():
    """A user law returning NaN at small porosity once gave NaN limits."""

    class NanBelow:
        def k(self, phi, material):
            phi = np.asarray(phi, dtype=float)
            return np.where(phi < 0.2, np.nan, material.k0 * (0 * phi + 1))

        def dk(self, phi, material):
            return 0 * np.asarray(phi, dtype=float)

    m = pm.Model(pm.Material(), pm.Hencky(), NanBelow())
    with pytest.raises(ValueError, match=r"k = nan m\^2 from the permeability law .*NanBelow"):
        pm.max_values(m)

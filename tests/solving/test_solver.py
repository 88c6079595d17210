"""Moving-boundary dynamics: verification against exact solutions and limits."""

import numpy as np
import pytest
import xarray as xr

import poromech as pm
from poromech.finite_volume import Boundary, FiniteVolume, Grid

LINEAR = pm.model("linear", phi0=0.5)

PAPER_TIMES = np.array([0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0])
PROBLEMS = {
    "consolidation": pm.Consolidation(-0.5),
    "pressure": pm.FluidDriven(pressure_drop=0.5),
    "flux": pm.FluidDriven(flux=0.2),
}


@pytest.mark.parametrize("name", ["linear", "nonlinear-k0", "nonlinear-kKC", "intermediate-kKC"])
@pytest.mark.parametrize("flux", [None, 0.3])
def test_jacobian_matches_finite_differences(name, flux):
    rng = np.random.default_rng(1)
    fv = FiniteVolume(pm.model(name), Grid(12, 3.0, 0.05))
    t = 0.01
    y = fv.pack(t, 0.5 + 0.05 * rng.standard_normal(12), 0.05)
    bc = Boundary(0.45, None, flux) if flux is not None else Boundary(0.45, 0.3, None)
    J = fv.jacobian(t, y, bc).toarray()
    fd = np.empty_like(J)
    for j in range(y.size):
        e = np.zeros_like(y)
        e[j] = 1e-7 * max(1e-3, abs(y[j]))
        fd[:, j] = (fv.rhs(t, y + e, bc) - fv.rhs(t, y - e, bc)) / (2 * e[j])
    assert np.max(np.abs(J - fd)) < 1e-7 * np.max(np.abs(fd))


@pytest.mark.parametrize("kind", list(PROBLEMS))
def test_linear_model_matches_analytic_series_to_discretisation_error(kind):
    problem = PROBLEMS[kind]
    exact = pm.linear_solution(LINEAR, problem, PAPER_TIMES, [0.0, 1.0]).delta
    errors = []
    for cells in (100, 200):
        sol = pm.solve(
            pm.model("linear"), problem, 1.0, PAPER_TIMES, cells=cells, rtol=1e-9, atol=1e-11
        )
        errors.append(np.max(np.abs(sol.delta / exact - 1)))
    assert errors[1] < 2e-3
    assert errors[1] < errors[0] / 3  # the error is the grid's: it falls like N^-2
    # the profile too, at the cell centres
    sol = pm.solve(pm.model("linear"), problem, 0.1, [0.1], cells=200, rtol=1e-9, atol=1e-11)
    ref = pm.linear_solution(LINEAR, problem, [0.1], sol.X[0, 1:-1])
    assert np.max(np.abs(sol.phi[0, 1:-1] - ref.phi[0])) < 1e-4


def test_defaults_reach_1e4_in_delta_from_t_0001():
    for kind, problem in PROBLEMS.items():
        exact = pm.linear_solution(LINEAR, problem, PAPER_TIMES, [0.0, 1.0]).delta
        sol = pm.solve(pm.model("linear"), problem, 1.0, PAPER_TIMES)
        assert np.max(np.abs(sol.delta / exact - 1)) < 1e-4, kind


@pytest.mark.slow
@pytest.mark.parametrize("name", ["nonlinear-k0", "nonlinear-kKC"])
@pytest.mark.parametrize("kind", ["consolidation", "pressure"])
def test_defaults_reach_1e4_against_converged_reference(name, kind):
    m = pm.model(name)
    problem = PROBLEMS[kind]
    coarse = pm.solve(m, problem, 1.0, PAPER_TIMES, cells=800, rtol=1e-10, atol=1e-12).delta
    fine = pm.solve(m, problem, 1.0, PAPER_TIMES, cells=1600, rtol=1e-10, atol=1e-12).delta
    ref = (4 * fine - coarse) / 3  # second order: Richardson extrapolation
    sol = pm.solve(m, problem, 1.0, PAPER_TIMES)
    assert np.max(np.abs(sol.delta / ref - 1)) < 1e-4


@pytest.mark.parametrize(
    "name", ["linear", "nonlinear-k0", "nonlinear-kKC", "intermediate-k0", "intermediate-kKC"]
)
@pytest.mark.parametrize("kind", list(PROBLEMS))
def test_every_model_tends_to_its_exact_steady_state(name, kind):
    m, problem = pm.model(name), PROBLEMS[kind]
    t_end = 25 * pm.relaxation_time(m, problem)
    sol = pm.solve(m, problem, t_end, [t_end], cells=200, rtol=1e-9, atol=1e-11)
    exact = pm.steady_state(m, problem)
    assert sol.delta[-1] == pytest.approx(exact.delta, rel=2e-4)
    assert sol.flux[-1] == pytest.approx(exact.flux, rel=2e-4, abs=1e-6)
    assert sol.pressure_drop[-1] == pytest.approx(exact.pressure_drop, rel=2e-4, abs=1e-8)
    assert np.max(np.abs(sol.v_s[-1])) < 1e-5


@pytest.mark.parametrize("name", ["nonlinear-k0", "nonlinear-kKC", "intermediate-kKC"])
@pytest.mark.parametrize("kind", list(PROBLEMS))
def test_solid_volume_is_conserved_to_round_off(name, kind):
    sol = pm.solve(pm.model(name), PROBLEMS[kind], 1.0, cells=100)
    assert sol.t.size > 20
    assert np.max(np.abs(sol.solid_volume() - 0.5)) < 1e-13
    # the displacement closes: u_s(delta) = delta (Eq. 34)
    assert np.max(np.abs(sol.u_s[:, 0] - sol.delta)) < 1e-13


@pytest.mark.parametrize("name", ["nonlinear-k0", "nonlinear-kKC"])
def test_spatial_convergence_is_second_order(name):
    m, problem = pm.model(name), PROBLEMS["pressure"]
    times = [0.01, 0.1]
    d = [
        pm.solve(m, problem, 0.1, times, cells=n, rtol=1e-11, atol=1e-13).delta
        for n in (50, 100, 200)
    ]
    order = np.log2(np.abs(d[0] - d[1]) / np.abs(d[1] - d[2]))
    assert np.all(order > 1.8) and np.all(order < 2.4), order


def test_time_error_follows_the_tolerance():
    m, problem = pm.model("nonlinear-kKC"), PROBLEMS["consolidation"]
    ref = pm.solve(m, problem, 1.0, PAPER_TIMES, cells=100, rtol=1e-12, atol=1e-14).delta
    errors = []
    for rtol in (1e-4, 1e-6, 1e-8):
        sol = pm.solve(m, problem, 1.0, PAPER_TIMES, cells=100, rtol=rtol, atol=rtol * 1e-2)
        errors.append(np.max(np.abs(sol.delta / ref - 1)))
        assert errors[-1] < 50 * rtol
    assert errors[0] > errors[1] > errors[2]


def test_paper_relaxation_rates():
    def tau(name, problem):
        return pm.relaxation_time(pm.model(name), problem)

    c = PROBLEMS["consolidation"]
    lin = tau("linear", c)
    assert lin == pytest.approx(1 / np.pi**2, rel=1e-6)
    assert 3.5 < lin / tau("nonlinear-k0", c) < 4.5  # "about 4 times faster"
    assert lin / tau("nonlinear-kKC", c) < 0.5  # "less than half the rate"
    f = PROBLEMS["pressure"]
    assert tau("linear", f) == pytest.approx(1 / np.pi**2, rel=1e-6)
    assert lin / tau("nonlinear-k0", f) > 2.0  # "more than twice the rate"
    assert 0.75 < lin / tau("nonlinear-kKC", f) < 0.85  # "about 80% of the rate"
    assert tau("linear", PROBLEMS["flux"]) == pytest.approx(4 / np.pi**2, rel=1e-6)


@pytest.mark.parametrize("name", ["linear", "nonlinear-k0", "nonlinear-kKC"])
@pytest.mark.parametrize("kind", ["consolidation", "pressure", "flux"])
def test_fit_and_eigenvalue_time_scales_agree(name, kind):
    m, problem = pm.model(name), PROBLEMS[kind]
    eig = pm.relaxation_time(m, problem)
    fit = pm.relaxation_time(m, problem, method="fit")
    assert fit == pytest.approx(eig, rel=1e-3)


def test_imposed_flux_and_pressure_drop_reach_the_same_steady_state():
    m = pm.model("nonlinear-kKC")
    q = pm.steady_state(m, PROBLEMS["pressure"]).flux
    a = pm.solve(m, PROBLEMS["pressure"], 6.0, [6.0], cells=200)
    b = pm.solve(m, pm.FluidDriven(flux=q), 8.0, [8.0], cells=200)
    assert b.delta[-1] == pytest.approx(a.delta[-1], rel=1e-5)
    assert b.pressure_drop[-1] == pytest.approx(0.5, rel=1e-4)
    assert a.flux[-1] == pytest.approx(q, rel=1e-4)


def test_ramped_load_ends_where_the_step_load_does():
    m = pm.model("nonlinear-kKC")
    ramp = pm.Consolidation(lambda t: -0.5 * min(t / 0.2, 1.0))
    a = pm.solve(m, PROBLEMS["consolidation"], 6.0, [6.0], cells=100)
    b = pm.solve(m, ramp, 6.0, [6.0], cells=100)
    assert b.delta[-1] == pytest.approx(a.delta[-1], rel=1e-6)


def test_loading_then_unloading_returns_to_the_relaxed_state():
    m = pm.model("nonlinear-kKC")
    cycle = pm.Consolidation(lambda t: -0.4 * np.sin(np.pi * t / 0.5) ** 2 if t < 0.5 else 0.0)
    sol = pm.solve(m, cycle, 8.0, [0.25, 8.0], cells=100)
    assert sol.delta[0] > 0.01
    assert abs(sol.delta[-1]) < 1e-6
    assert np.max(np.abs(sol.phi[-1] - 0.5)) < 1e-6


def test_restart_from_a_previous_state():
    m, problem = pm.model("nonlinear-k0"), PROBLEMS["pressure"]
    whole = pm.solve(m, problem, 0.2, [0.2], cells=100, rtol=1e-9, atol=1e-11)
    first = pm.solve(m, problem, 0.1, [0.1], cells=100, rtol=1e-9, atol=1e-11)
    second = pm.solve(
        m, problem, 0.1, [0.1], cells=100, rtol=1e-9, atol=1e-11, initial=first.final_state
    )
    assert second.delta[-1] == pytest.approx(whole.delta[-1], rel=1e-4)
    assert np.max(np.abs(second.solid_volume() - 0.5)) < 1e-12


def test_porosity_leaving_the_unit_interval_raises_with_the_partial_solution():
    m = pm.model("nonlinear-kKC")
    q = 1.5 * pm.max_values(m).flux
    with pytest.raises(pm.SolverError) as info:
        pm.solve(m, pm.FluidDriven(flux=q), 5.0, cells=60)
    err = info.value
    assert "porosity" in str(err) and err.t > 0 and err.kind == "porosity"
    assert not err.partial.success and err.partial.t.size > 0
    assert err.partial.t[-1] <= err.t
    # the crossing is located inside the step: just before it the wall porosity is positive
    dense = pm.solve(m, pm.FluidDriven(flux=q), err.t * (1 - 1e-6), cells=60)
    assert dense.success and dense.phi[-1, 1:-1].min() > 0


def test_time_dependent_load_past_the_limit_raises_with_the_time():
    m = pm.model("nonlinear-k0")  # Hencky carries at most M/e ~ 0.368 in tension
    with pytest.raises(pm.SolverError) as info:
        pm.solve(m, pm.Consolidation(lambda t: 0.2 + t), 1.0, cells=60)
    err = info.value
    assert err.kind == "load" and "M/e" in str(err)
    assert err.t == pytest.approx(1 / np.e - 0.2, rel=1e-8)  # located where the load passes M/e
    assert err.partial.t.size > 0 and np.all(err.partial.load <= 1 / np.e)


def test_an_exception_from_a_law_is_classified_and_chained():
    """A bug in a law is not relabelled as a load past its limits (regression)."""

    class Buggy:
        def k(self, phi, material):
            if np.any(np.asarray(phi) < 0.49):
                raise ValueError("a bug in the law")
            return 1.0 + 0 * np.asarray(phi)

        def dk(self, phi, material):
            return 0 * np.asarray(phi)

    m = pm.Model(pm.Material(), pm.Hencky(), Buggy())
    with pytest.raises(pm.SolverError) as info:
        pm.solve(m, pm.Consolidation(lambda t: -t), 1.0, cells=20)
    err = info.value
    assert err.kind == "model" and "ValueError: a bug in the law" in err.cause
    assert isinstance(err.__cause__, ValueError) and "limits" not in err.cause


def test_failed_time_integration_raises_with_the_partial_solution():
    class Breaks:
        """A permeability that is undefined below phi = 0.45."""

        def k(self, phi, material):
            phi = np.asarray(phi, dtype=float)
            return np.where(phi > 0.45, 1.0, np.nan)

        def dk(self, phi, material):
            return np.zeros_like(np.asarray(phi, dtype=float))

    m = pm.Model(pm.Material(), pm.Hencky(), Breaks())
    with np.errstate(invalid="ignore"):
        with pytest.raises(pm.SolverError) as info:
            pm.solve(m, pm.Consolidation(lambda t: -0.3 * min(t / 0.1, 1.0)), 1.0, cells=40)
    assert info.value.partial is not None and not info.value.partial.success
    assert info.value.kind in ("integration", "porosity", "model")


def test_a_law_not_finite_where_the_wall_s_porosity_is_sought_is_named():
    class Breaks:
        """A permeability that is undefined below phi = 0.3."""

        def k(self, phi, material):
            phi = np.asarray(phi, dtype=float)
            return np.where(phi > 0.3, (phi / 0.5) ** 2, np.nan)

        def dk(self, phi, material):
            phi = np.asarray(phi, dtype=float)
            return np.where(phi > 0.3, 2 * phi / 0.25, np.nan)

    m = pm.Model(pm.Material(), pm.Hencky(), Breaks())
    with pytest.raises(pm.SolverError) as info:
        pm.solve(m, pm.FluidDriven(flux=0.1), 1.0, cells=40)
    err = info.value
    assert err.kind == "model" and "permeability law" in err.cause and "not finite" in err.cause
    assert "largest steady flux" not in err.cause and err.partial is not None


def test_loads_past_the_limits_fail_before_any_work():
    with pytest.raises(ValueError, match="load"):
        pm.solve(pm.model("nonlinear-k0"), pm.Consolidation(0.5), 1.0)
    with pytest.raises(ValueError, match="pressure_drop"):
        pm.solve(pm.model("nonlinear-kKC"), pm.FluidDriven(pressure_drop=5.0), 1.0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"t_end": 0.0}, "t_end"),
        ({"t_end": np.nan}, "t_end"),
        ({"t_end": 1.0, "t_eval": [0.5, 0.2]}, "t_eval"),
        ({"t_end": 1.0, "t_eval": [0.5, 2.0]}, "t_eval"),
        ({"t_end": 1.0, "cells": 2}, "cells"),
        ({"t_end": 1.0, "rtol": -1.0}, "rtol"),
    ],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pm.solve(pm.model("linear"), PROBLEMS["consolidation"], **kwargs)


def test_netcdf_round_trip_is_exact(tmp_path):
    sol = pm.solve(pm.model("nonlinear-kKC"), PROBLEMS["flux"], 0.1, [0.0, 0.01, 0.1], cells=40)
    path = tmp_path / "run.nc"
    sol.to_netcdf(path)
    back = pm.read_netcdf(path)
    assert isinstance(back, pm.Solution) and back == sol
    assert back.model == sol.model and back.problem == sol.problem
    xr.testing.assert_identical(back.to_xarray(), sol.to_xarray())
    ds = sol.to_xarray()
    assert ds.attrs["model"] == "nonlinear-kKC" and ds["phi"].attrs["units"] == "1"
    # equality sees a changed value
    other = pm.solve(pm.model("nonlinear-kKC"), PROBLEMS["flux"], 0.1, [0.0, 0.01, 0.1], cells=41)
    assert back != other


def test_linear_run_ends_at_its_steady_fields_on_the_lagrangian_coordinate():
    """Regression: the linear model's run and steady state share X in [0, L], x = X + u_s."""
    m, problem = pm.model("linear"), pm.Consolidation(-0.5)
    t_end = 25 * pm.relaxation_time(m, problem)
    sol = pm.solve(m, problem, t_end, [t_end], cells=100, rtol=1e-10, atol=1e-12)
    assert sol.X[-1, 0] == 0.0 and sol.X[-1, -1] == 1.0
    steady = pm.steady_state(m, problem, points=sol.X[-1])
    for name in ("x", "X", "phi", "u_s", "sigma_xx", "p"):
        np.testing.assert_allclose(
            getattr(sol, name)[-1], getattr(steady.fields, name), atol=1e-6, err_msg=name
        )
    assert sol.x[-1, 0] == pytest.approx(steady.delta, rel=1e-6)  # the free edge moved to delta*
    # the fields reconstructed by the series agree with the run's too
    series = pm.linear_solution(m, problem, [t_end], sol.X[-1])
    np.testing.assert_allclose(series.x[-1], sol.x[-1], atol=1e-6)


def test_residual_evaluations_stay_capped():
    """A slow regression shows as more work: caps on the evaluations of typical runs."""
    # measured here: 807, 1001 and 510 evaluations, 14-17 Jacobians; the caps leave ~25 %
    for name, problem, cap in (
        ("nonlinear-kKC", PROBLEMS["consolidation"], 1000),
        ("nonlinear-k0", PROBLEMS["pressure"], 1250),
        ("linear", PROBLEMS["flux"], 650),
    ):
        sol = pm.solve(pm.model(name), problem, 1.0, PAPER_TIMES, cells=100)
        assert sol.nfev < cap and sol.njev < 25, (name, sol.nfev, sol.njev)


def test_fields_are_consistent():
    m = pm.model("nonlinear-kKC")
    sol = pm.solve(m, PROBLEMS["pressure"], 0.05, [0.05], cells=100)
    np.testing.assert_allclose(sol.X, sol.x - sol.u_s)
    np.testing.assert_allclose(sol.J, m.J_of_phi(sol.phi))
    assert sol.p[0, -1] == 0.0 and sol.p[0, 0] == pytest.approx(0.5)
    # total flux q = phi v_f + (1 - phi) v_s is uniform (Eq. 31)
    q = sol.phi * sol.v_f + (1 - sol.phi) * sol.v_s
    np.testing.assert_allclose(q, np.broadcast_to(sol.flux[:, None], q.shape), atol=1e-12)
    assert sol.v_s[0, -1] == pytest.approx(0.0, abs=1e-12)  # the wall does not move


def test_user_defined_laws_work_in_the_dynamics():
    from user_laws import ExponentialPermeability  # a law poromech does not ship

    m = pm.Model(pm.Material(), pm.laws.NeoHookean(), ExponentialPermeability(3.0))
    problem = pm.FluidDriven(pressure_drop=0.4)
    t_end = 25 * pm.relaxation_time(m, problem)
    sol = pm.solve(m, problem, t_end, [t_end], cells=200, rtol=1e-9, atol=1e-11)
    exact = pm.steady_state(m, problem)
    assert sol.delta[-1] == pytest.approx(exact.delta, rel=2e-4)
    assert sol.flux[-1] == pytest.approx(exact.flux, rel=2e-4)
    assert np.max(np.abs(sol.solid_volume() - 0.5)) < 1e-13


def test_times_with_units():
    gel = pm.Material(M="10 kPa", k0="1e-12 m^2", mu="1 mPa s", L="5 mm")
    m = pm.model("nonlinear-k0", material=gel)
    a = pm.solve(m, pm.Consolidation("-5 kPa"), "5 s", ["1 s", "5 s"], cells=50)
    b = pm.solve(m, pm.Consolidation(-5e3), 5.0, [1.0, 5.0], cells=50)
    np.testing.assert_array_equal(a.delta, b.delta)
    with pytest.raises(ValueError, match="t_end"):
        pm.solve(m, pm.Consolidation(-5e3), "5 m")


def test_a_load_that_jumps_mid_run():
    m = pm.model("nonlinear-k0")
    jump = pm.Consolidation(lambda t: -0.3 if t < 0.5 else 0.1)
    sol = pm.solve(m, jump, 2.0, [0.5, 2.0], cells=100)
    before = pm.steady_state(m, pm.Consolidation(-0.3)).delta
    after = pm.steady_state(m, pm.Consolidation(0.1)).delta
    assert sol.delta[0] == pytest.approx(before, rel=2e-3)
    assert sol.delta[1] == pytest.approx(after, rel=2e-3)
    assert np.max(np.abs(sol.solid_volume() - 0.5)) < 1e-13


@pytest.mark.slow
@pytest.mark.parametrize(
    "kw",
    [dict(cells=60, rtol=1e-9, atol=1e-11), dict(method="engine", rtol=1e-9, atol=1e-11)],
    ids=["finite-volume", "engine"],
)
def test_the_located_failure_time_agrees_with_bisection_on_runs(kw):
    """Where the wall porosity reaches 0 under a flux above q_max: event location on the
    dense output against a bisection on t_end of whole runs, each failing or not."""
    m = pm.model("nonlinear-kKC")
    problem = pm.FluidDriven(flux=1.5 * pm.max_values(m).flux)
    with pytest.raises(pm.SolverError) as info:
        pm.solve(m, problem, 5.0, **kw)
    located = info.value.t

    def fails(t_end):
        try:
            pm.solve(m, problem, t_end, [t_end], **kw)
        except pm.SolverError:
            return True
        return False

    lo, hi = 0.5 * located, 2.0 * located
    assert fails(hi) and not fails(lo)
    while hi - lo > 1e-6 * located:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if fails(mid) else (mid, hi)
    assert located == pytest.approx(0.5 * (lo + hi), rel=1e-5)


def test_a_load_function_returning_nothing_fails_clearly_with_the_partial_solution():
    def load(t):
        return -0.1 if t < 0.05 else None

    with pytest.raises(ValueError, match=r"load\(t\) must return a finite number, got None"):
        pm.solve(pm.model("linear"), pm.Consolidation(lambda t: None), 1.0, cells=20)
    with pytest.raises(pm.SolverError) as info:
        pm.solve(pm.model("linear"), pm.Consolidation(load), 0.2, cells=20)
    err = info.value
    assert err.kind == "model" and "must return a finite number, got None" in err.cause
    assert err.partial.t.size > 0 and 0.04 < err.t <= 0.06


def test_a_load_exactly_at_the_tensile_limit_is_refused_not_frozen():
    """At sigma'*/M = 1/e Hencky's stiffness vanishes at the edge: no flow, delta = 0 forever."""
    m = pm.model("nonlinear-k0")
    with pytest.raises(ValueError, match="diffusivity .* vanishes"):
        pm.solve(m, pm.Consolidation(1 / np.e), 1.0, cells=40)
    near = pm.solve(m, pm.Consolidation(0.99 / np.e), 1.0, [1.0], cells=40)
    assert near.delta[-1] < -0.1  # just inside the limit the sample stretches


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"t_eval": []}, "at least one output time"),
        ({"rtol": 1.0}, r"rtol must lie in \[1e-13, 0.1\]"),
        ({"rtol": 1e-16}, r"rtol must lie in"),
    ],
)
def test_arguments_that_once_failed_deep_inside(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pm.solve(pm.model("nonlinear-k0"), PROBLEMS["consolidation"], 1.0, **kwargs)


def test_an_initial_state_from_another_material_is_refused():
    m, problem = pm.model("nonlinear-kKC"), PROBLEMS["consolidation"]
    state = pm.solve(m, problem, 0.1, [0.1], cells=40).final_state
    other = pm.model("nonlinear-kKC", material=pm.Material(L=2.0))
    with pytest.raises(ValueError, match=r"solid volume .* another material"):
        pm.solve(other, problem, 0.1, [0.1], cells=40, initial=state)


def test_ctrl_c_keeps_what_was_computed(monkeypatch):
    from poromech.finite_volume import FiniteVolume

    real = FiniteVolume.rhs

    def interrupt_late(self, t, y, bc):  # Ctrl-C once the run is past t = 0.05
        if t > 0.05:
            raise KeyboardInterrupt
        return real(self, t, y, bc)

    monkeypatch.setattr(FiniteVolume, "rhs", interrupt_late)
    with pytest.raises(KeyboardInterrupt) as info:
        pm.solve(pm.model("nonlinear-k0"), PROBLEMS["consolidation"], 1.0, PAPER_TIMES, cells=40)
    partial = info.value.partial
    assert not partial.success and partial.t.size > 0 and partial.t[-1] < 1.0
    assert any("solve interrupted at t = " in n for n in info.value.__notes__)


@pytest.mark.parametrize("name", ["nonlinear-kKC", "linear"])
def test_near_the_largest_steady_flux_the_answer_converges_and_past_it_the_wall_closes(name):
    """Regressions: at 0.99 q_max the wall porosity was found on Hencky's tensile branch
    (Delta p = -0.368 against 0.866, reported as success); just above q_max the run
    succeeded (or gave Delta p = nan for the linear model) instead of clogging."""
    m = pm.model(name)
    q_max = pm.max_values(m).flux
    exact = pm.steady_state(m, pm.FluidDriven(flux=0.99 * q_max)).pressure_drop
    t_end = 25 * pm.relaxation_time(m, pm.FluidDriven(flux=0.99 * q_max))
    errors = []
    for cells in (100, 400):
        sol = pm.solve(m, pm.FluidDriven(flux=0.99 * q_max), t_end, [t_end], cells=cells)
        assert np.isfinite(sol.pressure_drop[-1]) and 0 < sol.phi[-1, -1] < m.phi0
        errors.append(abs(sol.pressure_drop[-1] / exact - 1))
    assert errors[1] < 1e-3  # and converging in the cells, unless exact already (linear)
    assert errors[0] < 1e-6 or errors[1] < errors[0] / 4
    with pytest.raises(pm.SolverError) as info:
        pm.solve(m, pm.FluidDriven(flux=1.001 * q_max), 3 * t_end, cells=100)
    assert info.value.kind == "porosity" and "closed" in info.value.cause
    assert np.all(np.isfinite(info.value.partial.pressure_drop))


@pytest.mark.slow
def test_consolidation_near_the_compressive_limit_converges():
    """Regression: Kozeny-Carman at sigma'*/M = -1.38 (phi0 = 0.5), where the edge porosity is
    near zero and D vanishes there: delta(2 T_pe) once grew with the cells from 6e-6 to 6e-4.
    Against Richardson on 400 and 800 cells the error falls with the cells, at first order
    at these resolutions (measured here: 2.9e-3, 1.4e-3, 6.7e-4 at 50, 100, 200 cells)."""
    m, problem = pm.model("nonlinear-kKC", phi0=0.5), pm.Consolidation(-1.38)
    kw = dict(rtol=1e-9, atol=1e-11)
    fine = [pm.solve(m, problem, 2.0, [2.0], cells=n, **kw).delta[-1] for n in (400, 800)]
    ref = (4 * fine[1] - fine[0]) / 3
    assert 0.4 < ref < pm.steady_state(m, problem).delta  # on its way to delta* = 0.499
    errors = [
        abs(pm.solve(m, problem, 2.0, [2.0], cells=n, **kw).delta[-1] / ref - 1) for n in (100, 200)
    ]
    assert errors[1] < 1e-3 and errors[1] < errors[0] / 1.8


def test_too_many_output_times_are_refused_before_anything_is_allocated():
    from poromech.solver import MAX_OUTPUT_TIMES

    t = np.linspace(0.0, 1.0, MAX_OUTPUT_TIMES + 1)
    with pytest.raises(ValueError, match=f"at most {MAX_OUTPUT_TIMES} are recorded"):
        pm.solve(pm.model("linear"), PROBLEMS["consolidation"], 1.0, t)

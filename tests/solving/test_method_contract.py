"""The contract every method of solve implements (poromech.solving.contract), checked once
for each entry of the one table of methods (poromech.solver.METHODS)."""

import dataclasses

import numpy as np
import pytest

import poromech as pm
from poromech import solver
from poromech.solving import options
from poromech.solving.contract import Method

NAMES = sorted(solver.METHODS)
T_EVAL = [0.0, 0.01, 0.1, 1.0]


def test_the_table_holds_every_method_by_its_name():
    assert set(solver.METHODS) == set(options.METHODS)
    for name, method in solver.METHODS.items():
        assert isinstance(method, Method) and method.name == name
    assert options.DEFAULT_METHOD in solver.METHODS


@pytest.fixture(scope="module")
def runs():
    m = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.Consolidation(-0.4)
    return m, problem, {name: pm.solve(m, problem, 1.0, T_EVAL, method=name) for name in NAMES}


@pytest.mark.parametrize("name", NAMES)
def test_a_run_names_its_method_and_keeps_it_through_netcdf(runs, name, tmp_path):
    _, _, by_name = runs
    run = by_name[name]
    assert run.success and run.method == name
    run.to_netcdf(tmp_path / "run.nc")
    back = pm.read_netcdf(tmp_path / "run.nc")
    assert back == run and back.method == name
    assert back.to_xarray().attrs["method"] == name


@pytest.mark.parametrize("name", NAMES)
def test_a_method_owns_its_solutions_and_gives_their_state_and_solid(runs, name):
    m, problem, by_name = runs
    method = solver.METHODS[name]
    run = by_name[name]
    unnamed = dataclasses.replace(run, method="")  # as read from an older file
    assert method.owns(unnamed)
    others = [dataclasses.replace(by_name[o], method="") for o in NAMES if o != name]
    assert not any(method.owns(other) for other in others)
    np.testing.assert_allclose(run.solid_volume(), (1 - m.phi0) * m.material.L, rtol=1e-9)
    np.testing.assert_array_equal(unnamed.solid_volume(), run.solid_volume())
    state = run.final_state
    assert isinstance(state, pm.State) and state.delta == run.delta[-1]
    np.testing.assert_array_equal(unnamed.final_state.phi, state.phi)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("restart", NAMES)
def test_a_state_of_either_method_starts_either(runs, name, restart):
    m, problem, by_name = runs
    state = by_name[name].final_state
    on = pm.solve(m, problem, 0.5, [0.0, 0.5], initial=state, method=restart, rtol=1e-6)
    assert on.method == restart
    assert on.delta[0] == pytest.approx(state.delta, abs=1e-6)  # (the state, to rtol)
    steady = pm.steady_state(m, problem).delta
    assert abs(on.delta[-1] - steady) < abs(state.delta - steady)  # it goes on relaxing


@pytest.mark.parametrize("name", NAMES)
def test_a_failure_is_located_and_keeps_what_was_computed(name):
    m = pm.model("nonlinear-kKC")
    problem = pm.FluidDriven(flux=1.5 * pm.max_values(m).flux)  # the wall's pores close
    with pytest.raises(pm.SolverError) as info:
        pm.solve(m, problem, 5.0, [0.1, 0.2, 0.3, 1.0, 5.0], method=name)
    error = info.value
    assert error.kind == "porosity" and 0.3 < error.t < 1.0
    assert error.partial.method == name and not error.partial.success
    assert list(error.partial.t) == [0.1, 0.2, 0.3]


@pytest.mark.parametrize("name", NAMES)
def test_the_same_call_twice_gives_the_same_bits(name):
    m, problem = pm.model("intermediate-kKC", phi0=0.4), pm.FluidDriven(pressure_drop=0.3)
    first, again = (pm.solve(m, problem, 1.0, T_EVAL, method=name) for _ in range(2))
    assert first == again

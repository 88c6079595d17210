"""The engine's per-process caches (engine/memo.py) and the batched similarity profiles:
the same objects for the same inputs, and the same numbers to the last bit as unbatched."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm
from poromech.engine import memo, start
from poromech.engine.chebyshev import Chebyshev
from poromech.engine.collocation import Collocation
from poromech.engine.formulation import Lagrangian
from poromech.engine.start import Start

T_EVAL = np.array([0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0])


def test_the_caches_give_one_object_for_equal_inputs():
    m = pm.model("nonlinear-kKC", phi0=0.5)
    f = memo.formulation(m)
    assert f is memo.formulation(pm.model("nonlinear-kKC", phi0=0.5)) and f == Lagrangian(m)
    col = memo.collocation(f, 24, "values")
    assert col is memo.collocation(f, np.int64(24), "values")
    assert col is not memo.collocation(f, 24, "wall flux")
    fresh = Collocation(f, 24, "values")
    for name in ("K", "Kc", "W", "Wc", "P", "R", "Q"):
        np.testing.assert_array_equal(getattr(col, name), getattr(fresh, name))
    p = pm.Consolidation(-0.5)
    assert memo.initial_edges(f, p) is memo.initial_edges(f, pm.Consolidation(-0.5))
    assert memo.initial_edges(f, p) == f.edges(p, 0.0)


def test_the_caches_check_their_inputs_as_the_uncached_objects_do():
    f = memo.formulation(pm.model("linear"))
    for bad in (24.0, True, 1):
        with pytest.raises(ValueError, match="Chebyshev intervals"):
            memo.collocation(f, bad, "values")
    with pytest.raises(ValueError, match="load"):  # past the limits, every time
        memo.initial_edges(f, pm.Consolidation(-2.0))
    with pytest.raises(ValueError, match="load"):
        memo.initial_edges(f, pm.Consolidation(-2.0))
    # loads equal as numbers but not as written keep their own boundary data
    plus = memo.initial_edges(f, pm.FluidDriven(flux=0.0))
    minus = memo.initial_edges(f, pm.FluidDriven(flux=-0.0))
    assert np.copysign(1.0, plus.flux) == 1.0 and np.copysign(1.0, minus.flux) == -1.0


def test_a_model_that_cannot_be_hashed_is_solved_uncached():
    m = pm.model("linear")
    f = Lagrangian(m)

    class Unhashable(Lagrangian):
        __hash__ = None

    g = Unhashable(m)
    assert memo.collocation(g, 16, "values") is not memo.collocation(g, 16, "values")
    assert memo.initial_edges(g, pm.Consolidation(-0.3)) == f.edges(pm.Consolidation(-0.3), 0.0)


def test_repeated_solves_are_identical_to_a_solve_with_the_caches_cleared():
    m = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.FluidDriven(pressure_drop=0.3)
    opts = dict(method="engine", rtol=3e-5, atol=3e-7, nodes=24)
    first = pm.solve(m, problem, 1.0, T_EVAL, **opts)
    again = pm.solve(m, problem, 1.0, T_EVAL, **opts)
    for cache in (memo._formulation, memo._initial_edges, memo._collocation):
        cache.cache_clear()
    start.clear_layers()
    cleared = pm.solve(m, problem, 1.0, T_EVAL, **opts)
    for name in ("t", *first.profile_names, *first.series_names):
        np.testing.assert_array_equal(getattr(again, name), getattr(first, name))
        np.testing.assert_array_equal(getattr(cleared, name), getattr(first, name))


def test_a_runs_layers_do_not_depend_on_what_ran_before():
    """An expert run's layers are made to its rtol, a run to a tolerance's to the tightest:
    each is cached under its own tolerance, so a run gives the same bits whether or not the
    other ran first."""
    m = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.Consolidation(load=-0.5)  # (its layer differs at 1e-8 and 1e-11: 2e-9)
    opts = dict(method="engine", rtol=1e-5, atol=1e-7)
    start.clear_layers()
    alone = pm.solve(m, problem, 1.0, T_EVAL, **opts)
    start.clear_layers()
    pm.solve(m, problem, 1.0, T_EVAL, method="engine", tol=1e-6)  # (the tightest layers)
    after = pm.solve(m, problem, 1.0, T_EVAL, **opts)
    np.testing.assert_array_equal(after.delta, alone.delta)
    loose = start.layer(memo.formulation(m, True), 0.9, 1e-8)  # (the key holds the tolerance)
    assert start.layer(memo.formulation(m, True), 0.9, 1e-11) is not loose


@pytest.mark.parametrize(
    "problem", [pm.Consolidation(-0.5), pm.FluidDriven(pressure_drop=0.4, load=-0.2)]
)
def test_the_batched_profiles_are_the_unbatched_ones_to_the_last_bit(problem):
    f = memo.formulation(pm.model("nonlinear-kKC", phi0=0.5))
    start = Start(f, problem, f.edges(problem, 0.0), 1.0)
    assert start.left is not None and start.right is not None
    times = [1e-4, 0.001, 0.003, start.t_s]
    for n in (16, 24, 65):
        X = Chebyshev(n, f.length).X
        dv, g, tail = start.profiles(times, X)
        for i, t in enumerate(times):  # one time and one function at a time, as before
            r, L, left, right = np.sqrt(t), f.length, start.left, start.right
            s, z = X / r, (L - X) / r
            np.testing.assert_array_equal(dv[i], left.excess(s) + right.excess(z))
            np.testing.assert_array_equal(g[i], left.slope(s) / r - right.slope(z) / r)
            one = r * (left.cumulative(L / r) - left.cumulative(s)) + r * right.cumulative(z)
            np.testing.assert_array_equal(tail[i], one)
            stacked = left.profile(np.stack([s, s]))
            for row, fun in enumerate((left.excess, left.slope, left.cumulative)):
                np.testing.assert_array_equal(stacked[row, 1], fun(s))

"""solve_batch: many members at once, each as pm.solve would solve it, failures alone."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import poromech as pm

T_EVAL = np.array([1e-3, 1e-2, 0.1, 0.3, 1.0])


def _members():
    """200 mixed members: the five models, four loads, five phi0, both drainages, and a
    displacement ramp in place of a load in every fourth."""
    out = []
    combos = itertools.product(
        pm.MODELS, (-0.1, -0.25, -0.4, 0.1), (0.3, 0.45, 0.6, 0.7, 0.8), ("both", "piston")
    )
    for i, (name, load, phi0, drainage) in enumerate(combos):
        m = pm.model(name, phi0=phi0)
        if i % 4 == 3:
            problem = pm.Consolidation(
                displacement=pm.RampHold(0.02, ramp_time=0.05), drainage=drainage
            )
        else:
            problem = pm.Consolidation(load=load, drainage=drainage)
        out.append((m, problem))
    return out


def _relative(a, b):
    scale = np.maximum(np.abs(b), 1e-3 * np.max(np.abs(b)))
    return np.max(np.abs(a - b) / scale)


def test_batch_agrees_with_looped_solves_and_fails_members_alone():
    members = _members()
    assert len(members) == 200
    # one member past its limit: the pores would close (phi0 = 0.3, -5 M)
    members[17] = (pm.model("nonlinear-kKC", phi0=0.3), pm.Consolidation(load=-5.0))
    models, problems = zip(*members, strict=True)
    # on two threads: each member's arithmetic is its own, whatever runs beside it
    batch = pm.solve_batch(list(models), list(problems), 1.0, T_EVAL, rtol=1e-6, workers=2)
    assert batch.delta.shape == batch.load.shape == (200, T_EVAL.size)
    assert not batch.ok[17] and "porosity" in batch.errors[17]
    assert np.all(np.isnan(batch.delta[17]))
    with pytest.raises(ValueError, match="member 17"):
        batch[17]
    others = np.arange(200) != 17
    assert batch.ok[others].all() and all(e is None for e in np.array(batch.errors)[others])
    for i in np.flatnonzero(others):
        alone = pm.solve(models[i], problems[i], 1.0, T_EVAL, rtol=1e-6)
        # (each member is a solve of its own: the same numbers, bit for bit)
        assert np.array_equal(batch.delta[i], alone.delta), i
        assert np.array_equal(batch.load[i], alone.load), i
        assert batch[i].success and np.array_equal(batch[i].t, T_EVAL)


def test_batch_at_a_tolerance_keeps_each_members_estimate():
    m = pm.model("nonlinear-kKC")
    loads = [pm.Consolidation(load=s) for s in (-0.2, -0.5)]
    batch = pm.solve_batch(m, loads, 1.0, T_EVAL, tol=1e-6)
    for i, problem in enumerate(loads):
        alone = pm.solve(m, problem, 1.0, T_EVAL, tol=1e-6)
        assert batch[i].error.largest <= 1e-6
        assert _relative(batch.delta[i], alone.delta) <= 1e-8


def test_a_member_that_fails_midway_keeps_what_it_computed():
    m = pm.model("nonlinear-kKC", phi0=0.3)
    # a flux past the largest steady flux: the wall's pores close during the run
    q_max = float(pm.max_values(m, 0.0).flux)
    problems = [pm.FluidDriven(flux=3 * q_max), pm.FluidDriven(flux=0.2 * q_max)]
    t = np.geomspace(1e-4, 1.0, 30)
    batch = pm.solve_batch(m, problems, 1.0, t, rtol=1e-6)
    assert batch.ok.tolist() == [False, True]
    partial = batch[0]
    assert not partial.success and 0 < partial.t.size < t.size
    n = partial.t.size
    assert np.array_equal(batch.delta[0, :n], partial.delta)
    assert np.all(np.isnan(batch.delta[0, n:]))
    assert "solve failed at t =" in batch.errors[0]


def test_times_a_row_per_member_and_the_dataset():
    models = [pm.model("linear", phi0=p) for p in (0.4, 0.6)]
    times = np.array([[0.01, 0.1, 1.0], [0.02, 0.2, 2.0]])
    batch = pm.solve_batch(models, pm.Consolidation(load=-0.2), [1.0, 2.0], times, rtol=1e-6)
    assert np.array_equal(batch.t, times)
    assert np.array_equal(batch[1].t, times[1])
    ds = batch.to_xarray()
    assert ds.delta.dims == ("member", "time") and ds.ok.values.all()
    assert len(batch) == 2 and len(list(batch)) == 2
    assert "2 members" in repr(batch)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(tol=1e-6, rtol=1e-6), "tol"),
        (dict(rtol=-1.0), "rtol"),
        (dict(t_eval=np.ones((3, 2))), "2 rows"),
        (dict(t_eval=None), "t_eval"),
        (dict(t_end=[1.0, 2.0, 3.0]), "t_end"),
        (dict(t_end=-1.0), "t_end must be a positive"),
        (dict(t_eval=np.array([0.1, np.nan])), "finite times"),
        (dict(chunks=2), "give a client"),
        (dict(workers=0), "workers must be a positive integer"),
        (dict(workers=1.5), "workers"),
    ],
)
def test_bad_arguments_are_refused_before_any_member_runs(kwargs, match, monkeypatch):
    def no_solve(*args, **kwargs):
        raise AssertionError("a member ran")

    monkeypatch.setattr("poromech.solver.solve", no_solve)
    args = dict(t_end=1.0, t_eval=T_EVAL)
    args.update({k: kwargs.pop(k) for k in ("t_eval", "t_end") if k in kwargs})
    m = pm.model("linear")
    with pytest.raises(ValueError, match=match):
        pm.solve_batch(m, [pm.Consolidation(load=-0.1)] * 2, **args, **kwargs)


def test_unequal_lists_and_unknown_options():
    m = pm.model("linear")
    with pytest.raises(ValueError, match="equal length"):
        pm.solve_batch([m] * 3, [pm.Consolidation(load=-0.1)] * 2, 1.0, T_EVAL)
    with pytest.raises(ValueError, match="at least one member"):
        pm.solve_batch([], pm.Consolidation(load=-0.1), 1.0, T_EVAL)
    with pytest.raises(TypeError, match="rtoll"):
        pm.solve_batch(m, pm.Consolidation(load=-0.1), 1.0, T_EVAL, rtoll=1e-6)


def test_the_cluster_gives_the_local_numbers():
    distributed = pytest.importorskip("distributed")
    m = pm.model("nonlinear-kKC")
    problems = [pm.Consolidation(load=s) for s in (-0.1, -0.3, -0.5, -9.0)]
    local = pm.solve_batch(m, problems, 1.0, T_EVAL, rtol=1e-6)
    with distributed.Client(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as client:
        remote = pm.solve_batch(m, problems, 1.0, T_EVAL, rtol=1e-6, client=client, chunks=3)
    assert np.array_equal(remote.delta, local.delta, equal_nan=True)
    assert remote.ok.tolist() == local.ok.tolist() == [True, True, True, False]
    assert remote.errors == local.errors


def test_the_numpy_path_gives_the_compiled_answers():
    pytest.importorskip("numba")
    models = [pm.model(name, phi0=0.5) for name in pm.MODELS]
    problem = pm.Consolidation(load=-0.3)
    compiled = pm.solve_batch(models, problem, 1.0, T_EVAL, rtol=1e-6, compiled=True)
    plain = pm.solve_batch(models, problem, 1.0, T_EVAL, rtol=1e-6, compiled=False)
    for a, b in zip(compiled.delta, plain.delta, strict=True):
        assert _relative(a, b) <= 1e-12


@pytest.mark.slow
def test_a_local_cluster_on_request_and_a_bad_client():
    pytest.importorskip("distributed")
    m = pm.model("linear")
    problems = [pm.Consolidation(load=s) for s in (-0.1, -0.2)]
    local = pm.solve_batch(m, problems, 1.0, T_EVAL, rtol=1e-6)
    remote = pm.solve_batch(m, problems, 1.0, T_EVAL, rtol=1e-6, client="local")
    assert np.array_equal(remote.delta, local.delta)
    for bad in ("localhost", 3):
        with pytest.raises(ValueError, match="client must be"):
            pm.solve_batch(m, problems, 1.0, T_EVAL, rtol=1e-6, client=bad)

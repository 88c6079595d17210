"""Every recorded state passes the library's checks: each condition broken, each caught."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm
from poromech.engine.collocation import Collocation
from poromech.finite_volume.system import System

KKC = pm.model("nonlinear-kKC", phi0=0.5)


def _breaking(monkeypatch, owner, name, corrupt, after: int = 0):
    """Make owner.name corrupt the rows it returns from the ``after``-th call on."""
    original = getattr(owner, name)
    calls = {"n": 0}

    def broken(self, *args, **kwargs):
        row = dict(original(self, *args, **kwargs))
        calls["n"] += 1
        if calls["n"] > after:
            row = {k: np.array(v, dtype=float) for k, v in row.items()}
            corrupt(row)
        return row

    monkeypatch.setattr(owner, name, broken)


def _set(key, index, value=None, add=None):
    def corrupt(row):
        if add is not None:
            row[key][index] += add
        else:
            row[key][index] = value

    return corrupt


CASES = [
    (pm.Consolidation(-0.3), _set("v_s", 3, np.nan), "fields v_s are not finite", "integration"),
    (pm.Consolidation(-0.3), _set("phi", 2, 1.2), r"porosity left \(0, 1\)", "porosity"),
    (pm.Consolidation(-0.3), _set("J", 1, 3.0), "stable branch of the stress law", "porosity"),
    (pm.Consolidation(-0.3), _set("phi", 5, add=1e-4), "the solid volume", "integration"),
    (pm.Consolidation(-0.3), _set("sigma_xx", 0, add=1e-3), "at the free edge", "integration"),
    (
        pm.FluidDriven(pressure_drop=0.3),
        _set("sigma_xx", -1, add=1e-3),
        "at the wall.*load - pressure_drop",
        "integration",
    ),
    (pm.Consolidation(-0.3), _set("load", (), add=1e-3), "is not the imposed", "integration"),
    (
        pm.FluidDriven(flux=0.1),
        _set("flux", (), add=1e-3),
        "flux .* is not the imposed",
        "integration",
    ),
]


@pytest.mark.parametrize(("problem", "corrupt", "message", "kind"), CASES)
def test_a_broken_state_stops_the_finite_volume_run(monkeypatch, problem, corrupt, message, kind):
    _breaking(monkeypatch, System, "fields", corrupt)
    with pytest.raises(pm.SolverError, match=message) as err:
        pm.solve(KKC, problem, 1.0, t_eval=[0.1, 0.5, 1.0], cells=40)
    assert err.value.kind == kind
    assert err.value.t == 0.1  # the first output time: the check is at every one
    assert err.value.partial.t.size == 0 and not err.value.partial.success


def test_a_broken_state_stops_the_lagrangian_run(monkeypatch):
    # the engine makes the fields of its outputs together, a row each: the last one broken
    _breaking(monkeypatch, Collocation, "fields", _set("sigma_xx", (-1, 0), add=1e-3))
    with pytest.raises(pm.SolverError, match="at the free edge") as err:
        pm.solve(KKC, pm.Consolidation(-0.3), 1.0, t_eval=[0.1, 0.5, 1.0], method="engine")
    assert err.value.t == 1.0
    np.testing.assert_array_equal(err.value.partial.t, [0.1, 0.5])


def test_the_solid_check_follows_the_tolerance_under_displacement_control(monkeypatch):
    # conserved to round-off under load control (1e-9 L), to 100 rtol under displacement control
    # one cell's porosity off by 1e-6: the solid volume off by about 2e-8 L
    _breaking(monkeypatch, System, "fields", _set("phi", 5, add=1e-6))
    problem = pm.Consolidation(displacement=pm.RampHold(0.05, 0.5))
    run = pm.solve(KKC, problem, 1.0, t_eval=[0.5, 1.0], cells=40)  # below 1e-4 L: passes
    assert run.success
    with pytest.raises(pm.SolverError, match="the solid volume"):
        pm.solve(KKC, pm.Consolidation(-0.1), 1.0, t_eval=[0.5, 1.0], cells=40)


@pytest.mark.parametrize(
    ("settings", "method"),
    [({"cells": 20}, "finite-volume"), ({"method": "engine", "rtol": 1e-6}, "engine")],
)
def test_a_crawling_integration_stops_with_its_own_error(monkeypatch, settings, method):
    # a run whose steps stop advancing it is stopped by the shared driver, located, with what
    # it computed, whichever the method
    from poromech.solving import driver

    monkeypatch.setattr(driver, "STALL_STEPS", 5)
    monkeypatch.setattr(driver, "STALL_FRACTION", 1.0)  # five steps short of t_end: stalled
    with pytest.raises(pm.SolverError, match="the integration stalled: 5 steps") as err:
        pm.solve(KKC, pm.Consolidation(-0.3), 1.0, **settings)
    assert 0.0 < err.value.t < 1.0 and err.value.partial.t.size >= 5
    assert err.value.partial.method == method
    monkeypatch.setattr(driver, "STALL_FRACTION", 1e-12)
    assert pm.solve(KKC, pm.Consolidation(-0.3), 1.0, **settings).success

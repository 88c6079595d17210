"""The engine on a protocol's later steps: their layers' similarity solutions, the nodes that
resolve them, and a multi-step protocol solved to its tolerance."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.special import erfc

import poromech as pm
from poromech.engine import Lagrangian
from poromech.engine.chebyshev import Chebyshev
from poromech.engine.similarity import EdgeLayer, Rescaled
from poromech.engine.start import NODE_CHOICES, step_nodes


def test_a_step_from_a_uniform_state_of_the_linear_model_is_an_erfc():
    f = Lagrangian(pm.model("linear"))
    a, b = float(f.v_of_stress(-0.3)), float(f.v_of_stress(-0.1))
    layer = EdgeLayer(Rescaled(f, a), b / a)
    s = np.linspace(0.0, 12.0, 61)
    D = float(f.diffusivity(1.0))  # (constant)
    np.testing.assert_allclose(a * layer.excess(s), (b - a) * erfc(s / (2 * D**0.5)), atol=1e-13)


@pytest.mark.parametrize(("before", "after"), [(-0.6, -0.1), (-0.3, -0.6), (-0.2, 0.1)])
def test_the_rescaled_layer_solves_the_similarity_ode_from_its_far_field(before, after):
    """v = a F(s): (D(v) v')' + (s/2) v' = 0, v(0) = b, v -> a, on a finer grid."""
    f = Lagrangian(pm.model("nonlinear-kKC"))
    a, b = float(f.v_of_stress(before)), float(f.v_of_stress(after))
    layer = EdgeLayer(Rescaled(f, a), b / a)
    c = Chebyshev(300, layer.width)
    v = a * (1 + layer.excess(c.X))
    residual = c.D1 @ (f.diffusivity(v) * (c.D1 @ v)) + 0.5 * c.X * (c.D1 @ v)
    assert np.max(np.abs(residual[1:-1])) < 1e-7 * abs(b - a)
    assert v[0] == pytest.approx(b, abs=1e-13) and v[-1] == pytest.approx(a, abs=1e-13)


def test_rescaled_from_one_is_the_plain_layer():
    f = Lagrangian(pm.model("nonlinear-kKC"))
    v_e = float(f.v_of_stress(-0.4))
    s = np.linspace(0.0, 5.0, 21)
    plain, rescaled = EdgeLayer(f, v_e), EdgeLayer(Rescaled(f, 1.0), v_e)
    np.testing.assert_allclose(rescaled.excess(s), plain.excess(s), rtol=0, atol=1e-14)


def test_the_later_steps_choose_the_nodes():
    kkc = pm.model("nonlinear-kKC", phi0=0.5)
    f = Lagrangian(kkc)
    creep = pm.Protocol(pm.Step(load=-0.3), pm.Hold(1.0))
    assert step_nodes(f, creep, 1e-6) == 0  # the first step is the start's
    loading = pm.Protocol(pm.Step(load=-0.3), pm.Hold(0.5), pm.Step(load=-0.6), pm.Hold(0.5))
    unloading = pm.Protocol(pm.Step(load=-0.6), pm.Hold(0.5), pm.Step(load=-0.1), pm.Hold(0.5))
    counts = [step_nodes(f, p, rtol) for p in (loading, unloading) for rtol in (1e-4, 1e-6)]
    assert all(n in NODE_CHOICES for n in counts)
    assert counts[0] < counts[1] and counts[2] < counts[3]  # more for a tighter rtol
    assert counts[1] < counts[3]  # the swelling layer of Kozeny-Carman is the sharper
    piston = pm.Protocol(*unloading.segments, drainage="piston")
    assert step_nodes(f, piston, 1e-6) <= counts[3]  # one face's layer, not two
    # a step after displacement control starts from the reaction, not known before the run
    switched = pm.Protocol(
        pm.RampTo(displacement=-0.05, over=0.1), pm.Hold(0.5), pm.Step(load=-0.1), pm.Hold(0.5)
    )
    assert step_nodes(f, switched, 1e-6) == 0
    # the run takes them
    run = pm.solve(kkc, unloading, 1.0, [0.5, 1.0], method="engine", rtol=1e-6)
    assert run.x.shape[1] - 1 == counts[3]


@pytest.mark.slow
def test_a_multi_step_protocol_meets_its_tolerance():
    """Loading, further loading, then swelling: each later step's layer resolved by the time
    the tolerance counts again (1e-3 T_pe after it); before, the unloading's flux missed
    1e-6 by 1e-2 and three rounds of tightening could not recover it."""
    m = pm.model("nonlinear-kKC", phi0=0.5)
    p = pm.Protocol(
        pm.Step(load=-0.3), pm.Hold(0.5), pm.Step(load=-0.6), pm.Hold(0.5),
        pm.Step(load=-0.1), pm.Hold(0.5),
    )  # fmt: skip
    after = np.array([1e-3, 3e-3, 1e-2, 0.1, 0.499])
    t = np.concatenate([after + k * 0.5 for k in range(3)])
    with warnings.catch_warnings():
        warnings.simplefilter("error", pm.AccuracyWarning)
        sol = pm.solve(m, p, 1.5, t, tol=1e-6)
    assert sol.error.met and sol.error.counted.all()
    # (96 intervals are 4e-7 off in the flux just after the swelling step; 128 are within
    # 1e-8 of 192)
    truth = pm.solve(m, p, 1.5, t, method="engine", rtol=1e-11, atol=1e-13, nodes=128)
    delta = np.abs(sol.delta - truth.delta) / np.abs(truth.delta)
    flux = np.abs(sol.flux - truth.flux) / np.abs(truth.flux).max()
    assert delta.max() <= 1e-6 and flux.max() <= 1e-6
    for name, err in (("delta", delta.max()), ("flux", flux.max())):  # the estimate: honest
        assert err <= np.max(sol.error.relative[name]) <= 10 * err


def test_a_protocol_of_laws_that_cannot_be_hashed_chooses_its_nodes_uncached():
    from user_laws import NeoHookean  # (cannot be hashed: no layer of it is cached)

    user = pm.Model(pm.Material(), NeoHookean(), pm.model("nonlinear-k0").permeability)
    p = pm.Protocol(pm.Step(load=-0.3), pm.Hold(0.5), pm.Step(load=-0.1), pm.Hold(0.5))
    n = step_nodes(Lagrangian(user), p, 1e-6)
    assert n in NODE_CHOICES and n > 0
    sol = pm.solve(user, p, 1.0, [0.5, 1.0], method="engine", rtol=1e-6)
    assert sol.success and sol.x.shape[1] - 1 >= n


def test_a_load_step_after_a_later_one_after_a_switch_of_control_counts():
    f = Lagrangian(pm.model("nonlinear-kKC", phi0=0.5))
    switched = [pm.RampTo(displacement=-0.05, over=0.1), pm.Hold(0.5), pm.Step(load=-0.6)]
    then = pm.Protocol(*switched, pm.Hold(0.5), pm.Step(load=-0.1), pm.Hold(0.5))
    # the step to -0.6 M starts from the reaction (not counted); the one from -0.6 M to
    # -0.1 M is known, as in a protocol that starts under load
    direct = pm.Protocol(pm.Step(load=-0.6), pm.Hold(0.5), pm.Step(load=-0.1), pm.Hold(0.5))
    assert step_nodes(f, then, 1e-6) == step_nodes(f, direct, 1e-6) > 0

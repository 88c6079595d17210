"""The linear model under displacement control against its series, and self-consistency checks.

References: :func:`poromech.linear.linear_reaction` (series by separation of variables)
and :func:`poromech.dynamic_modulus` (closed form) for the linear model; for the
nonlinear ones, a load-controlled run fed the reaction of a displacement-controlled
run, and the exact steady state.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import poromech as pm
from poromech.analysis.cyclic import modulus_from_history
from poromech.finite_volume import DEFAULT_RELAX_DRIVEN
from poromech.linear import linear_reaction

LINEAR = pm.model("linear")
KKC = pm.model("nonlinear-kKC", phi0=0.5)


def _richardson(runs):
    coarse, fine = runs
    return (4.0 * fine - coarse) / 3.0  # the scheme is second order


@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_linear_ramp_and_hold_reaction_matches_the_series(drainage):
    history = pm.RampHold(0.05, 0.2)
    t = np.array([0.02, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0])
    problem = pm.Consolidation(displacement=history, drainage=drainage)
    runs = [
        pm.solve(LINEAR, problem, 2.0, t_eval=t, cells=n, rtol=1e-11, atol=1e-14).load
        for n in (200, 400)
    ]
    exact = linear_reaction(LINEAR, history, t, drainage)
    np.testing.assert_allclose(_richardson(runs), exact, rtol=1e-6)
    # and the series' own limits: none at rest, -M delta/L once relaxed
    assert linear_reaction(LINEAR, history, [0.0], drainage)[0] == 0.0
    assert linear_reaction(LINEAR, history, [50.0], drainage)[0] == pytest.approx(-0.05, rel=1e-12)


def test_piston_drainage_relaxes_four_times_more_slowly():
    # the half-sample picture: both faces drained is the piston problem on L/2
    t = np.array([0.05, 0.2, 0.6])
    slow = linear_reaction(LINEAR, pm.RampHold(0.05, 0.4), 4.0 * t, "piston")
    fast = linear_reaction(LINEAR, pm.RampHold(0.05, 0.1), t, "both")
    np.testing.assert_allclose(slow, fast, rtol=1e-12)


def test_a_fast_ramp_tends_to_the_step_series():
    t = np.array([0.05, 0.1, 0.3])
    step = linear_reaction(LINEAR, 0.05, t, "piston")
    for ramp_time, tol in ((1e-3, 1e-2), (1e-4, 1e-3)):
        ramp = linear_reaction(LINEAR, pm.RampHold(0.05, ramp_time), t, "piston")
        np.testing.assert_allclose(ramp, step, rtol=tol)
    with pytest.raises(ValueError, match="diverges at t = 0"):
        linear_reaction(LINEAR, 0.05, [0.0, 1.0], "piston")
    with pytest.raises(ValueError, match="linear kinematics"):
        linear_reaction(KKC, 0.05, [1.0])


@pytest.mark.slow
@pytest.mark.parametrize(
    ("drainage", "omega"),
    [("piston", w) for w in (0.03, 0.3, 3.0, 10.0, 30.0)] + [("both", 0.3), ("both", 30.0)],
)
def test_linear_dynamic_modulus_of_the_numerics_matches_the_closed_form(drainage, omega):
    period = 2.0 * math.pi / omega
    p = pm.Protocol(
        pm.Oscillate(displacement=1e-3, frequency=omega, cycles=3 + int(2.0 / period)),
        drainage=drainage,
    )
    t = p.duration - period + np.arange(64) * (period / 64)  # the last period
    runs = []
    for cells in (200, 400):
        run = pm.solve(LINEAR, p, p.duration, t_eval=t, rtol=1e-10, atol=1e-13, cells=cells)
        runs.append(modulus_from_history(t, run.delta, run.load, omega, 1.0))
    exact = complex(pm.dynamic_modulus(LINEAR, omega, drainage=drainage).modulus)
    assert abs(_richardson(np.array(runs)) - exact) < 1e-6 * abs(exact)


class _Reaction:
    """A displacement-controlled run's reaction as a load history: cubic splines in
    sqrt(t - corner) on each piece, where the reaction behaves like a power series."""

    def __init__(self, corners, pieces):
        self.breakpoints = tuple(corners)
        self.splines = [CubicSpline(u, load) for u, load in pieces]

    def __call__(self, t):
        i = int(np.searchsorted(self.breakpoints, t, side="right")) - 1
        i = min(max(i, 0), len(self.splines) - 1)
        return float(self.splines[i](math.sqrt(max(t - self.breakpoints[i], 0.0))))


def test_the_reaction_fed_back_as_a_load_gives_back_the_displacement():
    history = pm.RampHold(0.1, 0.2)
    u1, u2 = np.linspace(0, math.sqrt(0.2), 400), np.linspace(0, math.sqrt(0.8), 400)
    t = np.concatenate([u1**2, 0.2 + u2[1:] ** 2])
    relax = pm.solve(
        KKC,
        pm.Consolidation(displacement=history),
        1.0,
        t_eval=t,
        rtol=1e-11,
        atol=1e-14,
        cells=100,
    )
    load = _Reaction((0.0, 0.2), [(u1, relax.load[:400]), (u2, relax.load[399:])])
    check = np.linspace(0.01, 1.0, 100)
    creep = pm.solve(  # on the relaxation's grid: one discretisation, both ways
        KKC,
        pm.Consolidation(load=load),
        1.0,
        t_eval=check,
        rtol=1e-11,
        atol=1e-14,
        cells=100,
        relax=DEFAULT_RELAX_DRIVEN,
    )
    expected = np.array([history(s) for s in check])
    np.testing.assert_allclose(creep.delta, expected, rtol=0, atol=1e-6 * 0.1)


@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_the_final_reaction_is_the_hencky_stress_at_the_imposed_strain(drainage):
    problem = pm.Consolidation(displacement=pm.RampHold(0.1, 0.2), drainage=drainage)
    run = pm.solve(KKC, problem, 30.0, t_eval=[30.0], rtol=1e-12, atol=1e-14, cells=100)
    J = 1.0 - 0.1
    assert run.load[-1] == pytest.approx(math.log(J) / J, rel=1e-10)


def test_a_staircase_ends_where_a_single_step_does():
    stairs = []
    for d in (0.03, 0.06, 0.09):
        stairs += [pm.RampTo(displacement=d, over=0.1), pm.Hold(1.0)]
    stairs[-1] = pm.Hold(20.0)
    single = [pm.RampTo(displacement=0.09, over=0.5), pm.Hold(20.0)]  # slow: the piston seals
    ends = []
    for segments in (stairs, single):
        p = pm.Protocol(*segments, drainage="piston")
        run = pm.solve(KKC, p, p.duration, t_eval=[p.duration], rtol=1e-12, atol=1e-14, cells=100)
        ends.append(run.load[-1])
    assert ends[0] == pytest.approx(ends[1], rel=1e-10)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: pm.Table((0.0, 2.0, 1.0), (0.0, 0.1, 0.2)), r"times\[2\] = 1.0 after times\[1\]"),
        (lambda: pm.Table((0.5, 1.0), (0.0, 0.1)), "times must start at 0"),
        (lambda: pm.Table((0.0, 1.0), (0.0,)), "as many values as times"),
        (lambda: pm.RampHold(0.1, ramp_time=-1.0), "ramp_time must be a positive number"),
        (lambda: pm.Consolidation(-1.0, displacement=0.1), "exactly one of load and displacement"),
    ],
)
def test_bad_protocol_input_is_one_line_naming_the_parameter(make, match):
    with pytest.raises(ValueError, match=match) as err:
        make()
    assert "\n" not in str(err.value)

"""Protocols: segments under load or displacement control, each from the previous one's end."""

from __future__ import annotations

import re

import numpy as np
import pytest

import poromech as pm
from poromech.problems import Consolidation
from poromech.problems.histories import RampHold

METHODS = ["finite-volume", "engine"]


@pytest.fixture(scope="module")
def kkc():
    return pm.model("nonlinear-kKC", phi0=0.5)


@pytest.mark.parametrize("method", METHODS)
def test_a_first_segment_is_the_single_problem(kkc, method):
    t = [0.1, 0.5, 1.0]
    p = pm.Protocol(pm.Step(load=-0.3), pm.Hold(1.0), pm.Step(load=0.0), pm.Hold(1.0))
    # the same settings for both (a tolerance could tighten one run and not the other), and
    # the engine on the same nodes (left to itself it takes more, for the later step)
    alone = pm.solve(kkc, Consolidation(-0.3), 1.0, t_eval=t, method=method, rtol=1e-6)
    same = {} if method == "finite-volume" else {"nodes": alone.x.shape[1] - 1}
    run = pm.solve(kkc, p, 2.0, t_eval=[*t, 1.5, 2.0], method=method, rtol=1e-6, **same)
    np.testing.assert_allclose(run.delta[:3], alone.delta, rtol=1e-12)
    assert run.problem is p


def test_recovery_continues_from_the_state_creep_reached(kkc):
    p = pm.Protocol(pm.Step(load=-0.3), pm.Hold(1.0), pm.Step(load=0.0), pm.Hold(1.0))
    run = pm.solve(kkc, p, 2.0, t_eval=[1.0, 1.05, 1.2, 2.0], rtol=1e-9, atol=1e-11)
    creep = pm.solve(kkc, Consolidation(-0.3), 1.0, t_eval=[1.0], rtol=1e-9, atol=1e-11)
    recovery = pm.solve(
        kkc,
        Consolidation(0.0),
        1.0,
        t_eval=[0.05, 0.2, 1.0],
        initial=creep.final_state,
        relax=np.inf,
        grading=0.0,
        rtol=1e-9,
        atol=1e-11,
    )
    assert run.delta[0] == pytest.approx(creep.delta[0], rel=1e-12)
    # the same physics from the same state; only the grids differ (graded vs relaxed)
    np.testing.assert_allclose(run.delta[1:], recovery.delta, rtol=2e-3, atol=1e-6)
    assert np.all(run.load[1:] == 0.0)
    assert run.delta[-1] < 1e-4 * run.delta[0]  # it swells back to rest


@pytest.mark.parametrize("method", METHODS)
def test_relaxation_then_unloading_hands_over_at_the_reaction(kkc, method):
    p = pm.Protocol(
        pm.RampTo(displacement=0.1, over=0.2), pm.Hold(2.0), pm.RampTo(load=0.0, over=0.2)
    )
    t_switch = 2.2
    times = [t_switch, t_switch + 1e-6, 2.3, 2.4, 2.6]
    run = pm.solve(kkc, p, 2.6, t_eval=times, method=method)
    held = pm.steady_state(kkc, Consolidation(displacement=0.1))
    # at the switch the reaction has relaxed to the load that holds the displacement,
    assert run.load[0] == pytest.approx(float(held.load), rel=1e-4)
    # the load ramp starts from it, continuously, and reaches 0 after 0.2
    assert run.load[1] == pytest.approx(run.load[0], rel=1e-4)
    assert run.load[2] == pytest.approx(0.5 * run.load[0], rel=1e-4)
    assert abs(run.load[3]) < 1e-12 and run.load[4] == 0.0  # and is held there
    assert run.delta[1] == pytest.approx(0.1, rel=1e-6)  # the edge does not jump


@pytest.mark.parametrize("method", METHODS)
def test_a_staircase_of_strain_steps_relaxes_on_every_stair(kkc, method):
    stairs = (0.03, 0.06, 0.09)
    segments = []
    for d in stairs:
        segments += [pm.RampTo(displacement=d, over=0.05), pm.Hold(4.0)]
    p = pm.Protocol(*segments, drainage="piston")
    ends = np.cumsum([s.duration for s in segments])[1::2]
    run = pm.solve(kkc, p, ends[-1], t_eval=ends, method=method)
    # (the engine's delta is the integral of 1 - J: the solid's volume, conserved to 1e-9 L)
    np.testing.assert_allclose(
        run.delta, stairs, rtol=0, atol=1e-12 if method == "finite-volume" else 1e-9
    )
    for load, d in zip(run.load, stairs, strict=True):
        assert load == pytest.approx(
            float(pm.steady_state(kkc, Consolidation(displacement=d)).load), rel=1e-5
        )


@pytest.mark.parametrize("method", METHODS)
def test_the_integrator_lands_on_every_break(kkc, method):
    p = pm.Protocol(pm.RampTo(displacement=0.05, over=0.1), pm.Hold(0.3), pm.Step(load=-0.2))
    run = pm.solve(kkc, p, 0.8, method=method)
    for t in (0.1, 0.4):
        assert np.any(run.t == t)


@pytest.mark.parametrize("method", METHODS)
def test_a_ramp_hold_is_the_two_segment_protocol(kkc, method):
    t = [0.2, 0.3, 1.0]
    a = pm.solve(kkc, Consolidation(displacement=RampHold(0.08, 0.3)), 1.0, t, method=method)
    b = pm.solve(
        kkc,
        pm.Protocol(pm.RampTo(displacement=0.08, over=0.3), pm.Hold(0.7)),
        1.0,
        t_eval=t,
        method=method,
    )
    # the same runs, restarted at the same times (the engine's restarts differ in where
    # they take their first step: 1e-11 apart at the default tolerance)
    np.testing.assert_allclose(a.load, b.load, rtol=1e-12 if method == "finite-volume" else 1e-10)


@pytest.mark.parametrize("method", METHODS)
def test_oscillation_about_the_prestrain(kkc, method):
    p = pm.Protocol(
        pm.RampTo(displacement=0.05, over=0.1),
        pm.Hold(1.0),
        pm.Oscillate(displacement=0.005, frequency=30.0, cycles=2),
    )
    run = pm.solve(kkc, p, p.duration, method=method)
    after = run.t >= 1.1
    atol = 1e-9
    if method == "engine":  # delta is the solid's integral: the oscillation's start (a
        # corner of delta) opens fresh edge layers, resolved 1e-3 T_pe later (2e-8 L off
        # before); then delta is within the integration's atol on J (1e-8; measured 1.3e-9)
        after = run.t >= 1.1 + 1e-3 * kkc.material.T_pe
        atol = 1e-8 * kkc.material.L
    expected = 0.05 + 0.005 * np.sin(30.0 * (run.t[after] - 1.1))
    np.testing.assert_allclose(run.delta[after], expected, rtol=0, atol=atol)
    assert p.duration == pytest.approx(1.1 + 4 * np.pi / 30.0)


def test_protocol_errors():
    with pytest.raises(ValueError, match="cannot step.*RampTo"):
        pm.Step(displacement=0.1)
    with pytest.raises(ValueError, match="at least one segment"):
        pm.Protocol()
    with pytest.raises(ValueError, match="segment 1 is .*Step, RampTo, Hold or Oscillate"):
        pm.Protocol(pm.Hold(1.0), -0.5)
    with pytest.raises(ValueError, match="exactly one of load and displacement"):
        pm.RampTo(load=-1.0, displacement=0.1, over=1.0)
    with pytest.raises(ValueError, match="over must be a positive number"):
        pm.RampTo(load=-1.0, over=0.0)
    with pytest.raises(ValueError, match="unknown drainage"):
        pm.Protocol(pm.Hold(1.0), drainage="base")


def test_segments_take_units():
    seg = pm.RampTo(displacement="0.1 mm", over="2 min")
    assert seg.value == pytest.approx(1e-4) and seg.duration == pytest.approx(120.0)
    assert pm.Oscillate(load="1 kPa", frequency="2 rad/s", cycles=1).amplitude == 1000.0
    # a frequency in Hz is cycles per second: 2 pi rad/s each (pint alone would say 1 rad/s)
    hz = pm.Oscillate(load="1 kPa", frequency="1 Hz", cycles=1)
    assert hz.frequency == pytest.approx(2 * np.pi, rel=1e-15)
    assert hz == pm.Oscillate(load="1 kPa", frequency=2 * np.pi, cycles=1)


# --- protocols as text, on the command line and in run files -----------------------------------


def test_protocol_text_reads_as_the_api():
    from poromech.problems import protocols

    p = protocols.parse(
        "ramp 0.1 mm over 100 s, hold 2000 s, ramp load 0 Pa over 1 min", "displacement", "piston"
    )
    assert p == pm.Protocol(
        pm.RampTo(displacement=1e-4, over=100.0),
        pm.Hold(2000.0),
        pm.RampTo(load=0.0, over=60.0),
        drainage="piston",
    )
    q = protocols.parse("step -5 kPa, hold 10 min, sine 1 kPa at 2 rad/s for 3 cycles", "load")
    assert q.segments[2] == pm.Oscillate(load=1000.0, frequency=2.0, cycles=3)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("ramp 1 mm", "segment 1 'ramp 1 mm': expected '... over ...'"),
        ("hold 1 s, jump 3", "segment 2 'jump 3': unknown segment 'jump'"),
        ("step displacement 1 mm", "cannot be displaced instantly"),
        ("sine 1 mm at 2 rad/s for 3", "expected 'for N cycles'"),
        ("hold 5 kPa", "duration"),
    ],
)
def test_protocol_text_errors_name_the_segment(text, expected):
    from poromech.problems import protocols

    with pytest.raises(ValueError, match=re.escape(expected)):
        protocols.parse(text, "displacement")


def _cli(*argv):
    from poromech import cli

    return cli.main(list(argv))


def test_run_takes_a_displacement_protocol(tmp_path, capsys, kkc):
    out = tmp_path / "relax.nc"
    text = "ramp 0.1 over 0.2, hold 1"
    code = _cli(
        "run",
        "--displacement",
        text,
        "--drainage",
        "piston",
        "--t-end",
        "1.2",
        "--times",
        "0.2,1.2",
        "--out",
        str(out),
        "--no-progress",
    )
    assert code == 0
    got = pm.read_netcdf(out)
    direct = pm.solve(
        kkc,
        pm.Protocol(pm.RampTo(displacement=0.1, over=0.2), pm.Hold(1.0), drainage="piston"),
        1.2,
        t_eval=[0.2, 1.2],
        # (the default method of every entry point: the engine, to tol 1e-6)
    )
    np.testing.assert_allclose(got.load, direct.load, rtol=1e-12)
    assert "drained through the piston only" in capsys.readouterr().out


def test_run_takes_a_creep_recovery_load_protocol(tmp_path, kkc):
    out = tmp_path / "creep.nc"
    code = _cli(
        "run",
        "--load",
        "step -0.3, hold 1, step 0, hold 1",
        "--t-end",
        "2",
        "--times",
        "1,2",
        "--out",
        str(out),
        "--no-progress",
    )
    assert code == 0
    got = pm.read_netcdf(out)
    np.testing.assert_array_equal(got.load, [-0.3, 0.0])


def test_run_refuses_displacement_with_a_flux(tmp_path, capsys):
    code = _cli(
        "run", "--displacement", "ramp 0.1 over 1", "--flux", "0.1", "--out", str(tmp_path / "x.nc")
    )
    assert code == 2
    assert "do not combine with --pressure-drop or --flux" in capsys.readouterr().err


def test_a_run_file_protocol_round_trips_and_runs_as_the_api(tmp_path, kkc):
    from poromech import config

    text = """
[model]
name = "nonlinear-kKC"
[problem]
drainage = "piston"
[[protocol]]
type = "ramp"
displacement = "0.1 m"
over = "0.2 s"
[[protocol]]
type = "hold"
duration = 1
[[protocol]]
type = "ramp"
load = 0
over = 0.2
[run]
t_end = 1.4
times = [0.2, 1.2, 1.4]
cells = 60
"""
    study = config.loads(text)
    expected = pm.Protocol(
        pm.RampTo(displacement=0.1, over=0.2),
        pm.Hold(1.0),
        pm.RampTo(load=0.0, over=0.2),
        drainage="piston",
    )
    assert study.problem == expected
    assert config.loads(config.dumps(study)).problem == expected
    solution = config.execute(study, tmp_path)
    direct = pm.solve(kkc, expected, 1.4, t_eval=[0.2, 1.2, 1.4], cells=60)
    np.testing.assert_array_equal(solution.load, direct.load)


def test_a_run_file_displacement_and_drainage_round_trip():
    from poromech import config

    text = """
[model]
name = "linear"
[problem]
displacement = { type = "ramp", end = "0.1 m", duration = "0.5 s" }
drainage = "piston"
"""
    study = config.loads(text)
    assert study.problem == Consolidation(displacement=pm.Ramp(0.0, 0.1, 0.5), drainage="piston")
    assert config.loads(config.dumps(study)).problem == study.problem


@pytest.mark.parametrize(
    ("extra", "expected"),
    [
        ('[[protocol]]\ntype = "jump"\n', "protocol[0].type"),
        ('[[protocol]]\ntype = "hold"\nover = 3\n', "protocol[0].over"),
        ('[[protocol]]\ntype = "step"\ndisplacement = 0.1\n', "cannot be displaced instantly"),
        ("[problem]\nload = -0.1\ndisplacement = 0.1\n", "exactly one of problem.load"),
        ('[problem]\nload = -0.1\ndrainage = "top"\n', "problem.drainage"),
        ('[problem]\npressure_drop = 0.1\ndrainage = "piston"\n', "consolidation in a chamber"),
    ],
)
def test_run_file_protocol_errors(extra, expected):
    from poromech import config

    with pytest.raises(config.RunFileError, match=re.escape(expected)):
        config.loads('[model]\nname = "linear"\n' + extra)


@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_cyclic_displacement_gives_the_dynamic_modulus(kkc, drainage):
    # the full nonlinear moving-grid solver, driven by a small oscillation about a prestrain,
    # against the closed form of the linearised problem (poromech.analysis.cyclic)
    from poromech.analysis.cyclic import modulus_from_history

    omega, amplitude, prestrain = 2.0 * np.pi, 2e-4, 0.1
    p = pm.Protocol(
        pm.RampTo(displacement=prestrain, over=0.2),
        pm.Hold(4.0),
        pm.Oscillate(displacement=amplitude, frequency=omega, cycles=6),
        drainage=drainage,
    )
    period = 2.0 * np.pi / omega
    t = p.duration - 2 * period + np.arange(64) * (2 * period / 64)  # the last two cycles
    run = pm.solve(kkc, p, p.duration, t_eval=t, rtol=1e-9, atol=1e-12)
    measured = modulus_from_history(t, run.delta, run.load, omega, kkc.material.L)
    exact = pm.dynamic_modulus(kkc, omega, prestrain=prestrain, drainage=drainage)
    # measured here: 1e-5 at the default cells, falling with the grid (3e-5 at 100 cells)
    assert abs(measured - complex(exact.modulus)) < 1e-4 * abs(complex(exact.modulus))
    assert measured.real > 0 and measured.imag > 0


def test_the_simulated_dynamic_test_measures_the_closed_form(kkc):
    # method="simulation": the periodic steady state of the full problem, about a prestrain
    omega = np.array([0.3, 3.0, 30.0])
    args = dict(prestrain=0.1, amplitude=1e-3, drainage="piston")
    sim = pm.dynamic_modulus(kkc, omega, method="simulation", **args)
    exact = pm.dynamic_modulus(kkc, omega, **args)
    np.testing.assert_allclose(sim.modulus, exact.modulus, rtol=1e-3)
    np.testing.assert_allclose(sim.storage, exact.storage, rtol=1e-3)
    # the second-order response too, to the accuracy the stroke allows
    np.testing.assert_allclose(sim.mean_shift, exact.mean_shift, rtol=1e-2)
    np.testing.assert_allclose(sim.second_harmonic, exact.second_harmonic, rtol=1e-2)
    with pytest.raises(ValueError, match="needs an amplitude > 0"):
        pm.dynamic_modulus(kkc, 1.0, method="simulation")
    with pytest.raises(ValueError, match="unknown method 'fft'"):
        pm.dynamic_modulus(kkc, 1.0, method="fft")


@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_the_engine_runs_a_protocol_as_the_converged_finite_volumes(kkc, drainage):
    # a relaxation, a switch to load control at the reaction, a recovery: the reference is
    # the finite volumes' Richardson extrapolation over 400 and 800 cells
    p = pm.Protocol(
        pm.RampTo(displacement=0.05, over=0.3),
        pm.Hold(0.7),
        pm.RampTo(load=-0.02, over=0.2),
        pm.Hold(0.8),
        drainage=drainage,
    )
    t = np.linspace(0.05, p.duration, 20)
    fine = [
        pm.solve(kkc, p, p.duration, t_eval=t, cells=n, rtol=1e-10, atol=1e-12) for n in (400, 800)
    ]
    load = (4 * fine[1].load - fine[0].load) / 3
    delta = (4 * fine[1].delta - fine[0].delta) / 3
    run = pm.solve(kkc, p, p.duration, t_eval=t, method="engine", rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(run.load, load, rtol=0, atol=2e-6 * np.abs(load).max())
    np.testing.assert_allclose(run.delta, delta, rtol=0, atol=2e-6 * np.abs(delta).max())


def test_a_fast_compression_after_tension_seals_the_piston_where_converged_runs_do(kkc):
    # found by the property tests: from tension at once into a fast compression. A search
    # of the piston's porosity over the whole stable range missed its root at the switch
    # (the excess is not monotone near phi = 0) and failed there; the pores stay open at
    # the switch and close later, at a time that converges with the grid
    p = pm.Protocol(
        pm.RampTo(displacement=-0.25, over=0.0625),
        pm.Step(load=0.0),
        pm.RampTo(displacement=0.0, over=0.0625),
    )
    seals = []
    for cells in (20, 80):
        with pytest.raises(pm.SolverError, match="at the piston") as err:
            pm.solve(kkc, p, p.duration, cells=cells)
        assert err.value.kind == "porosity"
        assert err.value.partial.t[-1] <= err.value.t and err.value.partial.t.size > 10
        seals.append(err.value.t)
    assert 0.0625 < seals[1] < p.duration
    assert seals[0] == pytest.approx(seals[1], rel=0.02)


def test_a_ramp_and_hold_takes_units_as_the_rest_of_the_api():
    """Finding 5 of the lab-data issue: pm.RampHold refused "0.1 mm"."""
    given = pm.RampHold("0.1 mm", "2 s")
    assert given == pm.RampHold(1e-4, 2.0) and given.unit == "m"
    assert pm.Consolidation(displacement=given).displacement(1.0) == pytest.approx(5e-5)
    load = pm.RampHold("-5 kPa", "1 min")
    assert (load.peak, load.ramp_time, load.unit) == (-5000.0, 60.0, "Pa")
    assert pm.Consolidation(load=load).load(60.0) == -5000.0
    with pytest.raises(ValueError, match=r"displacement = .* has a peak in Pa \(a stress\)"):
        pm.Consolidation(displacement=load)
    with pytest.raises(ValueError, match=r"load = .* has a peak in m \(a length\)"):
        pm.Consolidation(load=given)
    with pytest.raises(ValueError, match=r"peak = '3 s' is neither a length"):
        pm.RampHold("3 s", 1.0)
    with pytest.raises(ValueError, match=r"ramp_time = '2 m' has the wrong units"):
        pm.RampHold(1e-4, "2 m")
    assert pm.RampHold(1e-4, 2.0).unit is None  # plain numbers: SI, whatever they impose

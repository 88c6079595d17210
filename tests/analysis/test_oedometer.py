"""Oedometer tests: the staged protocol, its stages, and the Casagrande and Taylor readings
of c_v against Terzaghi's curve and a simulated test."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm
from poromech.analysis.oedometer import casagrande, stage_curves, taylor
from poromech.problems.oedometer import oedometer_test, stage_times


def terzaghi_U(T):
    m = np.arange(300)
    M = 0.5 * np.pi * (2 * m + 1)
    return 1.0 - np.sum(2.0 / M**2 * np.exp(-np.multiply.outer(T, M**2)), axis=-1)


@pytest.mark.parametrize("drainage", ["both", "top"])
def test_the_constructions_read_terzaghi_s_curve(drainage):
    c_v, height, final = 3e-8, 0.02, 4e-4
    path = height / 2 if drainage == "both" else height
    t = np.geomspace(1e-4, 10.0, 400) * path**2 / c_v  # (to its end, as a stage is held)
    s = final * terzaghi_U(c_v * t / path**2)
    # (Taylor's 1.15 is Terzaghi's 1.1545 rounded: his line meets the curve at T = 0.8355)
    for estimate, within in ((casagrande(t, s, height, drainage), 0.002),
                             (taylor(t, s, height, drainage), 0.02)):  # fmt: skip
        assert estimate.c_v == pytest.approx(c_v, rel=within), estimate
        assert abs(estimate.d0) < 1e-3 * final
    assert casagrande(t, s, height, drainage).d100 == pytest.approx(final, rel=2e-3)
    # another c_v is another reading (the constructions can fail)
    slow = final * terzaghi_U(0.5 * c_v * t / path**2)
    assert taylor(t, slow, height, drainage).c_v == pytest.approx(0.5 * c_v, rel=0.02)
    assert casagrande(t, slow, height, drainage).c_v == pytest.approx(0.5 * c_v, rel=0.002)


CLAY = dict(
    compression=pm.LogCompression(Cc=0.45, e_ref=1.2, sigma_ref=50e3),
    conductivity=pm.LogConductivity(K_ref=2e-10, e_ref=1.2, Ck=0.45),
)


def tangent_c_v(stress):
    """c_v = K (1 + e) ln 10 sigma' / (Cc gamma_w): the curves' at a stress."""
    e = CLAY["compression"].void_ratio(stress)
    K = CLAY["conductivity"].conductivity(e)
    return K * (1 + e) * np.log(10) * stress / (0.45 * 9.81e3)


def test_an_oedometer_run_and_its_stages_read_as_the_clay_s_c_v():
    soil = pm.soil_model(**CLAY, stress=100e3, height=0.02)
    day = 86400.0
    stages = [(105e3, day), (110e3, day), (104e3, day)]  # small steps: near Terzaghi's
    test = oedometer_test(100e3, stages, drainage="both")
    assert [s.value for s in test.segments] == [-5e3, -10e3, -4e3]
    t = stage_times(test, points=60, first=1e-5)
    run = pm.solve(soil, test, test.duration, t, tol=1e-6)
    curves = stage_curves(run, 100e3)
    assert [c.stress for c in curves] == [105e3, 110e3, 104e3]
    assert curves[0].height == pytest.approx(0.02)
    for curve, (lo, hi) in zip(curves, [(100e3, 105e3), (105e3, 110e3), (110e3, 104e3)],
                               strict=True):  # fmt: skip
        expected = tangent_c_v(0.5 * (lo + hi))
        for reading in (casagrande, taylor):
            estimate = reading(curve.t, curve.settlement, curve.height, "both")
            assert estimate.c_v == pytest.approx(expected, rel=0.03), (reading, curve.stress)
    # loading settles, unloading swells
    assert curves[1].settlement[-1] > 0 > curves[2].settlement[-1]


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: oedometer_test(-1.0, [(1e4, 10.0)]), "initial"),
        (lambda: oedometer_test(1e4, []), "at least one stage"),
        (lambda: oedometer_test(1e4, [(2e4, 0.0)]), "stage 0's duration"),
        (lambda: oedometer_test(1e4, [(2e4, 1.0), (-3.0, 1.0)]), "stage 1's stress"),
        (lambda: oedometer_test(1e4, [2e4]), "stage 0 must be a"),
        (lambda: oedometer_test(1e4, [(2e4, 1.0)], drainage="bottom"), "drainage"),
        (lambda: taylor([1.0, 2.0], [0.0, 1.0], 0.02), "at least 8 points"),
        (lambda: casagrande(np.arange(10.0), np.arange(10.0), 0.02), "positive"),
        (lambda: taylor(np.arange(1.0, 11.0), np.arange(10.0), 0.02, "left"), "drainage"),
    ],
)
def test_bad_oedometer_input_is_refused(make, match):
    with pytest.raises(ValueError, match=match):
        make()


RECOMPRESSION = dict(
    compression=pm.LogCompression(Cc=0.45, e_ref=1.2, sigma_ref=50e3, Cr=0.05),
    conductivity=pm.LogConductivity(K_ref=2e-10, e_ref=1.2, Ck=0.45),
)


def test_loading_unloading_reloading_follows_the_recompression_line_back_to_the_virgin_one():
    from poromech.analysis.oedometer import run_oedometer

    day = 86400.0
    stresses = [200e3, 400e3, 100e3, 400e3, 800e3]
    run = run_oedometer(**RECOMPRESSION, initial=100e3, height=0.02,
                        stages=[(s, day) for s in stresses], cells=200)  # fmt: skip
    # the lines, written here: e_n = 1.2 - 0.45 log10(s/50 kPa), e_r from 400 kPa down
    virgin = 1.2 - 0.45 * np.log10(np.array(stresses) / 50e3)
    expected = virgin.copy()
    expected[2] = virgin[1] + 0.05 * np.log10(400e3 / 100e3)  # unloaded: the swelling line
    np.testing.assert_allclose(run.void_ratio, expected, rtol=1e-12)
    assert run.void_ratio[3] == pytest.approx(run.void_ratio[1], rel=1e-12)  # back on it
    # the heights hold the solids, (1 + e) times their height
    solids = 0.02 / (1 + 1.2 - 0.45 * np.log10(2.0))
    np.testing.assert_allclose(run.height, solids * (1 + expected), rtol=1e-12)
    # each stage's settlement comes to its change of height at rest
    starts = np.concatenate([[0.02], run.height[:-1]])
    for stage, before, after in zip(run.stages, starts, run.height, strict=True):
        assert stage.settlement[-1] == pytest.approx(before - after, rel=1e-4, abs=1e-9)
    # unloading swells; reloading below the past maximum is the swelling line back, stiffer
    # than the virgin line: it comes to rest sooner than the first loading of as much
    assert run.stages[2].settlement[-1] < 0
    u_reload = run.stages[3].settlement / run.stages[3].settlement[-1]
    u_first = run.stages[1].settlement / run.stages[1].settlement[-1]
    assert np.interp(0.5, u_reload, run.stages[3].t) < np.interp(0.5, u_first, run.stages[1].t)


def test_an_overconsolidated_layer_loaded_past_its_preconsolidation_stress():
    compression = pm.LogCompression(Cc=0.45, e_ref=1.2, sigma_ref=50e3, Cr=0.05,
                                    preconsolidation=200e3)  # fmt: skip
    soil = pm.soil_model(compression, RECOMPRESSION["conductivity"], 100e3, 0.02)
    assert isinstance(soil.elasticity, pm.laws.RecompressionVoidRatio)
    assert soil.elasticity.ratio == 2.0
    surcharge = pm.Surcharge(initial=100e3, final=400e3)
    e0 = 1.2 - 0.45 * np.log10(200e3 / 50e3) + 0.05 * np.log10(2.0)
    e1 = 1.2 - 0.45 * np.log10(400e3 / 50e3)
    final = 0.02 * (e0 - e1) / (1 + e0)
    assert pm.steady_state(soil, surcharge).delta == pytest.approx(final, rel=1e-10)
    T = soil.material.T_pe
    with pytest.raises(ValueError, match="finite-volume"):  # (the lines' corner)
        pm.solve(soil, surcharge, T, [T])
    run = pm.solve(soil, surcharge, 100 * T, [100 * T], method="finite-volume", cells=100)
    assert run.settlement[-1] == pytest.approx(final, rel=1e-4)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: pm.LogCompression(Cc=0.2, e_ref=1.0, sigma_ref=1e4, Cr=0.3), "Cr = 0.3 exceeds"),
        (
            lambda: pm.LogCompression(Cc=0.2, e_ref=1.0, sigma_ref=1e4, preconsolidation=2e4),
            "needs Cr",
        ),  # fmt: skip
        (lambda: pm.LogCompression(Cc=0.2, e_ref=1.0, sigma_ref=1e4, Cr=-0.1), "Cr"),
        (lambda: pm.laws.RecompressionVoidRatio(Cc=0.2, Cr=0.3), "exceeds"),
        (lambda: pm.laws.RecompressionVoidRatio(ratio=0.5), "ratio"),
    ],
)
def test_bad_recompression_is_refused(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_a_stage_not_held_to_rest_is_refused():
    from poromech.analysis.oedometer import run_oedometer

    with pytest.raises(ValueError, match="stage 1 .* not at rest"):
        run_oedometer(**RECOMPRESSION, initial=100e3, height=0.02,
                      stages=[(200e3, 86400.0), (400e3, 600.0)])  # fmt: skip


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(points=1), "points"),
        (dict(first=0.0), "first"),
        (dict(times=[np.array([10.0])]), "one array per stage"),
        (dict(stages=[(200e3, 86400.0), (200e3, 86400.0)]), "stage 1's stress"),
    ],
)
def test_bad_oedometer_runs_are_refused(kwargs, match):
    from poromech.analysis.oedometer import run_oedometer

    args = dict(initial=100e3, height=0.02, stages=[(200e3, 86400.0), (400e3, 86400.0)])
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        run_oedometer(**RECOMPRESSION, **args)
    with pytest.raises(ValueError, match="past the normal compression line's end"):
        pm.LogCompression(Cc=0.5, e_ref=1.0, sigma_ref=1e4, Cr=0.1, preconsolidation=1e7)

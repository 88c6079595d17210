"""Fitting a soil's curves to an oedometer test's stages (poromech.fitting.oedometer)."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm
from poromech.analysis.oedometer import run_oedometer

DAY = 86400.0
STAGES = [(200e3, DAY), (400e3, DAY), (200e3, DAY)]
TIMES = [np.geomspace(30.0, DAY, 15)] * 3
TRUTH = (
    pm.LogCompression(Cc=0.45, e_ref=1.2, sigma_ref=50e3, Cr=0.05),
    pm.LogConductivity(K_ref=2e-10, e_ref=1.2, Ck=0.45),
)


def synthetic(noise, seed=3):
    """The stages' settlement from the recompression forward model, with noise."""
    run = run_oedometer(*TRUTH, 100e3, 0.02, STAGES, times=TIMES,
                        options=dict(rtol=1e-8, atol=1e-10))  # fmt: skip
    rng = np.random.default_rng(seed)
    return [
        (t, np.interp(t, stage.t, stage.settlement) + rng.normal(0.0, noise, t.size))
        for stage, t in zip(run.stages, TIMES, strict=True)
    ]


def test_the_fit_recovers_the_curves_within_its_intervals():
    data = synthetic(2e-6)
    start = (
        pm.LogCompression(Cc=0.6, e_ref=1.2, sigma_ref=50e3, Cr=0.08),
        pm.LogConductivity(K_ref=5e-10, e_ref=1.2, Ck=0.6),
    )
    fit = pm.fit_oedometer(STAGES, data, *start, 100e3, 0.02)
    truth = {"Cc": 0.45, "Cr": 0.05, "K_ref": 2e-10, "Ck": 0.45}
    for name, value in truth.items():
        lo, hi = fit.ci95[name]
        assert lo < value < hi, (name, fit.ci95[name])
        assert fit.params[name] == pytest.approx(value, rel=0.05)
    assert fit.sigma == pytest.approx(2e-6, rel=0.35) and fit.sigma_estimated
    assert len(fit.c_v) == 3 and all(row["fitted"] > 0 for row in fit.c_v)
    text = fit.report()
    assert "Cc" in text and "Casagrande" in text and "Taylor" in text
    # a held parameter stays held
    held = pm.fit_oedometer(STAGES, data, *TRUTH, 100e3, 0.02, free=["K_ref"])
    assert set(held.params) == {"K_ref"} and held.compression.Cc == 0.45


def test_a_parameter_the_stages_do_not_fix_is_said_so():
    """Loading only, on the virgin line: nothing depends on Cr."""
    stages, times = STAGES[:2], TIMES[:2]
    run = run_oedometer(*TRUTH, 100e3, 0.02, stages, times=times,
                        options=dict(rtol=1e-8, atol=1e-10))  # fmt: skip
    data = [(t, np.interp(t, s.t, s.settlement)) for s, t in zip(run.stages, times, strict=True)]
    fit = pm.fit_oedometer(stages, data, *TRUTH, 100e3, 0.02, free=["Cc", "Cr"], sigma=1e-6)
    assert fit.ci95["Cr"] == (0.0, np.inf) and any("do not fix Cr" in w for w in fit.warnings)
    assert fit.params["Cc"] == pytest.approx(0.45, rel=1e-4)
    lo, hi = fit.ci95["Cc"]
    assert 0 < lo < 0.45 < hi < np.inf
    with pytest.raises(ValueError, match="cannot fix"):
        pm.fit_oedometer(stages, [(t[:2], s[:2]) for t, s in data], *TRUTH, 100e3, 0.02)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(free=["M"]), "frees Cc, Cr, K_ref, Ck"),
        (dict(free=["Cc", "Cc"]), "distinct"),
        (dict(free=[]), "distinct"),
        (dict(data=[(np.arange(3.0), np.zeros(3))]), "data holds 1 stages"),
        (dict(data=[(np.arange(1.0, 4.0), np.zeros(2))] * 3), "stage 0's data"),
    ],
)
def test_bad_fits_are_refused(kwargs, match):
    args = dict(
        stages=STAGES,
        data=[(t, np.zeros_like(t)) for t in TIMES],
        compression=TRUTH[0],
        conductivity=TRUTH[1],
        initial=100e3,
        height=0.02,
    )
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        pm.fit_oedometer(**args)
    no_cr = pm.LogCompression(Cc=0.45, e_ref=1.2, sigma_ref=50e3)
    with pytest.raises(ValueError, match="needs the compression's Cr"):
        pm.fit_oedometer(STAGES, args["data"], no_cr, TRUTH[1], 100e3, 0.02)


def test_the_power_laws_constants_are_fitted_too():
    compression = pm.PowerCompression(A=9.0, B=-0.15, Z=2e3)
    conductivity = pm.PowerConductivity(C=4e-10, D=4.2)
    stages, times = STAGES[:2], TIMES[:2]
    run = run_oedometer(compression, conductivity, 100e3, 0.02, stages, times=times,
                        options=dict(rtol=1e-8, atol=1e-10))  # fmt: skip
    data = [(t, np.interp(t, s.t, s.settlement)) for s, t in zip(run.stages, times, strict=True)]
    start = (pm.PowerCompression(A=9.0, B=-0.16, Z=2e3), pm.PowerConductivity(C=5e-10, D=4.2))
    fit = pm.fit_oedometer(stages, data, *start, 100e3, 0.02, free=["B", "C"], sigma=1e-7)
    assert fit.params["B"] == pytest.approx(-0.15, rel=1e-4)
    assert fit.params["C"] == pytest.approx(4e-10, rel=1e-3)
    lo, hi = fit.ci95["B"]
    assert lo < -0.15 < hi < 0
    assert all(row["fitted"] > 0 for row in fit.c_v)
    with pytest.raises(ValueError, match="not one of PowerCompression's"):
        pm.fit_oedometer(stages, data, *start, 100e3, 0.02, free=["Cc"])

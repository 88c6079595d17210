"""The soils' figures: the lines read back against the run they were drawn from."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

import poromech as pm
from poromech import plot

matplotlib.use("Agg")
YEAR = 365 * 86400.0


@pytest.fixture(scope="module")
def run():
    soil = pm.soil_model(
        pm.LogCompression(Cc=1.0, e_ref=2.70, sigma_ref=40e3),
        pm.LogConductivity(K_ref=2e-8, e_ref=4.30, Ck=1.30),
        stress=40e3,
        height=10.0,
    )
    t = np.array([0.0, 0.1, 1.0, 5.0, 20.0]) * YEAR
    return pm.solve(soil, pm.Surcharge(initial=40e3, final=440e3), t[-1], t, rtol=1e-6)


def test_the_settlement_curve_is_the_run_s_in_log_time_downward(run):
    fig = plot.settlement_curve(run)
    ax = fig.axes[0]
    (line,) = ax.get_lines()
    np.testing.assert_allclose(line.get_xdata(), run.t[1:] / YEAR)
    np.testing.assert_allclose(line.get_ydata(), run.settlement[1:])  # (metres: > 1 m)
    assert ax.get_xscale() == "log" and ax.yaxis_inverted() and "years" in ax.get_xlabel()
    plot.close(fig)


@pytest.mark.parametrize("field", ["p", "void_ratio", "stress"])
def test_the_isochrones_are_the_profiles_against_depth_downward(run, field):
    fig = plot.isochrones(run, field, times=[0.1 * YEAR, 5 * YEAR])
    ax = fig.axes[0]
    lines = ax.get_lines()
    assert len(lines) == 2 and ax.yaxis_inverted()
    for line, row in zip(lines, (1, 3), strict=True):
        depth = run.x[row] - run.x[row][0]
        np.testing.assert_allclose(line.get_ydata(), depth)
        expected = {
            "p": 1e-3 * run.p[row],
            "void_ratio": run.phi[row] / (1 - run.phi[row]),
            "stress": 40.0 - 1e-3 * run.sigma_xx[row],  # (kPa, from the initial 40 kPa)
        }[field]
        np.testing.assert_allclose(line.get_xdata(), expected)
    assert depth[-1] == pytest.approx(10.0 - run.settlement[3])
    plot.close(fig)
    with pytest.raises(ValueError, match="field must be one of"):
        plot.isochrones(run, "porosity")


def test_the_stress_is_the_surcharge_s_plus_its_change_and_a_change_elsewhere(run):
    fig = plot.isochrones(run, "stress", times=[20 * YEAR])
    line = fig.axes[0].get_lines()[0]
    assert line.get_xdata()[0] == pytest.approx(440.0)  # (the top, at the final surcharge)
    plot.close(fig)
    plain = pm.solve(pm.model("linear"), pm.Consolidation(load=-0.1), 1.0, [0.0, 1.0])
    fig = plot.isochrones(plain, "stress")
    assert "change" in fig.axes[0].get_xlabel()
    plot.close(fig)
    with pytest.raises(ValueError, match="times > 0"):
        plot.isochrones(pm.solve(pm.model("linear"), pm.Consolidation(load=-0.1), 1.0, [0.0]))

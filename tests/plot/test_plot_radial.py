"""The radial bodies' figures: the lines read back against the run they were drawn from."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

import poromech as pm
from poromech import plot

matplotlib.use("Agg")
MODEL = pm.model("nonlinear-kKC", phi0=0.5)
T = np.array([0.0, 0.01, 0.1, 1.0])


@pytest.fixture(scope="module")
def disc():
    problem = pm.UnconfinedCompression(load=-0.05, thickness=0.1)
    return pm.solve(MODEL, problem, T[-1], T, nodes=12, rtol=1e-6)


def test_the_profiles_are_the_run_s_fields_against_the_current_radius(disc):
    fig = plot.radial_profiles(disc, fields=("p", "phi"), times=[0.01, 1.0])
    pressure, porosity = fig.axes
    assert pressure.get_xlabel() == "current radius r [m]"
    assert "pore pressure" in pressure.get_ylabel() and "[Pa]" in pressure.get_ylabel()
    for line, row in zip(pressure.get_lines(), (1, 3), strict=True):
        np.testing.assert_array_equal(line.get_xdata(), disc.r[row])
        np.testing.assert_array_equal(line.get_ydata(), disc.p[row])
    np.testing.assert_array_equal(porosity.get_lines()[-1].get_ydata(), disc.phi[3])
    plot.close(fig)


def test_the_history_of_a_disc_has_its_axial_stretch_and_force(disc):
    fig = plot.radial_history(disc)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["outer radius [m]", "pressure at the centre [Pa]", "axial stretch",
                      "axial force [N]"]  # fmt: skip
    np.testing.assert_array_equal(fig.axes[2].get_lines()[0].get_ydata(), disc.lambda_z)
    plot.close(fig)
    sphere = pm.solve(MODEL, pm.SphereConsolidation(load=-0.1), 1.0, T, nodes=12, rtol=1e-6)
    fig = plot.radial_history(sphere)
    assert len(fig.axes) == 2  # (no axial direction)
    plot.close(fig)


def test_a_field_that_is_not_a_profile_is_refused(disc):
    with pytest.raises(ValueError, match="field 'force' is not a profile"):
        plot.radial_profiles(disc, fields=("force",))


def test_a_run_of_one_output_at_t_0_is_drawn():
    """Found in review: five log-spaced rows of none after t = 0 raised from numpy."""
    rest = pm.solve(MODEL, pm.SphereConsolidation(load=-0.1), 0.1, [0.0], nodes=8)
    fig = plot.radial_profiles(rest)
    np.testing.assert_array_equal(fig.axes[0].get_lines()[0].get_ydata(), rest.p[0])
    plot.close(fig)

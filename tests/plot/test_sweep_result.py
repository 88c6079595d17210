"""A sweep's result drawn as it comes (finding 6 of the lab-data issue: no command drew one,
and plot.sweep_curves(ds["tau"]) raised a bare TypeError)."""

import numpy as np
import pytest

import poromech as pm
from poromech import cli, plot


@pytest.fixture(scope="module")
def swept():
    ds = pm.sweep("relaxation", load=[-0.1, -0.2, -0.3], model=["linear", "nonlinear-kKC"],
                  executor="serial", progress=False)  # fmt: skip
    return ds


def test_a_sweep_is_its_variable_against_the_first_axis_a_curve_per_model(swept):
    fig = plot.sweep_result(swept)
    (ax,) = fig.axes
    lines = ax.get_lines()
    assert len(lines) == 2
    for line, name in zip(lines, ["linear", "nonlinear-kKC"], strict=True):
        np.testing.assert_array_equal(line.get_xdata(), swept["load"].values)
        np.testing.assert_array_equal(line.get_ydata(), swept["tau"].sel(model=name).values)
    assert "[s]" in ax.get_ylabel() and ax.get_legend().get_title().get_text() == "model"
    plot.close(fig)


def test_failed_points_are_left_out(swept):
    broken = swept.copy(deep=True)
    broken["error"][1, 0] = "the integration failed"
    fig = plot.sweep_result(broken)
    assert np.isnan(fig.axes[0].get_lines()[0].get_ydata()[1])
    plot.close(fig)


def test_sweep_curves_given_a_sweep_says_what_draws_one(swept):
    with pytest.raises(TypeError, match=r"with plot.sweep_result"):
        plot.sweep_curves(swept["tau"])
    with pytest.raises(ValueError, match=r"y = 'nope' is not a variable"):
        plot.sweep_result(swept, "nope")
    with pytest.raises(ValueError, match=r"x = 'phi0' is not an axis"):
        plot.sweep_result(swept, x="phi0")


def test_the_plot_command_draws_a_sweep_file(swept, tmp_path, capsys):
    path = tmp_path / "study.sweep.nc"
    swept.to_netcdf(path, engine="h5netcdf")
    code = cli.main(["plot", str(path)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "wrote the plot of the sweep" in out and (tmp_path / "study.sweep.png").stat().st_size


def test_a_fit_figure_shows_its_data_in_units_of_their_size():
    """Finding 4 of the lab-data issue: labels in raw metres, a linear time axis."""
    from poromech.plot.fits import display_unit

    assert display_unit("delta", [2e-4, 5e-4]) == (1e-6, "µm")
    assert display_unit("delta", [2e-3]) == (1e-3, "mm")
    assert display_unit("load", [-2.5e4]) == (1e3, "kPa")
    assert display_unit("t", [1.0, 900.0]) == (60.0, "min")
    assert display_unit("t", [1.0, 50.0]) == (1.0, "s")
    assert display_unit("t", [4e4]) == (3600.0, "h")
    assert display_unit("delta", [0.0, np.nan]) == (1.0, "m")

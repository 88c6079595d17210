"""What the instrument measures: force, fluid expelled, pore pressure at the wall."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm
from poromech import cli, plot
from poromech.linear import linear_solution


def _gel(area=None):
    return pm.model("nonlinear-kKC", material=pm.Material(phi0=0.5, area=area))


def test_a_material_takes_an_area_with_units():
    assert pm.Material(area="2 cm^2").area == pytest.approx(2e-4)
    assert pm.Material().area is None
    with pytest.raises(ValueError, match="area must be a positive number"):
        pm.Material(area=0.0)
    with pytest.raises(ValueError, match="area"):
        pm.Material(area="3 kPa")


def test_force_and_volume_are_the_stress_and_deflection_times_the_area():
    problem = pm.Consolidation(displacement=pm.RampHold(0.1, 0.2), drainage="piston")
    run = pm.solve(_gel(area=3.0), problem, 1.0, t_eval=[0.1, 0.2, 1.0], cells=60)
    np.testing.assert_array_equal(run.force, 3.0 * run.load)
    np.testing.assert_array_equal(run.expelled_volume, 3.0 * run.delta)
    np.testing.assert_array_equal(run.expelled, run.delta)
    bare = pm.solve(_gel(), problem, 1.0, t_eval=[1.0], cells=60)
    assert bare.force is None and bare.expelled_volume is None


def test_a_sealed_wall_holds_the_pore_pressure_and_the_piston_is_ambient():
    run = pm.solve(
        _gel(), pm.Consolidation(-0.3, drainage="piston"), 12.0, t_eval=[0.05, 0.3, 12.0]
    )
    np.testing.assert_array_equal(run.p[:, 0], 0.0)  # the piston drains
    np.testing.assert_allclose(run.wall_pressure, -run.pressure_drop, rtol=1e-12, atol=1e-15)
    assert np.all(run.wall_pressure[:2] > 0.0)  # squeezed fluid under the load
    assert run.wall_pressure[-1] < 1e-6  # and it drains away
    drained = pm.solve(_gel(), pm.Consolidation(-0.3), 1.0, t_eval=[0.05, 0.3])
    np.testing.assert_array_equal(drained.wall_pressure, 0.0)


def test_the_linear_wall_pressure_is_the_analytic_one():
    # the sealed wall of the linear model: p(L) = -Delta p of the no-flux analytic solution
    m = pm.model("linear")
    t = np.array([0.02, 0.1, 0.5])
    run = pm.solve(m, pm.Consolidation(-0.2, drainage="piston"), 0.5, t_eval=t, cells=400)
    exact = linear_solution(m, pm.FluidDriven(flux=0.0, load=-0.2), t)
    np.testing.assert_allclose(run.wall_pressure, -exact.pressure_drop, rtol=2e-4)
    assert np.all(run.wall_pressure > 0)


def test_the_measures_are_in_the_dataset_and_the_file_with_units(tmp_path):
    m = _gel(area=2e-4)
    problem = pm.Consolidation(displacement=0.0, drainage="piston")
    run = pm.solve(m, pm.Consolidation(-0.2, drainage="piston"), 0.5, t_eval=[0.1, 0.5], cells=40)
    ds = run.to_xarray()
    assert ds["force"].attrs["units"] == "N" and ds["expelled_volume"].attrs["units"] == "m^3"
    assert ds["wall_pressure"].attrs["units"] == "Pa"
    np.testing.assert_array_equal(ds["force"].values, run.force)
    path = tmp_path / "run.nc"
    run.to_netcdf(path)
    back = pm.read_netcdf(path)
    assert back == run and back.model.material.area == 2e-4
    assert back.problem == pm.Consolidation(-0.2, drainage="piston")
    assert problem.drainage == "piston"


def test_a_displacement_run_reads_back_with_its_problem(tmp_path):
    m = _gel()
    run = pm.solve(m, pm.Consolidation(displacement=0.0), 0.1, t_eval=[0.1], cells=20)
    run.to_netcdf(tmp_path / "d.nc")
    assert pm.read_netcdf(tmp_path / "d.nc").problem == pm.Consolidation(displacement=0.0)


def test_the_cli_summary_and_plot_show_the_instrument(tmp_path, capsys):
    out = tmp_path / "relax.nc"
    code = cli.main(
        [
            "run", "--displacement", "ramp 0.1 over 0.2, hold 1", "--drainage", "piston",
            "--area", "2 cm^2", "--t-end", "1.2", "--cells", "60", "--out", str(out),
            "--no-progress",
        ]
    )  # fmt: skip
    assert code == 0
    text = " ".join(capsys.readouterr().out.split())
    run = pm.read_netcdf(out)
    assert f"({float(run.force[-1]):.6g} N)" in text
    assert "pore pressure at the wall" in text and "reaction on the piston" in text
    png = tmp_path / "relax.png"
    assert cli.main(["plot", str(out), "--instrument", "--out", str(png)]) == 0
    assert png.stat().st_size > 10_000
    fig = plot.instrument_history(run)
    labels = [ax.get_ylabel() for ax in fig.axes]
    plot.close(fig)
    assert labels == [
        "force on the piston [N]",
        r"pore pressure at the wall $p(L)/\mathcal{M}$",
        r"fluid expelled [m$^3$]",
    ]


def test_the_modulus_spectrum_draws_storage_loss_and_phase():
    w = np.geomspace(0.01, 100, 20)
    kkc = _gel()
    results = [pm.dynamic_modulus(kkc, w, prestrain=0.1, drainage=d) for d in ("both", "piston")]
    fig = plot.modulus_spectrum(*results)
    e_axis, phase_axis = fig.axes
    assert e_axis.get_xscale() == "log" and e_axis.get_yscale() == "log"
    lines = e_axis.get_lines()
    assert len(lines) == 4  # storage and loss of each
    np.testing.assert_allclose(lines[0].get_ydata(), results[0].storage)
    np.testing.assert_allclose(phase_axis.get_lines()[1].get_ydata(), np.degrees(results[1].phase))
    assert "loss angle" in phase_axis.get_ylabel()
    plot.close(fig)
    with pytest.raises(ValueError, match="at least two frequencies"):
        plot.modulus_spectrum(pm.dynamic_modulus(kkc, 1.0))

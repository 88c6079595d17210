"""`poromech sweep FILE.toml`: the [sweep] table of a run file from the command line."""

import numpy as np
import pytest
import xarray as xr

import poromech as pm
from poromech import cli

STUDY = """\
[sweep]
task = "steady"
executor = "serial"
[sweep.axes]
model = ["linear", "nonlinear-kKC"]
pressure_drop = [0.1, 0.5, 50.0]
"""


def test_sweep_file_matches_the_library(tmp_path, capsys):
    path = tmp_path / "study.toml"
    path.write_text(STUDY, encoding="utf-8")
    assert cli.main(["sweep", str(path), "--no-progress"]) == 0
    ds = xr.open_dataset(tmp_path / "study.sweep.nc", engine="h5netcdf").load()
    for i, name in enumerate(["linear", "nonlinear-kKC"]):
        ref = pm.steady_state(pm.model(name), pm.FluidDriven(pressure_drop=np.array([0.1, 0.5])))
        np.testing.assert_allclose(ds["delta"].values[i, :2], ref.delta, rtol=1e-12)
    # the pressure drop past the limit is recorded as a failed point, the rest complete
    assert all(ds["error"].values[:, 2] != "") and np.all(np.isnan(ds["delta"].values[:, 2]))
    assert "6 points (2 failed)" in capsys.readouterr().out


@pytest.mark.parametrize(
    "text, message",
    [
        ("[sweep\n", "(syntax): missing; expected valid TOML"),
        ("[run]\nt_end = 1\n", "sweep: missing; expected a [sweep] table"),
        ('[sweep]\ntask = "nope"\n[sweep.axes]\nload = [-0.1]\n', 'sweep.task = "nope"'),
    ],
)
def test_bad_sweep_files_exit_2_listing_the_mistakes(tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    assert cli.main(["sweep", str(path)]) == 2
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert out == "" and lines[0] == f"poromech sweep: error: {path}: 1 error in the run file:"
    assert message in lines[1] and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_missing_file_exits_2(tmp_path, capsys):
    assert cli.main(["sweep", str(tmp_path / "none.toml")]) == 2
    assert "cannot be read" in capsys.readouterr().err


def test_sweep_file_takes_the_material_and_model_of_the_file(tmp_path, capsys):
    """[material] and [model] are the defaults of every point; [sweep.axes] may carry units."""
    text = """\
[material]
phi0 = 0.3
M = "2 kPa"
poisson = 0.2
L = "5 mm"
[model]
name = "nonlinear-k0"
[problem]
type = "fluid-driven"
pressure_drop = "100 Pa"
[sweep]
task = "steady"
executor = "serial"
[sweep.axes]
M = ["1 kPa", "2 kPa"]
"""
    path = tmp_path / "gel.toml"
    path.write_text(text, encoding="utf-8")
    assert cli.main(["sweep", str(path), "--no-progress"]) == 0
    assert "2 points (0 failed) over M" in capsys.readouterr().out
    ds = xr.open_dataset(tmp_path / "gel.sweep.nc", engine="h5netcdf").load()
    np.testing.assert_array_equal(ds["M"].values, [1e3, 2e3])
    for i, M in enumerate([1e3, 2e3]):
        material = pm.Material(phi0=0.3, M=M, poisson=0.2, L=5e-3)
        ref = pm.steady_state(pm.model("nonlinear-k0", material=material), pm.FluidDriven(100.0))
        assert ds["delta"].values[i] == pytest.approx(float(ref.delta), rel=1e-12)
        assert ds["flux"].values[i] == pytest.approx(float(ref.flux), rel=1e-12)
    assert float(ds["phi0"]) == 0.3 and str(ds["model"].values) == "nonlinear-k0"
    assert float(ds["pressure_drop"]) == 100.0 and "Lambda" not in ds.coords


def test_a_file_alone_never_connects_and_nothing_is_overwritten(tmp_path, capsys):
    path = tmp_path / "study.toml"
    path.write_text(
        '[sweep]\ntask = "steady"\nexecutor = "dask"\nscheduler = "tcp://127.0.0.1:1"\n'
        "[sweep.axes]\nload = [-0.1]\n",
        encoding="utf-8",
    )
    assert cli.main(["sweep", str(path), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "network address" in err and "--allow-network" in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study.toml"]
    # the command line may override the file's executor, or allow it
    assert cli.main(["sweep", str(path), "--no-progress", "--scheduler", "serial"]) == 0
    capsys.readouterr()
    assert cli.main(["sweep", str(path), "--no-progress", "--scheduler", "serial"]) == 2
    assert "study.sweep.nc' exists already; give --force" in capsys.readouterr().err
    argv = ["sweep", str(path), "--no-progress", "--scheduler", "serial", "--force"]
    assert cli.main(argv) == 0


def test_ctrl_c_during_a_sweep_is_one_line_and_exit_status_130(tmp_path, capsys, monkeypatch):
    from poromech.config.sweeps import Sweep

    def interrupted(self, *args, **kwargs):
        exc = KeyboardInterrupt()
        exc.add_note("sweep interrupted: 3 of 6 points recorded in 'store'")
        raise exc

    monkeypatch.setattr(Sweep, "run", interrupted)
    path = tmp_path / "study.toml"
    path.write_text(STUDY, encoding="utf-8")
    assert cli.main(["sweep", str(path), "--no-progress"]) == cli.INTERRUPTED == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "interrupted: sweep interrupted: 3 of 6 points recorded in 'store'" in err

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
        ("[sweep\n", "not valid TOML"),
        ("[run]\nt_end = 1\n", "no [sweep] table"),
        ('[sweep]\ntask = "nope"\n[sweep.axes]\nload = [-0.1]\n', "sweep.task"),
    ],
)
def test_bad_sweep_files_exit_2_with_one_line(tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    assert cli.main(["sweep", str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_missing_file_exits_2(tmp_path, capsys):
    assert cli.main(["sweep", str(tmp_path / "none.toml")]) == 2
    assert "cannot read" in capsys.readouterr().err

"""Run files write inside their folder, checked by where paths lead, not by their text
(finding 10 of the lab-data issue)."""

import os

import pytest

from poromech import cli, config
from poromech.config import RunFileError

CASE = """
[model]
name = "linear"
[problem]
load = -0.2
[run]
t_end = 0.1
times = [0, 0.1]
[output]
netcdf = "{netcdf}"
"""


def write(folder, netcdf="out/run.nc"):
    path = folder / "study.toml"
    path.write_text(CASE.format(netcdf=netcdf), encoding="utf-8")
    return path


@pytest.mark.skipif(not hasattr(os, "symlink"), reason="needs symbolic links")
def test_a_linked_output_folder_that_leads_elsewhere_is_refused(tmp_path):
    here, elsewhere = tmp_path / "here", tmp_path / "elsewhere"
    here.mkdir()
    elsewhere.mkdir()
    (here / "out").symlink_to(elsewhere, target_is_directory=True)
    study = config.load(write(here))
    with pytest.raises(ValueError, match=r"output.netcdf = 'out/run.nc' leads outside"):
        config.execute(study, here)
    assert list(elsewhere.iterdir()) == []


@pytest.mark.skipif(not hasattr(os, "symlink"), reason="needs symbolic links")
def test_a_dangling_link_to_a_file_elsewhere_creates_nothing_there(tmp_path, capsys):
    here = tmp_path / "here"
    here.mkdir()
    target = tmp_path / "ANY_NAME"
    (here / "link.nc").symlink_to(target)
    path = write(here, "link.nc")
    code = cli.main(["run", str(path), "--force"])
    _, err = capsys.readouterr()
    assert code == 2 and "output.netcdf = 'link.nc' leads outside" in err
    assert not target.exists()


def test_a_link_inside_the_folder_is_followed(tmp_path):
    (tmp_path / "results").mkdir()
    if hasattr(os, "symlink"):
        (tmp_path / "out").symlink_to(tmp_path / "results", target_is_directory=True)
    else:
        (tmp_path / "out").mkdir()
    study = config.load(write(tmp_path))
    solution = config.execute(study, tmp_path)
    assert solution.success and (tmp_path / "out" / "run.nc").exists()


@pytest.mark.parametrize("name", ["run\\u0000.nc", "run\\n.nc", "a\\tb.nc"])
def test_control_characters_in_an_output_name_name_the_key(tmp_path, name):
    with pytest.raises(RunFileError) as info:
        config.loads(CASE.format(netcdf=name), source="study.toml")
    (issue,) = info.value.errors
    assert issue.key == "output.netcdf" and "without control characters" in str(issue)


def test_the_default_output_times_of_an_oscillation_resolve_its_period():
    """Finding 5 of the lab-data issue: log-spaced default times aliased a sine into a
    zig-zag."""
    import numpy as np

    import poromech as pm
    from poromech.config import OutputTimes
    from poromech.config.sections import POINTS_PER_PERIOD

    omega = 2 * np.pi / 0.5  # a period of 0.5 s
    cyclic = pm.Protocol(pm.Step(load=-0.2), pm.Oscillate(load=-0.1, frequency=omega, cycles=8))
    t = OutputTimes().resolve(4.0, cyclic)
    steps = np.diff(t)
    np.testing.assert_allclose(steps, steps[0], rtol=1e-9)  # equally spaced
    assert 0.5 / steps[0] >= POINTS_PER_PERIOD and t[0] == 0.0 and t[-1] == 4.0
    sine = pm.Consolidation(pm.Sine(mean=-0.2, amplitude=0.05, frequency=omega))
    np.testing.assert_array_equal(OutputTimes().resolve(4.0, sine), t)
    creep = OutputTimes().resolve(4.0, pm.Consolidation(-0.2))
    assert creep[1] / creep[-1] < 1e-2  # a step load keeps log-spaced times
    asked = OutputTimes("log", 10).resolve(4.0, cyclic)  # a spacing asked for is kept
    assert asked.size == 11 and asked[1] < asked[2] / 1.5

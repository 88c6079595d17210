"""The [sweep] section of a run file: checked with the rest, run as poromech.sweep.sweep would."""

import numpy as np
import pytest
import xarray as xr

from poromech import config
from poromech.config import RunFileError
from poromech.models import model
from poromech.problems import Consolidation, Ramp
from poromech.steady import steady_state
from poromech.sweep import Dynamics, Steady, sweep


def sweep_file(table: str, rest: str = "") -> str:
    return rest + "\n[sweep]\n" + table


def issues_of(text: str, **kwargs) -> dict[str, config.Issue]:
    with pytest.raises(RunFileError) as info:
        config.loads(text, source="test.toml", **kwargs)
    for issue in info.value.errors:
        assert str(issue) in str(info.value)
    return {issue.key: issue for issue in info.value.errors}


def test_sweep_section_runs_the_table(tmp_path):
    text = sweep_file(
        """task = "steady"
executor = "serial"
store = "out"
[sweep.axes]
model = ["linear", "nonlinear-kKC"]
load = [-0.1, -0.2]
phi0 = 0.4
[sweep.fixed]
problem = "consolidation"
"""
    )
    study = config.loads(text)
    assert study.model is None and study.problem is None and not study.has_case
    ds = study.sweep.run(tmp_path, progress=False)
    direct = sweep(
        "steady",
        executor="serial",
        progress=False,
        model=["linear", "nonlinear-kKC"],
        load=[-0.1, -0.2],
        phi0=0.4,
        problem="consolidation",
    )
    xr.testing.assert_identical(ds, direct)
    assert (tmp_path / "out" / "sweep.json").exists()
    text = sweep_file(
        """task = "dynamics"
[sweep.options]
times = [0.1]
cells = 50
[sweep.axes]
model = "linear"
load = [-0.1]
"""
    )
    study = config.loads(text)
    task, kwargs = study.sweep.arguments()
    assert task == Dynamics(times=(0.1,), cells=50)
    assert kwargs["executor"] == "auto" and kwargs["store"] is None
    ds = study.sweep.run(executor="serial", progress=False)
    assert ds.delta.dims == ("load", "t")


def test_a_dynamics_sweep_file_chooses_the_engine():
    text = sweep_file(
        """task = "dynamics"
[sweep.options]
times = [0.1]
method = "engine"
tol = 1e-6
[sweep.axes]
model = "linear"
load = [-0.1]
"""
    )
    task, _ = config.loads(text).sweep.arguments()
    assert task == Dynamics(times=(0.1,), method="engine", tol=1e-6)
    bad = sweep_file(
        """task = "dynamics"
[sweep.options]
method = "engine"
cells = 50
[sweep.axes]
model = "linear"
"""
    )
    with pytest.raises(RunFileError, match="cells applies to the finite volumes only"):
        config.loads(bad)


def test_sweep_section_reports_every_error_at_once():
    text = sweep_file(
        """task = "dynamics"
executor = "dask"
workers = 0
colour = "blue"
[sweep.options]
times = [0.1]
cels = 10
[sweep.axes]
modle = ["linear"]
load = ["a lot"]
permeability = ["kc"]
[sweep.fixed]
load = -0.1
flux = 0.1
problem = "consolidation"
"""
    )
    issues = issues_of(text)
    for key in (
        "sweep.colour",
        "sweep.options.cels",
        "sweep.axes.modle",
        "sweep.axes.load[0]",
        "sweep.axes.permeability[0]",
        "sweep.fixed.load",
        "sweep.scheduler",
        "sweep.workers",
        "sweep.axes",
    ):
        assert key in issues, key
    assert "did you mean 'model'" in issues["sweep.axes.modle"].expected
    assert "consolidation problem takes no flux" in issues["sweep.axes"].expected
    assert "one of constant, kozeny-carman" in issues["sweep.axes.permeability[0]"].expected
    assert "given once" in issues["sweep.fixed.load"].expected
    assert list(issues_of(sweep_file('task = "steady"\n'))) == ["sweep.axes"]
    assert config.loads(sweep_file('task = "steady"\n[sweep.axes]\nload = -0.1\n')).sweep
    assert list(issues_of('sweep = "x"\n')) == ["sweep"]


def test_sweep_values_carry_units_and_are_checked_like_the_material():
    text = sweep_file('task = "steady"\n[sweep.axes]\nload = ["-1 kPa", -2000]\nL = "5 mm"\n')
    s = config.loads(text).sweep
    assert s.axes == {"load": [-1000.0, -2000.0]} and s.fixed == {"L": 0.005}
    issues = issues_of(
        sweep_file('task = "steady"\n[sweep.axes]\nphi0 = [0.5, 1.5]\nload = ["1 m", -1, -1]\n')
    )
    assert "in (1e-06, 1 - 1e-06)" in issues["sweep.axes.phi0[1]"].expected
    assert "wrong units" in issues["sweep.axes.load[0]"].expected
    issues = issues_of(sweep_file('task = "steady"\n[sweep.axes]\nload = [-1, -1]\n'))
    assert "repeat" in issues["sweep.axes.load"].expected
    issues = issues_of(sweep_file('task = "steady"\n[sweep.axes]\n[sweep.fixed]\nload = [-1]\n'))
    assert "sweep.axes" in issues["sweep.fixed.load"].expected


def test_the_file_gives_the_defaults_of_every_point():
    rest = """
[material]
phi0 = 0.3
poisson = 0.2
[model]
elasticity = "linear"
permeability = "constant"
kinematics = "exact"
[problem]
type = "fluid-driven"
flux = 0.1
load = -0.05
"""
    s = config.loads(sweep_file('task = "steady"\n[sweep.axes]\nphi0 = [0.2, 0.4]\n', rest)).sweep
    # the named model, the material less what is swept, both loads
    assert s.fixed == {"poisson": 0.2, "model": "intermediate-k0", "flux": 0.1, "load": -0.05}
    s = config.loads(
        sweep_file('task = "steady"\n[sweep.axes]\nLambda = [0.1, 0.2]\nload = [0, -0.1]\n', rest)
    ).sweep
    assert s.fixed == {"phi0": 0.3, "model": "intermediate-k0", "flux": 0.1}  # no poisson
    s = config.loads(
        sweep_file('task = "steady"\n[sweep.axes]\npressure_drop = [0.1]\nmodel = "linear"', rest)
    ).sweep
    assert s.fixed == {"model": "linear", "phi0": 0.3, "poisson": 0.2, "load": -0.05}
    # a loading history cannot be the load of the points, unless the sweep gives the load
    ramp = '[problem]\nload = { type = "ramp", end = -0.1, duration = 1 }\n[model]\nname = "linear"'
    issues = issues_of(sweep_file('task = "steady"\n[sweep.axes]\nphi0 = [0.3]\n', ramp))
    assert list(issues) == ["problem.load"] and "constant" in issues["problem.load"].expected
    study = config.loads(sweep_file('task = "steady"\n[sweep.axes]\nload = [-0.1]\n', ramp))
    assert study.problem.load == Ramp(0.0, -0.1, 1.0) and study.sweep.fixed == {"model": "linear"}


def test_a_file_with_a_sweep_still_describes_its_run(tmp_path):
    rest = '[model]\nname = "linear"\n[problem]\nload = -0.1\n[run]\nt_end = 1\ncells = 20\n'
    study = config.loads(sweep_file('task = "steady"\n[sweep.axes]\nload = [-0.1, -0.2]\n', rest))
    assert study.has_case and study.problem == Consolidation(-0.1)
    assert config.loads(config.dumps(study)) == study.replace(sweep=None)  # one run's inputs
    sweep_only = sweep_file('task = "steady"\n[sweep.axes]\nload = [-0.1]\n')
    issues = issues_of(sweep_only, need="run")
    assert set(issues) == {"model", "problem"} and "poromech sweep" in issues["model"].expected
    with pytest.raises(ValueError, match="no single run"):
        config.execute(config.loads(sweep_only), tmp_path)
    assert list(issues_of(rest, need="sweep")) == ["sweep"]


def test_cli_run_of_a_file_with_a_sweep_runs_its_case(tmp_path, capsys):
    from poromech import cli

    rest = '[model]\nname = "linear"\n[problem]\nload = -0.1\n[run]\nt_end = 1\ncells = 20\n'
    path = tmp_path / "both.toml"
    path.write_text(sweep_file('task = "steady"\n[sweep.axes]\nload = [-0.1]\n', rest))
    assert cli.main(["run", str(path), "--no-progress"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert f"run its [sweep] with: poromech sweep {path}" in out
    assert (tmp_path / "both.nc").is_file()
    path.write_text(sweep_file('task = "steady"\n[sweep.axes]\nload = [-0.1]\n'))
    assert cli.main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert "2 errors" in err and "'poromech sweep'" in err


def test_scheduler_becomes_the_executor(cluster):
    text = sweep_file(
        f'task = "steady"\nexecutor = "dask"\nscheduler = "{cluster.scheduler_address}"\n'
        "[sweep.axes]\nload = [-0.1, -0.2]\n"
    )
    s = config.loads(text).sweep
    assert s.executor == cluster.scheduler_address
    with pytest.raises(ValueError, match="network address.*--allow-network"):
        s.arguments()  # a file alone never makes poromech connect anywhere
    assert s.arguments(allow_network=True)[0] == Steady()
    ds = s.run(progress=False, allow_network=True)
    ref = steady_state(model("nonlinear-kKC"), Consolidation(np.array([-0.1, -0.2])), points=2)
    np.testing.assert_allclose(ds.delta, ref.delta, rtol=1e-12)

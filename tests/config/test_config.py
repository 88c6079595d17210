"""Run files: checked whole before any work, run as the API would, recorded beside the results."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

from poromech import config
from poromech.config import RunFileError, fits, schema
from poromech.material import Material
from poromech.models import MODELS, model
from poromech.problems import Consolidation, FluidDriven, Ramp, Table
from poromech.solver import SolverError, solve
from poromech.steady import max_values

ROOT = Path(__file__).resolve().parents[2]

# a small, quick study in laboratory units
SMALL = """
title = "small"

[material]
phi0 = 0.4
M = "20 kPa"
Lambda = "5 kPa"
k0 = "2e-13 m^2"
mu = "1 mPa s"
L = "2 mm"

[model]
name = "nonlinear-k0"

[problem]
type = "fluid-driven"
pressure_drop = "3 kPa"

[run]
t_end = "3 s"
times = { spacing = "linear", count = 7 }
cells = 30
rtol = 1e-5
atol = 1e-7
"""


def file_dataset(path):
    """The Dataset in a NetCDF file that poromech wrote: its variables and attributes."""
    import xarray as xr

    return xr.load_dataset(path, engine="h5netcdf")


def write(tmp_path: Path, text: str, name: str = "study.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def errors_of(text: str) -> dict[str, config.Issue]:
    with pytest.raises(RunFileError) as info:
        config.loads(text, source="test.toml")
    exc = info.value
    assert isinstance(exc, ValueError)
    for issue in exc.errors:  # every error is in the message, by its key
        assert str(issue) in str(exc)
        assert issue.key in str(exc)
    return {issue.key: issue for issue in exc.errors}


# --- the example ---------------------------------------------------------------------------------


def test_example_file_is_the_template():
    assert (ROOT / "examples" / "study.toml").read_text(encoding="utf-8") == config.template()


def test_template_is_valid_and_shows_every_key():
    study = config.loads(config.template())
    text = config.template()
    data = tomllib.loads(text)
    # the [sweep], the [[protocol]], the [fit] and the [soil] are shown commented
    assert set(data) == set(schema.SECTIONS) - {"sweep", "protocol", "fit", "soil"}
    for keys in (
        schema.MATERIAL_KEYS,
        schema.MODEL_KEYS,
        schema.PROBLEM_KEYS,
        schema.RUN_KEYS,
        schema.OUTPUT_KEYS,
        schema.SWEEP_KEYS,
        fits.FIT_KEYS,
    ):
        for key in keys:  # set, or shown in a comment
            assert f"{key} = " in text or f"[sweep.{key}]" in text, key
    for word in ("ramp", "table", "log", "linear", "fluid-driven", "[[protocol]]", *MODELS):
        assert word in text
    # its numbers, converted independently
    mat = study.material
    assert (mat.M, mat.k0, mat.mu, mat.L) == pytest.approx((1e4, 1e-12, 1e-3, 5e-3), rel=1e-15)
    assert mat.T_pe == pytest.approx(2.5, rel=1e-14)  # the comment's T_pe
    assert study.problem.load == Ramp(0.0, -5e3, 2.0)
    assert study.t_end == 20.0 and study.t_eval[0] == 0 and study.t_eval[1] == 0.01


# --- errors --------------------------------------------------------------------------------------

MALFORMED = """
titel = "typo"

[material]
phi0 = 1.5
M = "10 kPa"
L = "10 kPa"
k0 = true
Lx = 3

[model]
name = "nonlinear-kkc"

[problem]
type = "fluid-driven"
pressure_drop = "3 kPa"
flux = "1 um/s"
load = { type = "ramp", end = "-1 kPa", duration = "5 m" }

[run]
t_end = "-1 s"
cells = "many"
rtol = -1
times = ["0 s", "2 s", "1 s"]

[output]
netcdf = "out.txt"

[runn]
x = 1
"""


def test_malformed_file_reports_every_error_at_once():
    errors = errors_of(MALFORMED)
    expected = {
        # unknown keys
        "titel": "did you mean 'title'",
        "runn": "unknown key",
        "material.Lx": "unknown key",
        # out-of-range values
        "material.phi0": "(1e-06, 1 - 1e-06)",
        "run.rtol": "must lie in [1e-13, 0.1]",
        "run.t_end": "> 0",
        "run.times[2]": "after 2 s",
        # wrong types
        "material.k0": "[m^2]",
        "run.cells": "integer >= 3",
        "output.netcdf": ".nc",
        # wrong units
        "material.L": "wrong units: expected a length [m]",
        "problem.load.duration": "wrong units: expected a time [s]",
        # an unknown model, and both drives
        "model.name": "did you mean 'nonlinear-kKC'",
        "problem.flux": "exactly one of problem.pressure_drop and problem.flux",
    }
    assert set(errors) == set(expected)
    for key, fragment in expected.items():
        assert fragment in errors[key].expected, (key, errors[key])
    assert errors["material.L"].value == "10 kPa"
    assert errors["run.cells"].value == "many"
    assert "got a stress or pressure" in str(errors["material.L"])
    message = str(pytest.raises(RunFileError, config.loads, MALFORMED, source="x.toml").value)
    assert message.startswith("x.toml: 14 errors in the run file:")


BAD = {
    "unknown section": ("[materials]\nM = 1", "materials", "did you mean 'material'"),
    "material not a table": ('material = "soft"', "material", "table"),
    "Lambda and poisson": (
        "[material]\nLambda = 0.1\npoisson = 0.2",
        "material.poisson",
        "not both",
    ),
    "Lambda out of range": ("[material]\nLambda = 2.0", "material.Lambda", "(-M/2, M)"),
    "poisson range": ("[material]\npoisson = 0.5", "material.poisson", "(-1, 1/2)"),
    "not a quantity": ('[material]\nmu = "water"', "material.mu", '"1 mPa s"'),
    "no model": (None, "model", "[model]"),
    "model by parts, unknown law": (
        '[model]\nelasticity = "mooney-rivlin"',
        "model.elasticity",
        "linear, hencky",
    ),
    "name against parts": (
        '[model]\nname = "linear"\nkinematics = "exact"',
        "model.name",
        "drop the name",
    ),
    "model name not a string": ("[model]\nname = 3", "model.name", "string"),
    "unknown problem type": ('[problem]\ntype = "drained"\nload = -0.1', "problem.type", "one of"),
    "consolidation with a flux": (
        '[problem]\ntype = "consolidation"\nload = -0.1\nflux = 0.1',
        "problem.flux",
        "fluid-driven",
    ),
    "no load": ('[problem]\ntype = "consolidation"', "problem.load", "missing"),
    "fluid-driven without a drive": (
        '[problem]\ntype = "fluid-driven"',
        "problem.pressure_drop",
        "exactly one",
    ),
    "load past the limit": ("[problem]\nload = -5.0", "problem.load", "porosity"),
    "history past the limit": (
        '[problem]\nload = { type = "table", points = [[0, 0], [1, -0.1], [2, -5.0]] }',
        "problem.load",
        "at t = 2 s",
    ),
    "pressure drop past the limit": (
        "[problem]\npressure_drop = 50.0",
        "problem.pressure_drop",
        "porosity",
    ),
    "history without type": ("[problem]\nload = { end = -0.1 }", "problem.load.type", "ramp"),
    "history unknown key": (
        '[problem]\nload = { type = "ramp", end = -0.1, duration = 1, over = 2 }',
        "problem.load.over",
        "unknown key",
    ),
    "table not from zero": (
        '[problem]\nload = { type = "table", points = [[1, 0], [2, -0.1]] }',
        "problem.load.points[0][0]",
        "t = 0",
    ),
    "table pair": (
        '[problem]\nload = { type = "table", points = [[0, 0], [1]] }',
        "problem.load.points[1]",
        "pair",
    ),
    "table units": (
        '[problem]\nload = { type = "table", points = [[0, 0], ["1 s", "1 m"]] }',
        "problem.load.points[1][1]",
        "wrong units",
    ),
    "flux units": ('[problem]\nflux = "1 kPa"', "problem.flux", "a velocity"),
    "times past t_end": (
        "[run]\nt_end = 1\ntimes = [0, 2]",
        "run.times[1]",
        "within [0, run.t_end]",
    ),
    "times spacing": ('[run]\ntimes = { spacing = "cubic" }', "run.times.spacing", "log, linear"),
    "times count": ("[run]\ntimes = { count = 1.5 }", "run.times.count", "integer >= 2"),
    "times first": ("[run]\nt_end = 1\ntimes = { first = 2 }", "run.times.first", "below"),
    "times of linear spacing": (
        '[run]\ntimes = { spacing = "linear", first = 0.1 }',
        "run.times.first",
        "log",
    ),
    "cells as float": ("[run]\ncells = 100.0", "run.cells", "integer"),
    "atol with units": ('[run]\natol = "1 m"', "run.atol", "dimensionless"),
    "same output files": (
        '[output]\nnetcdf = "a.nc"\ninputs = "a.nc"',
        "output.inputs",
        ".toml",
    ),
    "title not a string": ("title = 3", "title", "string"),
}


@pytest.mark.parametrize("text, key, fragment", BAD.values(), ids=BAD.keys())
def test_each_kind_of_error_names_its_key(text, key, fragment):
    base = {"model": '[model]\nname = "nonlinear-k0"', "problem": "[problem]\nload = -0.1"}
    if text is not None:
        section = text.split("]", 1)[0].lstrip("[") if text.startswith("[") else ""
        base.pop(section, None)
    else:
        base.pop("model")
    source = "\n\n".join([t for t in (text,) if t] + list(base.values()))
    errors = errors_of(source)
    assert key in errors, errors
    assert fragment in str(errors[key]), errors[key]


def test_syntax_and_unreadable_files(tmp_path):
    with pytest.raises(RunFileError, match=r"line 2") as info:
        config.loads("[model]\nname = \n")
    assert info.value.errors[0].key == "(syntax)"
    with pytest.raises(RunFileError, match="cannot be read"):
        config.load(tmp_path / "missing.toml")


# --- a valid file reproduces the API --------------------------------------------------------


def test_valid_file_reproduces_the_api_exactly(tmp_path):
    path = write(tmp_path, SMALL)
    study = config.load(path)
    solution = config.execute(study, tmp_path / "out")

    mat = Material(phi0=0.4, M=2e4, Lambda=5e3, k0=2e-13, mu=1e-3, L=2e-3)
    direct = solve(
        model("nonlinear-k0", material=mat),
        FluidDriven(pressure_drop=3e3),
        3.0,
        np.linspace(0.0, 3.0, 7),
        cells=30,
        rtol=1e-5,
        atol=1e-7,
    )
    assert solution.success and solution.message == direct.message
    for name in ("t", "x_faces", *direct.series_names, *direct.profile_names):
        np.testing.assert_array_equal(getattr(solution, name), getattr(direct, name), name)
    assert (solution.nfev, solution.njev, solution.nlu) == (direct.nfev, direct.njev, direct.nlu)

    ds = file_dataset(tmp_path / "out" / "study.nc")
    np.testing.assert_array_equal(ds["delta"].values, direct.delta)
    np.testing.assert_array_equal(ds["phi"].values, direct.phi)
    inputs = (tmp_path / "out" / "study.inputs.toml").read_text(encoding="utf-8")
    assert ds.attrs["inputs"] == inputs
    assert ds.attrs["inputs_file"] == "study.inputs.toml"
    assert ds["t"].attrs["units"] == "s"


def test_loading_histories_reproduce_the_api(tmp_path):
    text = """
[model]
name = "linear"
[problem]
load = { type = "table", points = [["0 s", 0], ["0.2 s", -0.2], ["0.5 s", -0.1]] }
[run]
t_end = 1
times = [0, 0.1, 0.3, 0.6, 1]
cells = 20
"""
    study = config.loads(text)
    solution = config.execute(study, tmp_path)
    direct = solve(
        model("linear"),
        Consolidation(Table((0.0, 0.2, 0.5), (0.0, -0.2, -0.1))),
        1.0,
        [0, 0.1, 0.3, 0.6, 1],
        cells=20,
    )
    np.testing.assert_array_equal(solution.delta, direct.delta)
    np.testing.assert_array_equal(solution.load, [0.0, -0.1, -0.16666666666666669, -0.1, -0.1])
    ramp = Ramp(1.0, 3.0, 2.0)
    assert [ramp(t) for t in (-1.0, 0.0, 1.0, 2.0, 5.0)] == [1.0, 1.0, 2.0, 3.0, 3.0]
    table = Table((0.0, 1.0), (0.0, -2.0))
    assert [table(t) for t in (0.0, 0.25, 1.0, 9.0)] == [0.0, -0.5, -2.0, -2.0]


def test_defaults_are_filled_in(tmp_path):
    study = config.loads('[model]\nname = "linear"\n[problem]\nload = -0.1', stem="mine")
    assert study.material == Material()
    assert study.model == model("linear")
    assert study.problem == Consolidation(-0.1)
    assert study.t_end == Material().T_pe == 1.0
    assert (study.method, study.cells, study.rtol, study.atol) == ("engine", None, None, None)
    assert (study.tol, study.nodes) == (1e-6, None)
    t = study.t_eval
    assert t.size == 201 and t[0] == 0.0 and t[1] == pytest.approx(1e-4) and t[-1] == 1.0
    assert (study.netcdf, study.inputs) == ("mine.nc", "mine.inputs.toml")
    data = tomllib.loads(config.dumps(study))
    assert set(data["material"]) == {"phi0", "M", "Lambda", "k0", "mu", "L"}
    assert data["material"]["Lambda"] == f"{1 / 3!r} Pa"
    assert data["run"] == {
        "t_end": "1.0 s",
        "times": {"spacing": "log", "count": 200, "first": "0.0001 s"},
        "method": "engine",
        "tol": 1e-6,
    }
    assert data["model"] == {
        "name": "linear",
        "elasticity": "linear",
        "permeability": "constant",
        "kinematics": "linear",
    }


@pytest.mark.parametrize("name, parts", [(n, s.parts) for n, s in MODELS.items()])
def test_models_by_parts_are_the_named_models(name, parts):
    keys = ("elasticity", "permeability", "kinematics")
    text = "[model]\n" + "\n".join(f'{k} = "{v}"' for k, v in zip(keys, parts, strict=True))
    study = config.loads(text + '\n[material]\nphi0 = 0.3\n[problem]\nload = "-0.1 Pa"')
    assert study.model == model(name, phi0=0.3)


def test_a_custom_combination_of_parts():
    text = '[model]\nelasticity = "hencky"\nkinematics = "linear"\npermeability = "constant"'
    study = config.loads(text + "\n[problem]\nload = -0.1")
    assert study.model.name == "custom"
    assert type(study.model.elasticity).__name__ == "Hencky"
    assert study.model.kinematics == "linear"
    again = config.loads(config.dumps(study))
    assert again == study


# --- the resolved copy -----------------------------------------------------------------------

VARIANTS = {
    "template": config.template(),
    "small": SMALL,
    "flux with a ramp": """
[material]
phi0 = 0.3
M = "0.01 MPa"
poisson = 0.2
k0 = "1 um^2"
mu = "1 cP"
L = "0.5 cm"
[model]
elasticity = "linear"
permeability = "kozeny-carman"
name = "my gel"
[problem]
flux = { type = "ramp", start = "0 um/s", end = "1 um/s", duration = "1 min" }
load = "-100 Pa"
[run]
t_end = "10 min"
times = ["0 s", "1 s", "1 min", "10 min"]
[output]
netcdf = "results/flux.nc"
inputs = "results/flux.toml"
""",
    "constant as a table": """
[model]
name = "intermediate-kKC"
[problem]
type = "fluid-driven"
pressure_drop = { type = "constant", value = "0.25 Pa" }
load = { type = "table", points = [[0, 0], ["1 s", "-0.1 Pa"]] }
""",
}


@pytest.mark.parametrize("text", VARIANTS.values(), ids=VARIANTS.keys())
def test_resolved_copy_reloads_to_the_same_study(tmp_path, text):
    study = config.loads(text)
    resolved = config.dumps(study)
    again = config.loads(resolved)
    assert again == study
    np.testing.assert_array_equal(again.t_eval, study.t_eval)
    assert config.dumps(again) == resolved  # a fixed point
    # every value with a unit names its SI unit
    data = tomllib.loads(resolved)
    assert all(v.endswith((" Pa", " m", " m^2", " Pa s")) for k, v in data["material"].items()
               if k != "phi0")  # fmt: skip
    assert data["run"]["t_end"].endswith(" s")


def test_resolved_copy_written_beside_the_results_reloads(tmp_path):
    path = write(tmp_path, SMALL)
    study = config.load(path)
    config.execute(study, tmp_path)
    copy = tmp_path / "study.inputs.toml"
    assert config.load(copy) == study
    assert f"from {path}" in copy.read_text(encoding="utf-8")


def test_what_a_run_file_cannot_say():
    from poromech.laws.permeability import Constant
    from poromech.models import Model

    study = config.loads(SMALL)
    odd = study.replace(problem=Consolidation(lambda t: -0.1 * t))
    with pytest.raises(ValueError, match="Python function"):
        config.dumps(odd)

    class Stiff:
        def stress(self, J, material):
            return J - 1

        lateral_stress = stress

        def dstress(self, J, material):
            return 1.0 + 0 * J

    custom = Model(study.material, Stiff(), Constant())
    with pytest.raises(ValueError, match="not one a run file can name"):
        config.dumps(study.replace(model=custom))


def test_a_failed_run_writes_the_partial_solution(tmp_path):
    m = model("nonlinear-kKC", phi0=0.5)
    flux = 8 * float(max_values(m).flux)  # far above q_max (Eq. E1)
    text = f"""
[material]
phi0 = 0.5
[model]
name = "nonlinear-kKC"
[problem]
flux = {flux!r}
[run]
t_end = 1
cells = 40
"""
    study = config.loads(text)
    with pytest.raises(SolverError) as info:
        config.execute(study, tmp_path)
    ds = file_dataset(tmp_path / "study.partial.nc")
    assert ds.attrs["success"] == 0
    np.testing.assert_array_equal(ds["delta"].values, info.value.partial.delta)
    assert not (tmp_path / "study.nc").exists()
    # the resolved inputs are written with results only; the partial file carries them
    assert not (tmp_path / "study.inputs.toml").exists()
    assert config.loads(ds.attrs["inputs"]) == study
    # a second run does not overwrite what the first wrote, unless forced
    with pytest.raises(ValueError, match="study.partial.nc' exists already; give --force"):
        config.execute(study, tmp_path)
    with pytest.raises(SolverError):
        config.execute(study, tmp_path, force=True)


# --- the command line ---------------------------------------------------------------------------


def cli_run(capsys, *argv):
    from poromech import cli

    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_init_writes_the_template_and_refuses_to_overwrite(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = cli_run(capsys, "init")
    assert code == 0 and err == ""
    assert (tmp_path / "study.toml").read_text(encoding="utf-8") == config.template()
    assert "poromech run study.toml" in out
    code, out, err = cli_run(capsys, "init")
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "--force" in err
    code, _, _ = cli_run(capsys, "init", tmp_path / "other.toml")
    assert code == 0 and (tmp_path / "other.toml").is_file()
    (tmp_path / "study.toml").write_text("changed", encoding="utf-8")
    assert cli_run(capsys, "init", "--force")[0] == 0
    assert (tmp_path / "study.toml").read_text(encoding="utf-8") == config.template()


def test_cli_run_of_a_run_file_matches_execute(capsys, tmp_path):
    path = write(tmp_path, SMALL, "gel.toml")
    code, out, err = cli_run(capsys, "run", path, "--no-progress")
    assert code == 0, err
    assert "Wrote the resolved inputs to" in out and "gel.inputs.toml" in out
    ds = file_dataset(tmp_path / "gel.nc")
    expected = config.execute(config.load(path), tmp_path / "api")
    np.testing.assert_array_equal(ds["delta"].values, expected.delta)
    np.testing.assert_array_equal(ds["p"].values, expected.p)
    assert config.load(tmp_path / "gel.inputs.toml") == config.load(path)


def test_cli_run_of_the_init_template_with_a_ramp(capsys, tmp_path):
    path = tmp_path / "study.toml"
    assert cli_run(capsys, "init", path)[0] == 0
    text = path.read_text(encoding="utf-8")
    text = text.replace('count = 100, first = "10 ms"', 'count = 5, first = "1 s"')
    path.write_text(text, encoding="utf-8")
    code, out, err = cli_run(capsys, "run", path, "--no-progress")
    assert code == 0, err
    summary = " ".join(out.split())
    assert "ramped from 0 to -5000 Pa over 2 s" in summary
    assert "steady state under the final loads" in summary
    ds = file_dataset(tmp_path / "study.nc")
    assert ds.sizes["t"] == 6
    np.testing.assert_allclose(ds["load"].values, [0, -2500, -5000, -5000, -5000, -5000])


def test_cli_run_file_errors_all_listed_exit_2(capsys, tmp_path):
    path = write(tmp_path, MALFORMED, "bad.toml")
    code, out, err = cli_run(capsys, "run", path)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert lines[0] == f"poromech run: error: {path}: 14 errors in the run file:"
    assert len(lines) == 15
    for key in ("material.L", "model.name", "problem.flux", "run.cells", "titel"):
        assert any(line.strip().startswith(key) for line in lines[1:]), key
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_cli_run_file_and_options_exclude_each_other(capsys, tmp_path):
    path = write(tmp_path, SMALL)
    code, out, err = cli_run(capsys, "run", path, "--load", "-1 kPa", "--cells", "10")
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert "not both" in err and "--load" in err and "--cells" in err
    code, _, err = cli_run(capsys, "run", tmp_path / "none.toml")
    assert code == 2 and "cannot be read" in err


def test_cli_run_file_failure_exit_1_with_the_partial_solution(capsys, tmp_path):
    m = model("nonlinear-kKC", phi0=0.5)
    flux = 8 * float(max_values(m).flux)
    text = f'[material]\nphi0 = 0.5\n[model]\nname = "nonlinear-kKC"\n[problem]\nflux = {flux!r}'
    path = write(tmp_path, text + "\n[run]\nt_end = 1\ncells = 40\n")
    code, out, err = cli_run(capsys, "run", path)
    assert code == 1 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert "porosity" in err and str(tmp_path / "study.partial.nc") in err
    assert not (tmp_path / "study.inputs.toml").exists()  # inputs go with results only


def test_cli_options_accept_units(capsys):
    """--load "-5 kPa" etc. are the SI numbers: the same table as the plain options."""
    with_units = [
        "steady", "--model", "nonlinear-kKC", "--phi0", "30 %", "--M", "10 kPa",
        "--poisson", "0.2", "--k0", "1 um^2", "--mu", "1 cP", "--L", "5 mm",
        "--load", "-1 kPa", "--flux", "0.5 um/s", "--json",
    ]  # fmt: skip
    plain = [
        "steady", "--model", "nonlinear-kKC", "--phi0", "0.3", "--M", "10000",
        "--poisson", "0.2", "--k0", "1e-12", "--mu", "0.001", "--L", "0.005",
        "--load", "-1000", "--flux", "5e-7", "--json",
    ]  # fmt: skip
    import json

    code, out, err = cli_run(capsys, *with_units)
    assert code == 0, err
    a = json.loads(out)
    code, out, _ = cli_run(capsys, *plain)
    b = json.loads(out)
    for key in ("delta", "flux", "pressure_drop", "load"):
        assert a[key] == pytest.approx(b[key], rel=1e-12), key
    for key, value in b["material"].items():
        assert a["material"][key] == pytest.approx(value, rel=1e-14), key


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["steady", "--L", "10 kPa"], "--L: wrong units in '10 kPa': expected a length [m]"),
        (["steady", "--load", "-5 mm"], "--load: wrong units in '-5 mm': expected a stress"),
        (["steady", "--flux", "1 Pa"], "expected a velocity"),
        (["steady", "--mu", "1 Pa"], "expected a dynamic viscosity [Pa s]"),
        (["steady", "--phi0", "0.3 m"], "expected a dimensionless number"),
        (["run", "--t-end", "5 m"], "--t-end: wrong units"),
        (["run", "--t-end", "-1 s"], "> 0"),
        (["run", "--times", "0,1 m"], "wrong units in '1 m'"),
        (["steady", "--k0", "lots"], "invalid number or quantity"),
    ],
)
def test_cli_inconsistent_units_one_line_exit_2(capsys, argv, fragment):
    code, out, err = cli_run(capsys, *argv)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert fragment in lines[0]


def test_cli_times_with_units(capsys, tmp_path):
    out = tmp_path / "r.nc"
    argv = ["run", "--model", "linear", "--M", "2 Pa", "--load", "-0.2 Pa", "--cells", "10"]
    code, _, err = cli_run(capsys, *argv, "--t-end", "2 min", "--times", "0,30 s,1 min,2 min",
                           "--out", out)  # fmt: skip
    assert code == 0, err
    np.testing.assert_array_equal(file_dataset(out)["t"].values, [0.0, 30.0, 60.0, 120.0])


def _table_file(points: list[tuple[float, float]]) -> str:
    rows = ", ".join(f"[{t!r}, {v!r}]" for t, v in points)
    return (
        '[model]\nname = "nonlinear-kKC"\n[problem]\ntype = "consolidation"\n'
        f'load = {{ type = "table", points = [{rows}] }}\n'
    )


@pytest.mark.slow
def test_a_long_table_is_checked_in_one_pass_and_its_first_bad_point_named():
    """100,001 points (once quadratic: minutes); a load past the limit at t = 900 s is named."""
    n = 100_001
    points = [(0.01 * i, -0.1 * min(i / 100, 1.0)) for i in range(n)]
    study = config.loads(_table_file(points))
    assert study.problem.load(500.0) == pytest.approx(-0.1)
    points[90_000] = (900.0, -5.0)
    points[95_000] = (950.0, -6.0)
    with pytest.raises(RunFileError) as info:
        config.loads(_table_file(points))
    (issue,) = info.value.errors
    assert issue.key == "problem.load" and "(at t = 900 s)" in str(issue)
    assert "porosity vanishes" in str(issue)


@pytest.mark.parametrize(
    "section, key",
    [
        ('[output]\nnetcdf = "../escape.nc"', "output.netcdf"),
        ('[output]\nnetcdf = "/tmp/elsewhere.nc"', "output.netcdf"),
        ('[output]\ninputs = "sub/../../up.toml"', "output.inputs"),
        (
            '[sweep]\ntask = "steady"\nstore = "../points"\n[sweep.axes]\nload = [-0.1]',
            "sweep.store",
        ),
    ],
)
def test_outputs_stay_inside_the_run_files_folder(section, key):
    base = '[model]\nname = "linear"\n[problem]\nload = -0.1\n'
    with pytest.raises(RunFileError) as info:
        config.loads(base + section)
    assert [e.key for e in info.value.errors] == [key]
    assert "inside the run file's folder" in str(info.value)
    assert config.loads(base + '[output]\nnetcdf = "results/run.nc"').netcdf == "results/run.nc"


def test_a_run_never_overwrites_its_own_run_file(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(
        '[model]\nname = "linear"\n[problem]\nload = -0.1\n[run]\ncells = 10\nt_end = 0.1\n'
        '[output]\ninputs = "study.toml"\n',
        encoding="utf-8",
    )
    study = config.load(path)
    before = path.read_text(encoding="utf-8")
    with pytest.raises(ValueError, match="is the run file itself"):
        config.execute(study, tmp_path, force=True)
    assert path.read_text(encoding="utf-8") == before and not (tmp_path / "study.nc").exists()


def test_a_run_file_with_too_many_cells_names_the_key():
    with pytest.raises(RunFileError) as info:
        config.loads('[model]\nname = "linear"\n[problem]\nload = -0.1\n[run]\ncells = 100000000\n')
    (issue,) = info.value.errors
    assert issue.key == "run.cells" and "in [3, 100000]" in str(issue)


def test_a_run_file_asking_for_too_many_output_times_names_the_key():
    text = '[model]\nname = "linear"\n[problem]\nload = -0.1\n[run]\ntimes = { count = 10000000 }\n'
    with pytest.raises(RunFileError) as info:
        config.loads(text)
    assert [e.key for e in info.value.errors] == ["run.times.count"]

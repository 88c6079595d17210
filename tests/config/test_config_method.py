"""Run files choose the method: [run] method = "engine" (the default, as for every entry
point) or "finite-volume"."""

import tomllib

import pytest

import poromech as pm
from poromech import config
from poromech.config import RunFileError, Study
from poromech.models import model
from poromech.problems import Consolidation

CASE = """
[model]
name = "nonlinear-kKC"
[problem]
load = -0.5
[run]
t_end = 0.1
times = [0, 0.001, 0.01, 0.05, 0.1]
"""
TIMES = [0.0, 0.001, 0.01, 0.05, 0.1]


def case_text(run: str) -> str:
    return CASE + run + "\n"


def cli_run(capsys, *argv):
    from poromech import cli

    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def run_errors(run: str) -> dict[str, config.Issue]:
    with pytest.raises(RunFileError) as info:
        config.loads(case_text(run), source="test.toml")
    for issue in info.value.errors:  # each in the message, by its key
        assert issue.key in str(info.value) and str(issue) in str(info.value)
    return {issue.key: issue for issue in info.value.errors}


def test_the_default_is_the_engine_as_for_every_entry_point():
    study = config.loads(case_text(""))
    assert study.method == "engine" == pm.solving.DEFAULT_METHOD
    assert (study.cells, study.rtol, study.atol, study.tol, study.nodes) == (
        None, None, None, 1e-6, None
    )  # fmt: skip
    assert study.solve_options() == {"method": "engine", "tol": 1e-6}
    data = tomllib.loads(config.dumps(study))["run"]
    assert list(data) == ["t_end", "times", "method", "tol"]
    assert data["method"] == "engine"
    assert config.loads(case_text('method = "engine"')) == study


def test_cells_without_a_method_ask_for_the_finite_volumes():
    study = config.loads(case_text("cells = 40"))
    assert study.solve_options() == {  # (the tolerances: the default, by the solid fraction)
        "method": "finite-volume", "cells": 40
    }  # fmt: skip
    assert config.loads(case_text('method = "finite-volume"\ncells = 40')) == study


def test_the_former_name_of_the_engine_still_reads():
    with pytest.warns(DeprecationWarning, match="now called 'engine'"):
        study = config.loads(case_text('method = "lagrangian"'))
    assert study == config.loads(case_text('method = "engine"'))


def test_the_engine_defaults_to_tol():
    study = config.loads(case_text('method = "engine"'))
    assert (study.method, study.tol) == ("engine", pm.solving.accuracy.DEFAULT_TOL)
    assert (study.cells, study.rtol, study.atol, study.nodes) == (None, None, None, None)
    assert study.solve_options() == {"method": "engine", "tol": 1e-6}
    data = tomllib.loads(config.dumps(study))["run"]
    assert list(data) == ["t_end", "times", "method", "tol"]
    assert (data["method"], data["tol"]) == ("engine", 1e-6)


def test_the_engines_expert_settings_fill_in_their_defaults():
    study = config.loads(case_text('method = "engine"\nnodes = 24'))
    assert study.solve_options() == {
        "method": "engine", "rtol": 1e-6, "atol": 1e-8, "nodes": 24
    }  # fmt: skip
    study = config.loads(case_text('method = "engine"\natol = 1e-9'))
    assert study.solve_options() == {"method": "engine", "rtol": 1e-6, "atol": 1e-9}
    assert study.tol is None and study.nodes is None


ROUND_TRIPS = {
    "finite volumes": "cells = 40\nrtol = 1e-7",
    "engine to tol": 'method = "engine"\ntol = 3e-8',
    "engine, rtol": 'method = "engine"\nrtol = 1e-7\natol = 1e-10',
    "engine, nodes": 'method = "engine"\nnodes = 40',
}


@pytest.mark.parametrize("run", ROUND_TRIPS.values(), ids=ROUND_TRIPS.keys())
def test_the_resolved_inputs_reload_to_the_same_study(run):
    study = config.loads(case_text(run))
    resolved = config.dumps(study)
    again = config.loads(resolved)
    assert again == study
    assert again.solve_options() == study.solve_options()
    assert config.dumps(again) == resolved  # a fixed point
    other = "engine" if study.method == "finite-volume" else "finite-volume"
    assert f'method = "{study.method}"' in resolved and f'"{other}"' not in resolved


BAD = {
    "unknown method": ('method = "engin"', "run.method", "did you mean 'engine'?"),
    "method in capitals": ('method = "Finite-Volume"', "run.method", "'finite-volume'"),
    "method not a string": ("method = 1", "run.method", "engine, finite-volume"),
    "cells with the engine": (
        'method = "engine"\ncells = 40',
        "run.cells",
        "run.cells applies to the finite volumes only",
    ),
    "tol with cells": ("cells = 40\ntol = 1e-6", "run.tol", "applies to the engine only"),
    "tol with the finite volumes": (
        'method = "finite-volume"\ntol = 1e-6',
        "run.tol",
        "applies to the engine only",
    ),
    "nodes with cells": ("cells = 40\nnodes = 24", "run.nodes", "applies to the engine only"),
    "tol and rtol": (
        'method = "engine"\ntol = 1e-6\nrtol = 1e-6',
        "run.tol",
        "give either run.tol or run.rtol",
    ),
    "tol and nodes": (
        'method = "engine"\ntol = 1e-6\nnodes = 24\natol = 1e-9',
        "run.tol",
        "give either run.tol or run.atol, run.nodes",
    ),
    "tol too tight": ('method = "engine"\ntol = 1e-11', "run.tol", "in [1e-10, 0.01]"),
    "tol too loose": ('method = "engine"\ntol = 0.1', "run.tol", "in [1e-10, 0.01]"),
    "tol zero": ('method = "engine"\ntol = 0', "run.tol", "in [1e-10, 0.01]"),
    "tol not a number": ('method = "engine"\ntol = true', "run.tol", "a number"),
    "too few nodes": ('method = "engine"\nnodes = 1', "run.nodes", "integer >= 2"),
    "too many nodes": ('method = "engine"\nnodes = 513', "run.nodes", "in [2, 512]"),
    "nodes not an integer": ('method = "engine"\nnodes = 24.0', "run.nodes", "integer"),
    "engine rtol negative": ('method = "engine"\nrtol = -1e-6', "run.rtol", "in [1e-13, 0.1]"),
}


@pytest.mark.parametrize("run, key, fragment", BAD.values(), ids=BAD.keys())
def test_each_bad_combination_names_its_key(run, key, fragment):
    errors = run_errors(run)
    assert set(errors) == {key}, errors
    assert fragment in errors[key].expected, errors[key]


def test_a_study_built_in_python_refuses_settings_its_method_does_not_take():
    base = {"material": pm.Material(), "model": model("linear"), "problem": Consolidation(-0.1)}
    with pytest.raises(ValueError, match="cells applies to the finite volumes only"):
        Study(**base, t_end=1.0, method="engine", cells=40)
    with pytest.raises(ValueError, match="tol applies to the engine only"):
        Study(**base, t_end=1.0, cells=40, tol=1e-6)
    with pytest.raises(ValueError, match="unknown method 'spectral'"):
        Study(**base, t_end=1.0, method="spectral")
    grid = Study(**base, t_end=1.0, method="finite-volume")  # (its defaults filled in)
    assert grid.solve_options() == {
        "method": "finite-volume", "cells": 500
    }  # fmt: skip
    engine = Study(**base, t_end=1.0, tol=1e-6)
    assert engine.solve_options() == {"method": "engine", "tol": 1e-6}
    again = config.loads(config.dumps(engine))  # (its times' first is filled in)
    assert again.solve_options() == engine.solve_options()
    assert again == engine.replace(times=again.times)


def test_a_run_file_on_the_engine_writes_what_solve_gives(tmp_path):
    path = tmp_path / "engine.toml"
    path.write_text(case_text('method = "engine"\ntol = 1e-5'), encoding="utf-8")
    study = config.load(path)
    solution = config.execute(study, tmp_path)
    expected = pm.solve(
        model("nonlinear-kKC"), Consolidation(-0.5), 0.1, TIMES, method="engine", tol=1e-5
    )
    assert expected.error is not None and expected.error.met
    assert solution == expected  # the estimate included
    assert pm.read_netcdf(tmp_path / "engine.nc") == expected
    assert expected.x_faces.shape == (len(TIMES), 0)  # the engine's: no cells
    assert config.load(tmp_path / "engine.inputs.toml") == study


def test_a_run_file_on_the_engine_with_expert_settings(tmp_path):
    path = tmp_path / "expert.toml"
    path.write_text(case_text('method = "engine"\nrtol = 1e-7\nnodes = 24'), "utf-8")
    solution = config.execute(config.load(path), tmp_path)
    expected = pm.solve(
        model("nonlinear-kKC"),
        Consolidation(-0.5),
        0.1,
        TIMES,
        method="engine",
        rtol=1e-7,
        atol=1e-8,
        nodes=24,
    )
    assert solution == expected and expected.error is None
    assert expected.x.shape[-1] == 25  # 24 intervals
    assert pm.read_netcdf(tmp_path / "expert.nc") == expected


def test_poromech_run_of_a_run_file_on_the_engine_says_so(capsys, tmp_path):
    path = tmp_path / "engine.toml"
    path.write_text(case_text('method = "engine"\ntol = 1e-5'), encoding="utf-8")
    code, out, err = cli_run(capsys, "run", path, "--no-progress")
    assert code == 0, err
    solution = pm.read_netcdf(tmp_path / "engine.nc")
    text = " ".join(out.split())
    error = solution.error
    assert (
        f"on the engine ({error.nodes} Chebyshev intervals) to tol = 1e-05, estimated error "
        f"{error.largest:.2g}:" in text
    )
    assert "cells" not in text
    code, out, err = cli_run(capsys, "run", path, "--method", "engine", "--force")
    assert code == 2 and "not both" in err and "--method" in err


def test_the_templates_engine_settings_are_valid():
    text = config.template()
    assert 'method = "engine"' in text and "\ntol = 1e-6 " in text
    assert "#   nodes = 64 " in text and "#   cells = 200 " in text
    run = 'method = "engine"\ntimes = { spacing = "log", count = 100, first = "10 ms" }\n'
    head = text[: text.index("[run]")]
    engine = config.loads(head + "[run]\n" + run + "tol = 1e-6\n")
    assert engine.solve_options() == {"method": "engine", "tol": 1e-6}
    expert = config.loads(head + "[run]\n" + run + "rtol = 1e-6\natol = 1e-8\nnodes = 64\n")
    assert expert.solve_options() == {
        "method": "engine", "rtol": 1e-6, "atol": 1e-8, "nodes": 64
    }  # fmt: skip


@pytest.mark.parametrize("value", ["[]", "{}", "3", "true"])
def test_a_method_of_the_wrong_type_is_a_run_file_error(value):
    # (a list once reached the alias table and raised TypeError: unhashable type)
    with pytest.raises(config.RunFileError, match=r"run.method = .*expected one of engine"):
        config.loads(f"[material]\nphi0 = 0.5\n[run]\nmethod = {value}\n")

"""Run files of the radial bodies ([problem] type = "sphere", "unconfined", "swelling",
"cavity"): each is the API's problem, writes back to itself, and runs through
``poromech run`` to a NetCDF file equal to pm.solve's; their bad keys are named."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm
from poromech import cli, config
from poromech.config import RunFileError

CASE = """
[material]
phi0 = 0.5
M = "1 kPa"
poisson = 0.25
k0 = "1e-12 m^2"
mu = "1 mPa*s"
L = "1 mm"

[model]
name = "nonlinear-kKC"

[problem]
{problem}

[run]
t_end = "0.5 s"
times = ["0.05 s", "0.2 s", "0.5 s"]
nodes = 16
"""
PROBLEMS = {
    "sphere": ('type = "sphere"\nload = "-300 Pa"',
               pm.SphereConsolidation(load=-300.0)),
    "unconfined": ('type = "unconfined"\n'
                   'load = { type = "ramp", end = "-50 Pa", duration = "0.1 s" }\n'
                   'thickness = "0.2 mm"\nradius = "1.5 mm"',
                   pm.UnconfinedCompression(load=pm.Ramp(0.0, -50.0, 0.1), thickness=2e-4,
                                            radius=1.5e-3)),
    "swelling": ('type = "swelling"\ngeometry = "cylinder"\nbath_pressure = "150 Pa"',
                 pm.FreeSwelling(geometry=pm.Cylinder(outer=1e-3), bath_pressure=150.0)),
    "cavity": ('type = "cavity"\ngeometry = "sphere"\ninner = "0.25 mm"\nflux = "1e-7 m/s"'
               '\nouter = "fixed"',
               pm.CavityInjection(geometry=pm.Sphere(inner=2.5e-4, outer=1e-3), flux=1e-7,
                                  outer="fixed")),
}  # fmt: skip


@pytest.mark.parametrize("kind", PROBLEMS)
def test_a_radial_run_file_is_the_api_s_problem_and_writes_back(kind):
    table, problem = PROBLEMS[kind]
    study = config.loads(CASE.format(problem=table))
    assert study.problem == problem
    assert study.solve_options() == {"nodes": 16}
    assert config.loads(config.dumps(study)) == study


@pytest.mark.parametrize("kind", ["sphere", "unconfined"])
def test_a_radial_run_file_runs_to_the_api_s_solution(kind, tmp_path, capsys):
    import xarray as xr

    table, problem = PROBLEMS[kind]
    path = tmp_path / "body.toml"
    path.write_text(CASE.format(problem=table))
    assert cli.main(["run", str(path)]) == 0
    out = capsys.readouterr().out
    assert f"Ran a {type(problem).__name__}" in out and "outer radius" in out
    study = config.load(path)
    alone = pm.solve(study.model, problem, study.t_end, study.t_eval, nodes=16)
    with xr.open_dataset(tmp_path / "body.nc", engine="h5netcdf") as ds:
        np.testing.assert_allclose(ds["r"].values, alone.r, rtol=1e-12)
        np.testing.assert_allclose(ds["lambda_z"].values, alone.lambda_z, rtol=1e-12)
        assert ds["p"].attrs["units"] == "Pa"
        assert f'type = "{kind}"' in ds.attrs["inputs"]


def test_a_radial_run_file_takes_the_finite_volumes():
    table, problem = PROBLEMS["sphere"]
    text = CASE.format(problem=table).replace("nodes = 16", 'method = "finite-volume"\ncells = 40')
    study = config.loads(text)
    assert study.solve_options() == {"method": "finite-volume", "cells": 40}
    assert config.loads(config.dumps(study)) == study


@pytest.mark.parametrize(
    ("kind", "change", "key"),
    [
        ("sphere", lambda s: s.replace('load = "-300 Pa"', 'load = "-300 Pa"\nthickness = 1'),
         "problem.thickness"),
        ("sphere", lambda s: s.replace('load = "-300 Pa"', 'load = "-300 m"'), "problem.load"),
        ("unconfined", lambda s: s.replace('thickness = "0.2 mm"\n', ""), "problem.thickness"),
        ("swelling", lambda s: s.replace('"cylinder"', '"cube"'), "problem.geometry"),
        ("swelling", lambda s: s.replace('bath_pressure = "150 Pa"', 'axial = "free"'),
         "problem.bath_pressure"),
        ("cavity", lambda s: s.replace('flux = "1e-7 m/s"', 'pressure_drop = "1 kPa"'),
         "problem.pressure_drop"),
        ("cavity", lambda s: s.replace('inner = "0.25 mm"', 'inner = "2 mm"'), "problem"),
        ("sphere", lambda s: s.replace("nodes = 16", "tol = 1e-6"), "run.tol"),
        ("sphere", lambda s: s.replace("nodes = 16", 'method = "fv"'), "run.method"),
    ],
)  # fmt: skip
def test_a_bad_radial_run_file_names_the_key(kind, change, key):
    with pytest.raises(RunFileError) as caught:
        config.loads(change(CASE.format(problem=PROBLEMS[kind][0])))
    assert any(issue.key == key for issue in caught.value.errors), caught.value


def test_a_radial_key_in_a_slab_s_problem_is_named():
    text = CASE.format(problem='type = "consolidation"\nload = "-100 Pa"\nthickness = "1 mm"')
    with pytest.raises(RunFileError) as caught:
        config.loads(text)
    assert any(issue.key == "problem.thickness" for issue in caught.value.errors)


def test_radial_studies_write_back_what_they_hold():
    """Found in review: a disc under a RampHold could not be written, a Study with
    method="engine" read back unequal, a tol was kept and then dropped, and a cavity at a
    pressure drop failed inside the writer. A RampHold is written as the ramp it is, the
    collocation's method is written as none, a tol is refused, and so is the cavity."""
    study = config.loads(CASE.format(problem=PROBLEMS["sphere"][0]))
    disc = pm.UnconfinedCompression(displacement=pm.RampHold(1e-5, 0.1), thickness=1e-3)
    back = config.loads(config.dumps(study.replace(problem=disc))).problem
    assert back.displacement == pm.Ramp(0.0, 1e-5, 0.1)
    assert all(back.value(t) == disc.value(t) for t in (0.0, 0.05, 0.1, 1.0))
    engine = study.replace(method="engine")
    assert engine.method is None and config.loads(config.dumps(engine)) == engine
    with pytest.raises(ValueError, match="tol = 1e-06: a radial body takes"):
        study.replace(tol=1e-6)
    shell = pm.CavityInjection(geometry=pm.Sphere(inner=2e-4, outer=1e-3), pressure_drop=10.0)
    with pytest.raises(ValueError, match="no transient to write"):
        config.dumps(study.replace(problem=shell))

"""The poromech command line: outputs against the library, help texts, errors."""

import argparse
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from poromech import cli
from poromech.material import Material
from poromech.models import MODELS, model
from poromech.problems import Consolidation, FluidDriven
from poromech.results import read_netcdf
from poromech.steady import steady_state

# 6 significant digits in the table
TABLE_REL = 1e-5


def file_dataset(path):
    """The Dataset in a NetCDF file that poromech wrote: its variables and attributes."""
    import xarray as xr

    return xr.load_dataset(path, engine="h5netcdf")


def run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def table_values(out: str) -> dict[str, float]:
    """symbol -> value from the rows of the steady table (columns split by 2+ spaces)."""
    values = {}
    for line in out.splitlines():
        parts = re.split(r"\s{2,}", line.strip())
        if len(parts) >= 4 and parts[1] in ("delta*", "q*", "Delta p*", "sigma'*"):
            values[parts[1]] = float(parts[2])
    return values


def table_scaled(out: str) -> dict[str, float]:
    values = {}
    for line in out.splitlines():
        parts = re.split(r"\s{2,}", line.strip())
        if len(parts) >= 6 and parts[1] in ("delta*", "q*", "Delta p*", "sigma'*"):
            values[parts[1]] = float(parts[4])
    return values


LOADINGS = [
    (["--pressure-drop", "0.3"], lambda: FluidDriven(pressure_drop=0.3)),
    (["--flux", "0.05"], lambda: FluidDriven(flux=0.05)),
    (["--load", "-0.2"], lambda: Consolidation(load=-0.2)),
    (
        ["--pressure-drop", "0.2", "--load", "-0.1"],
        lambda: FluidDriven(pressure_drop=0.2, load=-0.1),
    ),
]


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("loading", LOADINGS, ids=["dp", "flux", "consolidation", "dp+load"])
def test_steady_table_matches_library(capsys, name, loading):
    options, make_problem = loading
    code, out, err = run(capsys, "steady", "--model", name, "--phi0", "0.4", *options)
    assert code == 0, err
    assert err == ""
    state = steady_state(model(name, phi0=0.4), make_problem())
    got = table_values(out)
    assert got.keys() == {"delta*", "q*", "Delta p*", "sigma'*"}
    for symbol, expected in [
        ("delta*", state.delta),
        ("q*", state.flux),
        ("Delta p*", state.pressure_drop),
        ("sigma'*", state.load),
    ]:
        assert got[symbol] == pytest.approx(float(expected), rel=TABLE_REL, abs=1e-12), symbol
    assert name in out


def test_steady_linear_closed_form_with_units(capsys):
    """Independent of the library: the linear model's steady state (Eqs. 62-66).

    delta* = Delta p L / (2 M) and q* = k0 Delta p / (mu L); checks that every
    material option reaches the model.
    """
    M, L, k0, mu, dp = 2.0, 3.0, 5.0, 7.0, 0.4
    argv = ["steady", "--model", "linear", "--M", M, "--L", L, "--k0", k0, "--mu", mu]
    code, out, err = run(capsys, *map(str, argv), "--pressure-drop", str(dp), "--json")
    assert code == 0, err
    result = json.loads(out)
    assert result["delta"] == pytest.approx(dp * L / (2 * M), rel=1e-10)
    assert result["flux"] == pytest.approx(k0 * dp / (mu * L), rel=1e-10)
    assert result["pressure_drop"] == pytest.approx(dp, rel=1e-12)
    assert result["material"] == pytest.approx(
        {"phi0": 0.5, "M": M, "Lambda": M * 0.25 / 0.75, "k0": k0, "mu": mu, "L": L}
    )


def test_steady_json_matches_library(capsys):
    code, out, err = run(
        capsys, "steady", "--model", "nonlinear-kKC", "--phi0", "0.5", "--pressure-drop", "0.5",
        "--json",
    )  # fmt: skip
    assert code == 0, err
    result = json.loads(out)
    state = steady_state(model("nonlinear-kKC", phi0=0.5), FluidDriven(pressure_drop=0.5))
    assert result["model"] == "nonlinear-kKC"
    assert result["problem"] == "fluid-driven"
    assert result["imposed"] == "pressure_drop"
    for key in ("delta", "flux", "pressure_drop", "load"):
        assert result[key] == pytest.approx(float(getattr(state, key)), rel=1e-12, abs=1e-15)
    assert result["material"]["phi0"] == 0.5


def test_steady_json_consolidation_and_flux_kinds(capsys):
    code, out, _ = run(capsys, "steady", "--model", "linear", "--load", "-0.3", "--json")
    assert code == 0
    result = json.loads(out)
    assert result["problem"] == "consolidation"
    # linear consolidation (Eq. 54): delta* = -sigma'* L / M, no flow at steady state
    assert result["delta"] == pytest.approx(0.3, rel=1e-12)
    assert result["flux"] == pytest.approx(0.0, abs=1e-14)
    code, out, _ = run(capsys, "steady", "--model", "nonlinear-k0", "--flux", "0.1", "--json")
    assert code == 0
    assert json.loads(out)["imposed"] == "flux"
    assert json.loads(out)["flux"] == pytest.approx(0.1, rel=1e-10)


def test_steady_dimensional_material_table(capsys):
    """SI material: the table adds the paper's scaled values beside the SI ones."""
    opts = ["--M", "1e4", "--poisson", "0.2", "--k0", "1e-12", "--mu", "1e-3", "--L", "5e-3"]
    code, out, err = run(
        capsys, "steady", "--model", "nonlinear-kKC", *opts, "--pressure-drop", "2000"
    )
    assert code == 0, err
    material = Material(phi0=0.5, M=1e4, poisson=0.2, k0=1e-12, mu=1e-3, L=5e-3)
    state = steady_state(
        model("nonlinear-kKC", material=material), FluidDriven(pressure_drop=2000.0)
    )
    values, scaled = table_values(out), table_scaled(out)
    assert values["delta*"] == pytest.approx(float(state.delta), rel=TABLE_REL)
    assert values["q*"] == pytest.approx(float(state.flux), rel=TABLE_REL)
    assert scaled["delta*"] == pytest.approx(float(state.delta) / 5e-3, rel=TABLE_REL)
    assert scaled["Delta p*"] == pytest.approx(0.2, rel=TABLE_REL)
    assert scaled["q*"] == pytest.approx(
        float(state.flux) * 1e-3 * 5e-3 / (1e-12 * 1e4), rel=TABLE_REL
    )


@pytest.mark.parametrize("name", ["linear", "nonlinear-kKC"])
def test_steady_fields_csv(capsys, tmp_path, name):
    path = tmp_path / "profiles.csv"
    code, out, err = run(
        capsys, "steady", "--model", name, "--flux", "0.1", "--fields", str(path), "--points", "37"
    )
    assert code == 0, err
    assert str(path) in out
    header = path.read_text().splitlines()[0]
    assert header.split(",") == ["x", "X", "phi", "J", "u_s", "sigma_xx", "sigma_yy", "p"]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape == (37, 8)
    state = steady_state(model(name), FluidDriven(flux=0.1), points=37)
    for column, field in zip(data.T, header.split(","), strict=True):
        np.testing.assert_allclose(column, getattr(state.fields, field), rtol=1e-15, atol=1e-300)


def test_steady_fields_with_json_reports_the_file(capsys, tmp_path):
    path = tmp_path / "f.csv"
    code, out, _ = run(capsys, "steady", "--load", "-0.1", "--json", "--fields", str(path))
    assert code == 0
    assert json.loads(out)["fields_file"] == str(path)
    assert path.exists()


# --- help ------------------------------------------------------------------------------------


def _subparsers(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices
    return {}


def test_help_lists_commands(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0
    for command in ("steady", "run", "plot", "reproduce", "animate"):
        assert command in out
    assert "dimensionless" in out


def test_every_option_is_documented():
    parser = cli.build_parser()
    commands = _subparsers(parser)
    assert set(commands) >= {"steady", "run", "plot", "reproduce", "animate"}
    assert "demo" not in commands  # replaced by reproduce
    for name, sub in commands.items():
        for action in sub._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help and len(action.help) > 15, f"{name} {action.option_strings}"


@pytest.mark.parametrize(
    "option, words",
    [
        ("--load", ["[Pa]", "negative", "compression"]),
        ("--pressure-drop", ["[Pa]", "positive", "p(delta) - p(L)"]),
        ("--flux", ["[m/s]", "positive"]),
        ("--phi0", ["(1e-6, 1 - 1e-6)"]),
        ("--M", ["[Pa]"]),
        ("--Lambda", ["[Pa]"]),
        ("--poisson", ["(-1, 1/2)"]),
        ("--k0", ["[m^2]"]),
        ("--mu", ["[Pa s]"]),
        ("--L", ["[m]"]),
        ("--json", ["JSON"]),
        ("--fields", ["CSV", "sigma_xx"]),
        ("--points", ["points"]),
        ("--model", list(MODELS)),
    ],
)
def test_steady_help_gives_units_and_signs(capsys, option, words):
    code, out, _ = run(capsys, "steady", "--help")
    assert code == 0
    text = " ".join(out.split())  # undo line wrapping
    assert option in text
    help_of = {a.dest: a.help for a in _subparsers(cli.build_parser())["steady"]._actions}
    dest = option.lstrip("-").replace("-", "_")
    for word in words:  # the choices of --model are listed by argparse, not in its help
        assert word in (text if option == "--model" else help_of[dest]), (option, word)


def test_reproduce_and_animate_help(capsys):
    code, out, _ = run(capsys, "reproduce", "--help")
    assert code == 0
    for option in ("--out", "--fast", "--workers", "--no-progress"):
        assert option in out
    code, out, _ = run(capsys, "animate", "--help")
    assert code == 0
    for option in ("--out", "--model", "--load", "--pressure-drop", "--frames", "--fast"):
        assert option in out


# --- errors ----------------------------------------------------------------------------------

BAD = {
    "unknown model": (["steady", "--model", "bogus"], "invalid choice"),
    "non-numeric": (["steady", "--phi0", "abc"], "invalid number"),
    "not finite": (["steady", "--pressure-drop", "nan"], "finite"),
    "phi0 too large": (["steady", "--phi0", "1.5"], "phi0"),
    "phi0 zero": (["steady", "--phi0", "0"], "phi0"),
    "negative modulus": (["steady", "--M", "-1", "--load", "-0.1"], "M"),
    "Lambda and poisson": (["steady", "--Lambda", "0.2", "--poisson", "0.2"], "not allowed"),
    "both drives": (["steady", "--pressure-drop", "0.5", "--flux", "0.1"], "not allowed"),
    "compression past the limit": (
        ["steady", "--model", "nonlinear-k0", "--load", "-5"],
        "load",
    ),
    "tension past Hencky's limit": (["steady", "--model", "nonlinear-k0", "--load", "0.5"], ""),
    "pressure drop past the limit": (
        ["steady", "--model", "nonlinear-kKC", "--pressure-drop", "50"],
        "",
    ),
    "too few points": (["steady", "--points", "1"], "points"),
    "unknown command": (["bogus"], "invalid choice"),
    "no command": ([], "required"),
    "unknown option": (["steady", "--bogus"], "unrecognized"),
    "animate past the limit": (["animate", "--pressure-drop", "50"], ""),
    "animate tension past Hencky's limit": (
        ["animate", "--model", "nonlinear-k0", "--load", "0.5"],
        "--load",
    ),
    "reproduce no workers": (["reproduce", "--workers", "0"], ">= 1"),
    "run pressure drop past the limit": (
        ["run", "--model", "nonlinear-kKC", "--pressure-drop", "50"],
        "pressure_drop",
    ),
    "run tension past Hencky's limit": (["run", "--model", "nonlinear-k0", "--load", "0.5"], ""),
    "run phi0 out of range": (["run", "--phi0", "1"], "phi0"),
    "run t-end zero": (["run", "--t-end", "0"], "> 0"),
    "run negative rtol": (["run", "--rtol=-1e-6"], "> 0"),
    "run too few cells": (["run", "--cells", "2"], "in [3, 100000]"),
    "run times past t_end": (["run", "--t-end", "1", "--times", "0,2"], "--times"),
    "run unknown method": (["run", "--method", "lagrange"], "invalid choice: 'lagrange'"),
    "run tol on the finite volumes": (
        ["run", "--cells", "40", "--tol", "1e-6"],
        "--tol applies to the engine only",
    ),
    "run nodes on the finite volumes": (
        ["run", "--method", "finite-volume", "--nodes", "24"],
        "--nodes applies to the engine only",
    ),
    "run cells on the engine": (
        ["run", "--method", "engine", "--cells", "40"],
        "--cells applies to the finite volumes only",
    ),
    "run tol and rtol": (
        ["run", "--method", "engine", "--tol", "1e-6", "--rtol", "1e-6"],
        "give either --tol or --rtol",
    ),
    "run tol too loose": (
        ["run", "--method", "engine", "--tol", "0.1"],
        "--tol must lie in [1e-10, 0.01]",
    ),
    "run tol negative": (["run", "--method", "engine", "--tol=-1e-6"], "> 0"),
    "run too many nodes": (["run", "--method", "engine", "--nodes", "513"], "in [2, 512]"),
    "run too few nodes": (["run", "--method", "engine", "--nodes", "1"], "in [2, 512]"),
    "run negative time": (["run", "--times=-1,0.5"], ">= 0"),
    "run bad times": (["run", "--times", "0.1,,0.2"], "comma-separated"),
    "run both drives": (["run", "--pressure-drop", "0.5", "--flux", "0.1"], "not allowed"),
    "law parameter the laws lack": (
        ["steady", "--load", "-0.1", "--law-param", "beta=0.5"],
        "--law-param beta=0.5: unknown law parameter 'beta' for the hencky",
    ),
    "law parameter out of range": (
        ["steady", "--elasticity", "holmes-mow", "--law-param", "beta=-1"],
        "(valid range: beta >= 0)",
    ),
    "unknown law parameter": (
        ["steady", "--law-param", "betta=1"],
        "unknown law parameter 'betta'; the laws' parameters are: beta (holmes-mow elasticity)",
    ),
    "law parameter without a value": (["steady", "--law-param", "beta"], "NAME=VALUE"),
    "law parameter twice": (
        ["steady", "--elasticity", "holmes-mow", "--law-param", "beta=1", "beta=2"],
        "beta is given twice",
    ),
    "unknown law": (["steady", "--permeability", "darcy"], "invalid choice"),
    "plot missing file": (["plot", "nothere.nc"], "no such file"),
    "plot no file": (["plot"], "required"),
}


@pytest.mark.parametrize("argv, fragment", BAD.values(), ids=BAD.keys())
def test_bad_arguments_exit_2_with_one_line(capsys, tmp_path, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)  # animate must not get as far as writing anything
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("poromech")
    assert "error:" in lines[0]
    assert fragment in lines[0]
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_steady_with_the_lab_laws_and_their_shape_parameters(capsys):
    from poromech.laws import HolmesMowElasticity, HolmesMowPermeability
    from poromech.models import Model

    argv = ["steady", "--elasticity", "holmes-mow", "--permeability", "holmes-mow"]
    argv += ["--law-param", "beta=0.5", "kappa=3", "--pressure-drop", "0.3", "--json"]
    code, out, _ = run(capsys, *argv)
    assert code == 0
    m = Model(Material(), HolmesMowElasticity(beta=0.5), HolmesMowPermeability(kappa=3.0))
    state = steady_state(m, FluidDriven(pressure_drop=0.3))
    data = json.loads(out)
    assert (data["model"], data["elasticity"], data["permeability"]) == (
        "custom",
        "holmes-mow",
        "holmes-mow",
    )
    assert data["law_parameters"] == {"beta": 0.5, "kappa": 3.0, "m_k": 1.5}
    assert data["delta"] == pytest.approx(state.delta, rel=1e-12)
    assert data["flux"] == pytest.approx(state.flux, rel=1e-12)
    code, out, _ = run(capsys, *argv[:-1])  # the table names the laws with their parameters
    assert "Holmes-Mow (beta = 0.5) elasticity, Holmes-Mow (kappa = 3, m_k = 1.5)" in out


def test_unwritable_fields_file(capsys, tmp_path):
    code, _, err = run(
        capsys, "steady", "--load", "-0.1", "--fields", str(tmp_path / "missing" / "f.csv")
    )
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert "--fields" in err


def test_console_exit_status_and_stderr():
    """Through a real interpreter: the status reaches the shell, no traceback."""
    run_ = subprocess.run(
        [sys.executable, "-m", "poromech", "steady", "--phi0", "2"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run_.returncode == 2
    assert run_.stdout == ""
    assert len(run_.stderr.strip().splitlines()) == 1
    assert "phi0" in run_.stderr


# --- run -------------------------------------------------------------------------------------

#: Small runs: few cells, a short time.
SMALL = ["--cells", "40", "--t-end", "0.1"]


def default_times(t_end: float) -> np.ndarray:
    """The documented default output times: 0 and 200 log-spaced from 1e-4 t_end to t_end."""
    return np.concatenate([[0.0], np.geomspace(1e-4 * t_end, t_end, 200)])


def summary_number(out: str, symbol: str) -> float:
    """The value printed as '<symbol> = <number>' in the run summary."""
    text = " ".join(out.split())
    match = re.search(rf"(?<![\w*]){re.escape(symbol)} = (-?[0-9.eE+-]+)", text)
    assert match, (symbol, text)
    return float(match.group(1).rstrip("."))


def test_run_writes_netcdf_matching_solve(capsys, tmp_path):
    path = tmp_path / "run.nc"
    argv = ["run", "--model", "nonlinear-kKC", "--phi0", "0.5", "--load", "-0.5", *SMALL]
    code, out, err = run(capsys, *argv, "--out", str(path))
    assert code == 0, err
    assert err == ""  # no progress bar: stderr is not a terminal

    from poromech.solver import solve

    m = model("nonlinear-kKC", phi0=0.5)
    problem = Consolidation(load=-0.5)
    expected = solve(m, problem, 0.1, default_times(0.1), cells=40)
    ds = file_dataset(path)
    np.testing.assert_allclose(ds["t"].values, expected.t, rtol=1e-15)
    np.testing.assert_allclose(ds["delta"].values, expected.delta, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(ds["phi"].values, expected.phi, rtol=1e-12)
    assert ds.attrs["model"] == "nonlinear-kKC"
    assert ds.attrs["problem"] == "Consolidation"
    assert ds.attrs["load"] == -0.5
    assert ds.attrs["material_phi0"] == 0.5
    assert ds.attrs["success"] == 1
    assert read_netcdf(path) == expected  # the file gives back the solution, exactly

    # the summary: the final values, the work done, the steady state and the file
    assert summary_number(out, "delta") == pytest.approx(expected.delta[-1], rel=TABLE_REL)
    assert summary_number(out, "q") == pytest.approx(expected.flux[-1], rel=TABLE_REL, abs=1e-12)
    state = steady_state(m, problem)
    assert summary_number(out, "delta*") == pytest.approx(float(state.delta), rel=TABLE_REL)
    text = " ".join(out.split())
    assert f"{expected.nfev} evaluations of the right-hand side" in text
    assert f"{expected.njev} of the Jacobian" in text
    assert "40 cells" in text
    assert f"201 output times to {path}" in text
    # the deflection grows toward, and stays below, the exact steady state (Eq. 52)
    assert np.all(np.diff(ds["delta"].values) > 0)
    assert 0 < ds["delta"].values[-1] < float(state.delta)


def test_run_on_the_engine_to_a_tolerance_matches_solve(capsys, tmp_path):
    path = tmp_path / "engine.nc"
    argv = ["run", "--method", "engine", "--tol", "1e-5", "--load", "-0.5", "--t-end", "0.1"]
    code, out, err = run(capsys, *argv, "--out", str(path))
    assert code == 0, err
    from poromech.solver import solve

    m, problem = model("nonlinear-kKC"), Consolidation(load=-0.5)
    expected = solve(m, problem, 0.1, default_times(0.1), method="engine", tol=1e-5)
    assert read_netcdf(path) == expected  # the estimate included
    error = expected.error
    assert error is not None and error.met
    text = " ".join(out.split())
    assert (
        f"on the engine ({error.nodes} Chebyshev intervals) to tol = 1e-05, estimated "
        f"error {error.largest:.2g}: {expected.nfev} evaluations" in text
    )
    assert "cells" not in text
    assert summary_number(out, "delta") == pytest.approx(expected.delta[-1], rel=TABLE_REL)


def test_run_on_the_engine_with_expert_settings_and_the_default_method(capsys, tmp_path):
    from poromech.solver import solve

    m, problem = model("nonlinear-kKC"), Consolidation(load=-0.5)
    times = [0.0, 0.01, 0.1]
    common = ["--load", "-0.5", "--t-end", "0.1", "--times", "0,0.01,0.1"]
    path = tmp_path / "expert.nc"
    argv = ["run", "--method", "engine", "--rtol", "1e-7", "--nodes", "24", *common]
    code, out, err = run(capsys, *argv, "--out", str(path))
    assert code == 0, err
    expected = solve(m, problem, 0.1, times, method="engine", rtol=1e-7, nodes=24)
    assert read_netcdf(path) == expected and expected.error is None
    assert expected.x.shape[-1] == 25  # 24 intervals: N + 1 nodes
    text = " ".join(out.split())
    assert "on the engine (24 Chebyshev intervals) with rtol = 1e-07 and atol = 1e-08:" in text
    # --cells without --method chooses the finite volumes: the same run as --method finite-volume
    for extra, name in (([], "default.nc"), (["--method", "finite-volume"], "fv.nc")):
        code, out, err = run(capsys, "run", *common, "--cells", "40", *extra, "--out",
                             str(tmp_path / name))  # fmt: skip
        assert code == 0, err
        assert "on 40 cells with rtol = 1e-06 and atol = 1e-08:" in " ".join(out.split())
    fv = solve(m, problem, 0.1, times, cells=40)
    assert read_netcdf(tmp_path / "default.nc") == fv == read_netcdf(tmp_path / "fv.nc")


@pytest.mark.parametrize(
    "name, options, make_problem",
    [
        ("linear", ["--flux", "0.2"], lambda: FluidDriven(flux=0.2)),
        ("nonlinear-kKC", ["--flux", "0.2"], lambda: FluidDriven(flux=0.2)),
        ("nonlinear-k0", ["--pressure-drop", "0.5"], lambda: FluidDriven(pressure_drop=0.5)),
        (
            "intermediate-kKC",
            ["--pressure-drop", "0.3", "--load", "-0.1"],
            lambda: FluidDriven(0.3, load=-0.1),
        ),
    ],
    ids=["linear-flux", "kKC-flux", "k0-pressure-drop", "intermediate-pressure-drop+load"],
)
def test_run_fluid_driven_matches_solve(capsys, tmp_path, name, options, make_problem):
    path = tmp_path / "fluid.nc"
    times = [0.0, 0.003, 0.01, 0.1, 0.05]  # given unsorted: written sorted
    argv = ["run", "--model", name, *options, *SMALL, "--times", ",".join(map(str, times))]
    code, out, err = run(capsys, *argv, "--rtol", "1e-7", "--atol", "1e-9", "--out", str(path))
    assert code == 0, err

    from poromech.solver import solve

    problem = make_problem()
    expected = solve(model(name), problem, 0.1, sorted(times), cells=40, rtol=1e-7, atol=1e-9)
    ds = file_dataset(path)
    np.testing.assert_array_equal(ds["t"].values, sorted(times))
    for key in ("delta", "flux", "pressure_drop"):
        np.testing.assert_allclose(ds[key].values, getattr(expected, key), rtol=1e-12, atol=1e-15)
    assert ds.attrs["imposed"] == problem.imposed
    if problem.imposed == "flux":  # the imposed flux is the flux of the solution (Eq. 40)
        np.testing.assert_allclose(ds["flux"].values[1:], 0.2, rtol=1e-9)
    else:
        np.testing.assert_allclose(ds["pressure_drop"].values[1:], problem.pressure_drop)
    assert summary_number(out, "delta") == pytest.approx(expected.delta[-1], rel=TABLE_REL)


def test_run_linear_against_the_series(capsys, tmp_path):
    """Independent of the solver: delta(t) of the linear model from its series (Eq. 67)."""
    from poromech.linear import linear_solution

    path = tmp_path / "lin.nc"
    times = "0.01,0.03,0.1,0.3"
    code, _, err = run(
        capsys, "run", "--model", "linear", "--pressure-drop", "0.5", "--cells", "80",
        "--t-end", "0.3", "--times", times, "--out", str(path),
    )  # fmt: skip
    assert code == 0, err
    ds = file_dataset(path)
    t = [float(v) for v in times.split(",")]
    series = linear_solution(model("linear", phi0=0.5), FluidDriven(pressure_drop=0.5), t)
    np.testing.assert_allclose(ds["delta"].values, series.delta, rtol=2e-3)


def test_run_default_t_end_is_the_poroelastic_time(capsys, tmp_path):
    """SI material: t_end defaults to T_pe = mu L^2/(k0 M), and every option reaches the run."""

    M, L, k0, mu = 2.0, 3.0, 5.0, 7.0
    path = tmp_path / "si.nc"
    opts = ["--M", M, "--L", L, "--k0", k0, "--mu", mu, "--cells", 40, "--load", -0.4]
    code, out, err = run(capsys, "run", *map(str, opts), "--out", str(path))
    assert code == 0, err
    ds = file_dataset(path)
    T_pe = mu * L**2 / (k0 * M)
    assert ds["t"].values[-1] == pytest.approx(T_pe, rel=1e-14)
    np.testing.assert_allclose(ds["t"].values, default_times(T_pe), rtol=1e-14)
    assert (ds.attrs["material_M"], ds.attrs["material_L"]) == (M, L)
    assert (ds.attrs["material_k0"], ds.attrs["material_mu"]) == (k0, mu)
    assert "(1 T_pe)" in out


def test_run_progress_bar_only_on_a_terminal(capsys, tmp_path, monkeypatch):
    path = str(tmp_path / "p.nc")
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    code, out, err = run(capsys, "run", "--flux", "0.1", *SMALL, "--out", path)
    assert code == 0
    assert "100%" in err and "t = 0.1 / 0.1" in err
    assert "100%" not in out
    code, out, err = run(capsys, "run", "--flux", "0.1", *SMALL, "--out", path, "--no-progress")
    assert code == 2 and "exists already; give --force" in err  # no silent overwrite
    argv = ("run", "--flux", "0.1", *SMALL, "--out", path, "--no-progress", "--force")
    code, out, err = run(capsys, *argv)
    assert code == 0
    assert err == ""


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("poromech run: error:")
    assert "Traceback" not in err
    return lines[0]


def test_run_failure_writes_the_partial_solution(capsys, tmp_path):
    """A flux far above q_max (Eq. E1): the porosity vanishes at the wall during the run."""
    from poromech.solver import SolverError, solve
    from poromech.steady import max_values

    m = model("nonlinear-kKC", phi0=0.5)
    flux = 8 * float(max_values(m).flux)
    path = tmp_path / "fail.nc"
    argv = ["run", "--model", "nonlinear-kKC", "--flux", str(flux), "--cells", "40"]
    code, out, err = run(capsys, *argv, "--t-end", "1", "--out", str(path))
    assert code == 1
    assert out == ""
    line = _one_error_line(err)
    assert "porosity" in line
    partial = tmp_path / "fail.partial.nc"
    assert str(partial) in line
    assert not path.exists()

    with pytest.raises(SolverError) as info:
        solve(m, FluidDriven(flux=flux), 1.0, default_times(1.0), cells=40)
    failure = info.value
    assert f"t = {failure.t:.6g} s" in line
    ds = file_dataset(partial)
    assert ds.attrs["success"] == 0
    np.testing.assert_allclose(ds["t"].values, failure.partial.t, rtol=1e-15)
    np.testing.assert_allclose(ds["delta"].values, failure.partial.delta, rtol=1e-12)
    assert 0 < ds["t"].values[-1] <= failure.t < 1.0
    # the deflection cannot have passed the largest steady one (Eq. E3) by much
    assert ds["delta"].values[-1] > 0


@pytest.mark.slow
def test_run_failure_exit_status_reaches_the_shell(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "poromech", "run", "--model", "nonlinear-k0", "--flux", "20",
         "--cells", "40", "--t-end", "1", "--out", "x.nc"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )  # fmt: skip
    assert result.returncode == 1
    assert result.stdout == ""
    assert len(result.stderr.strip().splitlines()) == 1
    assert (tmp_path / "x.partial.nc").exists()


def test_run_unwritable_output_exit_2_before_solving(capsys, tmp_path):
    code, out, err = run(capsys, "run", *SMALL, "--out", str(tmp_path / "missing" / "r.nc"))
    assert code == 2
    assert out == ""
    assert "--out" in _one_error_line(err)
    assert list(tmp_path.iterdir()) == []


# --- plot ------------------------------------------------------------------------------------

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("plot") / "run.nc"
    code = cli.main(["run", "--model", "intermediate-k0", "--pressure-drop", "0.5", *SMALL,
                     "--out", str(path)])  # fmt: skip
    assert code == 0
    return path


def test_plot_writes_png_beside_the_file(capsys, run_file):
    png = run_file.with_suffix(".png")
    code, out, err = run(capsys, "plot", str(run_file))
    assert code == 0, err
    assert png.read_bytes()[:8] == PNG
    assert png.stat().st_size > 20_000
    assert str(png) in out
    assert "intermediate-k0" in out


def test_plot_out_and_times(capsys, run_file, tmp_path):
    png = tmp_path / "fig.png"
    code, out, err = run(
        capsys, "plot", str(run_file), "--out", str(png), "--times", "0,0.01,0.1", "--dpi", "40"
    )
    assert code == 0, err
    assert png.read_bytes()[:8] == PNG


def test_plot_of_a_failed_run(capsys, tmp_path):
    """The partial file of a failed run can be drawn too."""
    path = tmp_path / "f.nc"
    code, _, _ = run(capsys, "run", "--model", "linear", "--flux", "10", "--cells", "40",
                     "--t-end", "1", "--out", str(path))  # fmt: skip
    assert code == 1
    code, out, err = run(capsys, "plot", str(tmp_path / "f.partial.nc"), "--dpi", "40")
    assert code == 0, err
    assert (tmp_path / "f.partial.png").read_bytes()[:8] == PNG


def test_plot_rejects_other_files(capsys, tmp_path):
    import xarray as xr

    other = tmp_path / "other.nc"
    xr.Dataset({"a": ("x", [1.0, 2.0])}).to_netcdf(other, engine="h5netcdf")
    junk = tmp_path / "junk.nc"
    junk.write_text("not a NetCDF file")
    for path, fragment in ((other, "neither a solution"), (junk, "cannot read")):
        code, out, err = run(capsys, "plot", str(path))
        assert code == 2
        assert out == ""
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("poromech plot: error:"), err
        assert fragment in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["junk.nc", "other.nc"]


def test_plot_times_outside_the_run(capsys, run_file):
    code, out, err = run(capsys, "plot", str(run_file), "--times", "5")
    assert code == 2
    assert "--times" in err and len(err.strip().splitlines()) == 1


def test_run_and_plot_help(capsys):
    code, out, _ = run(capsys, "run", "--help")
    assert code == 0
    text = " ".join(out.split())
    for option in (
        "--model", "--phi0", "--load", "--pressure-drop", "--flux", "--M", "--poisson",
        "--k0", "--mu", "--L", "--t-end", "--times", "--cells", "--rtol", "--atol", "--out",
        "--no-progress", "--method", "--tol", "--nodes", "engine", "finite-volume",
    ):  # fmt: skip
        assert option in text, option
    for words in ("[s]", "T_pe", ".partial.nc", "NetCDF", "exit status"):
        assert words in text, words
    code, out, _ = run(capsys, "plot", "--help")
    assert code == 0
    text = " ".join(out.split())
    for option in ("FILE.nc", "--out", "--times", "--dpi", "PNG", "Lagrangian"):
        assert option in text, option


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["steady", "--points", "1000000000"], "--points: must be an integer in [2, 1000000]"),
        (["run", "--cells", "100000000"], "--cells: must be an integer in [3, 100000]"),
        (["plot", "x.nc", "--dpi", "100000"], "--dpi: must be at most 1200"),
    ],
)
def test_huge_sizes_are_refused_before_anything_is_allocated(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert fragment in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_ctrl_c_during_run_writes_the_partial_file_and_exits_130(capsys, tmp_path, monkeypatch):
    from poromech.finite_volume import FiniteVolume

    real = FiniteVolume.rhs

    def interrupt_late(self, t, y, bc):  # Ctrl-C once the run is past t = 0.05
        if t > 0.05:
            raise KeyboardInterrupt
        return real(self, t, y, bc)

    monkeypatch.setattr(FiniteVolume, "rhs", interrupt_late)
    out = tmp_path / "r.nc"
    code, _, err = run(capsys, "run", "--load", "-0.3", "--cells", "40", "--out", str(out))
    assert code == 130 and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "interrupted" in err and "r.partial.nc" in err
    back = read_netcdf(tmp_path / "r.partial.nc")
    assert not back.success and back.t.size > 0 and not out.exists()


def test_a_displacement_run_compares_its_reaction_with_the_steady_one(capsys, tmp_path):
    """Finding 5 of the lab-data issue: the summary compared the imposed delta with the
    steady state of a load."""
    protocol = "ramp 0.1 m over 0.2 s, hold 0.3 s"
    argv = ["run", "--displacement", protocol, "--t-end", "0.5", "--out", str(tmp_path / "d.nc")]
    code, out, err = run(capsys, *argv)
    text = " ".join(out.split())
    assert code == 0, err
    assert "delta/delta*" not in text
    ratio = re.search(r"sigma'/sigma'\* = ([0-9.e+-]+?)\.? ", text)
    assert ratio is not None, text
    assert float(ratio.group(1)) == pytest.approx(1.0, abs=1e-3)  # at rest after the ramp


def test_the_modulus_command_prints_the_dynamic_modulus(capsys):
    """Finding 5 of the lab-data issue: no command gave the dynamic modulus."""
    import json

    import poromech as pm

    code, out, err = run(capsys, "modulus", "--model", "nonlinear-kKC", "--frequency", "1", "10",
                         "1 Hz", "--prestrain", "0.05", "--json")  # fmt: skip
    assert code == 0, err
    rows = json.loads(out)["rows"]
    expected = pm.dynamic_modulus(pm.model("nonlinear-kKC"), [1.0, 10.0, 2 * np.pi], prestrain=0.05)
    for row, w, e in zip(rows, expected.frequency, expected.modulus, strict=True):
        assert row["omega_rad_s"] == w
        assert (row["storage_Pa"], row["loss_Pa"]) == (e.real, e.imag)
        assert row["phase_deg"] == pytest.approx(np.degrees(np.angle(e)), rel=1e-12)
    code, out, _ = run(capsys, "modulus", "--model", "linear", "--frequency", "2")
    assert code == 0 and "E′ [Pa]" in out and len(out.strip().splitlines()) == 3
    code, _, err = run(capsys, "modulus", "--frequency", "-1")
    assert code == 2 and "frequency must be positive" in err


def _indentation_csv(path, noise: float = 0.003):
    """A force-relaxation test of a gel (G = 10 kPa, nu = 0.3, D = 1e-9 m^2/s) under a 1-mm
    sphere held at 50 um, as a spreadsheet writes it: minutes and millinewtons, semicolons
    and decimal commas."""
    import poromech as pm

    indenter, depth = pm.SphericalIndenter("1 mm"), 50e-6
    t = np.geomspace(1e-3, 30, 60) * indenter.contact_radius(depth) ** 2 / 1e-9
    force = pm.indentation_force(indenter, depth, t, 1e4, 0.3, 1e-9)
    force = force * (1 + noise * np.random.default_rng(1).standard_normal(t.size))
    rows = [
        f"{a / 60:.10g};{f * 1e3:.10g}".replace(".", ",") for a, f in zip(t, force, strict=True)
    ]
    path.write_text("time (min);Force [mN]\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return indenter, depth, t, force


def test_the_indent_command_fits_an_indentation_test(capsys, tmp_path):
    """The lab-data issue: indentation through the command line, from a lab's file."""
    import json

    import poromech as pm

    indenter, depth, t, force = _indentation_csv(tmp_path / "relax.csv")
    data = str(tmp_path / "relax.csv")
    code, out, err = run(capsys, "indent", data, "--indenter", "sphere", "--radius", "1 mm",
                         "--depth", "50 um", "--mu", "1 mPa s", "--json")  # fmt: skip
    assert code == 0, err
    got = json.loads(out)
    direct = pm.fit_indentation(indenter, depth, t, force)
    for name, truth in (("shear_modulus", 1e4), ("poisson", 0.3), ("diffusivity", 1e-9)):
        assert got["params"][name] == pytest.approx(direct.params[name], rel=1e-6)
        lo, hi = got["ci95"][name]
        assert lo <= truth <= hi, name
    assert got["permeability_m2"] == pytest.approx(direct.permeability(1e-3), rel=1e-6)
    code, out, _ = run(capsys, "indent", str(tmp_path / "relax.csv"), "--indenter", "sphere",
                       "--radius", "1 mm", "--depth", "50 um")  # fmt: skip
    assert code == 0 and "shear_modulus" in out and "95 % [" in out


@pytest.mark.parametrize(
    "options, message",
    [
        (["--indenter", "cone", "--radius", "1 mm"], "--indenter cone takes --half-angle"),
        (["--indenter", "sphere", "--half-angle", "70"], "--indenter sphere takes --radius"),
        (["--indenter", "flat"], "--indenter flat takes --radius"),
    ],
)
def test_the_indent_command_names_what_its_indenter_needs(capsys, tmp_path, options, message):
    _indentation_csv(tmp_path / "relax.csv")
    code, _, err = run(capsys, "indent", str(tmp_path / "relax.csv"), "--depth", "50 um", *options)
    assert code == 2 and message in err and "Traceback" not in err


def test_an_indentation_file_without_a_force_lists_its_columns(tmp_path):
    import poromech as pm

    (tmp_path / "bad.csv").write_text("t [s],delta [mm]\n0,1\n1,2\n")
    with pytest.raises(ValueError, match=r"no force column among 't \[s\]' as t"):
        pm.IndentationTest.from_csv(tmp_path / "bad.csv", "50 um")


def test_pm_fit_with_an_indenter_is_the_indentation_fit(tmp_path):
    import poromech as pm
    from poromech.fitting.indentation import NAMES

    indenter, depth, t, force = _indentation_csv(tmp_path / "relax.csv")
    test = pm.IndentationTest.from_csv(tmp_path / "relax.csv", "50 um")
    np.testing.assert_allclose(test.t, t, rtol=1e-9)  # minutes and mN, decimal commas
    np.testing.assert_allclose(test.force, force, rtol=1e-9)
    fit = pm.fit(indenter, test, list(reversed(NAMES)))
    direct = pm.fit_indentation(indenter, depth, t, force)
    for name in NAMES:
        assert fit.params[name] == pytest.approx(direct.params[name], rel=1e-6)
    with pytest.raises(ValueError, match="free must name those three"):
        pm.fit(indenter, test, ["shear_modulus"])
    with pytest.raises(ValueError, match="takes no material"):
        pm.fit(indenter, test, NAMES, material=pm.Material())
    with pytest.raises(ValueError, match="one IndentationTest"):
        pm.fit(indenter, pm.Experiment(pm.Consolidation(-0.5), t=[1, 2], delta=[0.1, 0.2]), NAMES)

"""`poromech fit`: measured data in CSV files with units, fitted from the command line.

The data are made by poromech at known parameters plus seeded noise, written as a lab
would (minutes and micrometres in the headers): a creep test of a gel drained through the
piston (30 points, fitted on 30 cells as in tests/fitting/test_fit.py, so that each transient fit
takes about a second) and a permeation test (steady: exact states, fast), for the model
ranking and the profile intervals. The printed numbers are checked against the truth and
against the library's own fit of the same data, and the written files against what they
must hold.
"""

import re

import numpy as np
import pytest

import poromech as pm
from poromech import cli, config

TRUE = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
START = TRUE.replace(M=100e3, k0=2e-14)
SOLVER = {"cells": 30, "rtol": 1e-5}
CREEP = pm.Consolidation(load=-20e3, drainage="piston")
T = np.geomspace(0.01, 3.0, 30) * TRUE.T_pe
DP = np.linspace(1e3, 25e3, 10)
#: The options of the creep test: the start, the loading, the fit's cells.
CREEP_OPTIONS = [
    "--model", "nonlinear-kKC", "--phi0", "0.8", "--L", "1.2 mm", "--M", "100 kPa",
    "--k0", "2e-14 m^2", "--mu", "1 mPa s", "--load", "-20 kPa", "--drainage", "piston",
    "--cells", "30",
]  # fmt: skip
PERM_OPTIONS = [
    "--phi0", "0.8", "--L", "1.2 mm", "--M", "100 kPa", "--k0", "2e-14 m^2", "--mu",
    "1 mPa s", "--pressure-drop", "0",
]  # fmt: skip
ROW = re.compile(
    r"^\s+(?P<name>\w+)\s+=\s+(?P<value>\S+) \+/- (?P<se>\S+)\s+\(\s*\S+\)\s+"
    r"\[(?P<lo>\S+), (?P<hi>\S+)\]\s*(?P<unit>\S*)$"
)


def write_csv(path, header, columns):
    rows = "\n".join(",".join(repr(float(v)) for v in row) for row in zip(*columns, strict=True))
    path.write_text(header + "\n" + rows + "\n", encoding="utf-8")
    return path


def creep_data(seed=1):
    y = pm.solve(pm.model("nonlinear-kKC", material=TRUE), CREEP, T[-1], t_eval=T, **SOLVER).delta
    return y + 0.01 * y.max() * np.random.default_rng(seed).standard_normal(T.size)


def perm_data(model=None, seed=1):
    m = model or pm.model("nonlinear-kKC", material=TRUE)
    q = pm.steady_state(m, pm.FluidDriven(pressure_drop=DP)).flux
    return q * (1 + 0.01 * np.random.default_rng(seed).standard_normal(DP.size))


@pytest.fixture(scope="module")
def measured():
    return creep_data(), perm_data()


@pytest.fixture
def data(tmp_path, measured):
    """creep.csv (t [min], delta [um]) and perm.csv (pressure_drop [kPa], flux [um/s])."""
    creep, perm = measured
    write_csv(tmp_path / "creep.csv", "t [min],delta [um]", (T / 60, creep * 1e6))
    write_csv(tmp_path / "perm.csv", "pressure_drop [kPa],flux [um/s]", (DP / 1e3, perm * 1e6))
    return tmp_path


def run(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def table(out: str) -> dict:
    """name -> (value, stderr, lo, hi, unit) from the printed [[Parameters]] rows."""
    rows = {}
    block = out.split("[[Parameters]]", 1)[1].split("\n[[", 1)[0]
    for line in block.splitlines()[1:]:
        m = ROW.match(line)
        assert m, line
        rows[m["name"]] = (*(float(m[k]) for k in ("value", "se", "lo", "hi")), m["unit"])
    return rows


@pytest.fixture
def creep_fit(capsys, data):
    code, out, err = run(capsys, "fit", data / "creep.csv", "--free", "M", "k0", *CREEP_OPTIONS)
    assert code == 0, err
    return out, data


def test_creep_fit_prints_the_truth_within_its_intervals(creep_fit, measured):
    out, folder = creep_fit
    rows = table(out)
    assert set(rows) == {"M", "k0"}
    for name, unit in (("M", "Pa"), ("k0", "m^2")):
        value, se, lo, hi, shown = rows[name]
        assert lo < getattr(TRUE, name) < hi and shown == unit
        assert 0 < se < 0.05 * value
    assert "95% interval (fisher)" in out and "[[Fit statistics]]" in out
    assert "reduced chi-square = 1" in out and "[[Warnings]]" not in out
    # the library, given the same data, gives the same fit: the command line only parses
    e = pm.Experiment(CREEP, t=T, delta=measured[0])
    r = pm.fit("nonlinear-kKC", e, ["M", "k0"], START, solver=SOLVER)
    for name in ("M", "k0"):
        assert rows[name][0] == pytest.approx(r.params[name], rel=1e-4)  # 5 digits printed
        assert rows[name][2:4] == pytest.approx(r.ci95[name], rel=1e-3)  # 4 digits printed
    names = ["creep.csv", "creep.fit.html", "creep.fit.md", "creep.fitted.toml", "perm.csv"]
    assert sorted(p.name for p in folder.iterdir()) == names
    assert out.rstrip().endswith(
        f"Wrote {folder / 'creep.fit.md'}, {folder / 'creep.fit.html'} and "
        f"{folder / 'creep.fitted.toml'}."
    )


def test_cells_alone_ask_for_the_finite_volumes():
    from poromech.fitting.fitter import resolve_solver

    assert resolve_solver({"cells": 30})["method"] == "finite-volume"
    assert resolve_solver({"cells": 30, "method": "engine"})["method"] == "engine"
    assert resolve_solver(None) == pm.fitting.FIT_SOLVER


def test_the_finite_volumes_fit_on_request(capsys, data, measured):
    argv = ["fit", data / "creep.csv", "--free", "M", "k0", *CREEP_OPTIONS, "--out", data / "fv"]
    code, out, err = run(capsys, *argv, "--method", "finite-volume")
    assert code == 0, err
    rows = table(out)
    e = pm.Experiment(CREEP, t=T, delta=measured[0])
    solver = {"method": "finite-volume", "cells": 30, "rtol": 1e-5}
    r = pm.fit("nonlinear-kKC", e, ["M", "k0"], START, solver=solver)
    engine = pm.fit("nonlinear-kKC", e, ["M", "k0"], START)
    for name in ("M", "k0"):
        assert rows[name][0] == pytest.approx(r.params[name], rel=1e-4)
        assert r.params[name] != engine.params[name]  # another forward model: another fit


def test_the_reports_hold_the_table_and_the_page_loads_nothing(creep_fit):
    out, folder = creep_fit
    rows = table(out)
    md = (folder / "creep.fit.md").read_text(encoding="utf-8")
    assert md.startswith("# Fit of nonlinear-kKC to 1 experiment (30 points)")
    assert f"| M | {rows['M'][0]:.5g} |" in md and "| k0 |" in md and "data: " in md
    page = (folder / "creep.fit.html").read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</body></html>")
    assert page.count("<svg") == 1 and "residual" in page  # the figure, inline
    assert f'<td>M</td><td class="num">{rows["M"][0]:.5g}</td>' in page
    # self-contained: no address anywhere, nothing to fetch
    assert not re.search(r"https?:|//[\w.-]+\.\w", page)
    for tag in ("<script", "<link", "<img", "<iframe", "@import"):
        assert tag not in page
    assert set(re.findall(r"url\((.)", page)) <= {"#"}  # the figure's own clip paths only


def test_the_fitted_run_file_holds_the_fit_and_fits_again(creep_fit, capsys):
    out, folder = creep_fit
    rows = table(out)
    fitted = config.load(folder / "creep.fitted.toml", need="fit")
    assert fitted.material.M == pytest.approx(rows["M"][0], rel=1e-4)
    assert fitted.material.k0 == pytest.approx(rows["k0"][0], rel=1e-4)
    assert fitted.material.phi0 == 0.8 and fitted.problem == CREEP
    assert fitted.fit.free == ("M", "k0") and fitted.fit.cells == 30
    # [run] is the fit's forward runs: its method and settings, not the default's
    assert (fitted.method, fitted.cells, fitted.tol) == ("finite-volume", 30, None)
    assert fitted.fit.data[0].file == "creep.csv" and fitted.fit.report == "creep.fitted"
    data = pm.Experiment.from_csv(folder / "creep.csv", CREEP)
    np.testing.assert_array_equal(fitted.t_eval, data.t)  # runs at the data's times
    text = (folder / "creep.fitted.toml").read_text(encoding="utf-8")
    assert "# Started from: M = 1e+05 Pa, k0 = 2e-14 m^2." in text
    # fitting again from the fitted values lands where it started, beside the file
    code, again, err = run(capsys, "fit", folder / "creep.fitted.toml")
    assert code == 0, err
    for name in ("M", "k0"):
        assert table(again)[name][0] == pytest.approx(rows[name][0], rel=2e-3)
    assert (folder / "creep.fitted.fit.md").exists()


def test_a_run_file_fits_as_the_command_line_does(creep_fit, capsys):
    out, folder = creep_fit
    (folder / "gel.toml").write_text(
        """\
[material]
phi0 = 0.8
M = "100 kPa"
k0 = "2e-14 m^2"
mu = "1 mPa s"
L = "1.2 mm"

[model]
name = "nonlinear-kKC"

[problem]
load = "-20 kPa"
drainage = "piston"

[run]
t_end = "1 s"
times = ["0.5 s", "1 s"]
cells = 20

[fit]
data = ["creep.csv"]
free = ["M", "k0"]
cells = 30
""",
        encoding="utf-8",
    )
    code, from_file, err = run(capsys, "fit", folder / "gel.toml")
    assert code == 0, err
    assert table(from_file) == table(out)
    for suffix in (".fit.md", ".fit.html", ".fitted.toml"):
        assert (folder / f"gel{suffix}").exists()
    # `poromech run` runs the file's single case and points to `poromech fit`
    code, ran, err = run(capsys, "run", folder / "gel.toml", "--no-progress")
    assert code == 0, err
    assert f"fit its [fit] with: poromech fit {folder / 'gel.toml'}" in " ".join(ran.split())


def test_model_ranking_and_profile_intervals(capsys, data, measured):
    argv = ["fit", data / "perm.csv", "--free", "M", "k0", *PERM_OPTIONS, "--compare"]
    code, out, err = run(capsys, *argv, "--profile")
    assert code == 0, err
    assert out.startswith("Ranked 5 models by AIC (lower is better):\nrank  model")
    e = pm.Experiment(pm.FluidDriven(pressure_drop=DP), flux=measured[1])
    ranking = pm.compare_models(None, e, ["M", "k0"], START, ci="profile")
    printed = [line.split()[1] for line in out.split("\n\n")[0].splitlines()[2:]]
    assert printed == list(ranking.names) and printed[0] == "nonlinear-kKC"
    assert "[[Fit of nonlinear-kKC to 1 experiment (10 points)]]" in out
    assert "95% interval (profile)" in out
    rows = table(out)
    for name in ("M", "k0"):
        assert rows[name][2:4] == pytest.approx(ranking.best.ci95[name], rel=1e-3)
        assert rows[name][2] < getattr(TRUE, name) < rows[name][3]
    md = (data / "perm.fit.md").read_text(encoding="utf-8")
    assert "## Model choice" in md and "| 1 | nonlinear-kKC |" in md
    assert "<h2>Model choice</h2>" in (data / "perm.fit.html").read_text(encoding="utf-8")
    # some of the paper's models: ranked with the model of the options
    code, out, err = run(capsys, *argv, "linear", "--force")
    assert code == 0, err
    assert out.startswith("Ranked 2 models by AIC")
    assert [line.split()[1] for line in out.splitlines()[2:4]] == ["nonlinear-kKC", "linear"]


def test_a_lab_laws_shape_parameter_is_fitted_from_the_command_line(capsys, tmp_path):
    """Holmes-Mow permeability's exponent kappa, free beside M and k0, from a permeation test
    (flux against pressure drop, which compresses the sample and closes its pores)."""
    from poromech.laws import HolmesMowPermeability

    truth = pm.model("nonlinear-kKC", material=TRUE).replace(
        permeability=HolmesMowPermeability(kappa=2.5, m_k=0.0)
    )
    q = perm_data(truth, seed=5)
    write_csv(tmp_path / "perm.csv", "pressure_drop [kPa],flux [um/s]", (DP / 1e3, q * 1e6))
    argv = ["fit", tmp_path / "perm.csv", *PERM_OPTIONS, "--permeability", "holmes-mow"]
    argv += ["--law-param", "kappa=1", "m_k=0", "--free", "M", "k0", "kappa"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    rows = table(out)
    assert rows["kappa"][2] < 2.5 < rows["kappa"][3] and rows["kappa"][4] == ""
    assert rows["M"][2] < TRUE.M < rows["M"][3]
    fitted = config.load(tmp_path / "perm.fitted.toml")
    assert fitted.model.permeability.kappa == pytest.approx(rows["kappa"][0], rel=1e-4)
    assert fitted.model.permeability.m_k == 0.0  # the fixed shape parameter, kept


def test_out_dir_holds_every_output(capsys, data, tmp_path):
    out_dir = tmp_path / "reports" / "gel"
    argv = ["fit", data / "perm.csv", "--free", "M", "k0", *PERM_OPTIONS, "--out", out_dir]
    code, _, err = run(capsys, *argv)
    assert code == 0, err
    assert sorted(p.name for p in out_dir.iterdir()) == [
        "perm.fit.html",
        "perm.fit.md",
        "perm.fitted.toml",
    ]
    assert sorted(p.name for p in data.iterdir()) == ["creep.csv", "perm.csv", "reports"]
    # the data lie outside the fitted run file's folder: no [fit] it could not read
    text = (out_dir / "perm.fitted.toml").read_text(encoding="utf-8")
    assert "\n[fit]\n" not in text and "the data lie outside this folder" in text
    assert config.load(out_dir / "perm.fitted.toml").fit is None


def test_existing_outputs_are_kept_without_force(capsys, data):
    argv = ["fit", data / "perm.csv", "--free", "M", "k0", *PERM_OPTIONS]
    assert run(capsys, *argv)[0] == 0
    before = {p.name: p.read_bytes() for p in data.iterdir()}
    code, out, err = run(capsys, *argv)
    assert (code, out) == (2, "") and len(err.strip().splitlines()) == 1
    assert f"{str(data / 'perm.fit.md')!r} exists already; give --force" in err
    assert {p.name: p.read_bytes() for p in data.iterdir()} == before
    code, _, err = run(capsys, *argv, "--force")
    assert code == 0, err


def test_ctrl_c_gives_one_line_and_status_130_and_writes_nothing(capsys, data, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("poromech.config.fits.fit", interrupted)
    code, out, err = run(capsys, "fit", data / "creep.csv", "--free", "M", "k0", *CREEP_OPTIONS)
    assert code == 130 and out == ""
    assert err.strip().splitlines() == [
        "poromech fit: error: interrupted: the fit stopped before it ended; nothing was "
        "written (see 'poromech fit --help')"
    ]
    assert sorted(p.name for p in data.iterdir()) == ["creep.csv", "perm.csv"]
    # nor is a folder made for the outputs left behind
    out = data / "reports" / "creep"
    argv = ["fit", data / "creep.csv", "--free", "M", "k0", "--out", out, *CREEP_OPTIONS]
    assert run(capsys, *argv)[0] == 130
    assert not (data / "reports").exists()


BAD_HEADERS = {
    "delta in kPa": ("t [s],delta [kPa]", "delta (in", "has the wrong units: expected a length"),
    "unreadable header": ("t [s],delta [mm", "cannot read the header 'delta [mm'", ""),
    "not a unit": ("t [s],delta [bananas]", "delta (in", "neither a number"),
    "no measured column": ("t [s],notes", "no measured quantities", ""),
    "two measured columns": ("t [s],delta [mm],flux [um/s]", "several", "give --observed NAME"),
}


@pytest.mark.parametrize("header, first, second", BAD_HEADERS.values(), ids=BAD_HEADERS.keys())
def test_bad_data_files_exit_2_with_one_line_naming_the_file(
    capsys, tmp_path, header, first, second
):
    n = header.count(",") + 1
    rows = "\n".join(",".join(str(i + j + 1) for j in range(n)) for i in range(5))
    (tmp_path / "bad.csv").write_text(f"{header}\n{rows}\n", encoding="utf-8")
    code, out, err = run(capsys, "fit", tmp_path / "bad.csv", "--free", "M", "k0", "--load", "-0.1")
    assert (code, out) == (2, "")
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"poromech fit: error: {tmp_path / 'bad.csv'}")
    assert first in lines[0] and second in lines[0], lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]


BAD = {
    "missing file": (["nothere.csv", "--free", "M", "k0"], "nothere.csv: no such file"),
    "no free parameters": (["creep.csv"], "--free: name the parameters to fit"),
    "unknown free parameter": (
        ["creep.csv", "--free", "M", "kappa"],
        "--free kappa: not a parameter of the nonlinear-kKC model, whose parameters are phi0, "
        "M, k0, mu, L, poisson; kappa is a parameter of the holmes-mow permeability law "
        "(--permeability holmes-mow)",
    ),
    "free twice": (["creep.csv", "--free", "M", "M"], "--free: M is given twice"),
    "Lambda": (["creep.csv", "--free", "Lambda"], "--free Lambda: fit poisson instead"),
    "a shape parameter the compared models lack": (
        ["creep.csv", "--elasticity", "holmes-mow", "--free", "beta", "--compare", "linear"],
        "--free beta: not a parameter of the linear model",
    ),
    "bounds of a fixed parameter": (
        ["creep.csv", "--free", "M", "--bounds", "k0=1e-15:"],
        "--bounds k0: not a free parameter (free: M)",
    ),
    "bounds with the wrong units": (
        ["creep.csv", "--free", "M", "--bounds", "M=1 mm:"],
        "--bounds M: '1 mm' has the wrong units: expected a stress or pressure [Pa]",
    ),
    "bounds without a colon": (["creep.csv", "--free", "M", "--bounds", "M=1"], "NAME=LOWER:UPPER"),
    "a start outside the bounds": (
        ["creep.csv", "--free", "M", "--bounds", "M=200 kPa:"],
        "the starting value of M, 100000, lies outside its bounds",
    ),
    "rtol too large": (["creep.csv", "--free", "M", "--rtol", "0.5"], "--rtol must lie in (0"),
    "unknown law parameter": (
        ["creep.csv", "--free", "M", "--law-param", "kapa=1"],
        "unknown law parameter 'kapa'",
    ),
    "a run file and options": (["gel.toml", "--free", "M"], "not both: "),
    "a run file and data": (["gel.toml", "creep.csv"], "give one run file or CSV files"),
    "unwritable --out": (
        ["creep.csv", "--free", "M", "--out", "creep.csv/sub"],
        "cannot write the report into",
    ),
}


@pytest.mark.parametrize("argv, fragment", BAD.values(), ids=BAD.keys())
def test_bad_arguments_exit_2_with_one_line_before_any_work(
    capsys, data, monkeypatch, argv, fragment
):
    monkeypatch.chdir(data)
    (data / "gel.toml").write_text("[fit]\n", encoding="utf-8")
    before = sorted(p.name for p in data.iterdir())
    monkeypatch.setattr("poromech.config.fits.fit", None)  # no fit may start
    options = [a for a in CREEP_OPTIONS if a not in ("--free",)]
    code, out, err = run(capsys, "fit", *argv, *([] if "gel.toml" in argv else options))
    assert (code, out) == (2, ""), err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("poromech fit: error: "), err
    assert fragment in lines[0] and "Traceback" not in err
    assert sorted(p.name for p in data.iterdir()) == before


RUN_FILE = """\
[material]
phi0 = 0.8
M = "100 kPa"
k0 = "2e-14 m^2"
mu = "1 mPa s"
L = "1.2 mm"
[model]
name = "nonlinear-kKC"
[problem]
type = "fluid-driven"
pressure_drop = 0
[fit]
{fit}
"""
BAD_FILES = {
    "data outside the folder": (
        'data = ["../perm.csv"]\nfree = ["M"]',
        'fit.data[0] = "../perm.csv": expected a path inside the run file\'s folder',
    ),
    "an absolute data path": (
        'data = ["/etc/perm.csv"]\nfree = ["M"]',
        'fit.data[0] = "/etc/perm.csv": expected a path inside the run file\'s folder',
    ),
    "a missing data file": (
        'data = ["none.csv"]\nfree = ["M"]',
        'fit.data[0] = "none.csv": none.csv: no such file',
    ),
    "an unknown free parameter": (
        'data = ["perm.csv"]\nfree = ["M", "beta"]',
        'fit.free[1] = "beta": not a parameter of the nonlinear-kKC model',
    ),
    "a report outside the folder": (
        'data = ["perm.csv"]\nfree = ["M"]\nreport = "../x"',
        'fit.report = "../x": expected a path inside',
    ),
    "no [fit]": ("", "fit: missing; expected a [fit] table"),
}


@pytest.mark.parametrize("fit, message", BAD_FILES.values(), ids=BAD_FILES.keys())
def test_bad_run_files_exit_2_naming_the_key(capsys, data, fit, message):
    folder = data / "study"
    folder.mkdir()
    (folder / "perm.csv").write_bytes((data / "perm.csv").read_bytes())
    text = RUN_FILE.format(fit=fit) if fit else RUN_FILE.replace("[fit]\n{fit}\n", "")
    (folder / "gel.toml").write_text(text, encoding="utf-8")
    code, out, err = run(capsys, "fit", folder / "gel.toml")
    assert (code, out) == (2, "")
    lines = err.splitlines()
    assert lines[0] == f"poromech fit: error: {folder / 'gel.toml'}: 1 error in the run file:"
    assert len(lines) == 2 and message in lines[1], err
    assert sorted(p.name for p in folder.iterdir()) == ["gel.toml", "perm.csv"]


def test_the_run_file_and_its_data_are_never_overwritten(capsys, data):
    """A report named so that the fitted run file would be the run file itself."""
    text = RUN_FILE.format(fit='data = ["perm.csv"]\nfree = ["M", "k0"]\nreport = "gel"')
    path = data / "gel.fitted.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run(capsys, "fit", path, "--force")
    assert code == 2 and f"{str(path)!r} is the run file: choose another" in err
    assert path.read_text(encoding="utf-8") == text
    assert not (data / "gel.fit.md").exists()


def test_the_help_describes_the_command(capsys):
    code, out, _ = run(capsys, "fit", "--help")
    text = " ".join(out.split())
    assert code == 0
    for words in ("t [s]", "delta [mm]", "--free", "--compare", "--profile", "--law-param",
                  "NAME.fit.html", "NAME.fitted.toml", "[fit]", "130"):  # fmt: skip
        assert words in text, words
    code, out, _ = run(capsys, "--help")
    assert "fit material parameters to measured data" in out


def test_an_interrupt_while_the_documents_are_made_writes_none_and_the_rerun_goes(
    capsys, data, monkeypatch
):
    """Ctrl-C after the report's text and before its page: no file of the three is written,
    so the next run needs no --force."""
    from poromech.display import fit_documents

    text = RUN_FILE.format(fit='data = ["perm.csv"]\nfree = ["M", "k0"]\nreport = "gel"')
    path = data / "gel.toml"
    path.write_text(text, encoding="utf-8")
    real = fit_documents.html_document

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(fit_documents, "html_document", interrupted)
    code, _, err = run(capsys, "fit", path)
    assert code == 130 and "interrupted" in err
    names = ("gel.fit.md", "gel.fit.html", "gel.fitted.toml")
    assert not any((data / n).exists() for n in names)
    assert not [p for p in data.iterdir() if p.name.startswith(".")]  # no temporary left
    monkeypatch.setattr(fit_documents, "html_document", real)
    code, _, err = run(capsys, "fit", path)
    assert code == 0, err
    assert all((data / n).exists() for n in names)


def test_creep_tests_at_several_loads_fit_jointly_from_the_command_line(tmp_path, capsys):
    """Finding 2 of the lab-data issue: tests at several loads needed run-file syntax."""
    m = pm.model("nonlinear-kKC", material=TRUE)
    files = []
    for i, load in enumerate((-10e3, -20e3)):
        problem = pm.Consolidation(load=load, drainage="piston")
        y = pm.solve(m, problem, T[-1], t_eval=T, **SOLVER).delta
        y = y + 0.01 * y.max() * np.random.default_rng(i).standard_normal(T.size)
        files.append(write_csv(tmp_path / f"creep{i}.csv", "t [s],delta [m]", [T, y]))
    options = [o for o in CREEP_OPTIONS if o not in ("--load", "-20 kPa")]
    argv = ["fit", *map(str, files), "--free", "M", "k0", *options, "--loads", "-10 kPa", "-20 kPa"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    rows = table(out)
    for name, truth in (("M", TRUE.M), ("k0", TRUE.k0)):
        assert rows[name][2] <= truth <= rows[name][3], (name, rows[name])
    fitted = config.load(tmp_path / "creep0.fitted.toml", need="fit")
    assert [d.problem.load for d in fitted.fit.data] == [-10e3, -20e3]
    code, _, err = run(capsys, "fit", *map(str, files), *options, "--free", "M",
                       "--loads", "-10 kPa", "--force")  # fmt: skip
    assert code == 2 and "--loads: 1 loads for 2 data files" in err

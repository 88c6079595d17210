"""`poromech fit` with a population run file ([fit.samples.NAME]) and with --posterior:
what they print and write (all outputs together, or none), and what they refuse."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm
from poromech import cli

BASE = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
CREEP = pm.Consolidation(load=-20e3, drainage="piston")
#: Four plugs: their true M and k0, thickness and bath.
PLUGS = {
    "plug1": (45e3, 0.8e-14, 1.1e-3, "0.15 M"),
    "plug2": (55e3, 1.2e-14, 1.2e-3, "0.15 M"),
    "plug3": (50e3, 1.0e-14, 1.3e-3, "0.015 M"),
    "plug4": (60e3, 0.9e-14, 1.0e-3, "0.015 M"),
}


def write_creep(path, material, seed):
    t = np.geomspace(0.02, 3.0, 12) * material.T_pe
    model = pm.model("nonlinear-kKC", material=material)
    y = pm.solve(model, CREEP, t[-1], t, rtol=1e-6).delta
    y = y + 0.03 * y.max() * np.random.default_rng(seed).standard_normal(t.size)
    rows = "\n".join(f"{float(a) / 60!r},{float(b) * 1e6!r}" for a, b in zip(t, y, strict=True))
    path.write_text("time (min),delta [um]\n" + rows + "\n", encoding="utf-8")


def run(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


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
load = "-20 kPa"
drainage = "piston"

[fit]
free = ["M", "k0"]
covariates = ["bath"]
pooling = { M = "partial", k0 = "partial" }
report = "plugs"
"""


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plugs")
    text = RUN_FILE
    for i, (name, (M, k0, L, bath)) in enumerate(PLUGS.items()):
        write_creep(folder / f"{name}.csv", BASE.replace(M=M, k0=k0, L=L), seed=i)
        text += (
            f'\n[fit.samples.{name}]\ndata = ["{name}.csv"]\nL = "{L * 1e3:g} mm"\n'
            f'bath = "{bath}"\n'
        )
    (folder / "plugs.toml").write_text(text, encoding="utf-8")
    return folder


def test_a_population_run_file_fits_and_writes_its_reports(capsys, folder):
    code, out, err = run(capsys, "fit", folder / "plugs.toml")
    assert code == 0, err
    assert "Population fit of nonlinear-kKC to 4 samples" in out
    assert "bath=0.15 M" in out and "plug4" in out
    md = (folder / "plugs.population.md").read_text(encoding="utf-8")
    page = (folder / "plugs.population.html").read_text(encoding="utf-8")
    assert "| plug1 | M |" in md
    assert "<svg" in page and "http" not in page.replace("http://www.w3.org", "")
    # the same numbers as the library's own population fit of the same data
    samples = {n: pm.Experiment.from_csv(folder / f"{n}.csv", CREEP) for n in PLUGS}
    start = BASE.replace(M=100e3, k0=2e-14)
    mats = {n: start.replace(L=v[2]) for n, v in PLUGS.items()}
    mine = pm.fit_population(
        "nonlinear-kKC", samples, ["M", "k0"], material=mats,
        covariates={"bath": {n: v[3] for n, v in PLUGS.items()}},
    )  # fmt: skip
    assert f"{mine.population.mean['M']:.5g}" in out
    # a second run without --force refuses to overwrite, and writes nothing
    before = (folder / "plugs.population.md").stat().st_mtime_ns
    code, out, err = run(capsys, "fit", folder / "plugs.toml")
    assert code == 2 and "exists already" in err
    assert (folder / "plugs.population.md").stat().st_mtime_ns == before


def test_a_bad_population_run_file_is_refused_by_key(capsys, folder):
    text = (folder / "plugs.toml").read_text(encoding="utf-8")
    bad = folder / "bad.toml"
    bad.write_text(
        text.replace('bath = "0.015 M"', "", 1).replace('L = "1.1 mm"', 'L = "1.1 s"'),
        encoding="utf-8",
    )
    code, out, err = run(capsys, "fit", bad)
    assert code == 2
    assert "fit.samples.plug1.L" in err and "fit.samples.plug3.bath" in err
    bad.write_text(text.replace('M = "partial"', 'phi0 = "shared"'), encoding="utf-8")
    code, out, err = run(capsys, "fit", bad)
    assert code == 2 and "fit.pooling.phi0" in err
    bad.write_text(text.replace('M = "partial"', 'M = "pooled"'), encoding="utf-8")
    code, out, err = run(capsys, "fit", bad)
    assert code == 2 and "fit.pooling.M" in err


def test_the_posterior_from_the_command_line(capsys, folder):
    argv = [
        "fit", folder / "plug2.csv", "--free", "M", "k0", "--model", "nonlinear-kKC",
        "--phi0", "0.8", "--L", "1.2 mm", "--M", "100 kPa", "--k0", "2e-14 m^2",
        "--mu", "1 mPa s", "--load", "-20 kPa", "--drainage", "piston",
        "--posterior", "--walkers", "8", "--steps", "30", "--seed", "2",
    ]  # fmt: skip
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    assert "[[Posterior of nonlinear-kKC: 8 walkers x 30 steps, seed 2]]" in out
    text = (folder / "plug2.posterior.md").read_text(encoding="utf-8")
    assert "R-hat" in text
    az = pytest.importorskip("arviz")
    idata = az.from_netcdf(folder / "plug2.posterior.nc")
    assert idata.posterior["M"].shape == (4, 30)  # 4 chains of 2 walkers x 15 draws
    for suffix in (".fit.md", ".fit.html", ".fitted.toml"):
        assert (folder / f"plug2{suffix}").exists()


def test_an_interrupt_during_the_posterior_writes_nothing(capsys, folder, monkeypatch):
    """Ctrl-C after the fit, while the posterior samples: no report of the fit either."""

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("poromech.fitting.posterior.sample_posterior", interrupted)
    out_dir = folder / "interrupted"
    argv = [
        "fit", folder / "plug3.csv", "--free", "M", "k0", "--phi0", "0.8", "--L", "1.3 mm",
        "--M", "100 kPa", "--k0", "2e-14 m^2", "--mu", "1 mPa s", "--load", "-20 kPa",
        "--drainage", "piston", "--posterior", "--walkers", "8", "--steps", "30",
        "--out", out_dir,
    ]  # fmt: skip
    code, out, err = run(capsys, *argv)
    assert code == 130 and "nothing was written" in err
    assert not out_dir.exists()


def test_posterior_settings_are_checked_before_the_fit(capsys, folder):
    argv = ["fit", folder / "plug3.csv", "--free", "M", "k0", "--load", "-20 kPa",
            "--posterior", "--walkers", "5"]  # fmt: skip
    code, out, err = run(capsys, *argv)
    assert code == 2 and "--posterior: walkers must be an even integer >= 2 * 2 + 2" in err
    text = (folder / "plugs.toml").read_text(encoding="utf-8")
    bad = folder / "bad-posterior.toml"
    bad.write_text(text.replace('report = "plugs"', 'report = "plugs"\nposterior = true'))
    code, out, err = run(capsys, "fit", bad)
    assert code == 2 and "fit.posterior" in err  # (not beside samples)


def test_the_samples_as_a_csv_table_fit_as_the_tables_do(capsys, folder):
    """The same samples as a CSV table (semicolon-delimited, units in the headers, the
    thickness in mm): the same population as the TOML tables give."""
    table = "sample;data;L [mm];bath\n" + "".join(
        f"{n};{n}.csv;{L * 1e3:g};{bath}\n" for n, (_, _, L, bath) in PLUGS.items()
    )
    (folder / "samples.csv").write_text(table, encoding="utf-8")
    text = RUN_FILE.replace('report = "plugs"', 'report = "table"\nsamples = "samples.csv"')
    (folder / "table.toml").write_text(text, encoding="utf-8")
    code, out, err = run(capsys, "fit", folder / "table.toml", "--force")
    assert code == 0, err
    if not (folder / "plugs.population.md").exists():  # (when this test runs alone)
        assert run(capsys, "fit", folder / "plugs.toml")[0] == 0
    tables = (folder / "plugs.population.md").read_text(encoding="utf-8")
    from_csv = (folder / "table.population.md").read_text(encoding="utf-8")
    cut = from_csv.index("| sample |")  # (the tables' rows: the same numbers)
    assert from_csv[cut:].split("\n\n")[0] == tables[tables.index("| sample |") :].split("\n\n")[0]
    bad = RUN_FILE.replace('report = "plugs"', 'samples = "bad-samples.csv"')
    (folder / "bad-table.toml").write_text(bad, encoding="utf-8")
    for table, message in (
        ("sample,L [mm]\nplug1,1.1\n", "a column named 'data'"),
        ("sample,data,L [mm],L [m]\nplug1,plug1.csv,1.1,0.001\n", "given twice: L"),
        ("sample,data,bath\nplug1,plug1.csv,\nplug2,plug2.csv,a\n", "a level of bath"),
        ("sample;data\n\nplug1;plug1.csv;plug2.csv\n", "line 3"),
    ):
        (folder / "bad-samples.csv").write_text(table, encoding="utf-8")
        code, out, err = run(capsys, "fit", folder / "bad-table.toml")
        assert code == 2 and message in err, (table, err)

"""The [fit] section of run files: read and checked whole, data files included, written back.

The data are steady tests made by poromech at known parameters plus seeded noise (exact
steady states, so that the fits here take a fraction of a second): a permeation test
(flux against pressure drop) and an equilibrium stress-strain test (the reaction load
against the imposed displacement), the second with a loading of its own.
"""

import math

import numpy as np
import pytest

import poromech as pm
from poromech import config
from poromech.config import RunFileError, data, fits

TRUE = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
START = TRUE.replace(M=100e3, k0=2e-14)
DP = np.linspace(1e3, 25e3, 10)
STRAIN = np.linspace(0.02, 0.2, 8)

HEAD = """\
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
"""


def write(path, header, columns):
    rows = "\n".join(",".join(repr(float(v)) for v in row) for row in zip(*columns, strict=True))
    path.write_text(header + "\n" + rows + "\n", encoding="utf-8")


@pytest.fixture
def folder(tmp_path):
    m = pm.model("nonlinear-kKC", material=TRUE)
    rng = np.random.default_rng(7)
    q = pm.steady_state(m, pm.FluidDriven(pressure_drop=DP)).flux
    q = q * (1 + 0.01 * rng.standard_normal(q.size))
    write(tmp_path / "perm.csv", "pressure_drop [kPa],flux [um/s]", (DP / 1e3, q * 1e6))
    load = pm.steady_state(m, pm.Consolidation(displacement=STRAIN * TRUE.L)).load
    load = load + 0.01 * np.abs(load).max() * rng.standard_normal(load.size)
    write(tmp_path / "squeeze.csv", "displacement [mm],load [kPa]", (STRAIN * 1.2, load / 1e3))
    return tmp_path


def load(folder, fit: str, head: str = HEAD, name: str = "gel.toml", need="fit"):
    path = folder / name
    path.write_text(head + "\n[fit]\n" + fit, encoding="utf-8")
    return config.load(path, need=need)


JOINT = """\
data = ["perm.csv", { file = "squeeze.csv", type = "consolidation", displacement = 0 }]
free = ["M", "k0"]
"""


def test_a_fit_section_is_read_whole_with_its_data(folder):
    study = load(
        folder,
        JOINT
        + """\
bounds = { M = ["10 kPa", inf], k0 = [0, "1e-12 m^2"] }
profile = true
compare = "all"
criterion = "bic"
search = "multistart"
seed = 3
cells = 40
rtol = 1e-4
report = "gel-fit"
""",
    )
    f = study.fit
    assert [d.file for d in f.data] == ["perm.csv", "squeeze.csv"]
    perm, squeeze = f.data
    assert perm.problem == pm.FluidDriven(pressure_drop=0.0) and not perm.own
    assert squeeze.own and squeeze.problem == pm.Consolidation(displacement=0.0)
    assert perm.experiment.observed == "flux" and perm.experiment.size == DP.size
    np.testing.assert_allclose(perm.experiment.problem.pressure_drop, DP, rtol=1e-15)
    assert squeeze.experiment.observed == "load"
    np.testing.assert_allclose(squeeze.experiment.problem.displacement, STRAIN * TRUE.L, rtol=1e-14)
    assert f.free == ("M", "k0") and f.bounds == {"M": (1e4, None), "k0": (0.0, 1e-12)}
    assert (f.profile, f.compare, f.criterion) == (True, tuple(pm.MODELS), "bic")
    assert (f.search, f.seed, f.cells, f.rtol, f.report) == ("multistart", 3, 40, 1e-4, "gel-fit")
    assert f.options["ci"] == "profile" and f.solver == {
        "method": "finite-volume",  # cells without a method: the finite volumes
        "cells": 40,
        "rtol": 1e-4,
    }
    names = [m.name for m in f.models(study.model, study.material)]  # the [model] first
    assert names[0] == "nonlinear-kKC" and sorted(names) == sorted(pm.MODELS)
    # the defaults, named after the file
    d = load(folder, 'data = ["perm.csv"]\nfree = ["M"]\n').fit
    assert (d.profile, d.compare, d.criterion, d.search, d.seed) == (False, (), "aic", None, None)
    assert (d.cells, d.rtol, d.report, d.method) == (60, 1e-5, "gel", "engine")


def test_the_forward_method_is_chosen_in_the_fit_section(folder):
    study = load(folder, JOINT + 'method = "finite-volume"\ncells = 40\n')
    assert study.fit.solver == {"method": "finite-volume", "cells": 40, "rtol": 1e-5}
    text = config.dumps(study, fit=fits.fit_table(study.fit))
    assert 'method = "finite-volume"' in text
    assert config.loads(text, folder=folder, need="fit", stem="gel").fit == study.fit


def test_the_fit_section_is_written_back_and_reads_the_same(folder):
    study = load(folder, JOINT + 'bounds = { M = ["10 kPa", inf] }\ncompare = ["linear"]\n')
    text = config.dumps(study, fit=fits.fit_table(study.fit))
    assert 'bounds = { M = ["10000.0 Pa", inf] }' in text
    assert '{ file = "squeeze.csv", type = "consolidation", displacement = "0.0 m"' in text
    again = config.loads(text, folder=folder, need="fit", stem="gel")
    assert again.fit == study.fit and again.model == study.model
    assert "[fit]" not in config.dumps(study)  # the inputs of the file's single run


def test_a_joint_fit_of_two_tests_with_their_own_loading(folder):
    study = load(folder, JOINT)
    done = config.execute_fit(study, folder)
    r = done.result
    for name in ("M", "k0"):
        lo, hi = r.ci95[name]
        assert lo < getattr(TRUE, name) < hi
    # the same as the library's own joint fit of the same two tests
    direct = pm.fit("nonlinear-kKC", study.fit.experiments, ["M", "k0"], START)
    assert r.params == direct.params and r.ci95 == direct.ci95
    assert done.comparison is None
    assert sorted(p.name for p in done.files.values()) == [
        "gel.fit.html",
        "gel.fit.md",
        "gel.fitted.toml",
    ]
    fitted = config.load(folder / "gel.fitted.toml", need="fit")
    assert fitted.material == r.material and fitted.fit.data == study.fit.data
    assert fitted.t_end == study.t_end  # steady tests: no times of their own to run to
    # outputs are kept unless forced, and the run file never is overwritten
    with pytest.raises(ValueError, match="gel.fit.md' exists already; give --force"):
        config.execute_fit(study, folder)
    clash = study.replace(source=str(folder / "gel.fitted.toml"))  # writes gel.fitted.toml
    with pytest.raises(ValueError, match="gel.fitted.toml' is the run file: choose another"):
        config.execute_fit(clash, folder, force=True)


def test_a_fit_that_compares_models_needs_no_model(folder):
    head = HEAD.replace('[model]\nname = "nonlinear-kKC"\n', "")
    study = load(folder, 'data = ["perm.csv"]\nfree = ["M", "k0"]\ncompare = ["linear"]\n', head)
    assert study.model is None
    assert [m.name for m in study.fit.models(None, study.material)] == ["linear"]
    with pytest.raises(RunFileError, match="model: missing; expected a"):
        load(folder, 'data = ["perm.csv"]\nfree = ["M", "k0"]\n', head)


def test_the_lab_laws_shape_parameters_are_free_in_a_fit(folder):
    head = HEAD.replace('name = "nonlinear-kKC"', 'permeability = "holmes-mow"\nkappa = 1.5')
    study = load(
        folder, 'data = ["perm.csv"]\nfree = ["M", "kappa"]\nbounds = { kappa = [0, 5] }\n', head
    )
    assert study.model.permeability.kappa == 1.5
    assert study.fit.bounds == {"kappa": (0.0, 5.0)}
    with pytest.raises(RunFileError) as err:
        load(folder, 'data = ["perm.csv"]\nfree = ["M", "beta"]\n', head)
    (issue,) = err.value.errors
    assert issue.key == "fit.free[1]" and issue.value == "beta"
    assert "not a parameter of the custom model; its parameters are: phi0, M, k0" in str(issue)


BAD = {
    "data": ('data = "perm.csv"\nfree = ["M"]', "fit.data", "expected a non-empty list"),
    "no data": ('free = ["M"]', "fit.data", "expected a non-empty list"),
    "outside": ('data = ["../perm.csv"]\nfree = ["M"]', "fit.data[0]", "inside the run file's"),
    "absolute": ('data = ["/tmp/perm.csv"]\nfree = ["M"]', "fit.data[0]", "inside the run file's"),
    "not csv": ('data = ["perm.txt"]\nfree = ["M"]', "fit.data[0]", "ending in '.csv'"),
    "missing": ('data = ["none.csv"]\nfree = ["M"]', "fit.data[0]", "none.csv: no such file"),
    "a folder": ('data = ["sub.csv"]\nfree = ["M"]', "fit.data[0]", "sub.csv: not a file"),
    "entry key": (
        'data = [{ file = "perm.csv", sigma = 1 }]\nfree = ["M"]',
        "fit.data[0].sigma",
        "unknown key",
    ),
    "entry load": (
        'data = [{ file = "perm.csv", pressure_drop = "1 m" }]\nfree = ["M"]',
        "fit.data[0].pressure_drop",
        "wrong units",
    ),
    "no free": ('data = ["perm.csv"]', "fit.free", "expected a non-empty list"),
    "free twice": ('data = ["perm.csv"]\nfree = ["M", "M"]', "fit.free[1]", "given twice"),
    "Lambda": ('data = ["perm.csv"]\nfree = ["Lambda"]', "fit.free[0]", "fit 'poisson' instead"),
    "bounds of a fixed one": (
        'data = ["perm.csv"]\nfree = ["M"]\nbounds = { k0 = [0, 1] }',
        "fit.bounds.k0",
        "not free",
    ),
    "bounds units": (
        'data = ["perm.csv"]\nfree = ["M"]\nbounds = { M = ["1 m", inf] }',
        "fit.bounds.M (lower)",
        "wrong units",
    ),
    "a start outside the bounds": (
        'data = ["perm.csv"]\nfree = ["M"]\nbounds = { M = ["1 MPa", inf] }',
        "fit.bounds",
        "the starting value of M, 100000, lies outside its bounds",
    ),
    "compare": ('data = ["perm.csv"]\nfree = ["M"]\ncompare = ["kKC"]', "fit.compare[0]", "one of"),
    "profile": ('data = ["perm.csv"]\nfree = ["M"]\nprofile = "yes"', "fit.profile", "true or"),
    "cells": ('data = ["perm.csv"]\nfree = ["M"]\ncells = 2', "fit.cells", "an integer >= 3"),
    "method": ('data = ["perm.csv"]\nfree = ["M"]\nmethod = "fem"', "fit.method", "one of"),
    "rtol": ('data = ["perm.csv"]\nfree = ["M"]\nrtol = 1.0', "fit.rtol", "in (0, 0.1]"),
    "search": ('data = ["perm.csv"]\nfree = ["M"]\nsearch = "grid"', "fit.search", "one of"),
    "report": ('data = ["perm.csv"]\nfree = ["M"]\nreport = "../r"', "fit.report", "inside"),
    "unknown key": ('data = ["perm.csv"]\nfree = ["M"]\nfree_ = 1', "fit.free_", "unknown key"),
}


@pytest.mark.parametrize("fit, key, expected", BAD.values(), ids=BAD.keys())
def test_each_mistake_is_named_by_its_key(folder, fit, key, expected):
    (folder / "sub.csv").mkdir()
    with pytest.raises(RunFileError) as err:
        load(folder, fit)
    keys = {issue.key: issue for issue in err.value.errors}
    assert key in keys, err.value
    assert expected in keys[key].expected, keys[key]


def test_every_mistake_at_once_and_the_data_checked_by_run_too(folder):
    (folder / "bad.csv").write_text("t [s],delta [kPa]\n1,2\n2,3\n", encoding="utf-8")
    fit = 'data = ["bad.csv", "../x.csv"]\nfree = ["M", "kappa"]\ncells = 1\n'
    with pytest.raises(RunFileError) as err:
        load(folder, fit)
    keys = [issue.key for issue in err.value.errors]
    assert keys == ["fit.free[1]", "fit.cells", "fit.data[0]", "fit.data[1]"]
    assert "has the wrong units: expected a length" in err.value.errors[2].expected
    # `poromech run` checks the file whole, its [fit] included
    with pytest.raises(RunFileError, match="fit.data"):
        load(folder, fit, need="run")
    with pytest.raises(RunFileError, match=r"fit: missing; expected a \[fit\] table"):
        config.loads(HEAD, need="fit")
    head = HEAD.split("[problem]")[0]
    with pytest.raises(RunFileError, match="problem: missing"):
        load(folder, 'data = ["perm.csv"]\nfree = ["M"]\n', head)


def test_a_data_file_is_read_only_below_its_size_limit(folder, monkeypatch):
    monkeypatch.setattr(data, "MAX_DATA_BYTES", 100)
    with pytest.raises(RunFileError, match=r"bytes, more than a fit reads \(100 bytes"):
        load(folder, 'data = ["perm.csv"]\nfree = ["M"]\n')
    assert math.isfinite(fits.FIT_SOLVER["rtol"])

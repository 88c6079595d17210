"""The package as a whole: import without side effects, public names, version."""

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import poromech

ROOT = Path(__file__).resolve().parents[2]

# Run in a fresh interpreter: other tests import matplotlib into this one.
IMPORT_PROBE = """
import json, os, sys, warnings
before = set(os.listdir("."))
sys.argv = ["probe", "--bogus-option"]
with warnings.catch_warnings():
    warnings.simplefilter("error")
    import poromech
heavy = [
    m for m in ("matplotlib", "xarray", "tqdm", "h5netcdf", "pandas", "numba") if m in sys.modules
]
print(json.dumps({"heavy": heavy, "new_files": sorted(set(os.listdir(".")) - before)}))
"""


def test_import_has_no_side_effects(tmp_path):
    run = subprocess.run(
        [sys.executable, "-c", IMPORT_PROBE],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""
    lines = run.stdout.strip().splitlines()
    assert len(lines) == 1, f"import printed something: {run.stdout!r}"
    report = json.loads(lines[0])
    assert report["heavy"] == [], f"import poromech imported {report['heavy']}"
    assert report["new_files"] == []


def test_all_names_exist():
    assert len(poromech.__all__) == len(set(poromech.__all__)), "duplicate names in __all__"
    missing = [name for name in poromech.__all__ if not hasattr(poromech, name)]
    assert missing == []


def test_version_matches_pyproject():
    with open(ROOT / "pyproject.toml", "rb") as f:
        project = tomllib.load(f)["project"]
    assert poromech.__version__ == project["version"]


def test_console_script_declared():
    with open(ROOT / "pyproject.toml", "rb") as f:
        scripts = tomllib.load(f)["project"]["scripts"]
    assert scripts["poromech"] == "poromech.cli:main"


def test_python_dash_m_runs_the_cli():
    run = subprocess.run(
        [sys.executable, "-m", "poromech", "--version"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == f"poromech {poromech.__version__}"


# Which heavy modules a fresh interpreter holds after the given code (start-up cost).
HEAVY_PROBE = """
import sys
{code}
heavy = ("scipy.integrate", "scipy.optimize", "scipy.sparse", "xarray", "matplotlib")
print(sorted(m for m in sys.modules if m.startswith(heavy)))
"""


def _heavy_after(code: str) -> str:
    run = subprocess.run(
        [sys.executable, "-c", HEAVY_PROBE.format(code=code)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    return run.stdout.strip().splitlines()[-1]


def test_import_loads_no_heavy_scipy_subpackage():
    assert _heavy_after("import poromech") == "[]"


def test_a_first_engine_solve_loads_no_heavy_scipy_subpackage():
    code = (
        "import poromech\n"
        "m = poromech.model('nonlinear-kKC', phi0=0.5)\n"
        "poromech.solve(m, poromech.Consolidation(-0.5), 1.0, [0.1, 1.0],"
        " method='engine', rtol=1e-6)"
    )
    assert _heavy_after(code) == "[]"


def test_the_probe_sees_a_heavy_import():  # the probe can fail: the finite volumes load BDF
    code = (
        "import poromech\n"
        "poromech.solve(poromech.model('linear'), poromech.Consolidation(-0.1), 0.01, [0.01],"
        " cells=10)"
    )
    assert "scipy.integrate" in _heavy_after(code)


def test_lazy_names_and_submodules_resolve():
    assert poromech.fit is poromech.fitting.fit
    assert poromech.linear_solution is poromech.linear.linear_solution
    assert poromech.dynamic_modulus is poromech.analysis.cyclic.dynamic_modulus
    assert {"fit", "fitting", "linear_solution"} <= set(dir(poromech))
    assert callable(poromech.sweep)  # the function, not the subpackage of the same name
    with pytest.raises(AttributeError, match="no_such_name"):
        poromech.no_such_name  # noqa: B018


@pytest.mark.parametrize("old, new", sorted(poromech.MOVED.items()))
def test_a_moved_module_still_imports_by_its_former_name_with_a_warning(old, new):
    """``import poromech.cyclic`` (a module that moved into a package) still works: it is
    the module under its new name, and a DeprecationWarning says where it went."""
    code = f"""
import importlib, warnings
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    old = importlib.import_module("{old}")
new = importlib.import_module("{new}")
assert old is new, (old, new)
assert any(issubclass(w.category, DeprecationWarning) and "{new}" in str(w.message)
           for w in caught), [str(w.message) for w in caught]
print("ok")
"""
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "ok"


def test_the_engines_former_method_name_still_runs_with_a_warning():
    m, problem = poromech.model("linear"), poromech.Consolidation(-0.1)
    with pytest.warns(DeprecationWarning, match="now called 'engine'"):
        old = poromech.solve(m, problem, 1.0, [0.5, 1.0], method="lagrangian")
    assert old.method == "engine"
    assert old == poromech.solve(m, problem, 1.0, [0.5, 1.0], method="engine")

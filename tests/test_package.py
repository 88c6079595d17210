"""The package as a whole: import without side effects, public names, version."""

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import poromech

ROOT = Path(__file__).resolve().parents[1]

# Run in a fresh interpreter: other tests import matplotlib into this one.
IMPORT_PROBE = """
import json, os, sys, warnings
before = set(os.listdir("."))
sys.argv = ["probe", "--bogus-option"]
with warnings.catch_warnings():
    warnings.simplefilter("error")
    import poromech
heavy = [m for m in ("matplotlib", "xarray", "tqdm", "h5netcdf", "pandas") if m in sys.modules]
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

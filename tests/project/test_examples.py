"""The documentation runs: the README's Python blocks, the commands of the README and the
tour (docs/guide.md), and every script in examples/.

Each ```python block of the README is self-contained and is run on its own, in
a fresh namespace and a temporary working directory. Each example script is
run as a user would run it, in a separate interpreter, and must exit with 0;
it must open with a docstring that says what it shows and how long it takes.
"""

import ast
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

import poromech
from poromech import cli

# Whole processes, builds or browsers: out of the fast loop (make test-fast), in make test.
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def missing_names(code: str) -> list[str]:
    """The ``pm.NAME`` attributes the code uses that poromech does not export."""
    return sorted({n for n in re.findall(r"\bpm\.(\w+)", code) if not hasattr(poromech, n)})


def test_missing_names_finds_a_name_the_package_lacks():
    assert missing_names("pm.solve(m)\npm.no_such_function(1)\n") == ["no_such_function"]


def python_blocks(text: str) -> list[tuple[int, str]]:
    """(first line number, code) of each ```python fenced block."""
    blocks = []
    for match in re.finditer(r"^```python[ \t]*\n(.*?)^```[ \t]*$", text, re.S | re.M):
        line = text.count("\n", 0, match.start()) + 2
        blocks.append((line, match.group(1)))
    return blocks


BLOCKS = python_blocks(README.read_text(encoding="utf-8"))


def test_readme_has_python_examples():
    assert len(BLOCKS) >= 3
    used = " ".join(code for _, code in BLOCKS)
    for name in ("model(", "Consolidation(", "FluidDriven(", "steady_state(", "linear_solution("):
        assert name in used, name
    assert "solve(" in used


def test_readme_quick_start_has_the_two_commands():
    text = README.read_text(encoding="utf-8")
    quick = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    commands = re.findall(r"^```sh\n(.*?)^```", quick, re.S | re.M)
    assert len(commands) == 1
    assert commands[0].split("\n")[:-1] == ["make run", "make test"]


@pytest.mark.parametrize("line, code", BLOCKS, ids=[f"README.md:{n}" for n, _ in BLOCKS])
def test_readme_block_runs(tmp_path, monkeypatch, line, code):
    missing = missing_names(code)
    if missing:
        pytest.fail(f"uses names poromech does not export: {', '.join(missing)}")
    monkeypatch.chdir(tmp_path)
    compiled = compile(code, f"README.md:{line}", "exec")
    exec(compiled, {"__name__": "__readme__"})


#: The pages whose "Command line" section lists commands: the README and the tour.
COMMAND_PAGES = (README, ROOT / "docs" / "guide.md")


def readme_commands() -> list[str]:
    """The ``poromech ...`` lines of the Command line sections of the README and the tour."""
    lines = []
    for page in COMMAND_PAGES:
        text = page.read_text(encoding="utf-8")
        section = text.split("## Command line", 1)[1].split("\n## ", 1)[0]
        for block in re.findall(r"^```sh\n(.*?)^```", section, re.S | re.M):
            for line in block.splitlines():
                command = line.split("#", 1)[0].strip()
                if command.startswith("poromech ") and command not in lines:
                    lines.append(command)
    return lines


COMMANDS = readme_commands()


def test_readme_shows_the_commands():
    assert any(c.startswith("poromech steady ") for c in COMMANDS)
    assert any(c.startswith("poromech reproduce") for c in COMMANDS)


@pytest.mark.parametrize("command", COMMANDS)
def test_readme_command_runs(tmp_path, monkeypatch, capsys, command):
    monkeypatch.chdir(tmp_path)
    code = cli.main(shlex.split(command)[1:])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert out


def test_there_are_examples():
    assert EXAMPLES, "examples/ holds no script"


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_header(path):
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8")))
    assert doc, f"{path.name} has no header docstring"
    assert len(doc.splitlines()[0]) > 20, "the first line should say what it shows"
    assert re.search(r"runtime", doc, re.I), f"{path.name} does not say how long it takes"


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(tmp_path, path):
    missing = missing_names(path.read_text(encoding="utf-8"))
    if missing:
        pytest.fail(f"uses names poromech does not export: {', '.join(missing)}")
    run = subprocess.run(
        [sys.executable, str(path), str(tmp_path / "out")],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Traceback" not in run.stderr


def test_steady_states_example_reproduces_the_paper(tmp_path):
    """The deflections the example prints are the paper's (Fig. 10 caption)."""
    path = ROOT / "examples" / "steady_states.py"
    missing = missing_names(path.read_text(encoding="utf-8"))
    if missing:
        pytest.fail(f"uses names poromech does not export: {', '.join(missing)}")
    run = subprocess.run(
        [sys.executable, str(path), str(tmp_path)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    printed = {}
    for row in run.stdout.splitlines():
        parts = row.split()
        if len(parts) == 3 and parts[0] in ("linear", "nonlinear-k0", "nonlinear-kKC"):
            printed[parts[0]] = float(parts[1])
    assert printed == pytest.approx(
        {"linear": 0.25, "nonlinear-k0": 0.181, "nonlinear-kKC": 0.127}, abs=6e-4
    )
    assert (tmp_path / "steady_sweep.png").stat().st_size > 10_000

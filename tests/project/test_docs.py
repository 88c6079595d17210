"""The documentation site runs: every page's Python code, and the site build.

Each page of docs/ is run as a reader would run it: its ```python blocks are
executed in order in one namespace, in a fresh temporary working directory, so
that a later block may use what an earlier one defined and files the page
writes go nowhere else. The code asserts the numbers the text discusses, so a
change in the library that makes a page wrong fails here. ``mkdocs build
--strict`` must succeed (every page in the navigation, every link and every
API reference resolving); it is skipped, saying why, where mkdocs is not
installed (``pip install -e ".[docs]"``).
"""

import ast
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import poromech

# Whole processes, builds or browsers: out of the fast loop (make test-fast), in make test.
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md") if "_griffe" not in p.parts)


def python_blocks(text: str) -> list[tuple[int, str]]:
    """(first line number, code) of each ```python fenced block, in order."""
    blocks = []
    for match in re.finditer(r"^```python[^\n]*\n(.*?)^```[ \t]*$", text, re.S | re.M):
        line = text.count("\n", 0, match.start()) + 2
        blocks.append((line, match.group(1)))
    return blocks


def page_id(page: Path) -> str:
    return page.relative_to(DOCS).as_posix()


def test_the_docs_have_pages_with_code():
    names = {page_id(p) for p in PAGES}
    for required in (
        "index.md",
        "theory/equations.md",
        "theory/steady.md",
        "theory/linear.md",
        "theory/numerics.md",
        "limits.md",
        "tutorials/consolidation.md",
        "tutorials/pressure-drop.md",
        "tutorials/flux.md",
        "tutorials/tension.md",
        "tutorials/protocols.md",
        "tutorials/accuracy.md",
        "tutorials/fitting.md",
        "tutorials/custom-laws.md",
        "tutorials/sweeps.md",
        "tutorials/run-files.md",
        "reproduce.md",
    ):
        assert required in names, required
        if required != "index.md":
            assert python_blocks((DOCS / required).read_text(encoding="utf-8")), required


def test_python_blocks_are_found():
    text = "intro\n```python\nx = 1\n```\n\n```sh\nls\n```\n```python\ny = x + 1\n```\n"
    assert python_blocks(text) == [(3, "x = 1\n"), (10, "y = x + 1\n")]


CODE_PAGES = [p for p in PAGES if python_blocks(p.read_text(encoding="utf-8"))]


@pytest.mark.parametrize("page", CODE_PAGES, ids=page_id)
def test_page_code_runs(page, tmp_path, monkeypatch):
    blocks = python_blocks(page.read_text(encoding="utf-8"))
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__main__"}
    for line, code in blocks:
        # padded so that a traceback names the page and its own line numbers
        compiled = compile("\n" * (line - 1) + code, str(page), "exec")
        exec(compiled, namespace)  # noqa: S102 - the documentation's own code


def checks(code: str) -> bool:
    """True if a block asserts or raises, or shows nothing (defines, imports, assigns)."""
    tree = ast.parse(code)
    if any(isinstance(n, ast.Assert | ast.Raise) for n in ast.walk(tree)):
        return True
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)]
    return not any(isinstance(c.func, ast.Name) and c.func.id == "print" for c in calls)


def test_checks_tells_a_checked_block_from_one_that_only_prints():
    assert checks("x = 1\nassert x == 1\n") and checks("def f():\n    return 1\n")
    assert not checks("import poromech as pm\nprint(pm.model('linear'))\n")


@pytest.mark.parametrize("page", CODE_PAGES, ids=page_id)
def test_every_block_that_shows_a_result_checks_it(page):
    """A page's numbers are asserted where they are shown, so a wrong page fails."""
    unchecked = [
        line for line, code in python_blocks(page.read_text(encoding="utf-8")) if not checks(code)
    ]
    assert not unchecked, f"{page_id(page)}: blocks at lines {unchecked} print without checking"


def test_the_api_reference_covers_every_public_name():
    api = "\n".join(p.read_text(encoding="utf-8") for p in (DOCS / "api").glob("*.md"))
    documented = set(re.findall(r"^::: poromech\.(?:[\w.]+\.)?(\w+)\s*$", api, re.M))
    missing = [n for n in poromech.__all__ if n != "__version__" and n not in documented]
    assert not missing, f"not in the API reference: {missing}"


def test_the_physics_pages_cite_the_paper_equations():
    text = "\n".join(
        (DOCS / "theory" / name).read_text(encoding="utf-8")
        for name in ("equations.md", "steady.md", "linear.md", "numerics.md")
    )
    tags = set(re.findall(r"\\tag\{([A-Z]?\d+[a-d]?)\}", text))
    for eq in (
        [str(n) for n in (12, 27, 29, 30, 32, 34, 35, 36, 37, 38, 40, 41, 55, 67)]
        + ["31a", "31b", "31c", "31d"]
        + [f"D{n}" for n in range(1, 8)]
        + [f"E{n}" for n in range(1, 4)]
        + [f"C{n}" for n in (1, 7, 8)]
        + [str(n) for n in range(42, 50)]
    ):
        assert eq in tags or f"{eq}a" in tags, f"Eq. {eq} is not written out"


def test_the_markdown_extension_renders_docstring_markup():
    spec = importlib.util.spec_from_file_location("rst_markup", DOCS / "_griffe" / "rst_markup.py")
    if importlib.util.find_spec("griffe") is None:
        pytest.skip("griffe is not installed (pip install -e '.[docs]')")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    text = (
        "The law :math:`J = e` of :class:`~poromech.laws.Hencky`, see\n"
        ":func:`poromech.steady_state`::\n\n"
        "    .. math:: a = b\n"
        "              + c\n\n"
        "    x in [0, L] [m].\n"
    )
    out = mod.to_markdown(text)
    assert "\\(J = e\\)" in out
    assert "`Hencky`" in out and "`poromech.steady_state`:" in out
    assert "    $$\n    a = b\n    + c\n    $$" in out
    assert "[0, L] &#91;m]" in out
    assert ":math:" not in out and ":class:" not in out and "::" not in out
    module = mod.to_markdown("Tasks\n-----\nsome text", module=True)
    assert module.startswith("**Tasks**\nsome text")


def test_the_site_builds_strictly(tmp_path):
    if (
        importlib.util.find_spec("mkdocs") is None
        or importlib.util.find_spec("mkdocstrings") is None
    ):
        pytest.skip("mkdocs and mkdocstrings are not installed (pip install -e '.[docs]')")
    site = tmp_path / "site"
    run = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
        timeout=300,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    for page in PAGES:
        html = site / page_id(page).replace(".md", "/index.html").replace("index/index", "index")
        assert html.exists(), html
    # the API reference rendered its equations, not the docstrings' reStructuredText
    api = (site / "api" / "models" / "index.html").read_text(encoding="utf-8")
    assert "arithmatex" in api and ":math:" not in api

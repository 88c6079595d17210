"""The documentation site in a real browser, offline: every equation is typeset.

The site is built with ``mkdocs build --strict`` (as tests/project/test_docs.py builds
it) into a temporary folder, once for this module, and each page is opened from
disk in headless Chromium whose every request off this machine is aborted
(tests/browser.py). On each page, MathJax (copied into the site from the docs
extra by docs/_hooks/offline_math.py) must have loaded and typeset every math
span pymdownx.arithmatex wrote: the spans counted in the built HTML, each holding
one MathJax container (display math a display container), no TeX error, the
MathJax fonts loaded and no raw ``\\(`` or ``\\[`` left in the visible text. The
page must have asked for nothing off the machine and raised no JavaScript error.

Needs the docs and test extras and a Chromium (``apt-get install chromium``);
skipped, saying why, without them, except where ``CI_REQUIRE_BROWSER=1``.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from browser import is_local, offline_browser, offline_page, unavailable

# Whole processes, builds or browsers: out of the fast loop (make test-fast), in make test.
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md") if not {"_griffe", "_hooks"} & set(p.parts))
# The limit on the docs build (seconds).
BUILD_LIMIT = 60.0
# How long a page may take to load and typeset its math in the browser (ms).
PAGE_TIMEOUT_MS = 30_000
MATHJAX_ENTRY = "javascripts/mathjax/tex-mml-chtml.js"
# Math delimiters in a page's Markdown source (its API pages get math from docstrings).
SOURCE_MATH = re.compile(r"\\\(|\\\[|\$\$")
RAW_DELIMITERS = ("\\(", "\\)", "\\[", "\\]")
# A resource a page loads (script, stylesheet, font, icon), with its address.
RESOURCE = re.compile(r"<(?:script|link|img|source)\b[^>]*?\b(?:src|href)=\"([^\"]+)\"")

# What a page reports once MathJax has typeset it (null where MathJax never started).
MATH_REPORT = """async () => {
  if (!(window.MathJax && MathJax.startup && MathJax.startup.promise)) return null;
  await MathJax.startup.promise;
  await document.fonts.ready;
  const spans = [...document.querySelectorAll(".arithmatex")];
  const typeset = spans.filter((s) => s.querySelectorAll(":scope > mjx-container").length === 1);
  const displays = [...document.querySelectorAll("div.arithmatex")];
  const errors = [...document.querySelectorAll("mjx-merror, mjx-mtext[style*='color: red']")];
  return {
    version: MathJax.version,
    spans: spans.length,
    typeset: typeset.length,
    untypeset: spans.filter((s) => !typeset.includes(s)).slice(0, 3).map((s) => s.textContent),
    displays: displays.length,
    display_typeset: document.querySelectorAll("div.arithmatex > mjx-container[display='true']")
      .length,
    tex_errors: errors.map((e) => e.closest("mjx-container").textContent || e.textContent),
    fonts_failed: [...document.fonts].filter((f) => f.status === "error").map((f) => f.family),
    text: document.body.innerText,
  };
}"""


@dataclass(frozen=True)
class Site:
    path: Path
    seconds: float


def html_of(site: Path, page: Path) -> Path:
    """The built HTML of a docs/ page (directory URLs: a/b.md -> a/b/index.html)."""
    rel = page.relative_to(DOCS).with_suffix("")
    return site / (rel.parent if rel.name == "index" else rel) / "index.html"


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Site:
    if (
        importlib.util.find_spec("mkdocs") is None
        or importlib.util.find_spec("mkdocstrings") is None
    ):
        unavailable("mkdocs and mkdocstrings are not installed (pip install -e '.[docs]')")
    path = tmp_path_factory.mktemp("docs") / "site"
    start = time.perf_counter()
    run = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
        timeout=300,
    )
    seconds = time.perf_counter() - start
    assert run.returncode == 0, run.stdout + run.stderr
    return Site(path, seconds)


@pytest.fixture(scope="module")
def chromium():
    with offline_browser() as browser:
        yield browser


def test_html_of_names_the_built_pages():
    site = Path("/s")
    assert html_of(site, DOCS / "index.md") == site / "index.html"
    assert html_of(site, DOCS / "theory" / "steady.md") == site / "theory/steady/index.html"


def test_only_local_addresses_count_as_local():
    for url in (
        "file:///tmp/site/index.html",
        "data:text/plain,x",
        "http://localhost:5006/app",
        "http://127.0.0.1:8000/",
        "ws://[::1]:5006/ws",
    ):
        assert is_local(url), url
    for url in ("https://cdn.jsdelivr.net/npm/mathjax@3", "http://10.0.0.1/", "//example.org/a"):
        assert not is_local(url), url


def test_the_offline_page_blocks_the_network(chromium):
    cdn = "https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js"
    with offline_page(chromium) as view:
        view.page.set_content(f'<p>\\(x\\)</p><script src="{cdn}"></script>')
        assert view.blocked == [cdn]
        assert view.page.evaluate("typeof window.MathJax") == "undefined"


def test_the_docs_build_in_under_a_minute(site):
    assert site.seconds < BUILD_LIMIT, f"the docs build took {site.seconds:.1f} s"


def test_every_page_loads_its_resources_from_the_site(site):
    """No script, stylesheet or font comes from elsewhere; MathJax is in the site."""
    assert (site.path / MATHJAX_ENTRY).is_file()
    for page in PAGES:
        html = html_of(site.path, page).read_text(encoding="utf-8")
        assert MATHJAX_ENTRY in html, page
        remote = [url for url in RESOURCE.findall(html) if re.match(r"(?:[a-z]+:)?//", url)]
        assert not remote, f"{page.relative_to(DOCS)} loads {remote}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(DOCS).as_posix())
def test_the_math_is_typeset_offline(site, chromium, page):
    html = html_of(site.path, page)
    spans = html.read_text(encoding="utf-8").count('class="arithmatex"')
    if SOURCE_MATH.search(page.read_text(encoding="utf-8")):
        assert spans > 0, f"{page} has math but its page no arithmatex span"
    with offline_page(chromium) as view:
        view.page.set_default_timeout(PAGE_TIMEOUT_MS)
        view.page.goto(html.as_uri(), wait_until="load")
        report = view.page.evaluate(MATH_REPORT)
        assert report is not None, f"MathJax did not start; blocked: {view.blocked}"
        assert report["version"].startswith("3."), report["version"]
        assert report["spans"] == spans
        assert report["typeset"] == spans, f"not typeset: {report['untypeset']}"
        assert report["display_typeset"] == report["displays"]
        assert not report["tex_errors"], report["tex_errors"]
        assert not report["fonts_failed"], report["fonts_failed"]
        raw = [d for d in RAW_DELIMITERS if d in report["text"]]
        assert not raw, f"raw {raw} left in the text"
        assert not view.blocked, f"requests off the machine: {view.blocked}"
        assert not view.errors, view.errors

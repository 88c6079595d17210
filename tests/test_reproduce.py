"""The reproduction of the paper: figure files, the report, and its numbers against the paper.

``poromech reproduce --fast`` runs once for the module. Its numbers are read
back from the numbers.json it writes and checked two ways: against the
paper's statements (the intervals are rebuilt here from the paper's values
and their precision, not taken from the file), and against independent
computations (steady states, closed forms) done here.
"""

import json
import math

import numpy as np
import pytest

from poromech import cli
from poromech.models import MODELS, model
from poromech.problems import Consolidation, FluidDriven
from poromech.reproduce import FIGURES, consolidation_tau_closed_form, diffusivity
from poromech.steady import steady_state


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    code = cli.main(["reproduce", "--fast", "--out", str(out), "--no-progress"])
    numbers = json.loads((out / "numbers.json").read_text(encoding="utf-8"))
    return out, code, numbers


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def row(numbers, start: str) -> dict:
    (found,) = [r for r in numbers["rows"] if r["quantity"].startswith(start)]
    return found


def test_every_figure_file_and_the_report(reproduced):
    out, code, _ = reproduced
    assert code == 0
    assert len(FIGURES) == 11
    for number, stem, _ in FIGURES:
        assert stem.startswith(f"fig{number:02d}_")
        png = (out / f"{stem}.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5_000, stem
        assert (out / f"{stem}.pdf").read_bytes()[:5] == b"%PDF-", stem
    md = (out / "report.md").read_text(encoding="utf-8")
    html = (out / "report.html").read_text(encoding="utf-8")
    for number, stem, _ in FIGURES:
        assert f"## Fig. {number}:" in md
        assert f"({stem}.png)" in md
    assert html.count('src="data:image/png;base64,') == len(FIGURES)  # standalone
    assert "<img" in html and 'src="fig' not in html
    assert "contradicts itself" in md


def test_the_report_tables_are_the_numbers(reproduced):
    out, _, numbers = reproduced
    md = (out / "report.md").read_text(encoding="utf-8")
    for r in numbers["rows"]:
        quantity = r["quantity"].replace("|", "\\|")  # escaped in a Markdown table
        line = [ln for ln in md.splitlines() if f"| {quantity} |" in ln]
        assert line, r["quantity"]
        assert f"| {r['ours_text']} |" in line[0]
        assert line[0].rstrip().endswith("| yes |" if r["agrees"] else "| NO |")


def test_every_row_agrees_with_the_paper(reproduced):
    _, _, numbers = reproduced
    rows = numbers["rows"]
    assert len(rows) > 40
    for r in rows:  # the verdict is what the interval says about our number
        inside = (r["lo"] is None or r["ours"] >= r["lo"]) and (
            r["hi"] is None or r["ours"] <= r["hi"]
        )
        assert r["agrees"] == inside, r["quantity"]
        assert r["agrees"], (r["quantity"], r["paper"], r["ours_text"])


@pytest.mark.parametrize(
    "name, paper, half",
    [("linear", 0.25, 0.005), ("nonlinear-k0", 0.181, 0.0005), ("nonlinear-kKC", 0.127, 0.0005)],
)
def test_deflections_within_the_papers_decimals(reproduced, name, paper, half):
    """Fig. 10 caption: delta* = 0.25, 0.181, 0.127 at Delta p*/M = 0.5."""
    r = row(reproduced[2], f"delta*/L at Delta p*/M = 0.5, {name}")
    assert r["lo"] == pytest.approx(paper - half) and r["hi"] == pytest.approx(paper + half)
    assert abs(r["ours"] - paper) <= half
    # independently: the steady state (and for the linear model Delta p L/(2M), Eq. 64)
    s = steady_state(model(name, phi0=0.5), FluidDriven(pressure_drop=0.5))
    assert r["ours"] == pytest.approx(float(s.delta), rel=1e-12)
    if name == "linear":
        assert r["ours"] == pytest.approx(0.25, rel=1e-12)


@pytest.mark.parametrize(
    "kind, name, lo, hi",
    [
        ("consolidation", "nonlinear-k0", 3.5, 4.5),  # "about 4 times faster"
        ("consolidation", "nonlinear-kKC", 0.0, 0.5),  # "less than half the rate"
        ("fluid-driven", "nonlinear-k0", 2.0, math.inf),  # "more than twice the rate"
        ("fluid-driven", "nonlinear-kKC", 0.75, 0.85),  # "about 80% of the rate"
    ],
)
def test_rate_ratios_as_the_paper_states(reproduced, kind, name, lo, hi):
    rows = [
        x
        for x in reproduced[2]["rows"]
        if x["quantity"].startswith(f"relaxation rate / linear's, {kind}")
        and x["quantity"].endswith(name)
    ]
    (r,) = rows
    assert lo <= r["ours"] <= hi
    # the ratio is that of the stored time scales at the load of Figs. 5 and 10
    sweep = reproduced[2]["sweeps"][kind]
    i = int(np.argmin(np.abs(np.array(sweep["loads"]) - 0.5)))
    assert r["ours"] == pytest.approx(sweep["tau"]["linear"][i] / sweep["tau"][name][i])


def test_linear_time_scale_is_one_over_pi_squared(reproduced):
    for kind in ("consolidation", "fluid-driven"):
        taus = np.array(reproduced[2]["sweeps"][kind]["tau"]["linear"])
        np.testing.assert_allclose(taus, 1.0 / np.pi**2, rtol=1e-3)


@pytest.mark.parametrize("name", list(MODELS))
def test_consolidation_time_scale_matches_the_uniform_state_closed_form(reproduced, name):
    """tau = (L - delta*)^2/(pi^2 D(phi*)), computed here from the laws, not the sweep."""
    m = model(name, phi0=0.5)
    sweep = reproduced[2]["sweeps"]["consolidation"]
    for level, tau in zip(sweep["loads"], sweep["tau"][name], strict=True):
        s = steady_state(m, Consolidation(load=-level), points=2)
        phi = float(np.ravel(s.fields.phi)[0])
        if m.exact:
            expected = (1.0 - float(s.delta)) ** 2 / (np.pi**2 * float(diffusivity(m, phi)))
        else:
            expected = 1.0 / np.pi**2
        assert tau == pytest.approx(expected, rel=1e-3), level
        assert consolidation_tau_closed_form(m, level) == pytest.approx(expected, rel=1e-12)


def test_fig11_trends_are_read_from_the_sweep(reproduced):
    numbers = reproduced[2]
    sweep = numbers["sweeps"]["fluid-driven"]
    for name, trend in numbers["trends"].items():
        steps = np.diff(sweep["tau"][name])
        if name == "linear":
            continue
        expected = (
            "increases"
            if np.all(steps > 0)
            else "decreases"
            if np.all(steps < 0)
            else "not monotonic"
        )
        assert trend["trend"] == expected, name
    # the computation sides with the caption's first sentence for every model
    for name in ("nonlinear-k0", "intermediate-k0", "nonlinear-kKC", "intermediate-kKC"):
        t = numbers["trends"][name]
        assert t["trend"] == t["first_sentence"] != t["second_sentence"]

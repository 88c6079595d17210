"""The reproduction of the paper: figure files, the report, and its numbers against the paper.

``poromech reproduce --fast`` runs once for the module. Its numbers are read
back from the numbers.json it writes and checked two ways: against the
paper's statements (the intervals are rebuilt here from the paper's values
and their precision, not taken from the file), and against independent
computations (steady states, closed forms) done here.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgb

from poromech import cli, plot
from poromech.models import MODELS, model
from poromech.problems import Consolidation, FluidDriven
from poromech.reproduce import FIGURES, consolidation_tau_closed_form, diffusivity
from poromech.solver import solve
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


# --- the figure functions, on every model and both problems (small grids) ----------------------

CELLS = 30
T_END = 0.2
TIMES = np.concatenate([[0.0], np.geomspace(1e-3, T_END, 25)])
PROBLEMS = {
    "consolidation": Consolidation(load=-0.4),
    "fluid-driven": FluidDriven(pressure_drop=0.4),
}


@pytest.fixture(scope="module")
def runs():
    return {
        kind: [solve(model(n), p, T_END, TIMES, cells=CELLS) for n in MODELS]
        for kind, p in PROBLEMS.items()
    }


@pytest.mark.parametrize("kind", list(PROBLEMS))
def test_profiles_grid_draws_every_model_against_X(runs, kind):
    sols = runs[kind]
    fig = plot.profiles_grid(sols, times=[0.0, 0.01, T_END])
    axes = np.array(fig.axes).reshape(4, len(sols))
    for j, sol in enumerate(sols):
        ref = sol.X if sol.model.exact else sol.x  # the linear model: Lagrangian reading of x
        lines = axes[0, j].get_lines()
        assert len(lines) == 3
        np.testing.assert_array_equal(lines[-1].get_xdata(), ref[-1])
        np.testing.assert_array_equal(lines[-1].get_ydata(), sol.phi[-1])
        np.testing.assert_array_equal(axes[3, j].get_lines()[0].get_ydata(), sol.p[0])
        assert to_rgb(lines[-1].get_color()) != to_rgb(lines[0].get_color())  # light to dark
        assert lines[0].get_linestyle() == plot.model_style(sol.model)["linestyle"]
    # also from the Datasets
    plot.profiles_grid([s.to_xarray() for s in sols])


@pytest.mark.parametrize("kind", list(PROBLEMS))
def test_relaxation_history_draws_the_relative_difference(runs, kind):
    sols = runs[kind]
    steady = [float(steady_state(s.model, s.problem, points=2).delta) for s in sols]
    for left in ("delta", "relative"):
        fig = plot.relaxation_history(sols, left=left, taus=[0.05] * len(sols))
        lin, log = fig.axes[:2]
        assert log.get_yscale() == "log"
        curves = [ln for ln in log.get_lines() if ln.get_linestyle() != ":"]
        for sol, d_star, line in zip(sols, steady, curves, strict=True):
            rel = np.abs((d_star - sol.delta) / d_star)
            keep = rel > 0
            np.testing.assert_allclose(line.get_ydata(), rel[keep])
    plot.relaxation_history([s.to_xarray() for s in sols])


@pytest.mark.parametrize("kind", list(PROBLEMS))
def test_load_profiles_and_steady_sweeps(kind):
    levels = np.array([0.1, 0.3])
    problem = (
        Consolidation(load=-levels)
        if kind == "consolidation"
        else FluidDriven(pressure_drop=levels)
    )
    states = [steady_state(model(n), problem, points=11) for n in MODELS]
    fig = plot.load_profiles(states)
    axes = np.array(fig.axes).reshape(4, len(states))
    for j, s in enumerate(states):
        lines = axes[2, j].get_lines()
        np.testing.assert_array_equal(lines[1].get_ydata(), s.fields.sigma_xx[1])
        np.testing.assert_array_equal(lines[1].get_xdata(), s.fields.X[1])
    fig = plot.steady_sweep(states, "delta")
    lin, ratio = fig.axes[:2]
    ref = np.atleast_1d(states[0].delta)
    for s, line in zip(states, ratio.get_lines(), strict=True):
        np.testing.assert_allclose(line.get_ydata(), np.atleast_1d(s.delta) / ref)


def test_sweep_curves_and_timescale_sweep():
    models = [model(n) for n in MODELS]
    x = np.array([0.1, 0.2, 0.4])
    values = np.arange(15.0).reshape(5, 3) + 1.0
    fig = plot.timescale_sweep(models, x, values, problem="fluid-driven")
    lin, ratio = fig.axes[:2]
    np.testing.assert_allclose(ratio.get_lines()[2].get_ydata(), values[2] / values[0])
    for m, line in zip(models, lin.get_lines(), strict=True):
        assert to_rgb(line.get_color()) == to_rgb(plot.model_style(m)["color"])
        assert line.get_linestyle() == plot.model_style(m)["linestyle"]
    with pytest.raises(ValueError, match="shape"):
        plot.sweep_curves(models, x, values[:, :2], xlabel="x", ylabel="y")
    with pytest.raises(ValueError, match="reference"):
        plot.sweep_curves(models, x, values, xlabel="x", ylabel="y", reference="bogus")


def test_schematic_draws_three_panels():
    fig = plot.schematic()
    assert len(fig.axes) == 3
    # the wall (thick dashed black) and the free edge (dashed orange) in every panel
    for ax in fig.axes:
        styles = {(ln.get_linestyle(), to_rgb(ln.get_color())) for ln in ax.get_lines()}
        assert ("--", (0.0, 0.0, 0.0)) in styles
        assert ("--", to_rgb(plot.EDGE_COLOR)) in styles


@pytest.mark.parametrize("name", ["linear", "nonlinear-kKC"])
def test_animate_writes_a_gif(runs, tmp_path, name):
    from PIL import Image

    sol = runs["fluid-driven"][list(MODELS).index(name)]
    path = plot.animate(sol, tmp_path / "a.gif", frames=5, dpi=40)
    with Image.open(path) as im:
        assert im.n_frames == 5
    with pytest.raises(ValueError, match="gif"):
        plot.animate(sol, tmp_path / "a.avi")


def test_animate_command_writes_gifs(capsys, tmp_path):
    code = cli.main(["animate", "--fast", "--frames", "4", "--out", str(tmp_path)])
    out, err = capsys.readouterr()
    assert code == 0, err
    for stem in ("consolidation", "fluid_driven"):
        gif = tmp_path / f"{stem}.gif"
        assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
        assert str(gif) in out


def test_animate_rejects_a_load_past_the_limit(capsys, tmp_path):
    code = cli.main(["animate", "--model", "nonlinear-k0", "--load", "0.5", "--out", str(tmp_path)])
    _, err = capsys.readouterr()
    assert code == 2 and "--load" in err
    assert list(Path(tmp_path).iterdir()) == []

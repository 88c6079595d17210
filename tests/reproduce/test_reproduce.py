"""The reproduction of the paper: figure files, the report, and its numbers against the paper.

``poromech reproduce --fast`` runs once for the module. Its numbers are read
back from the numbers.json it writes and checked two ways: against the
paper's statements (the intervals are rebuilt here from the paper's values
and their precision, not taken from the file), and against independent
computations (steady states, closed forms) done here. The data it computed
(the Reproduction) is kept, so that each figure can be drawn again here and
its lines compared with that data.
"""

import html as html_module
import json
import math
import pickle

import numpy as np
import pytest

import poromech.reproduce.run as reproduce_run
from poromech import cli, plot
from poromech.models import MODELS, model
from poromech.problems import Consolidation, FluidDriven
from poromech.reproduce import FIGURES, PHI0, compute, consolidation_tau_closed_form, diffusivity
from poromech.reproduce.settings import FIG4_TIMES, FIG9_TIMES, PROFILE_LEVELS, RUN_LEVEL, THREE
from poromech.steady import steady_state

# Whole processes, builds or browsers: out of the fast loop (make test-fast), in make test.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    """``poromech reproduce --fast``: its folder, exit status, numbers and Reproduction."""
    out = tmp_path_factory.mktemp("reproduce")
    kept = []

    def keep(*args, **kwargs):
        kept.append(compute(*args, **kwargs))
        return kept[-1]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(reproduce_run, "compute", keep)
        code = cli.main(["reproduce", "--fast", "--out", str(out), "--no-progress"])
    numbers = json.loads((out / "numbers.json").read_text(encoding="utf-8"))
    (rep,) = kept
    return out, code, numbers, rep


@pytest.fixture(scope="module")
def reproduced(reproduction):
    return reproduction[:3]


@pytest.fixture(scope="module")
def rep(reproduction):
    return reproduction[3]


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
    assert [spec.number for spec in FIGURES] == list(range(1, 12))
    for spec in FIGURES:
        assert spec.stem.startswith(f"fig{spec.number:02d}_")
        png = (out / f"{spec.stem}.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5_000, spec.stem
        assert (out / f"{spec.stem}.pdf").read_bytes()[:5] == b"%PDF-", spec.stem
    md = (out / "report.md").read_text(encoding="utf-8")
    html = (out / "report.html").read_text(encoding="utf-8")
    for spec in FIGURES:
        assert f"## Fig. {spec.number}: {spec.title}" in md
        assert f"![Fig. {spec.number}]({spec.stem}.png)" in md
    assert html.count('src="data:image/png;base64,') == len(FIGURES)  # standalone
    assert "<img" in html and 'src="fig' not in html
    assert md.index("## Fig. 11:") < md.index("### Where the paper contradicts itself")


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


# --- the report's text quotes the computed numbers ------------------------------------------


def test_the_html_report_holds_every_row(reproduced):
    out, _, numbers = reproduced
    page = (out / "report.html").read_text(encoding="utf-8")
    for r in numbers["rows"]:
        cells = f"<td>{html_module.escape(r['quantity'])}</td><td>{html_module.escape(r['paper'])}"
        assert cells in page, r["quantity"]
        assert f"<td>{html_module.escape(r['ours_text'])}</td>" in page, r["quantity"]
    agree = sum(r["agrees"] for r in numbers["rows"])
    assert f"{agree} of the {len(numbers['rows'])} comparisons below agree" in page


def test_the_captions_quote_the_computation(reproduced, rep):
    out, _, numbers = reproduced
    md = (out / "report.md").read_text(encoding="utf-8")
    section = {
        spec.number: md.split(f"## Fig. {spec.number}: ", 1)[1].split("\n## ", 1)[0]
        for spec in FIGURES
    }
    d = {n: row(numbers, f"delta*/L at Delta p*/M = 0.5, {n}")["ours"] for n in THREE}
    assert (
        f"delta*/L = {d['linear']:.3f}, {d['nonlinear-k0']:.3f}, {d['nonlinear-kKC']:.3f}"
        in (section[8])
    )
    for number, kind in ((5, "consolidation"), (10, "fluid-driven")):
        sweep = numbers["sweeps"][kind]
        i = int(np.argmin(np.abs(np.array(sweep["loads"]) - RUN_LEVEL)))
        quoted = ", ".join(
            f"{sweep['tau'][n][i]:.4f} ({n})" for n in THREE
        )  # tau/T_pe of the three runs
        assert f"tau/T_pe = {quoted}." in section[number].replace("\n", " ")
    diff = row(numbers, "largest difference between")["ours_text"]
    assert f"(largest difference {diff})" in section[2]
    c = {n: float(steady_state(model(n, phi0=PHI0), Consolidation(-0.5)).delta) for n in THREE}
    assert f"{c['linear']:.3f} (linear), {c['nonlinear-k0']:.3f} (nonlinear)" in section[3]
    trends = numbers["trends"]["nonlinear-kKC"]
    assert f"{trends['tau_first']:.4f}" in section[11]  # the contradiction, with our numbers


# --- each figure, drawn again from the spec, shows the data it was given ----------------------


def spec_of(number: int):
    (spec,) = [s for s in FIGURES if s.number == number]
    return spec


def drawn(rep, number: int):
    spec = spec_of(number)
    pickle.dumps(spec.draw)  # sent to the worker processes
    return spec.draw(spec.data(rep))


def grid(fig, nrow: int) -> np.ndarray:
    return np.array(fig.axes).reshape(nrow, -1)


@pytest.mark.parametrize("number, kind", [(2, "consolidation"), (7, "fluid-driven")])
def test_steady_profile_figures(rep, number, kind):
    axes = grid(drawn(rep, number), 4)
    assert axes.shape == (4, 3)
    for j, (name, state) in enumerate(zip(THREE, rep.profiles[kind], strict=True)):
        assert axes[0, j].get_title() == name == state.model.name
        for i, field in enumerate(("phi", "u_s", "sigma_xx", "p")):
            lines = axes[i, j].get_lines()
            assert len(lines) == len(PROFILE_LEVELS)
            for k, line in enumerate(lines):  # the levels 0.1 ... 0.5, in order
                np.testing.assert_array_equal(line.get_xdata(), state.fields.X[k])
                np.testing.assert_array_equal(line.get_ydata(), getattr(state.fields, field)[k])
    assert [ax.get_ylabel() for ax in axes[:, 0]] == [
        plot.STEADY_FIELDS[f][0] for f in ("phi", "u_s", "sigma_xx", "p")
    ]


@pytest.mark.parametrize("number, kind", [(4, "consolidation"), (9, "fluid-driven")])
def test_dynamics_figures(rep, number, kind):
    axes = grid(drawn(rep, number), 4)
    times = FIG4_TIMES if number == 4 else FIG9_TIMES
    for j, run in enumerate(rep.runs[kind]):
        assert axes[0, j].get_title() == THREE[j]
        picked = [int(np.argmin(np.abs(run.t - w))) for w in times]
        lines = axes[2, j].get_lines()
        assert len(lines) == len(times)
        for line, i in zip(lines, picked, strict=True):
            np.testing.assert_allclose(run.t[i], times[picked.index(i)], atol=1e-12)
            np.testing.assert_array_equal(line.get_xdata(), run.X[i])
            np.testing.assert_array_equal(line.get_ydata(), run.sigma_xx[i])
    legend = [t.get_text() for t in axes[0, -1].get_legend().get_texts()]
    assert legend == [rf"$t/T_\mathrm{{pe}} = {w:.3g}$" for w in times]


@pytest.mark.parametrize("number, kind", [(5, "consolidation"), (10, "fluid-driven")])
def test_relaxation_figures(rep, number, kind):
    left, log = drawn(rep, number).axes
    assert log.get_yscale() == "log"
    for name, run in zip(THREE, rep.runs[kind], strict=True):
        d_star = float(steady_state(run.model, run.problem, points=2).delta)
        (curve,) = [ln for ln in log.get_lines() if ln.get_label() == name]
        rel = np.abs(d_star - run.delta) / d_star
        np.testing.assert_allclose(curve.get_ydata(), rel[rel > 0])
        (lcurve,) = [ln for ln in left.get_lines() if ln.get_label() == name]
        expected = run.delta if number == 5 else (d_star - run.delta) / d_star
        np.testing.assert_allclose(lcurve.get_ydata(), expected)
    guides = [ln for ln in log.get_lines() if ln.get_label().startswith("_")]
    assert len(guides) == len(THREE)  # exp(-t/tau), one per run


def test_steady_sweep_figures(rep):
    lin, ratio = drawn(rep, 3).axes
    ds = rep.steady_sweeps["consolidation"]
    names = ["linear", "nonlinear-k0", "intermediate-k0"]
    assert [ln.get_label() for ln in lin.get_lines()] == names
    for name, line, r in zip(names, lin.get_lines(), ratio.get_lines(), strict=True):
        delta = ds["delta"].sel(model=name).values
        np.testing.assert_array_equal(line.get_xdata(), ds["load"].values)
        np.testing.assert_array_equal(line.get_ydata(), delta)
        np.testing.assert_allclose(r.get_ydata(), delta / ds["delta"].sel(model="linear").values)
    axes = grid(drawn(rep, 8), 2)
    ds = rep.steady_sweeps["fluid-driven"]
    for i, var in enumerate(("delta", "flux")):
        lines = axes[i, 0].get_lines()
        assert [ln.get_label() for ln in lines] == list(MODELS)
        for name, line in zip(MODELS, lines, strict=True):
            np.testing.assert_array_equal(line.get_ydata(), ds[var].sel(model=name).values)
    assert axes[1, 0].get_xlabel() == r"$\Delta p^\star/\mathcal{M}$"


@pytest.mark.parametrize("number, kind", [(6, "consolidation"), (11, "fluid-driven")])
def test_timescale_figures(rep, number, kind):
    lin, ratio = drawn(rep, number).axes
    ds = rep.tau_sweeps[kind]
    assert lin.get_xlabel() == plot.LOAD_LABELS[kind]
    assert lin.get_ylabel() == r"$\tau/T_\mathrm{pe}$"
    for name, line in zip(MODELS, lin.get_lines(), strict=True):
        assert line.get_label() == name
        np.testing.assert_array_equal(line.get_ydata(), ds["tau"].sel(model=name).values)
    linear = ratio.get_lines()[0]
    np.testing.assert_allclose(linear.get_ydata(), 1.0)


def test_schematic_figure(rep):
    fig = drawn(rep, 1)
    assert [ax.get_title()[:3] for ax in fig.axes] == ["(a)", "(b)", "(c)"]

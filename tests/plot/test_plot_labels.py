"""Every axis of poromech.plot: a quantity in words and its symbol, in the paper's groups or SI;
and the colour-blind-safe palette beside the paper's.

The labels are read back from the figures; the colours are checked against the
Okabe-Ito palette and, through a simulation of colour-vision deficiency
(Machado, Oliveira & Fernandes 2009, severity 1), for staying apart.
"""

import re
from itertools import combinations

import numpy as np
import pytest
from matplotlib.colors import to_rgb

from poromech import plot
from poromech.material import Material
from poromech.models import MODELS, model
from poromech.plot.labels import QUANTITIES, axis_label, resolve_units, value_label
from poromech.problems import Consolidation, FluidDriven
from poromech.solver import solve
from poromech.steady import steady_state

#: An axis label: words, then one symbol in mathtext, then its unit in brackets (SI only).
LABEL = re.compile(r"^[A-Za-z][a-z ]*[a-z] \$[^$]+\$( \[[a-zA-Z/]+\])?$")

#: The Okabe-Ito colours (Okabe & Ito 2008) the colour-blind palette takes.
OKABE_ITO = {"blue": "#0072B2", "vermillion": "#D55E00", "bluish green": "#009E73"}
#: Which colour each of the paper's models gets in the colour-blind palette.
COLORBLIND = {
    "linear": OKABE_ITO["blue"],
    "nonlinear-k0": OKABE_ITO["vermillion"],
    "nonlinear-kKC": OKABE_ITO["bluish green"],
    "intermediate-k0": OKABE_ITO["vermillion"],
    "intermediate-kKC": OKABE_ITO["bluish green"],
}

#: A material of a lab (SI): 2 kPa, 5 mm, 1e-10 m^2, water.
LAB = Material(phi0=0.5, M=2e3, L=5e-3, k0=1e-10, mu=1e-3)
CELLS = 30


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name, mat, load in (("paper", Material(phi0=0.5), -0.5), ("lab", LAB, -0.5 * LAB.M)):
        t_end = LAB.T_pe if name == "lab" else 1.0
        t = np.concatenate([[0.0], np.geomspace(1e-3, 1.0, 12) * t_end])
        out[name] = solve(model("nonlinear-kKC", material=mat), Consolidation(load), t_end, t,
                          cells=CELLS)  # fmt: skip
    return out


def labels_of(fig) -> list[str]:
    return [
        text
        for ax in fig.axes
        if ax.get_visible()
        for text in (ax.get_xlabel(), ax.get_ylabel())
        if text
    ]


def figures(solution, units="auto", palette="paper"):
    """Every kind of figure of a run, with the options."""
    options = {"units": units, "palette": palette}
    state = steady_state(solution.model, solution.problem, points=5)
    return [
        plot.profiles(solution, fields=list(plot.SOLUTION_FIELDS), **options),
        plot.relaxation_history(solution, panels=list(plot.HISTORY_PANELS), **options),
        plot.relaxation_history(solution, "load", panels=("linear",), **options),
        plot.solution_overview(solution, **options),
        plot.steady_profiles(state, list(plot.STEADY_FIELDS), **options),
    ]


@pytest.mark.parametrize("units", ["paper", "SI"])
def test_every_axis_names_its_quantity_and_symbol(runs, units):
    seen = set()
    for fig in figures(runs["lab"], units):
        for text in labels_of(fig):
            assert LABEL.match(text), text
            seen.add(text)
    # in SI, every dimensional quantity carries its unit, and no scale appears
    for name, q in QUANTITIES.items():
        if name in plot.SOLUTION_FIELDS or name in ("t", "delta"):
            assert axis_label(name, units) in seen, name
            if units == "SI" and q.unit:
                assert axis_label(name, units).endswith(f" [{q.unit}]")
    if units == "SI":
        assert not any(r"\mathcal{M}" in t or "T_\\mathrm{pe}" in t or "/L$" in t for t in seen)


def test_the_paper_groups_read_as_the_paper_writes_them():
    assert axis_label("phi") == r"porosity $\phi_f$"
    assert axis_label("sigma_xx") == r"effective stress $\sigma'_{xx}/\mathcal{M}$"
    assert axis_label("t") == r"time $t/T_\mathrm{pe}$"
    assert axis_label("delta") == r"deflection $\delta/L$"
    assert axis_label("flux") == r"flux $q\,\mu L/(k_0\mathcal{M})$"
    assert axis_label("sigma_xx", "SI") == r"effective stress $\sigma'_{xx}$ [Pa]"
    assert axis_label("t", "SI") == r"time $t$ [s]"
    assert axis_label("phi", "SI") == axis_label("phi")  # dimensionless: the same
    assert value_label("t", 0.01) == r"$t/T_\mathrm{pe} = 0.01$"
    assert value_label("t", 12.5, "SI") == r"$t = 12.5$ s"
    # the tables of paper labels the rest of the package reads are the same labels
    assert plot.SOLUTION_FIELDS["p"] == (axis_label("p"), "M")
    assert plot.SERIES["flux"] == (axis_label("flux"), "flux")


def test_units_follow_the_material(runs):
    assert resolve_units("auto", runs["paper"].model.material) == "paper"
    assert resolve_units("auto", LAB) == "SI"
    assert resolve_units("paper", LAB) == "paper"
    with pytest.raises(ValueError, match="units must be one of auto, paper, SI, got 'cgs'"):
        resolve_units("cgs", LAB)
    with pytest.raises(ValueError, match="units must be one of"):
        plot.profiles(runs["lab"], units="cgs")


def test_a_lab_material_is_drawn_in_si_with_units(runs):
    sol = runs["lab"]
    fig = plot.relaxation_history(sol, panels=("linear",))
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("time $t$ [s]", r"deflection $\delta$ [m]")
    (line,) = ax.get_lines()[:1]
    np.testing.assert_array_equal(line.get_xdata(), sol.t)  # seconds, not t/T_pe
    np.testing.assert_array_equal(line.get_ydata(), sol.delta)  # metres
    fig = plot.profiles(sol, times=[sol.t[5]], fields=("sigma_xx",))
    (ax,) = [a for a in fig.axes if a.get_visible()]
    (line,) = ax.get_lines()
    np.testing.assert_array_equal(line.get_xdata(), sol.X[5])
    np.testing.assert_array_equal(line.get_ydata(), sol.sigma_xx[5])  # Pa
    assert ax.get_xlim() == (0.0, LAB.L)
    assert ax.get_legend().get_texts()[0].get_text() == f"$t = {sol.t[5]:.3g}$ s"
    title = plot.solution_overview(sol)._suptitle.get_text()
    assert title == r"nonlinear-kKC: consolidation, $\sigma'^\star = -1e+03$ Pa"
    # the same run in the paper's groups, when asked
    fig = plot.relaxation_history(sol, panels=("linear",), units="paper")
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_xdata(), sol.t / LAB.T_pe)


def test_runs_of_two_materials_share_one_unit_system(runs):
    fig = plot.relaxation_history([runs["paper"], runs["lab"]], panels=("linear",))
    assert fig.axes[0].get_xlabel() == "time $t$ [s]"  # the lab's forces SI on both
    state = steady_state(model("linear", material=LAB), FluidDriven(pressure_drop=300.0), points=3)
    fig = plot.steady_profiles(state, ["p"])
    assert fig.axes[0].get_ylabel() == "pressure $p$ [Pa]"
    assert fig.axes[0].get_legend().get_texts()[0].get_text() == r"$\Delta p^\star = 300$ Pa"


# --- colours ---------------------------------------------------------------------------------


def test_the_colorblind_palette_is_okabe_ito_in_every_figure(runs):
    for name in MODELS:
        style = plot.model_style(model(name), "colorblind")
        assert to_rgb(style["color"]) == to_rgb(COLORBLIND[name]), name
        paper = plot.model_style(model(name))
        assert style["linestyle"] == paper["linestyle"]  # the intermediate models still dashed
    sol = runs["paper"]
    expected = to_rgb(COLORBLIND["nonlinear-kKC"])
    for fig in figures(sol, palette="colorblind"):
        colors = {to_rgb(line.get_color()) for ax in fig.axes for line in ax.get_lines()}
        assert expected in colors or any(  # profiles: light to dark shades of it
            np.allclose(np.array(c) / max(c), np.array(expected) / max(expected), atol=0.05)
            for c in colors
        )
        assert to_rgb(plot.model_style(model("nonlinear-kKC"))["color"]) not in colors
    fig = plot.sweep_curves(
        [model(n) for n in MODELS],
        [0.1, 0.2],
        np.ones((5, 2)),
        xlabel="x",
        ylabel="y",
        palette="colorblind",
    )
    drawn = [to_rgb(line.get_color()) for line in fig.axes[0].get_lines()]
    assert drawn == [to_rgb(COLORBLIND[n]) for n in MODELS]


def test_the_schematic_takes_the_palette():
    def colors(fig):
        return {to_rgb(line.get_color()) for ax in fig.axes for line in ax.get_lines()}

    cb = plot.PALETTES["colorblind"]
    drawn = colors(plot.schematic("colorblind"))
    assert to_rgb(cb.edge) in drawn and to_rgb(cb.fluid) in drawn
    assert to_rgb(plot.EDGE_COLOR) not in drawn
    assert to_rgb(plot.EDGE_COLOR) in colors(plot.schematic())


def test_an_unknown_palette_lists_the_palettes():
    with pytest.raises(ValueError, match="unknown palette 'grey'; valid palettes are: paper, "):
        plot.model_style(model("linear"), "grey")
    with pytest.raises(ValueError, match="colorblind"):
        plot.schematic(palette="grey")


# Simulation of colour-vision deficiency: Machado et al. (2009), severity 1, on linear RGB.
DEFICIENCIES = {
    "protanopia": [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216],
                   [-0.003882, -0.048116, 1.051998]],
    "deuteranopia": [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413],
                     [-0.011820, 0.042940, 0.968881]],
    "tritanopia": [[1.255528, -0.076749, -0.178779], [-0.078411, 0.930809, 0.148070],
                   [0.004733, 0.691367, 0.303900]],
}  # fmt: skip


def seen_as(color, deficiency: str) -> np.ndarray:
    """The CIELAB coordinates (D65) of a colour as seen with a colour-vision deficiency."""
    c = np.array(to_rgb(color))
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    linear = np.clip(np.array(DEFICIENCIES[deficiency]) @ linear, 0.0, 1.0)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722],
                    [0.0193, 0.1192, 0.9505]]) @ linear  # fmt: skip
    t = xyz / np.array([0.95047, 1.0, 1.08883])
    f = np.where(t > (6 / 29) ** 3, np.cbrt(t), t / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def smallest_difference(palette: str, deficiency: str) -> float:
    """The smallest colour difference (CIE76 Delta E) between the three kinds of model."""
    p = plot.PALETTES[palette]
    seen = [seen_as(c, deficiency) for c in (p.linear, p.constant_k, p.kozeny_carman)]
    return min(float(np.linalg.norm(a - b)) for a, b in combinations(seen, 2))


def test_the_colorblind_models_stay_apart_where_the_papers_do_not():
    # the paper's red and green look alike to a deuteranope (Delta E < 10) ...
    assert smallest_difference("paper", "deuteranopia") < 10
    # ... the colour-blind palette's three stay clearly apart under each deficiency
    for deficiency in ("protanopia", "deuteranopia"):
        assert smallest_difference("colorblind", deficiency) > 30, deficiency
    assert smallest_difference("colorblind", "tritanopia") > 15

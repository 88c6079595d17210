"""The paper's other figures (poromech.plot): steady profiles, sweeps, the schematic, animations.

As in test_plot.py, the lines are read back from the figures and compared
with the results they were drawn from.
"""

from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgb

from poromech import cli, plot
from poromech.models import MODELS, model, model_from_parts
from poromech.problems import Consolidation, FluidDriven
from poromech.solver import solve
from poromech.steady import steady_state

#: The paper's colours and line styles (Figs. 3, 6, 8, 11).
PAPER_STYLE = {
    "linear": ("tab:blue", "-"),
    "nonlinear-k0": ("tab:red", "-"),
    "nonlinear-kKC": ("tab:green", "-"),
    "intermediate-k0": ("tab:red", "--"),
    "intermediate-kKC": ("tab:green", "--"),
}


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def test_model_style_is_the_papers_and_follows_the_parts():
    for name, (color, linestyle) in PAPER_STYLE.items():
        style = plot.model_style(model(name))
        assert (to_rgb(style["color"]), style["linestyle"], style["label"]) == (
            to_rgb(color),
            linestyle,
            name,
        )
    spec = MODELS["intermediate-kKC"]
    mine = model_from_parts(spec.elasticity, spec.permeability, spec.kinematics, name="mine")
    assert plot.model_style(mine) == {
        **plot.model_style(model("intermediate-kKC")),
        "label": "mine",
    }


LEVELS = np.array([0.3, 0.1])  # drawn in increasing magnitude, light to dark
STEADY_PROBLEMS = {
    "consolidation": (Consolidation(load=-LEVELS), r"$\sigma'^\star/\mathcal{M} = "),
    "fluid-driven": (FluidDriven(pressure_drop=LEVELS), r"$\Delta p^\star/\mathcal{M} = "),
}


@pytest.mark.parametrize("kind", list(STEADY_PROBLEMS))
def test_steady_profiles_draw_each_load_against_X(kind):
    problem, symbol = STEADY_PROBLEMS[kind]
    states = [steady_state(model(n), problem, points=11) for n in MODELS]
    fig = plot.steady_profiles(states, title="steady")
    assert fig._suptitle.get_text() == "steady"
    axes = np.array(fig.axes).reshape(4, len(states))
    for j, s in enumerate(states):
        assert axes[0, j].get_title() == s.model.name
        for i, field in enumerate(plot.DEFAULT_FIELDS):
            lines = axes[i, j].get_lines()
            assert len(lines) == 2
            for line, k in zip(lines, (1, 0), strict=True):  # |load| 0.1 first
                np.testing.assert_array_equal(line.get_xdata(), s.fields.X[k])
                np.testing.assert_array_equal(line.get_ydata(), getattr(s.fields, field)[k])
            assert {ln.get_linestyle() for ln in lines} == {PAPER_STYLE[s.model.name][1]}
    assert [ax.get_ylabel() for ax in axes[:, 0]] == [
        plot.STEADY_FIELDS[f][0] for f in plot.DEFAULT_FIELDS
    ]
    assert [ax.get_xlabel() for ax in axes[-1]] == ["Lagrangian coordinate $X/L$"] * len(states)
    legend = [t.get_text() for t in axes[0, -1].get_legend().get_texts()]
    sign = -1 if kind == "consolidation" else 1
    assert legend == [f"{symbol}{sign * 0.1:.3g}$", f"{symbol}{sign * 0.3:.3g}$"]


def test_steady_profiles_of_one_state_and_into_given_axes():
    import matplotlib.pyplot as plt

    state = steady_state(model("nonlinear-kKC"), FluidDriven(pressure_drop=0.5), points=21)
    fig = plot.steady_profiles(state, ["phi", "x"])
    phi, x = (ax.get_lines()[0] for ax in fig.axes)
    np.testing.assert_array_equal(phi.get_ydata(), state.fields.phi)
    np.testing.assert_array_equal(x.get_ydata(), state.fields.x)
    fig, axes = plt.subplots(1, 2)
    assert plot.steady_profiles(state, ["p", "J"], axes=axes) is fig
    np.testing.assert_array_equal(axes[1].get_lines()[0].get_ydata(), state.fields.J)
    with pytest.raises(ValueError, match="fields"):
        plot.steady_profiles(state, ["rho"])
    with pytest.raises(ValueError, match="at least one"):
        plot.steady_profiles([])
    with pytest.raises(ValueError, match="grid"):
        plot.steady_profiles(state, axes=axes)


def test_steady_profiles_of_an_si_material_in_the_paper_groups():
    from poromech.material import Material

    mat = Material(phi0=0.5, M=2e3, L=0.5, k0=1e-10, mu=1e-3)
    state = steady_state(model("nonlinear-k0", material=mat), Consolidation(load=-400.0), points=5)
    fig = plot.steady_profiles(state, ["u_s", "sigma_xx"], units="paper")
    u, s = (ax.get_lines()[0] for ax in fig.axes)
    np.testing.assert_allclose(u.get_xdata(), state.fields.X / 0.5)
    np.testing.assert_allclose(u.get_ydata(), state.fields.u_s / 0.5)
    np.testing.assert_allclose(s.get_ydata(), state.fields.sigma_xx / 2e3)
    assert (
        fig.axes[0].get_legend().get_texts()[0].get_text() == r"$\sigma'^\star/\mathcal{M} = -0.2$"
    )


def test_sweep_curves_draw_values_and_ratios():
    models = [model(n) for n in MODELS]
    x = np.array([0.1, 0.2, 0.4])
    values = np.arange(15.0).reshape(5, 3) + 1.0
    values[3, 1] = np.nan  # a failed point
    fig = plot.sweep_curves(
        models, x, values, xlabel=plot.LOAD_LABELS["fluid-driven"], ylabel="tau"
    )
    lin, ratio = fig.axes
    assert ratio.get_yscale() == "log"
    assert (lin.get_ylabel(), ratio.get_ylabel()) == ("tau", "ratio to linear")
    assert lin.get_xlabel() == ratio.get_xlabel() == r"pressure drop $\Delta p^\star/\mathcal{M}$"
    for m, v, line, r in zip(models, values, lin.get_lines(), ratio.get_lines(), strict=True):
        np.testing.assert_array_equal(line.get_xdata(), x)
        np.testing.assert_array_equal(line.get_ydata(), v)
        np.testing.assert_allclose(r.get_ydata(), v / values[0])
        assert (to_rgb(line.get_color()), line.get_linestyle()) == (
            to_rgb(PAPER_STYLE[m.name][0]),
            PAPER_STYLE[m.name][1],
        )
    assert [t.get_text() for t in lin.get_legend().get_texts()] == list(MODELS)


def test_sweep_curves_in_rows_to_another_reference():
    models = [model(n) for n in ("linear", "nonlinear-k0")]
    x = np.array([0.1, 0.5])
    values = np.array([[[1.0, 2.0], [3.0, 5.0]], [[2.0, 2.0], [1.0, 4.0]]])
    fig = plot.sweep_curves(
        models,
        x,
        values,
        xlabel="load",
        ylabel=["delta", "flux"],
        ratio_label=["d/d_k0", "q/q_k0"],
        reference="nonlinear-k0",
    )
    axes = np.array(fig.axes).reshape(2, 2)
    assert [ax.get_ylabel() for ax in axes.ravel()] == ["delta", "d/d_k0", "flux", "q/q_k0"]
    assert [ax.get_xlabel() for ax in axes[1]] == ["load", "load"]
    np.testing.assert_allclose(axes[1, 1].get_lines()[0].get_ydata(), [2.0, 0.5])
    np.testing.assert_allclose(axes[1, 1].get_lines()[1].get_ydata(), [1.0, 1.0])
    assert axes[1, 0].get_legend() is None and axes[0, 0].get_legend() is not None


BAD_SWEEPS = {
    "shape": ({"values": np.ones((5, 2))}, "shape"),
    "reference": ({"reference": "bogus"}, "reference"),
    "labels": ({"ylabel": ["a", "b"]}, "one label per row"),
}


@pytest.mark.parametrize("change, fragment", BAD_SWEEPS.values(), ids=BAD_SWEEPS.keys())
def test_sweep_curves_reject(change, fragment):
    args = {"values": np.ones((5, 3)), "xlabel": "x", "ylabel": "y", **change}
    with pytest.raises(ValueError, match=fragment):
        plot.sweep_curves([model(n) for n in MODELS], [0.1, 0.2, 0.3], **args)


def test_schematic_draws_three_panels():
    fig = plot.schematic()
    assert len(fig.axes) == 3
    titles = [ax.get_title() for ax in fig.axes]
    assert [t[:3] for t in titles] == ["(a)", "(b)", "(c)"]
    # the wall (thick dashed black) and the free edge (dashed orange) in every panel
    for ax in fig.axes:
        styles = {(ln.get_linestyle(), to_rgb(ln.get_color())) for ln in ax.get_lines()}
        assert ("--", (0.0, 0.0, 0.0)) in styles
        assert ("--", to_rgb(plot.EDGE_COLOR)) in styles
        texts = [t.get_text() for t in ax.texts]
        assert "$x = L$" in texts


def test_save_writes_each_format_and_closes(tmp_path):
    import matplotlib.pyplot as plt

    fig = plot.schematic()
    paths = plot.save(fig, tmp_path / "fig01", dpi=40)
    assert paths == [tmp_path / "fig01.png", tmp_path / "fig01.pdf"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert paths[1].read_bytes()[:5] == b"%PDF-"
    assert not plt.fignum_exists(fig.number)


@pytest.mark.parametrize("name", ["linear", "nonlinear-kKC"])
def test_animate_writes_a_gif(tmp_path, name):
    from PIL import Image

    t = np.concatenate([[0.0], np.geomspace(1e-3, 0.2, 20)])
    sol = solve(model(name), FluidDriven(pressure_drop=0.4), 0.2, t, cells=30)
    path = plot.animate(sol, tmp_path / "a.gif", frames=5, dpi=40)
    assert path == tmp_path / "a.gif"
    with Image.open(path) as im:
        assert im.n_frames == 5
    with pytest.raises(ValueError, match="gif"):
        plot.animate(sol, tmp_path / "a.avi")
    with pytest.raises(ValueError, match="fields"):
        plot.animate(sol, tmp_path / "b.gif", fields=["rho"])
    assert isinstance(plot.mp4_available(), bool)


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

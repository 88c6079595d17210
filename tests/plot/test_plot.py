"""The figures of runs (poromech.plot.dynamics): what is drawn is the data, in the paper's styles.

Each check reads the lines back from the figure and compares them with the
result they were drawn from, scaled by hand into the paper's groups. The
paper's other figures (steady profiles, sweeps, schematic, animations) are
checked in test_plot_figures.py.
"""

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.colors import to_rgb

from poromech import plot
from poromech.material import Material
from poromech.models import MODELS, model
from poromech.problems import Consolidation, FluidDriven
from poromech.results import read_netcdf
from poromech.solver import solve
from poromech.steady import steady_state

T_END = 0.1
CELLS = 40
TIMES = np.concatenate([[0.0], np.geomspace(1e-4, T_END, 30)])

PROBLEMS = {
    "consolidation": Consolidation(load=-0.5),
    "pressure-drop": FluidDriven(pressure_drop=0.5),
    "flux": FluidDriven(flux=0.1),
}

#: The paper's colours and line styles (Figs. 5, 6, 10, 11).
PAPER_STYLE = {
    "linear": ("tab:blue", "-"),
    "nonlinear-k0": ("tab:red", "-"),
    "nonlinear-kKC": ("tab:green", "-"),
    "intermediate-k0": ("tab:red", "--"),
    "intermediate-kKC": ("tab:green", "--"),
}


@pytest.fixture(scope="module")
def solutions():
    return {
        (name, kind): solve(model(name), problem, T_END, TIMES, cells=CELLS)
        for name in MODELS
        for kind, problem in PROBLEMS.items()
    }


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def as_data(solution, form, tmp_path):
    """The solution itself, or the one read back from its NetCDF file."""
    if form == "solution":
        return solution
    path = tmp_path / "s.nc"
    solution.to_netcdf(path)
    return read_netcdf(path)


def visible_axes(fig):
    return [ax for ax in fig.axes if ax.get_visible()]


def luminance(color) -> float:
    r, g, b = to_rgb(color)
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


CASES = [(name, kind) for name in MODELS for kind in PROBLEMS]
IDS = [f"{name}-{kind}" for name, kind in CASES]


@pytest.mark.parametrize("name, kind", CASES, ids=IDS)
def test_history_draws_delta_on_both_time_axes(solutions, name, kind, tmp_path):
    sol = solutions[name, kind]
    for form in ("solution", "file"):
        fig = plot.relaxation_history(as_data(sol, form, tmp_path), panels=("linear", "log"))
        linear_ax, log_ax = visible_axes(fig)
        assert linear_ax.get_xscale() == "linear" and log_ax.get_xscale() == "log"
        (line,) = linear_ax.get_lines()
        np.testing.assert_array_equal(line.get_xdata(), sol.t)  # T_pe = 1
        np.testing.assert_array_equal(line.get_ydata(), sol.delta)  # L = 1
        (log_line,) = log_ax.get_lines()
        np.testing.assert_array_equal(log_line.get_xdata(), sol.t[1:])  # t = 0 left out
        np.testing.assert_array_equal(log_line.get_ydata(), sol.delta[1:])
        color, linestyle = PAPER_STYLE[name]
        assert to_rgb(line.get_color()) == to_rgb(color)
        assert line.get_linestyle() == linestyle
        assert line.get_label() == name


@pytest.mark.parametrize("name, kind", CASES, ids=IDS)
def test_profiles_draw_the_fields_against_X(solutions, name, kind, tmp_path):
    sol = solutions[name, kind]
    # the paper's times within t_end = 0.1, each at the nearest output time
    wanted = [0.0, 0.001, 0.003, 0.01, 0.03, 0.1]
    expected = [int(np.argmin(np.abs(sol.t - w))) for w in wanted]
    for form in ("solution", "netcdf"):
        fig = plot.profiles(as_data(sol, form, tmp_path))
        axes = visible_axes(fig)
        assert len(axes) == 4  # one column: a row per field
        assert [ax.get_ylabel() for ax in axes] == [
            plot.SOLUTION_FIELDS[f][0] for f in ("phi", "u_s", "sigma_xx", "p")
        ]
        assert axes[-1].get_xlabel() == "Lagrangian coordinate $X/L$"
        assert axes[0].get_title() == name
        for ax, field in zip(axes, ("phi", "u_s", "sigma_xx", "p"), strict=True):
            lines = ax.get_lines()
            assert len(lines) == len(expected), field
            for line, i in zip(lines, expected, strict=True):
                np.testing.assert_array_equal(line.get_xdata(), sol.X[i])
                np.testing.assert_array_equal(line.get_ydata(), getattr(sol, field)[i])
            # light to dark in the model's line style
            shades = [luminance(line.get_color()) for line in lines]
            assert np.all(np.diff(shades) < 0), field
            assert {line.get_linestyle() for line in lines} == {PAPER_STYLE[name][1]}
        labels = [t.get_text() for t in axes[0].get_legend().get_texts()]
        assert labels == [rf"$t/T_\mathrm{{pe}} = {sol.t[i]:.3g}$" for i in expected]


@pytest.mark.parametrize("name, kind", CASES, ids=IDS)
def test_overview_has_history_and_profiles(solutions, name, kind):
    sol = solutions[name, kind]
    fig = plot.solution_overview(sol, fields=("phi", "p"))
    axes = visible_axes(fig)
    assert len(axes) == 4
    assert [ax.get_xscale() for ax in axes[:2]] == ["linear", "log"]
    (delta,) = axes[0].get_lines()
    np.testing.assert_array_equal(delta.get_ydata(), sol.delta)
    np.testing.assert_array_equal(axes[2].get_lines()[-1].get_xdata(), sol.X[-1])
    np.testing.assert_array_equal(axes[2].get_lines()[-1].get_ydata(), sol.phi[-1])
    np.testing.assert_array_equal(axes[3].get_lines()[-1].get_ydata(), sol.p[-1])
    assert [ax.get_ylabel() for ax in axes[2:]] == [
        plot.SOLUTION_FIELDS[f][0] for f in ("phi", "p")
    ]
    assert axes[3].get_legend() is not None and axes[2].get_legend() is None
    assert name in fig._suptitle.get_text()


def test_overview_saves_a_png(solutions, tmp_path):
    fig = plot.solution_overview(solutions["nonlinear-kKC", "flux"], title="a run")
    assert fig._suptitle.get_text() == "a run"
    title = plot.solution_overview(solutions["linear", "flux"])._suptitle.get_text()
    assert title == r"linear: fluid-driven, $q^\star\,\mu L/(k_0\mathcal{M}) = 0.1$"
    (path,) = plot.save(fig, tmp_path / "overview", formats=("png",), dpi=40)
    assert path == tmp_path / "overview.png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scaled_into_the_paper_groups(tmp_path):
    """SI material, units="paper": lengths over L, stresses over M, times over T_pe, fluxes
    over k0 M/(mu L)."""
    M, L, k0, mu = 2e3, 0.5, 1e-10, 1e-3
    mat = Material(phi0=0.5, M=M, L=L, k0=k0, mu=mu)
    T_pe = mu * L**2 / (k0 * M)
    t = T_pe * np.array([0.0, 0.001, 0.01, 0.05])
    sol = solve(model("nonlinear-k0", material=mat), FluidDriven(pressure_drop=0.3 * M), t[-1], t,
                cells=CELLS)  # fmt: skip
    for data in (sol, as_data(sol, "netcdf", tmp_path)):
        fig = plot.relaxation_history(data, "flux", panels=("linear",), units="paper")
        (line,) = visible_axes(fig)[0].get_lines()
        np.testing.assert_allclose(line.get_xdata(), t / T_pe, rtol=1e-14)
        np.testing.assert_allclose(line.get_ydata(), sol.flux * mu * L / (k0 * M), rtol=1e-14)
        fig = plot.relaxation_history(data, panels=("linear",), units="paper")
        np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_ydata(), sol.delta / L)
        fields = ("u_s", "sigma_xx", "v_f", "phi")
        fig = plot.profiles(data, times=[t[2]], fields=fields, units="paper")
        u, s, v, phi = (ax.get_lines()[0] for ax in visible_axes(fig))
        np.testing.assert_allclose(u.get_xdata(), sol.X[2] / L, rtol=1e-14)
        np.testing.assert_allclose(u.get_ydata(), sol.u_s[2] / L, rtol=1e-14)
        np.testing.assert_allclose(s.get_ydata(), sol.sigma_xx[2] / M, rtol=1e-14)
        np.testing.assert_allclose(v.get_ydata(), sol.v_f[2] * mu * L / (k0 * M), rtol=1e-14)
        np.testing.assert_array_equal(phi.get_ydata(), sol.phi[2])


def test_several_solutions_and_chosen_times(solutions):
    runs = [solutions[name, "pressure-drop"] for name in MODELS]
    fig = plot.relaxation_history(runs, "pressure_drop", panels=("linear", "log"), title="all five")
    assert fig._suptitle.get_text() == "all five"
    lines = fig.axes[0].get_lines()
    assert [line.get_label() for line in lines] == list(MODELS)
    for line, sol in zip(lines, runs, strict=True):
        np.testing.assert_array_equal(line.get_ydata(), sol.pressure_drop)
    sol = runs[0]
    fig = plot.profiles(sol, times=[0.05, 0.0021, 0.05], fields=["J"])
    lines = visible_axes(fig)[0].get_lines()
    picked = [int(np.argmin(np.abs(sol.t - w))) for w in (0.0021, 0.05)]
    assert len(lines) == 2  # the repeated time is drawn once, in time order
    for line, i in zip(lines, picked, strict=True):
        np.testing.assert_array_equal(line.get_ydata(), sol.J[i])


def test_default_times_add_the_final_time():
    sol = solve(model("linear"), Consolidation(-0.1), 0.7, [0.0, 0.01, 0.1, 0.3, 0.7],
                cells=CELLS)  # fmt: skip
    # 0, 0.01, 0.1 and 0.3 are the paper's; 0.7 is more than twice 0.3 and is added
    np.testing.assert_array_equal(plot.default_times(sol), [0.0, 0.01, 0.1, 0.3, 0.7])


def test_draws_into_given_axes(solutions):
    import matplotlib.pyplot as plt

    sol = solutions["linear", "consolidation"]
    fig, axes = plt.subplots(1, 3)
    assert plot.relaxation_history(sol, axes=axes[:2]) is fig
    assert plot.profiles(sol, fields=["p"], axes=axes[2:]) is fig
    assert len(axes[2].get_lines()) == 6


BAD = {
    "unknown quantity": (lambda s: plot.relaxation_history(s, "speed"), ValueError, "quantity"),
    "unknown panel": (
        lambda s: plot.relaxation_history(s, panels=["symlog"]),
        ValueError,
        "panels",
    ),
    "no solutions": (lambda s: plot.relaxation_history([]), ValueError, "at least one"),
    "steady of the wrong length": (
        lambda s: plot.relaxation_history(s, steady=[1.0, 2.0]),
        ValueError,
        "steady",
    ),
    "too few axes": (lambda s: plot.profiles(s, axes=[None]), ValueError, "axes"),
    "unknown field": (lambda s: plot.profiles(s, fields=["rho"]), ValueError, "fields"),
    "time past the run": (lambda s: plot.profiles(s, times=[1.0]), ValueError, "times"),
    "not a solution": (lambda s: plot.profiles(s.t), TypeError, "Solution"),
    "a steady state": (
        lambda s: plot.relaxation_history(steady_state(s.model, s.problem)),
        TypeError,
        "Solution",
    ),
    "a Dataset": (lambda s: plot.profiles(s.to_xarray()), TypeError, "Solution"),
}


@pytest.mark.parametrize("call, error, fragment", BAD.values(), ids=BAD.keys())
def test_bad_input(solutions, call, error, fragment):
    with pytest.raises(error, match=fragment):
        call(solutions["nonlinear-kKC", "consolidation"])


def test_matplotlib_is_imported_only_when_drawing():
    code = (
        "import sys, poromech.plot; assert 'matplotlib' not in sys.modules; "
        "import poromech.cli; assert 'matplotlib' not in sys.modules; "
        "import poromech.reproduce; assert 'matplotlib' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


# --- the paper's layouts: several runs side by side (Figs. 4, 5, 9, 10) -------------------------


@pytest.mark.parametrize("kind", list(PROBLEMS))
def test_profiles_draw_every_model_against_its_own_X(solutions, kind, tmp_path):
    sols = [solutions[name, kind] for name in MODELS]
    for data in (sols, [as_data(s, "file", tmp_path) for s in sols]):
        fig = plot.profiles(data, times=[0.0, 0.01, T_END])
        axes = np.array(fig.axes).reshape(4, len(sols))
        for j, sol in enumerate(sols):
            lines = axes[0, j].get_lines()
            assert len(lines) == 3
            np.testing.assert_array_equal(lines[-1].get_xdata(), sol.X[-1])
            np.testing.assert_array_equal(lines[-1].get_ydata(), sol.phi[-1])
            np.testing.assert_array_equal(axes[3, j].get_lines()[0].get_ydata(), sol.p[0])
            assert luminance(lines[-1].get_color()) < luminance(lines[0].get_color())
            assert lines[0].get_linestyle() == PAPER_STYLE[sol.model.name][1]
            assert axes[0, j].get_title() == sol.model.name
        assert [ax.get_ylabel() for ax in axes[:, 0]] == [
            plot.SOLUTION_FIELDS[f][0] for f in plot.DEFAULT_FIELDS
        ]
        assert all(ax.get_ylabel() == "" for ax in axes[:, 1])  # labelled once per row
        assert len(axes[0, -1].get_legend().get_texts()) == 3


@pytest.mark.parametrize("kind", ["consolidation", "pressure-drop"])
def test_relaxation_history_draws_the_approach_to_steady_state(solutions, kind):
    sols = [solutions[name, kind] for name in MODELS]
    steady = [float(steady_state(s.model, s.problem, points=2).delta) for s in sols]
    taus = [0.02] * len(sols)
    for panels in (("linear", "relative-log"), ("relative", "relative-log")):
        fig = plot.relaxation_history(sols, panels=panels, taus=taus)
        left, log = fig.axes
        assert log.get_yscale() == "log" and log.get_ylim()[0] == pytest.approx(1e-5)
        assert log.get_ylabel() == r"relative difference $|\delta^\star-\delta|/\delta^\star$"
        curves = [ln for ln in log.get_lines() if ln.get_label() in MODELS]
        assert [ln.get_label() for ln in curves] == list(MODELS)
        for sol, d_star, line in zip(sols, steady, curves, strict=True):
            rel = np.abs((d_star - sol.delta) / d_star)
            keep = rel > 0
            np.testing.assert_allclose(line.get_xdata(), sol.t[keep])
            np.testing.assert_allclose(line.get_ydata(), rel[keep])
        left_curves = [ln for ln in left.get_lines() if ln.get_label() in MODELS]
        dotted = [ln for ln in left.get_lines() if ln.get_linestyle() == ":"]
        for sol, d_star, line in zip(sols, steady, left_curves, strict=True):
            if panels[0] == "linear":  # delta(t)/L, with delta* dotted
                np.testing.assert_array_equal(line.get_ydata(), sol.delta)
            else:
                np.testing.assert_allclose(line.get_ydata(), (d_star - sol.delta) / d_star)
        if panels[0] == "linear":
            assert [ln.get_ydata()[0] for ln in dotted] == pytest.approx(steady)
        else:
            assert (
                dotted == []
                and left.get_ylabel() == r"relative difference $(\delta^\star-\delta)/\delta^\star$"
            )


def test_relaxation_history_under_varying_loads_uses_the_last_value(solutions, tmp_path):
    sol = solve(model("nonlinear-k0"), Consolidation(lambda t: -0.3 * min(t / 0.01, 1)), 0.1,
                np.linspace(0, 0.1, 11), cells=CELLS)  # fmt: skip
    back = as_data(sol, "file", tmp_path)  # a file cannot hold the ramp: no problem
    assert back.problem is None
    fig = plot.relaxation_history(back, panels=("relative",))
    (line,) = fig.axes[0].get_lines()
    np.testing.assert_allclose(line.get_ydata(), (sol.delta[-1] - sol.delta) / sol.delta[-1])
    given = plot.relaxation_history(sol, panels=("relative",), steady=[0.3])
    np.testing.assert_allclose(given.axes[0].get_lines()[0].get_ydata(), (0.3 - sol.delta) / 0.3)


def test_a_run_read_back_from_its_file_is_styled_as_its_model(solutions, tmp_path):
    for name in MODELS:
        sol = solutions[name, "flux"]
        back = as_data(sol, "file", tmp_path)
        (line,) = plot.relaxation_history(back, panels=("log",)).axes[0].get_lines()
        style = plot.model_style(sol.model)
        assert (to_rgb(line.get_color()), line.get_linestyle()) == (
            to_rgb(style["color"]),
            style["linestyle"],
        )


def test_the_linear_model_draws_its_profiles_at_its_own_X():
    """Each result is drawn at its own X field, whatever the model (no coordinate made here)."""
    sol = solve(model("linear"), Consolidation(load=-0.5), 0.05, [0.0, 0.05], cells=CELLS)
    fig = plot.profiles(sol, times=[0.05], fields=["phi"])
    (line,) = fig.axes[0].get_lines()
    np.testing.assert_array_equal(line.get_xdata(), sol.X[-1])


def test_linear_steady_state_and_long_solve_are_drawn_at_the_same_place():
    """Regression (issue 9, bug 2): the steady state and the late run sit on X in [0, L]."""
    m = model("linear", phi0=0.5)
    problem = Consolidation(load=-0.5)
    state = steady_state(m, problem, points=CELLS + 2)
    t_end = 3.0  # T_pe: the slowest mode has decayed by exp(-3 pi^2)
    sol = solve(m, problem, t_end, [0.0, t_end], cells=CELLS)
    fields = ["phi", "u_s", "sigma_xx", "p"]
    steady_lines = [ax.get_lines()[0] for ax in plot.steady_profiles(state, fields).axes]
    run_lines = [ax.get_lines()[-1] for ax in plot.profiles(sol, [t_end], fields).axes]
    for name, s_line, r_line in zip(fields, steady_lines, run_lines, strict=True):
        np.testing.assert_array_equal(s_line.get_xdata(), np.ravel(state.fields.X))
        np.testing.assert_array_equal(r_line.get_xdata(), sol.X[-1])
        # the same place: both on X in [0, L], where the late run equals the steady state
        for line in (s_line, r_line):
            assert line.get_xdata()[0] == pytest.approx(0.0, abs=1e-12), name
            assert line.get_xdata()[-1] == pytest.approx(1.0, abs=1e-12), name
        expected = np.interp(r_line.get_xdata(), s_line.get_xdata(), s_line.get_ydata())
        np.testing.assert_allclose(r_line.get_ydata(), expected, atol=1e-3, err_msg=name)

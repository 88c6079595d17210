"""The explorer without a browser: what it solves for the controls, what it draws, the page's logic.

The page itself runs in a real browser in test_explore_browser.py; here its
Bokeh document is built in-process and its widgets are set from Python, as
the browser would set them.
"""

import html
import math

import numpy as np
import pytest

from poromech.cli import COMMANDS, main
from poromech.explore import controls as ctl
from poromech.explore import scripts, views
from poromech.models import MODELS, model
from poromech.plot.style import PALETTES
from poromech.problems import Consolidation, FluidDriven, SphereConsolidation, UnconfinedCompression
from poromech.problems.histories import RampHold
from poromech.problems.protocols import Oscillate, Protocol, Step
from poromech.solver import SolverError, solve
from poromech.solving import DEFAULT_METHOD

bokeh = pytest.importorskip("bokeh")
from bokeh.palettes import Cividis256, Viridis256  # noqa: E402

#: A relaxation ramp too fast for the piston-drained nonlinear-kKC sample: it seals the piston.
SEALED = ctl.Controls(loading="relaxation", level=0.1, timescale=0.1, drainage="piston")
#: A compression past nonlinear-kKC's limit (the porosity vanishes at sigma'/M = -ln 4).
PAST_LIMIT = ctl.Controls(loading="creep", level=-1.5)


# --- the controls: what is solved ---------------------------------------------------------------


def test_controls_take_the_loadings_own_level_and_time_scale():
    for name, spec in ctl.LOADINGS.items():
        c = ctl.Controls(loading=name)
        assert c.level == spec.level.value
        if spec.timescale is None:
            assert math.isnan(c.timescale)
        else:
            assert c.timescale == spec.timescale.value
    moved = ctl.Controls(loading="creep", level=-0.2).with_loading("relaxation")
    assert moved.level == ctl.LOADINGS["relaxation"].level.value
    # fluid-driven runs are not drained through the piston: the drainage does not apply
    assert ctl.Controls(loading="fluid-driven", drainage="piston").drainage == "both"


@pytest.mark.parametrize(
    "field, value, names",
    [("model", "nonlinear", MODELS), ("loading", "squeeze", ctl.LOADINGS),
     ("drainage", "wall", ("both", "piston"))],
)  # fmt: skip
def test_unknown_control_values_list_the_valid_ones(field, value, names):
    with pytest.raises(ValueError, match=f"unknown {field} '{value}'") as info:
        ctl.Controls(**{field: value})
    assert all(name in str(info.value) for name in names)


def test_setup_builds_the_problem_of_each_loading():
    c = ctl.Controls(model="nonlinear-k0", phi0=0.3, level=-0.4, drainage="piston", duration=2.0)
    s = ctl.setup(c)
    assert s.model.name == "nonlinear-k0" and s.model.material.phi0 == 0.3
    assert s.problem == Consolidation(load=-0.4, drainage="piston")
    assert s.t_end == 2.0 and s.t_eval[0] == 0.0 and s.t_eval[-1] == 2.0
    assert s.t_eval.size == ctl.OUTPUT_TIMES
    ratios = s.t_eval[2:] / s.t_eval[1:-1]  # log-spaced after t = 0
    np.testing.assert_allclose(ratios, ratios[0])
    assert s.t_eval[1] == pytest.approx(ctl.FIRST_TIME * 2.0)

    s = ctl.setup(c.with_loading("relaxation"))
    assert s.problem == Consolidation(
        displacement=RampHold(ctl.LOADINGS["relaxation"].level.value,
                              ctl.LOADINGS["relaxation"].timescale.value),
        drainage="piston",
    )  # fmt: skip
    np.testing.assert_allclose(np.diff(s.t_eval), 2.0 / (ctl.OUTPUT_TIMES - 1))

    assert ctl.setup(c.with_loading("fluid-driven")).problem == FluidDriven(
        pressure_drop=ctl.LOADINGS["fluid-driven"].level.value
    )

    cyc = ctl.Controls(loading="cyclic", level=-0.6, timescale=0.5, duration=2.0)
    assert ctl.setup(cyc).problem == Protocol(
        Step(load=-0.3), Oscillate(load=-0.3, frequency=2 * np.pi / 0.5, cycles=4.0)
    )


def test_outcome_is_the_solvers_run_and_is_cached():
    c = ctl.Controls(model="intermediate-k0", level=-0.3)
    run = ctl.outcome(c)
    assert run.ok and run.message == "" and run.seconds > 0
    s = ctl.setup(c)
    direct = solve(s.model, s.problem, s.t_end, s.t_eval, rtol=ctl.RTOL, method=ctl.ENGINE)
    assert run.method == ctl.ENGINE == DEFAULT_METHOD  # every entry point's
    np.testing.assert_array_equal(run.solution.delta, direct.delta)
    np.testing.assert_array_equal(run.solution.phi, direct.phi)
    assert ctl.outcome(ctl.Controls(model="intermediate-k0", level=-0.3)) is run
    assert run.describe().startswith(f"solved by the engine ({direct.x.shape[-1]} points) in ")
    # every loading: the default method first, as pm.solve's
    for loading in ctl.LOADINGS:
        other = ctl.outcome(c.with_loading(loading))
        assert other.ok and other.method == ctl.ENGINE and other.solution.method == ctl.ENGINE
        assert other.describe().startswith("solved by the engine ("), loading


def test_where_the_engine_fails_the_moving_grid_is_tried(monkeypatch):
    c = ctl.Controls(model="nonlinear-kKC", level=-1.2)  # within the limit (-ln 4)
    s = ctl.setup(c)
    real = ctl._solve

    def engine_fails(setup, method):  # the engine computes this one: make it fail
        if method == ctl.ENGINE:
            raise SolverError("an engine failure", 0.1, None, "integration")
        return real(setup, method)

    monkeypatch.setattr(ctl, "_solve", engine_fails)
    ctl.outcome.cache_clear()
    try:
        run = ctl.outcome(c)
    finally:
        ctl.outcome.cache_clear()
    assert run.ok and run.method == ctl.GRID
    grid = solve(s.model, s.problem, s.t_end, s.t_eval, rtol=ctl.RTOL, cells=ctl.CELLS)
    np.testing.assert_array_equal(run.solution.delta, grid.delta)


def test_a_load_past_the_limit_is_the_librarys_message():
    run = ctl.outcome(PAST_LIMIT)
    s = ctl.setup(PAST_LIMIT)
    with pytest.raises(ValueError) as info:
        solve(s.model, s.problem, s.t_end, s.t_eval, rtol=ctl.RTOL, method=ctl.ENGINE)
    assert not run.ok and run.solution is None
    assert run.message == str(info.value) and "porosity" in run.message


def test_a_sealed_piston_keeps_what_was_computed():
    run = ctl.outcome(SEALED)
    s = ctl.setup(SEALED)
    with pytest.raises(SolverError) as info:
        solve(s.model, s.problem, s.t_end, s.t_eval, cells=ctl.CELLS, rtol=ctl.RTOL)
    assert not run.ok and run.message == str(info.value)
    assert "the pores at the piston" in run.message
    assert 0 < run.solution.t[-1] < s.t_end  # the partial run, until it failed
    # every output time before the failure, none after it
    kept = run.solution.t
    np.testing.assert_array_equal(kept, s.t_eval[: kept.size])
    assert kept[-1] <= info.value.t < s.t_eval[kept.size]
    assert run.describe().startswith("failed on the moving grid after ")


def test_a_refused_setting_is_not_said_to_be_solved():
    """Finding 7 of the lab-data issue: a refused run said "solved by the engine in 0.00 s"."""
    refused = ctl.outcome(ctl.Controls(model="nonlinear-kKC", phi0=0.05, level=-1.5))
    assert not refused.ok and refused.solution is None
    assert refused.describe().startswith("not run: the library refused")
    assert "solved" not in refused.describe()


# --- the views: what is drawn ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def creep():
    return ctl.outcome(ctl.Controls(model="nonlinear-k0", phi0=0.4, level=-0.5))


def test_frames_are_the_run_in_the_papers_groups(creep):
    sol = creep.solution
    f = views.frames(sol)
    mat = sol.model.material
    np.testing.assert_array_equal(f.tau, sol.t / mat.T_pe)
    np.testing.assert_array_equal(f.delta, sol.delta / mat.L)
    np.testing.assert_array_equal(f.load, sol.load / mat.M)
    np.testing.assert_array_equal(f.sigma, sol.sigma_xx / mat.M)
    k = 17
    prof = views.profile(f, k)
    np.testing.assert_array_equal(prof["X"], sol.X[k])
    np.testing.assert_array_equal(prof["p"], sol.p[k])
    np.testing.assert_array_equal(views.profile(f, 10**6)["phi"], sol.phi[-1])  # clipped
    assert "pressure_drop" in views.frames(sol, "pressure_drop").series


def test_the_sample_spans_the_free_edge_to_the_wall(creep):
    f = views.frames(creep.solution)
    for k in (0, 5, f.size - 1):
        cells, material = views.sample(f, k)
        assert cells["left"][0] == f.delta[k] and cells["right"][-1] == 1.0
        np.testing.assert_array_equal(cells["left"][1:], cells["right"][:-1])  # strips meet
        assert np.all(cells["right"] > cells["left"])
        x = material["x"]
        assert x.size == views.MATERIAL_LINES and np.all(np.diff(x) > 0)
        assert x[0] == pytest.approx(f.delta[k]) and x[-1] == pytest.approx(1.0)
    # compressed against the wall: the first material line has moved by delta, the last not
    assert views.sample(f, f.size - 1)[1]["x"][0] > 0.2


def test_the_readout_tells_the_values_at_the_time(creep):
    f = views.frames(creep.solution)
    text = views.readout(f, 30)
    assert f"t/T_pe = {f.tau[30]:.4g}" in text
    assert f"δ/L = {f.delta[30]:.4f}" in text and "σ′/M = -0.5000" in text
    assert f"φ_f at the piston = {f.phi[30][0]:.4f}" in text


# --- the page, built in-process ---------------------------------------------------------------


@pytest.fixture
def page():
    from bokeh.document import Document

    from poromech.explore.app import Explorer

    return Explorer(Document())


def test_the_page_shows_the_default_run(page):
    run = ctl.outcome(ctl.Controls())
    doc = page.doc
    assert doc.title == "poromech explore"
    frames = doc.get_model_by_name("frames").data
    np.testing.assert_array_equal(frames["delta"], run.solution.delta)
    assert page.time.value == run.solution.t.size - 1  # the final time first
    assert not page.message.visible
    assert page.title.text.startswith(ctl.Controls().describe())
    assert "solved by the engine" in page.title.text
    for name in ("model", "phi0", "loading", "level", "drainage", "duration", "time", "play"):
        assert doc.get_model_by_name(name) is not None, name
    for name in ("delta_plot", "load_plot", "phi_plot", "sigma_plot", "p_plot", "sample_plot"):
        assert doc.get_model_by_name(name) is not None, name


def test_a_control_runs_the_solver_again(page):
    before = np.array(page.frames_data.data["delta"])
    page.level.value = -0.8
    page.refresh()
    expected = ctl.outcome(ctl.Controls(level=-0.8)).solution.delta
    np.testing.assert_array_equal(page.frames_data.data["delta"], expected)
    assert expected[-1] > before[-1]  # a larger load compresses more
    page.model.value = "linear"
    page.refresh()
    assert page.outcome.controls.model == "linear"
    assert page.lines[0].glyph.line_color == "#1f77b4"  # the paper's blue for the linear model


def test_the_page_takes_the_palettes_colours_as_matplotlib_reads_them():
    from matplotlib.colors import to_hex

    from poromech.explore.app import _hex

    for palette in PALETTES.values():
        for color in (palette.linear, palette.constant_k, palette.kozeny_carman, palette.edge):
            assert _hex(color) == to_hex(color), color


def test_the_colour_blind_switch_takes_the_plot_palette(page):
    page.model.value = "nonlinear-k0"
    page.refresh()
    assert page.lines[0].glyph.line_color == "#d62728"  # the paper's red
    page.colorblind.active = True
    cb = PALETTES["colorblind"]
    assert {line.glyph.line_color for line in page.lines} == {cb.constant_k.lower()}
    assert page.edge.line_color == cb.edge.lower()
    assert page.colors.palette[0] == Cividis256[0]
    page.level.value = -0.3
    page.refresh()  # a new run keeps the palette
    assert page.lines[-1].glyph.line_color == cb.constant_k.lower()
    page.colorblind.active = False
    assert page.colors.palette[0] == Viridis256[0] and page.edge.line_color == "#ff7f0e"


def test_changing_the_loading_resets_its_controls(page):
    page.loading.value = "fluid-driven"
    page.refresh()
    spec = ctl.LOADINGS["fluid-driven"]
    assert page.level.title == spec.level.title and page.level.value == spec.level.value
    assert page.drainage.disabled and not page.timescale.visible
    assert page.load_fig.yaxis.axis_label == views.AXES["pressure_drop"]
    page.loading.value = "cyclic"
    page.refresh()
    assert page.timescale.visible and page.timescale.title == ctl.LOADINGS["cyclic"].timescale.title
    assert page.outcome.controls.loading == "cyclic" and page.outcome.ok


def test_a_run_is_sent_whole_and_drawn_in_the_browser(page):
    sol = page.outcome.solution
    f = views.frames(sol)
    columns = views.columns(f)
    for k in (0, 12, sol.t.size - 1):  # row k is output time k
        cells, material = views.sample(f, k)
        np.testing.assert_array_equal(columns["left"][k], cells["left"])
        np.testing.assert_array_equal(columns["material"][k], material["x"])
        np.testing.assert_array_equal(columns["sigma"][k], sol.sigma_xx[k])
        assert columns["readout"][k] == views.readout(f, k)
        assert columns["edge"][k] == sol.x[k][0]
    # sent to the page once: the series per time, the profiles and material lines flat
    data = page.frames_data.data
    assert data["readout"] == columns["readout"]
    np.testing.assert_array_equal(page.points_data.data["phi"], np.ravel(sol.phi))
    np.testing.assert_array_equal(page.lines_data.data["x"], np.ravel(columns["material"]))
    # the browser draws from them by itself: when the page is ready, when a run arrives and
    # when the slider moves (what it draws is checked in the browser: test_explore_browser.py)
    run_js, time_js = page.frames_data.js_property_callbacks["change:data"]
    assert run_js.code == scripts.SHOW_RUN and time_js.code == scripts.SHOW_TIME
    assert page.time.js_property_callbacks["change:value"] == [time_js]
    assert time_js.args["readout"] is page.readout and run_js.args["ranges"] == page.ranges


def test_play_steps_through_the_times_and_stops_at_the_end(page):
    page.time.value = page.time.end
    page.play.active = True  # from the last frame, play starts again from the first
    assert page.time.value == 0 and page.play.label.endswith("pause")
    page.advance()
    page.advance()
    assert page.time.value == 2
    page.time.value = page.time.end
    page.advance()
    assert not page.play.active and page.play.label.endswith("play")


@pytest.mark.parametrize("setting", [PAST_LIMIT, SEALED], ids=["past-limit", "sealed"])
def test_a_failing_setting_shows_the_librarys_message(page, setting):
    page.loading.value = setting.loading
    page.refresh()
    page.level.value = setting.level
    page.drainage.value = setting.drainage
    if not math.isnan(setting.timescale):
        page.timescale.value = setting.timescale
    page.refresh()
    message = ctl.outcome(setting).message
    assert page.message.visible
    assert "This run failed" in page.message.text
    assert html.escape(message) in page.message.text  # whole, as text
    assert "Traceback" not in page.message.text
    if setting is SEALED:  # what was computed until the piston sealed
        assert 0 < len(page.frames_data.data["t"]) < ctl.OUTPUT_TIMES
        assert list(page.wall.glyph.line_dash) == []  # solid: the wall is sealed
    else:
        assert len(page.frames_data.data["t"]) == 0
    spec = ctl.LOADINGS[setting.loading]
    page.level.value = spec.level.value  # back to a good setting
    if spec.timescale is not None:
        page.timescale.value = spec.timescale.value
    page.refresh()
    assert not page.message.visible and len(page.frames_data.data["t"]) == ctl.OUTPUT_TIMES
    page.drainage.value = "both"
    page.refresh()
    assert list(page.wall.glyph.line_dash) != []  # dashed: the wall lets the fluid through


# --- the command ----------------------------------------------------------------------------------


def test_the_command_is_registered_with_its_flags(capsys):
    assert "explore" in COMMANDS
    assert main(["explore", "--help"]) == 0
    text = capsys.readouterr().out
    for flag in ("--port N", "--host", "--no-browser", "127.0.0.1"):
        assert flag in text
    assert main(["explore", "--port", "0"]) == 2
    assert "--port: must be an integer in [1, 65535]" in capsys.readouterr().err


def test_a_busy_port_is_one_line(capsys):
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert main(["explore", "--port", str(port), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("poromech explore: error: --port: cannot listen on 127.0.0.1:")
    assert len(err.strip().splitlines()) == 1


def test_the_default_port_is_5006_or_a_free_one():
    from poromech.explore.server import DEFAULT_PORT, choose_port, url

    assert choose_port(port=8123) == 8123
    port = choose_port()
    assert port == DEFAULT_PORT or port > 1023
    assert url("127.0.0.1", 5006) == "http://127.0.0.1:5006/"
    assert url("0.0.0.0", 80) == "http://localhost:80/"


def test_the_models_are_the_registrys(page):
    # the page's model choice is the registry's, in its order, and each builds with phi0
    assert page.model.options == list(MODELS)
    c = ctl.Controls(model="intermediate-kKC", phi0=0.7)
    assert ctl.setup(c).model.parts == model("intermediate-kKC").parts


# --- forged messages: values no control of the page can send (finding 13) ---------------------


@pytest.mark.parametrize(
    "name, value, kept",
    [
        ("phi0", 5.0, ctl.PHI0.end),
        ("phi0", -1.0, ctl.PHI0.start),
        ("duration", 1e300, ctl.DURATION.end),
        ("level", float("nan"), ctl.LOADINGS["creep"].level.value),
    ],
)
def test_a_slider_value_past_its_range_is_held_within_it(page, name, value, kept):
    getattr(page, name).value = value
    page.refresh()
    assert getattr(page.outcome.controls, name) == kept
    assert getattr(page, name).value == kept  # and shown so
    assert page.outcome.ok or "valid range" in page.outcome.message  # the library's own word


def test_a_timescale_far_below_its_slider_is_its_slider_s_start():
    c = ctl.Controls(loading="cyclic", timescale=1e-300)
    assert c.timescale == ctl.LOADINGS["cyclic"].timescale.start


@pytest.mark.parametrize("name, value", [("model", "../../etc"), ("drainage", "sideways")])
def test_a_select_value_that_is_no_option_is_put_back(page, name, value):
    shown = page.outcome
    getattr(page, name).value = value
    page.refresh()
    assert getattr(page, name).value == getattr(shown.controls, name)
    assert page.outcome.controls == shown.controls and page.outcome.ok


def test_an_unknown_loading_is_put_back(page):
    page.loading.value = "explode"
    assert page.loading.value == "creep"
    page.refresh()
    assert page.outcome.ok and page.outcome.controls.loading == "creep"


def test_values_put_back_ask_for_no_second_run(page, monkeypatch):
    scheduled = []
    monkeypatch.setattr(page.doc, "add_next_tick_callback", scheduled.append)
    page.phi0.value = 5.0  # one change: one run scheduled
    assert len(scheduled) == 1
    page.refresh()  # puts phi0 back at its slider's end: no further run
    assert page.phi0.value == ctl.PHI0.end and len(scheduled) == 1


# --- the solves off the event loop (explore.runs) ----------------------------------------------


class Gate:
    """A solve that waits until the test lets it go, recording what it was asked for."""

    def __init__(self):
        import threading

        self.asked: list[ctl.Controls] = []
        self.go = threading.Event()

    def __call__(self, controls):
        self.asked.append(controls)
        assert self.go.wait(30), "the test never let the solve go"
        return ctl.Outcome(controls, None, "")


def wait_for(condition, what: str, seconds: float = 30.0) -> None:
    import time

    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, f"waited {seconds} s for {what}"
        time.sleep(0.01)


def test_a_burst_of_requests_costs_the_running_solve_and_the_last():
    from poromech.explore.runs import Runs

    gate = Gate()
    runs = Runs(gate)
    got = []
    runs.request("page", ctl.Controls(level=-0.05), got.append)
    wait_for(lambda: len(gate.asked) == 1, "the first solve to start")
    for k in range(2, 101):  # 99 more while the first runs: each replaces the last waiting
        runs.request("page", ctl.Controls(level=-k / 1000), got.append)
        assert runs.waiting == 1
    gate.go.set()
    wait_for(lambda: len(got) == 2, "the two results")
    assert [c.level for c in gate.asked] == [-0.05, -0.1]  # the running one, then the last
    assert runs.solved == 2 and runs.waiting == 0


def test_the_queue_holds_one_request_per_page_in_their_order():
    from poromech.explore.runs import Runs

    gate = Gate()
    runs = Runs(gate)
    runs.request("busy", ctl.Controls(), lambda r: None)
    wait_for(lambda: len(gate.asked) == 1, "the first solve to start")
    for page in ("a", "b", "a", "c", "b"):
        runs.request(page, ctl.Controls(level=-0.2 if page == "a" else -0.3), lambda r: None)
    assert runs.waiting == 3
    runs.cancel("c")  # a page closed: its request is dropped
    assert runs.waiting == 2  # (the worker still holds the first: none taken meanwhile)
    gate.go.set()
    wait_for(lambda: runs.solved == 3, "the waiting solves")
    assert [c.level for c in gate.asked[1:]] == [-0.2, -0.3]  # a before b, as they first asked


def test_a_solve_that_raises_is_a_message_and_the_worker_goes_on(caplog):
    from poromech.explore.runs import Runs

    def broken(controls):
        if controls.level == -0.2:
            raise RuntimeError("a bug")
        return ctl.Outcome(controls, None, "")

    got = []
    runs = Runs(broken)
    runs.request("a", ctl.Controls(level=-0.2), got.append)
    runs.request("b", ctl.Controls(level=-0.3), got.append)
    wait_for(lambda: len(got) == 2, "both results")
    assert got[0].message == "internal error (RuntimeError)" and "Traceback" not in got[0].message
    assert got[1].ok
    assert "the solve for" in caplog.text  # the traceback goes to the server's log


class Requests:
    """Stands in for the server's Runs: records the requests, solves none."""

    def __init__(self):
        self.asked = []

    def request(self, page, controls, deliver):
        self.asked.append(controls)


def test_a_served_page_shows_only_its_latest_request():
    from bokeh.document import Document

    from poromech.explore.app import Explorer

    runs = Requests()
    page = Explorer(Document(), runs=runs)  # the first run requested, not solved in the call
    assert page.outcome is None and runs.asked == [ctl.Controls()]
    page.level.value = -0.8
    page.refresh()
    assert runs.asked[-1] == ctl.Controls(level=-0.8)
    stale, latest = ctl.outcome(ctl.Controls()), ctl.outcome(ctl.Controls(level=-0.8))
    page._arrive(stale)  # a result of values the page has left: not shown
    assert page.outcome is None
    page._arrive(latest)
    assert page.outcome is latest
    np.testing.assert_array_equal(page.frames_data.data["delta"], latest.solution.delta)


# --- the radial bodies -----------------------------------------------------------------------


def test_a_disc_and_a_sphere_are_solved_and_drawn_along_their_radius(page):
    """The disc's and the sphere's loadings: their problems, their frames along the radius
    (the drained surface the edge drawn, the platens' strain and force or the shrinkage and
    the surface's stress the series), and the page's labels for each."""
    disc = ctl.Controls(loading="disc", level=0.1, timescale=0.2)
    s = ctl.setup(disc)
    assert s.problem == UnconfinedCompression(displacement=RampHold(0.1, 0.2), thickness=1.0)
    run = ctl.outcome(disc)
    assert run.ok and run.describe().startswith(f"solved by the engine ({ctl.RADIAL_NODES + 1} ")
    f = views.frames(run.solution)
    assert f.body == "disc" and f.X[0, 0] == 0.0 and f.X[0, -1] == 1.0
    np.testing.assert_allclose(f.delta[-1], 0.1, rtol=1e-12)  # (held at the level)
    np.testing.assert_allclose(f.load, run.solution.force / np.pi, rtol=1e-12)
    data = views.columns(f)
    np.testing.assert_array_equal(data["edge"], run.solution.radius)  # (b = L = 1)
    assert "F/(πb²M)" in data["readout"][-1] and "φ_f at the surface" in data["readout"][-1]
    page.loading.value = "sphere"
    page.refresh()
    assert page.outcome.ok and page.outcome.controls.loading == "sphere"
    assert isinstance(ctl.setup(page.outcome.controls).problem, SphereConsolidation)
    assert page.delta_fig.yaxis.axis_label == "shrinkage 1 − r_B/b"
    assert page.profile_figs["sigma"].xaxis.axis_label == "reference radius R/b"
    assert page.sample_fig.title.text.startswith("the sphere along its radius")
    assert page.drainage.disabled and not page.timescale.visible
    page.loading.value = "creep"
    page.refresh()
    assert page.delta_fig.yaxis.axis_label == views.AXES["delta"]

"""The explorer end to end: ``poromech explore`` served, driven in a headless Chromium, offline.

The command runs in a subprocess on a free port (``--no-browser``); the page is
opened in a browser that cannot reach past this machine (tests/browser.py),
and driven as a person would: the sliders by their keys, the selects by
their labels. Checked: the page loads with its plots and no request leaves
the machine, moving a control changes what is drawn, and a failing setting
shows the library's message. The timings are measured by
benchmarks/bench_explore.py, not here.
"""

import sys
from pathlib import Path

import pytest

from browser import offline_browser, offline_page
from explore_server import START_TIMEOUT, served_explorer
from poromech.explore import controls as ctl
from poromech.explore import scripts, views

# Whole processes, builds or browsers: out of the fast loop (make test-fast), in make test.
pytestmark = pytest.mark.slow

#: How long one change may take to show [ms] (generous, as above; the figures are benchmarked).
CHANGE_TIMEOUT = 20_000

READOUT = "() => Bokeh.documents[0].get_model_by_name('readout').text"
DATA = "(name) => Array.from(Bokeh.documents[0].get_model_by_name('frames').data[name])"
SOURCE = "([name, column]) => Array.from(Bokeh.documents[0].get_model_by_name(name).data[column])"
RANGE = "(name) => ((r) => [r.start, r.end])(Bokeh.documents[0].get_model_by_name(name).y_range)"
LOADED = (
    "() => window.Bokeh && Bokeh.documents.length > 0 && "
    "Bokeh.documents[0].get_model_by_name('frames').data.t.length > 0"
)


@pytest.fixture(scope="module")
def server():
    """``poromech explore`` in a subprocess; yields its address, stops it afterwards."""
    with served_explorer() as served:
        yield served.url
    assert f"serving on {served.url}" in served.out


@pytest.fixture(scope="module")
def chromium():
    with offline_browser() as browser:
        yield browser


@pytest.fixture
def view(server, chromium):
    with offline_page(chromium) as view:
        view.page.set_default_timeout(CHANGE_TIMEOUT)
        view.page.goto(server)
        view.page.wait_for_function(LOADED, timeout=START_TIMEOUT * 1000)
        yield view
    assert view.blocked == [], f"the page asked for non-local addresses: {view.blocked}"
    assert view.errors == [], f"the page had errors: {view.errors}"


def slider(page, title: str):
    """The handle of the slider whose title starts with ``title``."""
    return page.locator(".bk-Slider").filter(has_text=title).locator(".noUi-handle")


def select(page, title: str):
    return page.locator(".bk-Select").filter(has_text=title).locator("select")


def failure(page):
    """The page's message of a failed run, once shown."""
    bold = page.get_by_text("This run failed:")
    bold.wait_for()
    return bold.locator("xpath=..").inner_text()  # the whole message around it


def changed(page, before: str) -> str:
    """Wait until the readout differs from ``before``; returns the new one."""
    page.wait_for_function(f"(old) => ({READOUT})() != old", arg=before)
    return page.evaluate(READOUT)


def test_the_page_loads_offline_and_shows_the_run(view):
    page = view.page
    assert page.title() == "poromech explore"
    # delta, load, 3 profiles, the sample, and the lines of the title and the readout
    assert page.locator(".bk-Figure").count() == 8
    assert page.locator("canvas").count() >= 6
    run = ctl.outcome(ctl.Controls())  # the default setting, solved here the same way
    delta = page.evaluate(DATA, "delta")
    assert len(delta) == ctl.OUTPUT_TIMES
    assert delta[-1] == pytest.approx(float(run.solution.delta[-1]), rel=1e-12)
    assert f"δ/L = {run.solution.delta[-1]:.4f}" in page.evaluate(READOUT)
    # drawn by the page itself: the profiles at the final time, the first and last behind
    # them, each plot's range the run's extremes with a margin
    sol = run.solution
    assert page.evaluate(SOURCE, ["profile", "phi"]) == pytest.approx(sol.phi[-1], rel=1e-12)
    assert page.evaluate(SOURCE, ["cells", "phi"]) == pytest.approx(sol.phi[-1], rel=1e-12)
    assert page.evaluate(SOURCE, ["material", "x"])[0] == pytest.approx(sol.delta[-1])
    lo, hi = float(sol.p.min()), float(sol.p.max())
    pad = scripts.PAD * (hi - lo)
    assert page.evaluate(RANGE, "p_plot") == pytest.approx([lo - pad, hi + pad], rel=1e-12)
    title = page.evaluate("() => Bokeh.documents[0].get_model_by_name('title').text")
    assert title.startswith("nonlinear-kKC, φ_f,0 = 0.5, creep (step load), level -0.5")


def test_moving_the_load_slider_runs_the_solver_again(view):
    page = view.page
    before = page.evaluate(READOUT)
    delta_before = page.evaluate(DATA, "delta")[-1]
    handle = slider(page, "applied stress")
    for _ in range(5):  # five steps of 0.01 toward more compression
        handle.press("ArrowLeft")
    page.wait_for_function("() => Bokeh.documents[0].get_model_by_name('level').value < -0.545")
    after = changed(page, before)
    page.wait_for_function(f"() => ({READOUT})().includes('σ′/M = -0.5500')")
    expected = ctl.outcome(ctl.Controls(level=-0.55)).solution.delta[-1]
    delta_after = page.evaluate(DATA, "delta")[-1]
    assert delta_after == pytest.approx(float(expected), rel=1e-12)
    assert delta_after > delta_before and after != before


def test_the_time_slider_and_a_select_change_the_plots(view):
    page = view.page
    before = page.evaluate(READOUT)
    slider(page, views.AXES["t"]).press("Home")  # the first output time: the relaxed sample
    now = changed(page, before)
    assert "t/T_pe = 0 " in now and "δ/L = 0.0000" in now
    phi0 = ctl.Controls().phi0  # relaxed inside; the loaded faces at their steady porosity
    phi = page.evaluate(SOURCE, ["profile", "phi"])
    assert phi[1:-1] == pytest.approx([phi0] * (len(phi) - 2), rel=1e-12) and phi[0] < phi0
    select(page, "model").select_option("linear")
    expected = ctl.outcome(ctl.Controls(model="linear")).solution.delta
    page.wait_for_function(
        f"(d) => Math.abs(({DATA})('delta').at(-1) - d) < 1e-12", arg=float(expected[-1])
    )


def test_the_page_fits_a_1400_px_window(view):
    page = view.page
    page.set_viewport_size({"width": 1400, "height": 900})
    page.wait_for_timeout(200)  # (the layout follows the window on the next frame)
    width = page.evaluate("() => document.documentElement.scrollWidth")
    assert width <= 1400, f"the page is {width} px wide: it overflows a 1400-px window"


def test_a_load_past_the_limit_shows_the_librarys_message(view):
    page = view.page
    slider(page, "applied stress").press("Home")  # sigma'/M = -1.5, past -ln 4
    message = ctl.outcome(ctl.Controls(level=-1.5)).message
    text = failure(page)
    assert message in text and "Traceback" not in text
    assert page.evaluate(DATA, "delta") == []  # nothing to draw


def test_a_sealed_piston_shows_the_message_and_the_run_until_then(view):
    page = view.page
    select(page, "loading").select_option(label=ctl.LOADINGS["relaxation"].label)
    page.get_by_text("ramp time").wait_for()
    select(page, "drainage").select_option(label=ctl.DRAINAGE_LABELS["piston"])
    ramp = slider(page, "ramp time")
    for _ in range(10):  # from t0/T_pe = 0.2 to 0.1: too fast for the piston
        ramp.press("ArrowLeft")
    sealed = ctl.Controls(loading="relaxation", drainage="piston", timescale=0.1)
    run = ctl.outcome(sealed)
    assert not run.ok
    # the ramps on the way (0.19, 0.18, ...) may fail too: wait for this one's message
    page.wait_for_function(
        "(m) => Bokeh.documents[0].get_model_by_name('message').text.includes(m)",
        arg=run.message.split(":")[0],
    )
    text = failure(page)
    assert run.message in text
    assert "the pores at the piston closed" in text
    assert len(page.evaluate(DATA, "t")) == run.solution.t.size  # the run until it failed


@pytest.mark.slow
def test_the_benchmark_measures_in_this_browser(chromium):
    # benchmarks/bench_explore.py on a few presses: what it measures, not how fast
    import importlib.util
    import math

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_explore.py"
    spec = importlib.util.spec_from_file_location("bench_explore", path)
    bench = importlib.util.module_from_spec(spec)
    sys.modules["bench_explore"] = bench
    spec.loader.exec_module(bench)
    r = bench.run(quick=True, browser=chromium)
    assert r["blocked"] == []
    assert len(r["first"]) == 1 and len(r["time_slider"]) == len(r["new_value"]) == 3
    for key in ("first", "time_slider", "new_value", "cached", "solves"):
        assert all(math.isfinite(v) and v > 0 for v in r[key]), key
    text = bench.report(r)
    assert text.startswith("## Explorer")
    for row in ("first plot, from the start of the command", "time slider, one step"):
        assert f"| {row} |" in text


def test_a_sphere_is_solved_and_drawn_in_the_browser(view):
    """The sphere's loading in a real browser: its run arrives, the readout tells its
    shrinkage, and the sample (its strips along the radius) ends at its drained surface."""
    page = view.page
    before = page.evaluate(READOUT)
    select(page, "loading").select_option(label=ctl.LOADINGS["sphere"].label)
    page.wait_for_function(f"() => ({READOUT})().includes('1 − r_B/b')")
    assert changed(page, before) != before
    run = ctl.outcome(ctl.Controls(loading="sphere"))
    assert run.ok
    # (the server's run and this one: the same adaptive steps up to rounding, which the
    # radial collocation's matrix products may order otherwise: equal to the tolerance)
    shrink = page.evaluate(DATA, "delta")
    assert shrink[-1] == pytest.approx(1.0 - float(run.solution.radius[-1]), rel=ctl.RTOL)
    right = page.evaluate(SOURCE, ["cells", "right"])
    assert right[-1] == pytest.approx(float(run.solution.radius[-1]), rel=ctl.RTOL)
    title = page.evaluate("() => Bokeh.documents[0].get_model_by_name('sample_plot').title.text")
    assert title.startswith("the sphere along its radius")

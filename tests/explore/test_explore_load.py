"""The explorer under a bounded load on 127.0.0.1: it keeps answering, and its memory stays bounded.

``poromech explore`` is served in a subprocess. For a fixed number of rounds a
loader asks for pages ten at a time (no browser: each is a new session the
server builds and then lets expire), while two pages opened before it in a
headless Chromium have a slider pressed sixty times each and are closed while their
last runs may still be on their way. Throughout, a probe asks for a fresh page
and times the answer (the explorer, or while the server keeps all the pages it
may, its note to come back, HTTP 503), and the server's memory is sampled; after
the load, a fresh page is the explorer again. The load stops by
itself (:data:`ROUNDS` rounds, a few hundred requests in all).
"""

import concurrent.futures
import contextlib
import threading
import time
import urllib.error
import urllib.request

import pytest

from browser import offline_browser, offline_page
from explore_server import START_TIMEOUT, served_explorer
from poromech.explore import controls as ctl
from poromech.explore.server import SESSION_LIMIT, UNUSED_SECONDS

pytestmark = pytest.mark.slow

#: Rounds of the loader, and the pages it asks for at once in each.
ROUNDS, AT_ONCE = 25, 10
#: A fresh page is answered within this long throughout [s] (the issue's bound).
FRESH_PAGE_SECONDS = 2.0
#: The server's memory may grow past its own after the first page by at most this [MB]:
#: SESSION_LIMIT pages of about 3 MB each, with ample room for the allocator's slack.
MEMORY_BOUND_MB = 200
#: Key presses on each browser page's load slider (from -0.5 to -1.1, short of its limit).
PRESSES = 60

READY = (
    "() => window.Bokeh && Bokeh.documents.length > 0 && "
    "Bokeh.documents[0].get_model_by_name('frames').data.t.length > 0"
)
TITLE = "() => Bokeh.documents[0].get_model_by_name('title').text"


def fetch(url: str) -> tuple[float, int]:
    """Seconds to answer a page, and its HTTP status (503: the server's note that it is busy)."""
    t0 = time.perf_counter()
    try:
        with urllib.request.urlopen(url, timeout=60) as response:
            response.read()
            status = response.status
    except urllib.error.HTTPError as exc:
        exc.read()
        status = exc.code
    assert status in (200, 503), f"{url} answered {status}"
    return time.perf_counter() - t0, status


def rss_mb(pid: int) -> float:
    psutil = pytest.importorskip("psutil")
    return psutil.Process(pid).memory_info().rss / 1e6


def press_under_load(chromium, url: str) -> list[float]:
    """Two pages in the browser, in two steps (a generator): the first ``next`` opens them;
    the second presses a slider fast on each, closes it with its last run on its way, and
    gives the levels the pages showed."""
    levels = []
    with contextlib.ExitStack() as held:
        views = [held.enter_context(offline_page(chromium)) for _ in range(2)]
        for view in views:  # opened first, as the load starts
            view.page.goto(url)
            view.page.wait_for_function(READY, timeout=START_TIMEOUT * 1000)
        yield
        for view in views:
            page = view.page
            handle = page.locator(".bk-Slider").filter(has_text="applied stress")
            handle.locator(".noUi-handle").focus()
            for _ in range(PRESSES):
                page.keyboard.press("ArrowLeft")
            level = page.evaluate("() => Bokeh.documents[0].get_model_by_name('level').value")
            shown = f"level {level:g}"
            page.wait_for_function(f"(s) => ({TITLE})().includes(s)", arg=shown, timeout=60_000)
            levels.append(level)
            page.keyboard.press("ArrowRight")  # a last run, on its way as the page closes
    for view in views:
        assert view.blocked == [] and view.errors == [], (view.blocked, view.errors)
    yield levels


def test_the_explorer_answers_and_stays_bounded_under_load():
    with offline_browser() as chromium, served_explorer() as server:
        url = server.url
        fetch(url)
        baseline = rss_mb(server.proc.pid)
        probes: list[tuple[float, int]] = []  # (seconds, HTTP status) of each probe
        memory: list[float] = []
        done = threading.Event()

        def probe() -> None:  # a fresh page, every quarter second, while the load runs
            while not done.is_set():
                probes.append(fetch(url))
                memory.append(rss_mb(server.proc.pid))
                time.sleep(0.25)

        def load() -> None:
            with concurrent.futures.ThreadPoolExecutor(AT_ONCE) as pool:
                for _ in range(ROUNDS):
                    list(pool.map(fetch, [url] * AT_ONCE))

        pages = press_under_load(chromium, url)
        next(pages)  # the pages open
        with concurrent.futures.ThreadPoolExecutor(2) as background:
            prober, loader = background.submit(probe), background.submit(load)
            try:
                levels = next(pages)  # pressed and closed, under the load
                loader.result(timeout=600)  # (raises what the loader met)
            finally:
                done.set()
            prober.result(timeout=120)
        # after the load, the pages no browser holds end and a fresh page is the explorer
        deadline = time.monotonic() + UNUSED_SECONDS + 30
        while (after := fetch(url))[1] == 503:
            assert time.monotonic() < deadline, "the server was still busy 30 s after the load"
            time.sleep(0.5)
        peak = max(memory)
    spec = ctl.LOADINGS["creep"].level
    assert all(spec.start <= v < spec.value for v in levels), levels  # the pressed values shown
    assert len(probes) >= 10, f"only {len(probes)} probes ran"
    slowest = max(seconds for seconds, _ in probes)
    assert slowest < FRESH_PAGE_SECONDS, f"a probe took {slowest:.2f} s to answer: {probes}"
    # answered throughout: the explorer itself, or the note to come back (HTTP 503) while
    # the server keeps as many pages as it may; the pages held in the browser answered all
    # along (their slider's last values shown above), and a fresh explorer after the load
    assert after[0] < FRESH_PAGE_SECONDS, f"the explorer after the load took {after[0]:.2f} s"
    assert peak - baseline < MEMORY_BOUND_MB, (
        f"the server grew from {baseline:.0f} to {peak:.0f} MB under load "
        f"(at most {SESSION_LIMIT} pages kept)"
    )
    assert "Traceback" not in server.err, server.err[-3000:]
    assert "Failed sending message" not in server.err, server.err[-3000:]

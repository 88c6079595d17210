"""A reproduction killed outright takes its figure workers with it (their watchdog)."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

psutil = pytest.importorskip("psutil")

#: A figure whose drawing takes long: the workers are busy when the run is killed.
SLOW_FIGURE = """
import time

def draw(data):
    time.sleep(120)
"""
RUN = textwrap.dedent("""
    import types
    from pathlib import Path

    import slow_figure
    from poromech.reproduce import figures

    figures.FIGURES = tuple(
        figures.FigureSpec(n, f"f{n}", "slow", lambda rep: {}, slow_figure.draw, None)
        for n in (1, 2)
    )
    rep = types.SimpleNamespace(settings=types.SimpleNamespace(dpi=50), timings={})
    figures.draw_figures(rep, Path("."), workers=2)
""")
WAIT = 60  # seconds for the two workers to start
GONE = 10  # seconds for them to exit after the run is killed (the watchdog: 0.5 s)


def _alive(p) -> bool:
    try:
        return p.is_running() and p.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


@pytest.mark.slow
def test_killing_a_reproduction_ends_its_figure_workers(tmp_path):
    (tmp_path / "slow_figure.py").write_text(SLOW_FIGURE, encoding="utf-8")
    env = os.environ | {"PYTHONPATH": str(tmp_path)}
    run = subprocess.Popen([sys.executable, "-c", RUN], cwd=tmp_path, env=env)
    try:
        parent = psutil.Process(run.pid)
        deadline = time.monotonic() + WAIT
        while len(descendants := parent.children(recursive=True)) < 3:  # a server, 2 workers
            assert time.monotonic() < deadline, f"waited {WAIT} s for the two figure workers"
            assert run.poll() is None, "the run ended before its workers started"
            time.sleep(0.1)
        time.sleep(1.0)  # the workers take their figures
        run.send_signal(signal.SIGKILL)
        run.wait(timeout=30)
        deadline = time.monotonic() + GONE
        while alive := [p for p in descendants if _alive(p)]:
            assert time.monotonic() < deadline, (
                f"{len(alive)} worker processes still alive {GONE} s after the run was killed"
            )
            time.sleep(0.1)
    finally:
        run.kill()
        for p in psutil.Process().children(recursive=True):
            if "slow_figure" in " ".join(p.cmdline() if p.is_running() else []):
                p.kill()

"""``poromech explore`` served in a subprocess on a free local port, for the explorer's tests.

::

    from explore_server import served_explorer

    with served_explorer() as server:
        urllib.request.urlopen(server.url)

The server runs ``--no-browser`` with this checkout's ``src`` first on its path;
it is stopped (terminated, then killed) when the block ends, and what it wrote
is in ``server.out`` and ``server.err`` then.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import pytest

#: How long the server may take to come up [s] (generous: CI shares its cores).
START_TIMEOUT = 60.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Served:
    """A running ``poromech explore``: its address, its process, what it wrote once stopped."""

    url: str
    proc: subprocess.Popen
    out: str = ""
    err: str = ""


@contextmanager
def served_explorer() -> Iterator[Served]:
    """Serve the explorer in a subprocess until the block ends; fails if it does not come up."""
    pytest.importorskip("bokeh")
    port = free_port()
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[1] / "src")
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    proc = subprocess.Popen(
        [sys.executable, "-m", "poromech", "explore", "--port", str(port), "--no-browser"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    served = Served(f"http://127.0.0.1:{port}/", proc)
    deadline = time.monotonic() + START_TIMEOUT
    try:
        while True:
            if proc.poll() is not None:
                pytest.fail(f"poromech explore exited with {proc.returncode}: {proc.stderr.read()}")
            try:
                with urllib.request.urlopen(served.url, timeout=5) as response:
                    assert response.status == 200
                    break
            except OSError:
                if time.monotonic() > deadline:
                    pytest.fail(f"poromech explore did not serve {served.url} in {START_TIMEOUT} s")
                time.sleep(0.2)
        yield served
    finally:
        proc.terminate()
        try:
            served.out, served.err = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            served.out, served.err = proc.communicate()

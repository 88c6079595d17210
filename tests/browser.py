"""A real headless browser for the tests, that cannot reach the network.

Playwright drives the system's Chromium (Debian's ``chromium`` package:
``apt-get install chromium``; Playwright's own browser download is not used).
Every request of every page goes through a route that lets through only local
addresses (``file:``, ``data:``, ``blob:``, localhost and the loopback range)
and aborts the rest, recording them, so a test that passes proves that the page
works offline. Used by the docs' browser test and meant for any other page the
project serves (a local app on 127.0.0.1 is reachable)::

    from browser import offline_browser, offline_page

    with offline_browser() as chromium, offline_page(chromium) as view:
        view.page.goto(url)
        assert not view.blocked

Where Chromium or Playwright is missing the test is skipped, saying why; with
``CI_REQUIRE_BROWSER=1`` (set by .ci/run) it fails instead, so CI cannot skip
the browser tests by accident.
"""

from __future__ import annotations

import ipaddress
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, NoReturn
from urllib.parse import urlsplit

import pytest

# Executables tried in order, on PATH (Debian names it chromium, some systems chromium-browser).
CHROMIUM_NAMES = ("chromium", "chromium-browser")
# Chromium refuses its sandbox as root (CI runs as root); the test pages are the project's own.
CHROMIUM_ARGS = ("--no-sandbox",)
# URL schemes that never leave the machine.
LOCAL_SCHEMES = frozenset({"file", "data", "blob", "about"})
LOCAL_HOSTS = frozenset({"localhost"})
REQUIRE_ENV = "CI_REQUIRE_BROWSER"


def unavailable(reason: str) -> NoReturn:
    """Skip the calling test for ``reason``, or fail it where CI requires the browser tests."""
    if os.environ.get(REQUIRE_ENV) == "1":
        pytest.fail(f"{reason}, and {REQUIRE_ENV}=1 requires the browser tests to run")
    pytest.skip(reason)


def chromium_executable() -> str:
    """The path of the system's Chromium; skips (or fails, see `unavailable`) without one."""
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    unavailable("no chromium executable on PATH (apt-get install chromium)")


def is_local(url: str) -> bool:
    """True if loading ``url`` stays on this machine (file, data, localhost, loopback)."""
    parts = urlsplit(url)
    if parts.scheme in LOCAL_SCHEMES:
        return True
    host = parts.hostname
    if host is None:
        return False
    if host in LOCAL_HOSTS or host.endswith(".localhost"):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@contextmanager
def offline_browser() -> Iterator[Any]:
    """A headless Chromium launched by Playwright (a ``playwright.sync_api.Browser``)."""
    executable = chromium_executable()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        unavailable("playwright is not installed (pip install -e '.[test]')")
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(
            executable_path=executable, headless=True, args=list(CHROMIUM_ARGS)
        )
        try:
            yield chromium
        finally:
            chromium.close()


@dataclass
class OfflinePage:
    """A page whose non-local requests are aborted, with what it tried and what went wrong.

    ``blocked`` lists the URLs the route aborted (requests and WebSockets),
    ``errors`` the page's uncaught JavaScript exceptions and console errors.
    """

    page: Any
    blocked: list[str] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)


@contextmanager
def offline_page(browser: Any) -> Iterator[OfflinePage]:
    """A new page in its own browser context, which cannot reach past this machine."""
    context = browser.new_context()
    view = OfflinePage(page=None)

    def block(route: Any) -> None:
        view.blocked.append(route.request.url)
        route.abort("internetdisconnected")

    def block_web_socket(ws: Any) -> None:
        view.blocked.append(ws.url)
        ws.close()

    # local requests are not intercepted at all; every other one is aborted and recorded
    context.route(lambda url: not is_local(url), block)
    context.route_web_socket(lambda url: not is_local(url), block_web_socket)
    try:
        page = context.new_page()
        page.on("pageerror", lambda error: view.errors.append(f"uncaught: {error}"))
        page.on(
            "console",
            lambda msg: (
                view.errors.append(f"console: {msg.text} ({msg.location.get('url')})")
                if msg.type == "error"
                else None
            ),
        )
        view.page = page
        yield view
    finally:
        context.close()

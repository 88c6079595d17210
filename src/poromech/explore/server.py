"""Serving the explorer: a Bokeh server on one local port, its JavaScript served by itself.

:func:`serve` runs until interrupted; :func:`start` returns the started
server (for a test or a script that runs its own event loop). BokehJS is
served by the server itself, never from a CDN, so the page works offline.

The server stays responsive under load, and its memory bounded:

- the solves run off its event loop (:class:`~poromech.explore.runs.Runs`: one
  worker thread, the latest request of each page winning);
- it keeps at most :data:`SESSION_LIMIT` pages, and spends at most
  :data:`BUILD_SHARE` of its time building new ones; a page asked for beyond them is
  a short note (HTTP 503) that tries again by itself, and a page no browser
  holds any more ends after :data:`UNUSED_SECONDS`. Each page ending costs the server
  a full garbage collection (Bokeh's, as it frees the page's document), whose
  time grows with the pages kept: the limit bounds that pause too, and the
  objects of the imported modules are frozen out of it (:func:`gc.freeze`);
- a message that was on its way to a page as its browser closed it is a debug
  line, not a warning per message (:class:`_ClosedPageFilter`).
"""

from __future__ import annotations

import gc
import logging
import socket
import time
import webbrowser
from collections import deque
from collections.abc import Callable

__all__ = [
    "BLAS_THREADS",
    "DEFAULT_HOST",
    "DEFAULT_PORT",
    "BUSY_PATH",
    "BUILD_SHARE",
    "SESSION_LIMIT",
    "UNUSED_SECONDS",
    "choose_port",
    "serve",
    "start",
    "url",
]

#: Where the explorer listens unless told otherwise: this machine only.
DEFAULT_HOST = "127.0.0.1"
#: The port tried first (Bokeh's usual one); a free one is taken when it is busy.
DEFAULT_PORT = 5006
#: BLAS threads of the serving process: the explorer's systems are small (tens of unknowns),
#: where more threads only spin, against the browser too (a solve took 3x as long with two
#: on a busy 2-core machine).
BLAS_THREADS = 1
#: Pages (Bokeh sessions) the server keeps at once; each holds a document of a few MB.
SESSION_LIMIT = 10
#: A page no browser holds (closed, or never connected) ends after this long [s]: Bokeh's
#: default, time enough for a slow first load to connect (a page whose session ended before
#: its browser connected would be built again, past the limits below).
UNUSED_SECONDS = 15.0
#: How often the server looks for such pages [s].
CHECK_UNUSED_SECONDS = 1.0


class _ClosedPageFilter(logging.Filter):
    """Bokeh's "Failed sending message as connection was closed", logged once per message
    sent to a page its browser has just closed (Bokeh closes the connection itself
    then): a debug line, not a warning that fills the log."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.getMessage().startswith("Failed sending message as connection was closed"):
            record.levelno, record.levelname = logging.DEBUG, "DEBUG"
            return logging.getLogger(record.name).isEnabledFor(logging.DEBUG)
        return True


#: The share of its time the server spends building new pages, at most, over any second: a
#: page takes 0.1 s of its event loop to build on a quiet machine, 0.5 s on a loaded one, and
#: every other page waits meanwhile (a burst of requests is so let in as fast as the machine
#: allows, and no faster).
BUILD_SHARE = 0.5
#: Where a page asked for beyond these is sent: a note (HTTP 503) that tries again.
BUSY_PATH = "/busy"
#: After how long the note tries again [s].
RETRY_SECONDS = 2


def _busy_note() -> str:
    return (
        "<!doctype html><html><head><title>poromech explore (busy)</title>"
        f'<meta http-equiv="refresh" content="{RETRY_SECONDS}; url=/"></head><body>'
        "<h2>poromech explore is busy</h2>"
        f"<p>It keeps at most {SESSION_LIMIT} pages open, and builds new ones only as fast "
        f"as it can and still answer the open ones. This page tries again in {RETRY_SECONDS} s; "
        f"a page no browser holds ends after {UNUSED_SECONDS:g} s, and closing one of the "
        "open pages makes room.</p></body></html>"
    )


def _capacity(built: deque[tuple[float, float]]):
    """Bokeh's authentication hook used as the server's door (bokeh.server.auth_provider):
    a new page is let in while fewer than :data:`SESSION_LIMIT` are kept and building the
    pages of the last second took less than :data:`BUILD_SHARE` of it, else sent to
    :data:`BUSY_PATH` before any session is made for it (a session made only to be
    refused would cost a garbage collection as it ends). A page's own connection back
    to the server is always let in."""
    from bokeh.server.auth_provider import AuthProvider
    from bokeh.server.views.doc_handler import DocHandler
    from tornado.web import RequestHandler

    class Busy(RequestHandler):
        def get(self) -> None:
            self.set_status(503)
            self.set_header("Retry-After", str(RETRY_SECONDS))
            self.write(_busy_note())

    class Capacity(AuthProvider):
        @property
        def get_user(self):
            def user(handler):
                if not isinstance(handler, DocHandler):
                    return "page"
                now = time.monotonic()
                while built and now - built[0][0] > 1.0:
                    built.popleft()
                pages = len(handler.application.get_sessions("/"))
                if pages >= SESSION_LIMIT or sum(b for _, b in built) >= BUILD_SHARE:
                    return None
                return "page"

            return user

        @property
        def login_url(self) -> str:
            return BUSY_PATH

        @property
        def login_handler(self):
            return Busy

    return Capacity()


def _free(host: str, port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError:
            return False
    return True


def choose_port(host: str = DEFAULT_HOST, port: int | None = None) -> int:
    """The port to serve on: ``port`` if given, else 5006 when free, else any free port."""
    if port is not None:
        return port
    if _free(host, DEFAULT_PORT):
        return DEFAULT_PORT
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def url(host: str, port: int) -> str:
    """The page's address (a wildcard host is reached as localhost)."""
    shown = "localhost" if host in ("", "0.0.0.0", "::") else host
    if ":" in shown:
        shown = f"[{shown}]"
    return f"http://{shown}:{port}/"


def start(host: str = DEFAULT_HOST, port: int | None = None):
    """Start a Bokeh server of the explorer at ``/`` (not its event loop); returns the server.

    Raises
    ------
    ValueError
        If the port cannot be listened on (busy, or not allowed).
    """
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server
    from bokeh.settings import settings

    from poromech.explore.app import make_document
    from poromech.explore.runs import Runs

    runs = Runs()
    built: deque[tuple[float, float]] = deque()  # (when, how long) each page took to build

    def page(doc) -> None:
        start = time.monotonic()
        make_document(doc, runs)
        end = time.monotonic()
        built.append((end, end - start))

    settings.resources.set_value("server")  # BokehJS from this server, never from a CDN
    port = choose_port(host, port)
    origins = [f"{h}:{port}" for h in {"localhost", "127.0.0.1", host}]
    if host in ("", "0.0.0.0", "::"):
        origins = ["*"]  # asked to serve beyond this machine: any address of it
    try:
        server = Server(
            {"/": Application(FunctionHandler(page))},
            address=host,
            port=port,
            allow_websocket_origin=origins,
            num_procs=1,
            auth_provider=_capacity(built),
            unused_session_lifetime_milliseconds=int(UNUSED_SECONDS * 1000),
            check_unused_sessions_milliseconds=int(CHECK_UNUSED_SECONDS * 1000),
        )
    except OSError as exc:
        raise ValueError(f"--port: cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    server.start()
    return server


def _freeze_imports() -> None:
    """Import what a page uses, then keep those objects out of every later garbage
    collection (:func:`gc.freeze`): the collection Bokeh runs as each page ends then
    scans the pages' objects only (0.1 s less per page ending, measured)."""
    from bokeh.document import Document

    from poromech.explore.app import Explorer

    Explorer(Document())  # imports, compiles (or loads) the engine, solves the first page
    gc.collect()
    gc.freeze()


def _limit_blas_threads() -> None:
    """Run BLAS on :data:`BLAS_THREADS` threads in this process (threadpoolctl, the explore
    extra's; left as it is without it)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return
    threadpool_limits(limits=BLAS_THREADS, user_api="blas")


def serve(
    host: str = DEFAULT_HOST,
    port: int | None = None,
    open_browser: bool = True,
    echo: Callable[[str], None] = print,
) -> None:
    """Serve the explorer until interrupted (Ctrl-C), opening it in a browser.

    This process's BLAS runs on :data:`BLAS_THREADS` thread(s) from then on.

    Parameters
    ----------
    host : str
        The address to listen on: 127.0.0.1 (this machine only) by default.
    port : int, optional
        Default 5006, or a free port when 5006 is busy.
    open_browser : bool
        Open the page in the default web browser once the server runs.
    echo : callable
        Where the address is told.
    """
    _limit_blas_threads()
    logging.getLogger("bokeh.server.views.ws").addFilter(_ClosedPageFilter())
    _freeze_imports()
    server = start(host, port)
    address = url(host, server.port)
    echo(f"poromech explore: serving on {address} (Ctrl-C to stop)")
    if open_browser:
        server.io_loop.add_callback(webbrowser.open, address)
    try:
        server.io_loop.start()
    finally:
        server.stop()

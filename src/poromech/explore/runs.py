"""The explorer's solves, off the server's event loop: one worker thread, the latest request wins.

A Bokeh server answers every page from one event loop; a solve run on it (tens
of milliseconds, seconds for a hard setting) would hold every other page and
every new one until it ends. :class:`Runs` solves on one worker thread
instead, and keeps at most one waiting request per page: a page that asks
again before its last request was taken (a slider dragged, a key held down)
replaces it, so only its latest values are solved. The queue is so bounded
by the number of pages the server keeps (:data:`~poromech.explore.server.SESSION_LIMIT`),
and a burst of changes on one page costs at most two solves: the one running
when it started and its last.

The result reaches the page through the function it gave with its request,
called on the worker thread (the page hands it to its document's next tick,
the one document call Bokeh allows from another thread). The compiled engine
releases the interpreter while it steps (:mod:`~poromech.engine.compiled`),
so the event loop keeps answering while the worker solves.
"""

from __future__ import annotations

import logging
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable

from poromech.explore import controls as ctl

__all__ = ["Runs"]

log = logging.getLogger(__name__)

#: What a request delivers to: called with the Outcome, on the worker thread.
Deliver = Callable[[ctl.Outcome], None]


class Runs:
    """Solves the pages' requests on one worker thread, the latest request of each page winning.

    Parameters
    ----------
    solve : callable
        Controls -> Outcome; :func:`poromech.explore.controls.outcome` (cached) by default.
    """

    def __init__(self, solve: Callable[[ctl.Controls], ctl.Outcome] = ctl.outcome):
        self._solve = solve
        self._waiting: OrderedDict[Hashable, tuple[ctl.Controls, Deliver]] = OrderedDict()
        self._ready = threading.Condition()
        self._worker: threading.Thread | None = None
        #: Number of solves run (a test or a benchmark reads it).
        self.solved = 0

    def request(self, page: Hashable, controls: ctl.Controls, deliver: Deliver) -> None:
        """Ask for a solve of ``controls`` for ``page``; ``deliver`` gets its Outcome.

        A request of the same page still waiting is replaced (keeping its place in
        the queue): only the latest values of a page are solved."""
        with self._ready:
            self._waiting[page] = (controls, deliver)
            if self._worker is None:
                self._worker = threading.Thread(
                    target=self._work, name="poromech-explore-solves", daemon=True
                )
                self._worker.start()
            self._ready.notify()

    def cancel(self, page: Hashable) -> None:
        """Drop the page's waiting request, if any (a page closed)."""
        with self._ready:
            self._waiting.pop(page, None)

    @property
    def waiting(self) -> int:
        """Number of requests waiting (at most one per page)."""
        with self._ready:
            return len(self._waiting)

    def _next(self) -> tuple[ctl.Controls, Deliver]:
        with self._ready:
            while not self._waiting:
                self._ready.wait()
            _, request = self._waiting.popitem(last=False)
            return request

    def _work(self) -> None:
        while True:
            controls, deliver = self._next()
            try:
                result = self._solve(controls)
            except Exception as exc:  # a bug, not a refused setting (outcome catches those)
                log.exception("poromech explore: the solve for %s failed", controls)
                result = ctl.Outcome(controls, None, f"internal error ({type(exc).__name__})")
            self.solved += 1
            try:
                deliver(result)
            except Exception:  # a page gone meanwhile: the worker goes on with the others
                log.exception("poromech explore: a result could not be delivered")

"""``poromech explore``: a local web app to try the models, loadings and drainages.

Pick a model, phi0, a loading (creep, relaxation, fluid-driven, cyclic; a disc between
platens or a sphere, drawn along its radius), its level and the drainage; the page runs
:func:`poromech.solve` on every change
(coarse and cached, off the server's event loop, the latest change winning)
and shows delta(t), the load, the porosity, stress and pressure profiles with
a time slider and a play button, and the deforming sample. A setting the library refuses, or a run
that fails, shows the library's message in the page.

Modules
-------
controls
    What to solve for a set of control values (:class:`Controls`,
    :func:`setup`, the cached :func:`outcome`): no browser needed.
views
    The arrays each view draws, from a run (:func:`~poromech.explore.views.frames`).
app
    The Bokeh page (imports Bokeh: the ``explore`` extra).
runs
    The pages' solves on a worker thread, off the server's event loop, the latest
    request of each page winning (:class:`~poromech.explore.runs.Runs`).
server
    The Bokeh server on 127.0.0.1: :func:`serve`, :func:`start`; it keeps a bounded
    number of pages and builds new ones only as fast as it can still answer.
"""

from poromech.explore.controls import LOADINGS, Controls, Outcome, outcome, setup
from poromech.explore.server import serve, start

__all__ = ["LOADINGS", "Controls", "Outcome", "outcome", "serve", "setup", "start"]

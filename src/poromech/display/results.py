"""The displays of results: a steady state with its porosity profile, a run with delta(t)."""

from __future__ import annotations

import numpy as np

from poromech.display.inputs import LOADS, PHI, STAR, load_rows, problem_text
from poromech.display.table import Html, quantity, span, svg_figure, table, thin, units_note

DELTA = Html("deflection <i>δ</i>")
FLUX = Html("flux <i>q</i>")
PRESSURE_DROP = Html("pressure drop <i>Δp</i>")
#: Porosity profiles drawn for a vectorised steady state, at most.
MAX_PROFILES = 5


def steady_html(state) -> str:
    """The HTML display of a :class:`~poromech.SteadyState` (scalar or vectorised loads)."""
    mat = state.model.material
    phi = state.fields.phi
    rows = [
        ("model", state.model.name),
        ("problem", problem_text(state.problem)),
        quantity(LOADS["load"][0], state.load, "stress", mat),
        quantity(Html(f"{DELTA}{STAR}"), state.delta, "length", mat),
        quantity(Html(f"{FLUX}{STAR}"), state.flux, "flux", mat),
        quantity(Html(f"{PRESSURE_DROP}{STAR}"), state.pressure_drop, "stress", mat),
        quantity(Html(f"porosity at the free edge {PHI}(δ{STAR})"), phi[..., 0], None, mat),
        quantity(Html(f"porosity at the wall {PHI}(L)"), phi[..., -1], None, mat),
        ("points", str(phi.shape[-1])),
    ]
    if state.shape:
        rows.insert(2, ("loads", "×".join(str(n) for n in state.shape)))
    figure = _profile_figure(state)
    return table(f"Steady state of {state.model.name}", rows, note=units_note(mat), figure=figure)


def _profile_figure(state) -> str | None:
    """The porosity profile phi_f(x/L); a few of them, first to last, for vectorised loads."""
    from poromech.plot.labels import STEADY_FIELDS
    from poromech.plot.style import model_style

    npoints = state.fields.x.shape[-1]
    x = np.reshape(state.fields.x, (-1, npoints)) / state.model.material.L
    phi = np.reshape(state.fields.phi, (-1, npoints))
    pick = np.unique(np.linspace(0, len(x) - 1, min(len(x), MAX_PROFILES)).round().astype(int))
    style = model_style(state.model)

    def draw(ax):
        for i in pick:
            ax.plot(x[i], phi[i], color=style["color"], linestyle=style["linestyle"])
        ax.set_xlabel(STEADY_FIELDS["x"][0])
        ax.set_ylabel(STEADY_FIELDS["phi"][0])

    return svg_figure(draw)


def solution_html(solution) -> str:
    """The HTML display of a :class:`~poromech.Solution`: the run, its end, and delta(t)."""
    s = solution
    mat = s.model.material
    rows = [
        ("model", f"{s.model.name} ({s.model.kinematics} kinematics)"),
        *load_rows(s.problem, mat),
        ("status", "success" if s.success else "failed"),
        ("method", _method(s)),
        ("output times", str(s.t.size)),
    ]
    if not s.success:
        rows.append(("message", s.message))
    if s.t.size:
        rows += [
            quantity("time", s.t, "time", mat, fmt=span),
            quantity(Html(f"final {DELTA}"), s.delta[-1], "length", mat),
            quantity(Html(f"final {FLUX}"), s.flux[-1], "flux", mat),
            quantity(Html(f"final {PRESSURE_DROP}"), s.pressure_drop[-1], "stress", mat),
        ]
    if s.error is not None:
        e = s.error
        verdict = "within" if e.met else "NOT within"
        rows.append(("error estimate", f"{e.largest:.2g}, {verdict} tol = {e.tol:g}"))
    if s.nfev:
        rows.append(("work", f"{s.nfev} evaluations, {s.njev} Jacobians, {s.nlu} LU"))
    figure = _history_figure(s) if s.t.size > 1 else None
    return table(f"Solution of {s.model.name}", rows, note=units_note(mat), figure=figure)


def _method(solution) -> str:
    """How the solution was computed, told from what it holds."""
    if solution.cells:
        return f"finite volume, {solution.cells} cells"
    nodes = solution.x.shape[-1]
    if solution.nfev == 0:
        return f"analytic series, {nodes} points"
    return f"Chebyshev collocation, {nodes} nodes"


def _history_figure(solution) -> str | None:
    """delta(t)/L against t/T_pe."""
    from poromech.plot.labels import SERIES, TIME_LABEL
    from poromech.plot.style import model_style

    mat = solution.model.material
    keep = thin(solution.t.size)
    t = solution.t[keep] / mat.T_pe
    delta = solution.delta[keep] / mat.L
    style = model_style(solution.model)

    def draw(ax):
        ax.plot(t, delta, color=style["color"], linestyle=style["linestyle"])
        ax.set_xlabel(TIME_LABEL)
        ax.set_ylabel(SERIES["delta"][0])

    return svg_figure(draw)

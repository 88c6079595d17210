"""Steady profiles at several loads (paper Figs. 2 and 7)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from poromech.plot.columns import _Column, _draw_columns
from poromech.plot.labels import DEFAULT_FIELDS, STEADY_FIELDS, _check_fields
from poromech.plot.style import model_style
from poromech.problems import Consolidation
from poromech.results import SteadyState


def steady_profiles(
    states: Sequence,
    fields: Sequence[str] = DEFAULT_FIELDS,
    *,
    axes=None,
    title: str | None = None,
    legend: bool = True,
):
    r"""Steady profiles at several loads, one column per model (paper Figs. 2 and 7).

    Rows are the fields (porosity, displacement, effective stress and pressure
    by default), each drawn against the state's own Lagrangian coordinate X
    (``state.fields.X``); within a panel the loads go from light (smallest
    magnitude) to dark (largest) in the model's colour, the intermediate
    models dashed.

    Parameters
    ----------
    states : SteadyState or sequence of SteadyState
        Results of :func:`poromech.steady_state`, one per column, each for a
        1-D array of loads (or one load).
    fields : sequence of str
        The rows, from ``"phi"``, ``"J"``, ``"u_s"``, ``"sigma_xx"``,
        ``"sigma_yy"``, ``"p"``, ``"x"``.
    axes : 2-D array of Axes, optional
        A ``len(fields) x len(states)`` grid to draw into instead of a new figure.
    title : str, optional
        Figure title.
    legend : bool
        Label the loads beside the last column.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For no states, an unknown field or a wrong grid of axes.
    """
    states = [states] if isinstance(states, SteadyState) else list(states)
    if not states:
        raise ValueError("states must hold at least one SteadyState, got an empty sequence")
    fields = _check_fields(fields, STEADY_FIELDS)
    fig = _draw_columns(
        [_column(state, fields) for state in states],
        fields,
        {name: STEADY_FIELDS[name][0] for name in fields},
        axes,
        legend,
        "fields x states",
    )
    if title:
        fig.suptitle(title)
    return fig


def _column(state, fields: Sequence[str]) -> _Column:
    """The curves of one state, one per load, in increasing magnitude of the load."""
    mat = state.model.material
    consolidation = isinstance(state.problem, Consolidation)
    loads = np.atleast_1d(np.asarray(state.load if consolidation else state.pressure_drop))
    loads = loads.astype(float) / mat.M
    X = np.reshape(state.fields.X, (-1, np.shape(state.fields.X)[-1]))
    order = np.argsort(np.abs(loads), kind="stable")
    values = {}
    for name in fields:
        scale_name = STEADY_FIELDS[name][1]
        scale = 1.0 if scale_name is None else getattr(mat, scale_name)
        values[name] = (np.reshape(getattr(state.fields, name), X.shape) / scale)[order]
    symbol = r"\sigma'^\star" if consolidation else r"\Delta p^\star"
    labels = [rf"${symbol}/\mathcal{{M}} = {v:.3g}$" for v in loads[order]]
    return _Column(state.model.name, model_style(state.model), X[order] / mat.L, values, labels)

"""Figures of poromech results (the only module that imports matplotlib).

matplotlib is imported lazily, inside the functions, so ``import poromech``
stays free of it. Where there is no display (and no backend has been chosen
through ``MPLBACKEND`` or ``matplotlib.use``), the non-interactive Agg backend
is selected, so figures can always be saved.

Styles follow the paper: the linear model in blue, the nonlinear-k0 model in
red and the nonlinear-kKC model in green; the intermediate models are dashed,
in the colour of their permeability law (Figs. 3, 6, 8 and 11). Quantities are shown
in the paper's dimensionless groups: lengths over L, stresses and pressures
over M (with the default material these are the values themselves).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping, Sequence

import numpy as np

#: Colours of the paper's figures, keyed by permeability law / kinematics.
LINEAR_COLOR = "tab:blue"
CONSTANT_K_COLOR = "tab:red"
KOZENY_CARMAN_COLOR = "tab:green"
OTHER_COLOR = "tab:gray"

#: The quantities :func:`steady_profiles` can plot: field name -> (axis label, scale).
_FIELDS = {
    "phi": (r"porosity $\phi_f$", None),
    "J": (r"Jacobian $J$", None),
    "u_s": (r"displacement $u_s/L$", "L"),
    "sigma_xx": (r"effective stress $\sigma'_{xx}/\mathcal{M}$", "M"),
    "sigma_yy": (r"lateral effective stress $\sigma'_{yy}/\mathcal{M}$", "M"),
    "p": (r"pressure $p/\mathcal{M}$", "M"),
    "x": (r"position $x/L$", "L"),
}

DEFAULT_FIELDS = ("phi", "u_s", "sigma_xx", "p")

#: A panel whose values span less than this (relative) is drawn with a fixed range.
FLAT_RTOL = 1e-9


def _pyplot():
    """Import pyplot, choosing Agg first when no display is available."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
        headless = sys.platform.startswith("linux") and not (
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        )
        if headless:
            matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def model_style(model) -> dict:
    """Line style of a model as in the paper's figures.

    Parameters
    ----------
    model : Model
        Any model; the paper's five get the paper's styles. Others are styled
        by their parts: linear kinematics blue, constant permeability red,
        Kozeny-Carman green; dashed for linear elasticity with exact
        kinematics (the intermediate models).

    Returns
    -------
    dict
        Keyword arguments for ``Axes.plot`` (``color``, ``linestyle``, ``label``).
    """
    from poromech.laws.elasticity import LinearElastic
    from poromech.laws.permeability import Constant, KozenyCarman

    if not model.exact:
        color = LINEAR_COLOR
    elif isinstance(model.permeability, Constant):
        color = CONSTANT_K_COLOR
    elif isinstance(model.permeability, KozenyCarman):
        color = KOZENY_CARMAN_COLOR
    else:
        color = OTHER_COLOR
    dashed = model.exact and isinstance(model.elasticity, LinearElastic)
    return {"color": color, "linestyle": "--" if dashed else "-", "label": model.name}


def steady_profiles(
    states: Sequence,
    fields: Sequence[str] = DEFAULT_FIELDS,
    *,
    axes=None,
    title: str | None = None,
    legend: bool = True,
):
    """Plot steady-state profiles against the Lagrangian coordinate X (paper Figs. 2, 7).

    Parameters
    ----------
    states : sequence of SteadyState
        Results of :func:`poromech.steady_state`. A state computed for an
        array of loads contributes one curve per load.
    fields : sequence of str
        Which profiles to draw, one panel each, from ``"phi"``, ``"J"``,
        ``"u_s"``, ``"sigma_xx"``, ``"sigma_yy"``, ``"p"``, ``"x"``.
        Default: porosity, displacement, effective stress and pressure.
    axes : sequence of matplotlib Axes, optional
        Draw into these (one per field) instead of a new figure.
    title : str, optional
        Figure title.
    legend : bool
        Label the curves with the model names.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For an unknown field name, no states, or a wrong number of axes.
    """
    states = list(states)
    if not states:
        raise ValueError("states must hold at least one SteadyState, got an empty sequence")
    fields = list(fields)
    unknown = [f for f in fields if f not in _FIELDS]
    if unknown or not fields:
        raise ValueError(f"fields must be a non-empty list of {', '.join(_FIELDS)}, got {fields!r}")
    if axes is None:
        plt = _pyplot()
        ncol = min(len(fields), 4)
        nrow = -(-len(fields) // ncol)
        fig, grid = plt.subplots(
            nrow, ncol, figsize=(3.2 * ncol, 2.8 * nrow), squeeze=False, layout="constrained"
        )
        axes = list(grid.ravel())
        for ax in axes[len(fields) :]:
            ax.set_visible(False)
    else:
        axes = list(np.ravel(axes))
        if len(axes) < len(fields):
            raise ValueError(f"axes must hold one Axes per field ({len(fields)}), got {len(axes)}")
        fig = axes[0].figure

    for ax, name in zip(axes, fields, strict=False):
        ylabel, scale_name = _FIELDS[name]
        for state in states:
            material = state.model.material
            L = material.L
            scale = 1.0 if scale_name is None else getattr(material, scale_name)
            X = np.reshape(state.fields.X, (-1, np.shape(state.fields.X)[-1])) / L
            Y = np.reshape(getattr(state.fields, name), X.shape) / scale
            style = model_style(state.model)
            for i, (xr, yr) in enumerate(zip(X, Y, strict=True)):
                ax.plot(xr, yr, **(style if i == 0 else {**style, "label": None}))
        _widen_flat_limits(ax)
        ax.set_xlabel(r"Lagrangian coordinate $X/L$")
        ax.set_ylabel(ylabel)
        ax.set_xlim(0.0, 1.0)
    if legend:
        axes[0].legend(fontsize="small", frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def _widen_flat_limits(ax) -> None:
    """Give a panel of uniform profiles a readable y-range instead of a round-off one."""
    data = [np.asarray(line.get_ydata(), dtype=float) for line in ax.get_lines()]
    if not data:
        return
    lo = min(float(np.min(d)) for d in data)
    hi = max(float(np.max(d)) for d in data)
    if hi - lo <= FLAT_RTOL * max(1.0, abs(lo), abs(hi)):
        mid = 0.5 * (lo + hi)
        half = 0.05 * max(abs(mid), 1.0)
        ax.set_ylim(mid - half, mid + half)


def steady_profiles_grid(rows: Mapping[str, Sequence], fields: Sequence[str] = DEFAULT_FIELDS):
    """Several groups of steady states, one row of :func:`steady_profiles` panels each.

    Parameters
    ----------
    rows : mapping of str to sequence of SteadyState
        Row title -> the states drawn in that row (for example one row per problem).
    fields : sequence of str
        The profiles, one column each (see :func:`steady_profiles`).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If ``rows`` is empty, or as :func:`steady_profiles`.
    """
    if not rows:
        raise ValueError("rows must hold at least one group of states, got an empty mapping")
    plt = _pyplot()
    fields = list(fields)
    fig, axes = plt.subplots(
        len(rows),
        len(fields),
        figsize=(3.2 * len(fields), 2.8 * len(rows)),
        squeeze=False,
        layout="constrained",
    )
    for i, (title, states) in enumerate(rows.items()):
        steady_profiles(states, fields, axes=axes[i], legend=i == 0)
        axes[i][0].set_title(title, loc="left", fontsize="medium")
    return fig


def close(fig) -> None:
    """Release a figure made by this module (pyplot keeps figures until closed)."""
    _pyplot().close(fig)

"""The figure of a fit: data and fitted curve above, weighted residuals below, per experiment.

matplotlib is imported only here, when a figure is drawn (through :mod:`poromech.plot`'s
pyplot import, which picks a non-interactive backend where there is no display).
"""

from __future__ import annotations

import numpy as np

from poromech import units
from poromech.fitting.experiment import SI_UNITS

__all__ = ["axis_label", "plot_fit"]


def axis_label(name: str) -> str:
    """``"delta [m]"``: a quantity's name with its SI unit."""
    unit = units.UNIT_SYMBOLS.get(SI_UNITS.get(name, units.SI_UNITS.get(name, "")), "")
    return f"{name} [{unit}]" if unit else name


def draw_experiment(ax, experiment, fitted, style: dict) -> None:
    """Data as markers, the fit as a line, against the experiment's abscissa."""
    name, x = experiment.abscissa
    order = np.argsort(x, kind="stable")
    ax.plot(x, experiment.data, ".", color="0.35", markersize=3, label="data")
    ax.plot(np.asarray(x)[order], np.asarray(fitted)[order], color=style["color"],
            linestyle=style["linestyle"], label=style["label"])  # fmt: skip
    ax.set_ylabel(axis_label(experiment.observed))
    ax.set_title(experiment.name, fontsize="medium")


def plot_fit(result, fig=None):
    """Data, fit and weighted residuals of every experiment of a FitResult.

    Parameters
    ----------
    result : FitResult
    fig : matplotlib.figure.Figure, optional
        Drawn into (cleared first); default a new pyplot figure.

    Returns
    -------
    matplotlib.figure.Figure
        Two rows of axes, a column per experiment: the data (points) and the fit (line)
        against time or the varying load, and the residuals in units of sigma with the
        +-2 band.
    """
    from poromech.plot.figures import _pyplot
    from poromech.plot.style import model_style

    n = len(result.experiments)
    if fig is None:
        fig = _pyplot().figure(figsize=(3.6 * n, 4.4), layout="constrained")
    else:
        fig.clear()
    axes = fig.subplots(2, n, squeeze=False, sharex="col", height_ratios=(2.5, 1))
    style = model_style(result.model)
    residuals = result.split(result.residuals)
    for j, (e, fitted, r) in enumerate(zip(result.experiments, result.best_fit, residuals,
                                           strict=True)):  # fmt: skip
        top, bottom = axes[0, j], axes[1, j]
        draw_experiment(top, e, fitted, style)
        name, x = e.abscissa
        bottom.plot(x, r, ".", color=style["color"], markersize=3)
        bottom.axhline(0.0, color="0.5", linewidth=0.8)
        for level in (-2.0, 2.0):
            bottom.axhline(level, color="0.7", linewidth=0.6, linestyle=":")
        bottom.set_xlabel(axis_label(name))
        bottom.set_ylabel(r"residual $/\sigma$")
    axes[0, 0].legend(fontsize="small")
    return fig

"""The figure of a fit: data and fitted curve above, weighted residuals below, per experiment.

matplotlib is imported only here, when a figure is drawn (through :mod:`poromech.plot`'s
pyplot import, which picks a non-interactive backend where there is no display).
"""

from __future__ import annotations

import numpy as np

from poromech import units
from poromech.fitting.experiment import SI_UNITS

__all__ = ["axis_label", "draw_forest", "plot_fit", "plot_population"]


def axis_label(name: str, unit: str | None = None) -> str:
    """``"delta [m]"``: a quantity's name with its SI unit (or ``unit``, as shown)."""
    if unit is None:
        unit = units.UNIT_SYMBOLS.get(SI_UNITS.get(name, units.SI_UNITS.get(name, "")), "")
    return f"{name} [{unit}]" if unit else name


#: The units a fit's figure shows each SI unit in: (factor, symbol), the largest factor not
#: above the data's largest magnitude chosen (so that the numbers are mostly >= 1).
DISPLAY_UNITS = {
    "m": ((1e-9, "nm"), (1e-6, "µm"), (1e-3, "mm"), (1.0, "m")),
    "Pa": ((1.0, "Pa"), (1e3, "kPa"), (1e6, "MPa")),
    "m/s": ((1e-9, "nm/s"), (1e-6, "µm/s"), (1e-3, "mm/s"), (1.0, "m/s")),
    "s": ((1.0, "s"), (60.0, "min"), (3600.0, "h")),
}
#: A time axis spanning more than this ratio of its positive times is drawn logarithmic: the
#: early transient, which sets the permeability, is then not squashed against the axis.
LOG_TIME_SPAN = 100.0


def display_unit(name: str, values) -> tuple[float, str]:
    """(factor, symbol) to show ``values`` of quantity ``name`` in (:data:`DISPLAY_UNITS`):
    ``values / factor`` in ``symbol``; the SI unit where there is no choice."""
    si = SI_UNITS.get(name, units.SI_UNITS.get(name, ""))
    choices = DISPLAY_UNITS.get(si)
    v = np.abs(np.asarray(values, dtype=float))
    v = v[np.isfinite(v) & (v > 0)]
    if not choices or not v.size:
        return 1.0, units.UNIT_SYMBOLS.get(si, "")
    top = float(v.max()) / (10.0 if si == "s" else 1.0)  # (time: 10 min shown in min)
    factor, symbol = choices[0]
    for f, sym in choices:
        if f <= top:
            factor, symbol = f, sym
    return factor, symbol


def draw_experiment(ax, experiment, fitted, style: dict) -> tuple[float, str]:
    """Data as markers, the fit as a line, against the experiment's abscissa, in units
    chosen for their size; returns the abscissa's (factor, symbol)."""
    name, x = experiment.abscissa
    xf, xu = display_unit(name, x)
    yf, yu = display_unit(experiment.observed, experiment.data)
    x = np.asarray(x, dtype=float) / xf
    order = np.argsort(x, kind="stable")
    ax.plot(x, experiment.data / yf, ".", color="0.35", markersize=3, label="data")
    ax.plot(x[order], np.asarray(fitted)[order] / yf, color=style["color"],
            linestyle=style["linestyle"], label=style["label"])  # fmt: skip
    ax.set_ylabel(axis_label(experiment.observed, yu))
    ax.set_title(experiment.name, fontsize="medium")
    positive = x[x > 0]
    if name == "t" and positive.size > 1 and positive.max() > LOG_TIME_SPAN * positive.min():
        ax.set_xscale("log")
    return xf, xu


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
        xf, xu = draw_experiment(top, e, fitted, style)
        name, x = e.abscissa
        bottom.plot(np.asarray(x, dtype=float) / xf, r, ".", color=style["color"], markersize=3)
        bottom.axhline(0.0, color="0.5", linewidth=0.8)
        for level in (-2.0, 2.0):
            bottom.axhline(level, color="0.7", linewidth=0.6, linestyle=":")
        bottom.set_xlabel(axis_label(name, xu))
        bottom.set_ylabel(r"residual $/\sigma$")
    axes[0, 0].legend(fontsize="small")
    return fig


def draw_forest(ax, fit, name: str) -> None:
    """One parameter's forest plot: each sample's independent and pooled estimate with its
    95 % interval (a row each), the population's mean with its interval (a line and a band)
    and the range of 95 % of the samples about it (a lighter band)."""
    samples = list(fit.samples)
    pop = fit.population
    y = np.arange(len(samples))[::-1].astype(float)
    for offset, results, style in (
        (0.15, fit.independent, dict(color="0.5", marker="o", mfc="white", label="independent")),
        (-0.15, fit.samples, dict(color="C0", marker="o", label="pooled")),
    ):
        for i, s in enumerate(samples):
            r = results[s]
            if name not in r.free:
                continue
            lo, hi = r.ci95[name]
            v = r.params[name]
            shown = style if i == 0 else {k: x for k, x in style.items() if k != "label"}
            ax.errorbar(v, y[i] + offset, xerr=[[v - lo], [hi - v]], ls="none", capsize=2, **shown)
    if name in pop.mean:
        log = pop.log_scale[name]
        m, (lo, hi), tau = pop.mean[name], pop.mean_ci95[name], pop.spread[name]
        ax.axvline(m, color="C3", lw=1, label="population mean")
        ax.axvspan(lo, hi, color="C3", alpha=0.15)
        if tau > 0 and not pop.effects[name]:
            wide = (m * np.exp(-1.96 * tau), m * np.exp(1.96 * tau)) if log else (
                m - 1.96 * tau, m + 1.96 * tau)  # fmt: skip
            ax.axvspan(*wide, color="C3", alpha=0.06, label="95% of samples")
        if log:
            from matplotlib.ticker import NullFormatter

            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_yticks(y, samples)
    first = next(iter(fit.samples.values()))
    unit = next((p.unit for p in first.parameters if p.name == name), "")
    ax.set_xlabel(axis_label(name, "" if unit == "dimensionless" else unit))
    ax.set_title(name)


def plot_population(fit, fig=None):
    """The forest plots of a :class:`~poromech.fitting.population.PopulationFit`: an axes
    per free parameter."""
    from poromech.plot.figures import _pyplot

    n = len(fit.free)
    if fig is None:
        fig = _pyplot().figure(
            figsize=(4.0 * n, 0.45 * len(fit.samples) + 1.6), layout="constrained"
        )
    axes = fig.subplots(1, n, squeeze=False)[0]
    for ax, name in zip(axes, fit.free, strict=True):
        draw_forest(ax, fit, name)
    axes[0].legend(fontsize="small", loc="best")
    return fig

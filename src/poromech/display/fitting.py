"""The displays of fits: a FitResult with its data and fit, a ranking of models."""

from __future__ import annotations

import numpy as np

from poromech.display.table import Html, number, svg_figure, table


def _interval(lo: float, hi: float) -> str:
    return f"[{number(lo)}, {number(hi)}]"


def fit_html(result) -> str:
    """The HTML display of a :class:`~poromech.FitResult`: parameters, statistics, warnings,
    and the first experiment's data with the fitted curve."""
    from poromech.fitting.report import parameter_rows

    r = result
    rows = [("model", r.model.name)]
    rows += [("data", f"{e.name}: {e.size} points of {e.observed}") for e in r.experiments]
    for name, value, se, rel, _, unit in parameter_rows(r):
        lo, hi = r.ci95[name]
        rows.append(
            (Html(f"<b>{name}</b>"), f"{value} ± {se} ({rel})", unit,
             f"95% {_interval(lo, hi)} ({r.ci_method})")
        )  # fmt: skip
    rows += [
        ("χ², reduced", f"{number(r.chisqr)}, {number(r.redchi)}"),
        ("AIC, BIC", f"{number(r.aic)}, {number(r.bic)}"),
        ("points, free", f"{r.ndata}, {r.nvarys}"),
        ("forward solves", f"{r.nsolves} ({r.nfailed} failed) in {r.solve_time:.3g} s"),
        ("status", "converged" if r.success else f"not converged: {r.message}"),
    ]
    rows += [("warning", w) for w in r.warnings]
    figure = _fit_figure(r)
    note = "SI units"
    if len(r.experiments) > 1:
        note += f"; the figure shows the first of {len(r.experiments)} experiments"
    return table(f"Fit of {r.model.name}", rows, note=note, figure=figure)


def _fit_figure(result) -> str | None:
    from poromech.plot.fits import axis_label, draw_experiment
    from poromech.plot.style import model_style

    e, fitted = result.experiments[0], result.best_fit[0]
    style = model_style(result.model)

    def draw(ax):
        _, unit = draw_experiment(ax, e, fitted, style)
        ax.set_xlabel(axis_label(e.abscissa[0], unit))

    return svg_figure(draw)


def comparison_html(comparison) -> str:
    """The HTML display of a :class:`~poromech.ModelComparison`: the ranking."""
    c = comparison
    head = ("rank", "model", "parameters", "−2 ln L", "AIC", "BIC", f"Δ{c.criterion.upper()}",
            "weight")  # fmt: skip
    rows = [head, *c.rows()]
    rows += [("failed", name, why) for name, why in c.failures.items()]
    best = c.best
    weight = float(np.asarray(c.weights)[0])
    note = f"preferred: {best.model.name} (weight {weight:.3g}) by {c.criterion.upper()}"
    return table("Model comparison", rows, note=note)


def population_html(fit) -> str:
    """The HTML display of a :class:`~poromech.fitting.population.PopulationFit`: the
    population's means and spreads, each sample's estimates (independent and pooled), and
    the forest plot of the first free parameter."""
    from poromech.fitting.report import population_rows, sample_rows

    rows = [("parameter", "pooling", "mean", "95%", "spread (SD of ln p or p)", "95%")]
    rows += population_rows(fit)
    rows += [("sample", "parameter", "independent", "95%", "pooled", "95%")]
    rows += sample_rows(fit)
    warnings = [f"{s}: {w}" for s, r in fit.samples.items() for w in r.warnings]
    rows += [("warning", w) for w in warnings]

    def draw(ax):
        from poromech.plot.fits import draw_forest

        draw_forest(ax, fit, fit.free[0])

    first = next(iter(fit.samples.values()))
    note = (
        f"SI units; means geometric for log-normal parameters; {fit.nsolves} forward "
        f"solves in {fit.time:.3g} s; the figure shows {fit.free[0]}"
    )
    title = f"Population fit of {first.model.name} to {len(fit.samples)} samples"
    return table(title, rows, note=note, figure=svg_figure(draw))

"""The written report of a fit: a markdown document, and a self-contained HTML page with its figure.

Both hold the same parts: what was fitted (``notes``, such as the data files), the ranking of
the models when several were fitted (:class:`~poromech.ModelComparison`), the parameters with
their standard errors and 95 % intervals, the statistics, the correlations and the warnings.
The HTML page carries the figure of :func:`~poromech.plot.fits.plot_fit` as inline SVG
and its own style: it loads nothing from anywhere (no script, no stylesheet, no font, no
link), so that it reads the same offline, archived or mailed.
"""

from __future__ import annotations

import html
import io
import re
from collections.abc import Sequence

from poromech import __version__
from poromech.fitting.report import (
    _correlations,
    _fixed,
    _noise,
    parameter_rows,
    report,
    statistics,
    title,
)

__all__ = [
    "figure_svg",
    "html_document",
    "markdown_document",
    "population_html",
    "population_markdown",
]

#: Inches per experiment (width) and in all (height) of the report's figure.
FIGURE_WIDTH = 4.2
FIGURE_HEIGHT = 4.6

_CSS = """
body { font-family: sans-serif; max-width: 1000px; margin: 2em auto; line-height: 1.45;
       color: #222; padding: 0 1em; }
table { border-collapse: collapse; font-size: 0.9em; margin: 0.8em 0; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
th { background: #f2f2f2; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.warning { background: #fff4e5; border-left: 4px solid #e69500; padding: 0.4em 0.8em; }
svg { max-width: 100%; height: auto; }
"""


def _heading(result, comparison) -> str:
    if comparison is None:
        return title(result)
    return (
        f"{len(comparison.results)} models fitted to {len(result.experiments)} experiment"
        f"{'s' if len(result.experiments) > 1 else ''}; preferred: {result.model.name}"
    )


def _ranking_note(comparison) -> str:
    weight = float(comparison.weights[0])
    return (
        f"Ranked by {comparison.criterion.upper()} (lower is better); the Akaike weights are "
        f"the models' relative likelihoods. Preferred: {comparison.best.model.name} "
        f"(weight {weight:.3g}); its fit follows."
    )


def markdown_document(result, comparison=None, *, notes: Sequence[str] = ()) -> str:
    """The report of a fit (and of the ranking it won) as a markdown document.

    Parameters
    ----------
    result : FitResult
        The fit reported (with ``comparison``, the preferred model's).
    comparison : ModelComparison, optional
    notes : sequence of str
        Lines on what was fitted (the data files, the run file), listed first.
    """
    lines = [f"# {_heading(result, comparison)}", ""]
    lines += [f"- {note}" for note in notes]
    lines += [f"- written by poromech {__version__}; the figure is in the HTML report", ""]
    body = report(result, "markdown")
    if comparison is not None:
        lines += ["## Model choice", "", comparison.report("markdown"), ""]
        lines += [_ranking_note(comparison), ""]
    else:  # the document's heading is the fit's already
        body = body.split("\n", 2)[2]
    lines += [body, ""]
    return "\n".join(lines)


def _table(head: Sequence[str], rows: Sequence[Sequence[str]], numeric=()) -> str:
    out = ["<table>", "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"]
    num = ' class="num"'
    for row in rows:
        cells = "".join(
            f"<td{num if j in numeric else ''}>{html.escape(c)}</td>" for j, c in enumerate(row)
        )
        out.append(f"<tr>{cells}</tr>")
    out.append("</table>")
    return "\n".join(out)


def _page_head(head: str, notes: Sequence[str]) -> list[str]:
    """The start of a self-contained page: its title, style, heading and the notes (with
    the version that wrote it), up to the body's first part."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(head)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(head)}</h1>",
        "<ul>",
    ]
    parts += [f"<li>{html.escape(note)}</li>" for note in notes]
    parts += [f"<li>written by poromech {html.escape(__version__)}</li>", "</ul>"]
    return parts


def html_document(result, comparison=None, *, notes: Sequence[str] = ()) -> str:
    """The report of a fit as one self-contained HTML page, its figure inline (SVG).

    The parts and parameters are those of :func:`markdown_document`. The page refers to
    nothing outside itself.
    """
    r = result
    parts = _page_head(_heading(r, comparison), notes)
    if r.warnings:
        items = "".join(f"<li>{html.escape(w)}</li>" for w in r.warnings)
        parts.append(f'<div class="warning"><b>Warnings</b><ul>{items}</ul></div>')
    if comparison is not None:
        ranking_head = ("rank", "model", "parameters", "-2 ln L", "AIC", "BIC",
                        f"delta {comparison.criterion.upper()}", "weight")  # fmt: skip
        parts += ["<h2>Model choice</h2>", _table(ranking_head, comparison.rows(), (3, 4, 5, 6, 7))]
        failed = [f"{name}: the fit raised {why}" for name, why in comparison.failures.items()]
        parts += [f"<p>{html.escape(line)}</p>" for line in failed]
        parts.append(f"<p>{html.escape(_ranking_note(comparison))}</p>")
    if comparison is not None:
        parts.append(f"<h2>{html.escape(title(r))}</h2>")
    parts.append(f"<p>Fixed: {html.escape(_fixed(r))}.</p>")
    parts.append("<ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in _noise(r)) + "</ul>")
    param_head = ("parameter", "value", "stderr", "relative", f"95% interval ({r.ci_method})",
                  "unit")  # fmt: skip
    parts.append(_table(param_head, parameter_rows(r), (1, 2, 3)))
    figure = figure_svg(r)
    if figure is not None:
        parts += [
            "<h2>Data, fit and residuals</h2>",
            f"<figure>{figure}<figcaption>The data (points) and the fit (line) of each "
            "experiment, SI units, and the residuals in units of the noise level sigma, with "
            "the band of +-2.</figcaption></figure>",
        ]
    parts += ["<h2>Statistics</h2>", _table(("statistic", "value"), statistics(r))]
    corr = _correlations(r)
    if corr:
        rows = [(f"C({a}, {b})", f"{c:+.4f}") for a, b, c in corr]
        parts += ["<h2>Correlations</h2>", _table(("pair", "correlation"), rows, (1,))]
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def figure_svg(result) -> str | None:
    """The figure of a fit (:func:`~poromech.plot.fits.plot_fit`) as inline SVG, or
    None without matplotlib.

    Drawn on a bare :class:`matplotlib.figure.Figure` (no pyplot state, no backend), its
    text kept as text, and without the XML declaration, document type and namespace
    declarations, which an SVG inside an HTML page does without: nothing in it names an
    address.
    """
    from poromech.plot.fits import plot_fit

    n = len(result.experiments)
    return _svg(lambda fig: plot_fit(result, fig), (FIGURE_WIDTH * n, FIGURE_HEIGHT))


def _svg(plot, figsize) -> str | None:
    """What ``plot(fig)`` draws on a bare Figure of ``figsize``, as inline SVG (see
    :func:`figure_svg`); None without matplotlib."""
    try:
        import matplotlib
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover - matplotlib is a dependency of the plots
        return None
    with matplotlib.rc_context({"svg.fonttype": "none", "font.size": 9}):
        fig = Figure(figsize=figsize, layout="constrained")
        plot(fig)
        buf = io.StringIO()
        metadata = {"Date": None, "Creator": None, "Type": None, "Format": None}
        fig.savefig(buf, format="svg", metadata=metadata)
    text = buf.getvalue()
    text = text[text.index("<svg") :]
    return re.sub(r'\s+xmlns(:\w+)?="[^"]*"', "", text)


def population_markdown(fit, *, notes: Sequence[str] = ()) -> str:
    """The report of a population fit (:meth:`PopulationFit.report`) as markdown, with
    what was fitted (``notes``)."""
    lines = [f"- {note}" for note in notes]
    lines.append(f"- written by poromech {__version__}")
    return fit.report("markdown") + "\n\n" + "\n".join(lines) + "\n"


def population_html(fit, *, notes: Sequence[str] = ()) -> str:
    """The report of a population fit as one self-contained HTML page: the population,
    each sample's estimates and the forest plot (inline SVG)."""
    from poromech.fitting.report import population_rows, sample_rows
    from poromech.plot.fits import plot_population

    first = next(iter(fit.samples.values()))
    head = f"Population fit of {first.model.name} to {len(fit.samples)} samples"
    parts = _page_head(head, [*notes, f"{fit.nsolves} forward solves in {fit.time:.3g} s"])
    warnings = [f"{s}: {w}" for s, r in fit.samples.items() for w in r.warnings]
    if warnings:
        items = "".join(f"<li>{html.escape(w)}</li>" for w in warnings)
        parts.append(f'<div class="warning"><b>Warnings</b><ul>{items}</ul></div>')
    pop_head = ("parameter", "pooling", "mean", "95% interval", "spread (SD of ln p or p)",
                "95% interval")  # fmt: skip
    parts += ["<h2>Population</h2>", _table(pop_head, population_rows(fit), (2, 4))]
    n = len(fit.free)
    figure = _svg(lambda fig: plot_population(fit, fig), (4.0 * n, 0.45 * len(fit.samples) + 1.6))
    if figure is not None:
        parts += [
            "<h2>Samples against the population</h2>",
            f"<figure>{figure}<figcaption>Each sample's estimate with its 95% interval, fitted "
            "alone (open) and with the population as its prior (filled); the population's "
            "mean with its interval (line, band) and the range of 95% of the samples (light "
            "band).</figcaption></figure>",
        ]
    sample_head = ("sample", "parameter", "independent", "95% interval", "pooled",
                   "95% interval")  # fmt: skip
    parts += ["<h2>Samples</h2>", _table(sample_head, sample_rows(fit), (2, 4))]
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"

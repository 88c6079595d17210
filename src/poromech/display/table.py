"""The one HTML table builder, the formatting of numbers and units, and the inline figure.

Every display of :mod:`poromech.display` is made of these pieces: rows of cells
(:func:`quantity` makes the row of a number with its units), :func:`table` to
turn them into escaped HTML, and :func:`svg_figure` for a small figure beside it.
"""

from __future__ import annotations

import html
import io
from collections.abc import Callable, Iterable, Sequence

import numpy as np

#: Significant digits of the numbers shown.
DIGITS = 4
#: Values of an array shown before the ellipsis (vectorised steady states).
ARRAY_HEAD = 3
#: Size of the inline figures [in].
FIGURE_SIZE = (3.4, 2.3)
#: Margins of the inline figures, as fractions of the figure (fixed: no layout engine to run).
FIGURE_MARGINS = {"left": 0.2, "bottom": 0.2, "right": 0.96, "top": 0.95}
#: The most points of one curve in an inline figure (longer series are thinned).
MAX_FIGURE_POINTS = 400
#: Style of the tables: compact, readable in light and dark themes.
TABLE_STYLE = "border-collapse:collapse;font-size:0.9em;margin:0"
CELL_STYLE = "padding:1px 8px;text-align:left;vertical-align:baseline"


class Html(str):
    """Text that is already HTML: :func:`table` inserts it as it is.

    Only for markup written in :mod:`poromech.display` (symbols, units); anything
    that comes from the user stays a plain ``str`` and is escaped.
    """


def escape(text) -> str:
    """``text`` as HTML: an :class:`Html` string as it is, anything else escaped."""
    return text if isinstance(text, Html) else html.escape(str(text))


def number(value) -> str:
    """A number with :data:`DIGITS` significant digits (``nan`` and ``inf`` as such)."""
    return f"{float(value):.{DIGITS}g}"


def values(value) -> str:
    """A number, or an array as its first values and its last: ``0.1, 0.2, 0.3, …, 1 (10
    values)``; ``0 (all 10 values)`` for an array of one value."""
    arr = np.asarray(value, dtype=float)
    flat = arr.ravel()
    if flat.size == 1:
        return number(flat[0])
    if flat.size == 0:
        return "none"
    size = "×".join(str(n) for n in arr.shape)
    if np.all(flat == flat[0]):
        return f"{number(flat[0])} (all {size} values)"
    shown = [number(v) for v in flat[:ARRAY_HEAD]]
    if flat.size > ARRAY_HEAD + 1:
        shown.append("…")
    if flat.size > ARRAY_HEAD:
        shown.append(number(flat[-1]))
    return f"{', '.join(shown)} ({size} values)"


def span(value) -> str:
    """The first and the last value of an array: ``0 … 1``."""
    arr = np.ravel(value)
    return f"{number(arr[0])} … {number(arr[-1])}"


def table(title, rows: Iterable[Sequence], *, note=None, figure: str | None = None) -> str:
    """A compact HTML table: a title, rows of cells, a note below, a figure beside.

    Parameters
    ----------
    title : str or Html
        The caption.
    rows : iterable of sequences
        The rows; the first cell is the row's label, the others its value, units
        and remarks. Rows may have different lengths: the last cell of a short row
        spans the columns it lacks.
    note : str or Html, optional
        A line of small print below the table.
    figure : str, optional
        SVG markup (from :func:`svg_figure`) shown beside the table.

    Returns
    -------
    str
        An HTML fragment (a ``div``). The title, every cell and the note are
        escaped unless they are :class:`Html`.
    """
    lines = [
        f'<table style="{TABLE_STYLE}">',
        f'<caption style="text-align:left;font-weight:bold">{escape(title)}</caption>',
        "<tbody>",
    ]
    rows = [tuple(row) for row in rows]
    width = max((len(row) for row in rows), default=1)
    for label, *rest in rows:
        cells = [f'<th style="{CELL_STYLE};font-weight:normal">{escape(label)}</th>']
        cells.extend(f'<td style="{CELL_STYLE}">{escape(cell)}</td>' for cell in rest[:-1])
        if rest:  # the last cell spans what the row lacks, so that text leaves the columns be
            span = f' colspan="{width - len(rest)}"' if len(rest) < width - 1 else ""
            cells.append(f'<td style="{CELL_STYLE}"{span}>{escape(rest[-1])}</td>')
        lines.append(f"<tr>{''.join(cells)}</tr>")
    lines.append("</tbody></table>")
    if note is not None:
        lines.append(f'<p style="font-size:0.8em;margin:2px 0 0 0">{escape(note)}</p>')
    body = "\n".join(lines)
    if figure is None:
        return f'<div class="poromech-repr">\n{body}\n</div>'
    return (
        '<div class="poromech-repr" style="display:flex;flex-wrap:wrap;gap:1em;'
        f'align-items:flex-start">\n<div>\n{body}\n</div>\n<div>{figure}</div>\n</div>'
    )


def svg_figure(draw: Callable, figsize=FIGURE_SIZE) -> str | None:
    """An inline SVG of what ``draw(ax)`` draws on one axes; None without matplotlib.

    The figure is a bare :class:`matplotlib.figure.Figure`, not one of pyplot's,
    so that drawing it neither chooses a backend nor shows it a second time in
    Jupyter. Text stays text in the SVG (``svg.fonttype = "none"``), which keeps
    it small, and the margins are fixed, which keeps it fast.
    """
    try:
        import matplotlib
        from matplotlib.figure import Figure
    except ImportError:
        return None
    with matplotlib.rc_context({"svg.fonttype": "none", "font.size": 8}):
        fig = Figure(figsize=figsize)
        fig.subplots_adjust(**FIGURE_MARGINS)
        draw(fig.subplots())
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
    text = buf.getvalue()
    return text[text.index("<svg") :]  # without the XML declaration and the DOCTYPE


def thin(n: int) -> np.ndarray:
    """Indices of at most :data:`MAX_FIGURE_POINTS` of n points, the first and last kept."""
    if n <= MAX_FIGURE_POINTS:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, MAX_FIGURE_POINTS).round().astype(int))


# --- units ---------------------------------------------------------------------------------

#: Each kind of quantity: (SI unit, the paper's scale as a unit, Material attribute of the scale).
KINDS = {
    "length": (Html("m"), Html("L"), "L"),
    "stress": (Html("Pa"), Html("M"), "M"),
    "flux": (Html("m/s"), Html("k<sub>0</sub>M/(μL)"), "flux_scale"),
    "time": (Html("s"), Html("T<sub>pe</sub>"), "T_pe"),
}


def is_default_scale(material) -> bool:
    """Whether the material's values are the paper's dimensionless groups
    (:attr:`poromech.Material.is_paper_scale`)."""
    return material.is_paper_scale


def unit(kind: str, material) -> Html:
    """The unit a value of ``kind`` is shown in: its scale for the default material, else SI."""
    si, scale, _ = KINDS[kind]
    return scale if is_default_scale(material) else si


def with_unit(text, unit) -> Html:
    """A value and its unit in one cell: ``0.181 L``, ``2.5 s`` (both escaped unless Html)."""
    return Html(f"{escape(text)} {escape(unit)}".rstrip())


def quantity(label, value, kind: str | None, material, fmt: Callable = values) -> tuple:
    """The row of a number or an array, in the units of ``material``.

    Parameters
    ----------
    label : str or Html
    value : float or array_like
        In SI units, as poromech holds it.
    kind : {"length", "stress", "flux", "time"} or None
        What it measures (a key of :data:`KINDS`); None for a dimensionless value.
    material : Material
    fmt : callable
        Writes the value (default :func:`values`; :func:`span` for a range).

    Returns
    -------
    tuple
        ``(label, value with its unit)``, the unit being the paper's scale for
        the default material; for any other material ``(label, value with its SI
        unit, value in the paper's group with its scale)``.
    """
    if kind is None:
        return (label, fmt(value))
    si, scale, attr = KINDS[kind]
    if is_default_scale(material):
        return (label, with_unit(fmt(value), scale))
    scaled = np.asarray(value, dtype=float) / getattr(material, attr)
    return (label, with_unit(fmt(value), si), with_unit(fmt(scaled), scale))


def units_note(material):
    """The note that says which units a table of results of ``material`` is in."""
    if is_default_scale(material):
        return "default material: the values are the paper's dimensionless groups"
    return Html(
        "SI units; last column in the paper's groups (L, M, T<sub>pe</sub>, k<sub>0</sub>M/(μL))"
    )

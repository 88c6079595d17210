"""Rich display in Jupyter: poromech's objects as small HTML tables, with an inline figure.

:class:`~poromech.Material`, :class:`~poromech.Model`, :class:`~poromech.SteadyState` and
:class:`~poromech.Solution` each have a one-line ``_repr_html_`` that calls the function of
this package for its kind (:func:`material_html`, :func:`model_html`, :func:`steady_html`,
:func:`solution_html`). Each function lists the rows of what matters and hands them to
:func:`table`, the one builder of the HTML, which every kind shares.

To display a new kind of object (a fit result, a loading protocol): add a module here with a
function ``thing_html(thing) -> str`` that returns ``table(title, rows, note=..., figure=...)``,
with rows made by :func:`quantity` (a number with its units) or as tuples of cells, and a
figure from :func:`svg_figure`; export it below; give the class a ``_repr_html_`` that
imports this package and returns ``display.thing_html(self)``.

Modules
-------
table
    The one table builder :func:`table`, :class:`Html`, the number and unit formatting
    (:func:`number`, :func:`values`, :func:`quantity`), and :func:`svg_figure`.
inputs
    Material, Model, and the rows of a problem's loads (:func:`load_rows`).
results
    SteadyState and Solution.
fitting
    FitResult and ModelComparison.

Rules every function here keeps:

* **Text is escaped.** :func:`table` escapes every cell, title and note
  (``html.escape``), so that a user's model name, law label or message is shown as text,
  never run as markup; only :class:`Html` strings, written in this package, go in as they
  are.
* **Display is cheap.** It shows what the object holds and what costs a few
  evaluations of a law (a model's limits, with its cached ``tension_limit_J``); it never
  solves (no ``solve``, ``steady_state`` or ``max_values``) and changes nothing the
  object holds.
* **Units follow the material.** Results of the default material (``M = L = k0 = mu = 1``)
  are the paper's dimensionless groups and are labelled with their scales (``L``,
  ``M``, ``T_pe``, ``k0 M/(mu L)``); results of any other material are in SI units, with a
  last column in the paper's groups.
* **Figures are optional.** :func:`svg_figure` draws with matplotlib, imported only
  there; without matplotlib the table is shown alone.
"""

from poromech.display.fitting import comparison_html, fit_html, population_html
from poromech.display.inputs import (
    load_rows,
    material_html,
    model_html,
    protocol_html,
    segment_html,
)
from poromech.display.results import solution_html, steady_html
from poromech.display.table import (
    Html,
    escape,
    is_default_scale,
    number,
    quantity,
    span,
    svg_figure,
    table,
    unit,
    units_note,
    values,
    with_unit,
)

__all__ = [
    "Html",
    "comparison_html",
    "escape",
    "fit_html",
    "population_html",
    "is_default_scale",
    "load_rows",
    "material_html",
    "model_html",
    "number",
    "protocol_html",
    "quantity",
    "segment_html",
    "solution_html",
    "span",
    "steady_html",
    "svg_figure",
    "table",
    "unit",
    "units_note",
    "values",
    "with_unit",
]

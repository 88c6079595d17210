r"""Reproduce the paper: Figs. 1-11, the headline numbers and a report.

:func:`reproduce` computes everything the paper's figures show for its
material (phi0 = 0.5, the paper's dimensionless groups), draws the figures
through :mod:`poromech.plot` (PNG and PDF, named after what they show), and
writes ``report.md``, ``report.html`` (standalone, figures embedded) and
``numbers.json`` (every number of the report's tables, machine-readable).

What is computed
----------------
* Figs. 2 and 7: exact steady states (:func:`~poromech.steady.steady_state`)
  at the paper's load levels.
* Figs. 3 and 8: steady sweeps, and Figs. 6 and 11: relaxation-time sweeps
  (:func:`~poromech.analysis.relaxation_time`, spectral method), all five
  models, through :func:`poromech.sweep.sweep` on the local cores.
* Figs. 4, 5, 9 and 10: time integrations (:func:`~poromech.solver.solve`) of
  the linear, nonlinear-k0 and nonlinear-kKC models after a step load.

Each table row compares one of the paper's statements with the computation:
the paper's value, the interval that its stated precision allows (a number
given to three decimals allows half a unit of the third decimal, "about 4
times" allows 3.5 to 4.5, "less than half" allows anything below 0.5), ours,
and whether ours lies in that interval.

Modules
-------
settings
    The paper's material, load levels and output times; :class:`Settings`,
    :data:`FULL` and :data:`FAST`.
compute
    :func:`compute`: the data of the figures (:class:`Reproduction`).
comparisons, claims, timescales, rows
    :func:`numbers`: the comparisons with the paper and the checks.
figures, captions
    :data:`FIGURES`: one :class:`FigureSpec` per figure; :func:`draw_figures`.
report
    :func:`write_report`: Markdown, HTML and numbers.json.
run
    :func:`reproduce` and :func:`animate`.

This package does not import matplotlib; the figures are drawn by
:mod:`poromech.plot`, which imports it when called.
"""

from poromech.reproduce.comparisons import numbers
from poromech.reproduce.compute import Reproduction, compute
from poromech.reproduce.figures import FIGURES, FigureSpec, draw_figures
from poromech.reproduce.report import write_report
from poromech.reproduce.run import animate, reproduce
from poromech.reproduce.settings import FAST, FULL, PHI0, Settings
from poromech.reproduce.timescales import consolidation_tau_closed_form, diffusivity

__all__ = [
    "FAST",
    "FIGURES",
    "FULL",
    "PHI0",
    "FigureSpec",
    "Reproduction",
    "Settings",
    "animate",
    "compute",
    "consolidation_tau_closed_form",
    "diffusivity",
    "draw_figures",
    "numbers",
    "reproduce",
    "write_report",
]

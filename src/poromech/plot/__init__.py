"""Figures of poromech results, by kind (the only package that imports matplotlib).

matplotlib is imported lazily, inside the functions, so ``import poromech``
and ``import poromech.plot`` stay free of it. Where there is no display (and
no backend has been chosen through ``MPLBACKEND`` or ``matplotlib.use``), the
non-interactive Agg backend is selected, so figures can always be saved.

Styles follow the paper (:mod:`poromech.plot.style`): the linear model in
blue, nonlinear-k0 in red, nonlinear-kKC in green, the intermediate models
dashed; ``palette="colorblind"`` on every function takes colour-blind-safe
colours (Okabe-Ito) instead. Every axis names its quantity and symbol
(:mod:`poromech.plot.labels`): in the paper's dimensionless groups (phi_f,
sigma'_xx/M, t/T_pe) for the default material, in SI with units for any other
(``units="paper"`` or ``"SI"`` chooses); profiles are drawn against each
result's own Lagrangian coordinate X.

Modules
-------
style
    Colours and line styles of the models (:func:`model_style`), the palettes
    (:data:`PALETTES`: "paper", "colorblind").
labels
    Each quantity's name, symbol, scale and unit (:data:`QUANTITIES`), and its
    axis label (:func:`axis_label`).
steady
    Steady profiles at several loads (Figs. 2, 7): :func:`steady_profiles`.
dynamics
    Profiles at the paper's times (Figs. 4, 9): :func:`profiles`; the
    approach to steady state (Figs. 5, 10): :func:`relaxation_history`; one
    figure of a run: :func:`solution_overview`.
sweeps
    Swept quantities and their ratio to the linear model (Figs. 3, 6, 8, 11):
    :func:`sweep_curves`; a sweep's result (its Dataset): :func:`sweep_result`.
schematic
    The problem (Fig. 1): :func:`schematic`.
instrument
    What a confined-compression instrument measures against time:
    :func:`instrument_history`.
cyclic
    The dynamic modulus against frequency: :func:`modulus_spectrum`.
soils
    A soil layer's settlement against log time (:func:`settlement_curve`) and isochrones
    against depth, depth downward (:func:`isochrones`).
radial
    A sphere's or cylinder's fields against the current radius (:func:`radial_profiles`)
    and its radius, pressure and axial stretch against time (:func:`radial_history`).
animation
    Animations of a run: :func:`animate`.
figures
    :func:`save` and :func:`close`.
"""

from poromech.plot.animation import animate, mp4_available
from poromech.plot.cyclic import modulus_spectrum
from poromech.plot.dynamics import HISTORY_PANELS, profiles, relaxation_history, solution_overview
from poromech.plot.figures import close, save
from poromech.plot.instrument import instrument_history
from poromech.plot.labels import (
    DEFAULT_FIELDS,
    LOAD_LABELS,
    QUANTITIES,
    SERIES,
    SOLUTION_FIELDS,
    STEADY_FIELDS,
    UNITS,
    axis_label,
)
from poromech.plot.radial import radial_history, radial_profiles
from poromech.plot.run import PAPER_TIMES, default_times
from poromech.plot.schematic import schematic
from poromech.plot.soils import isochrones, settlement_curve
from poromech.plot.steady import steady_profiles
from poromech.plot.style import (
    CONSTANT_K_COLOR,
    EDGE_COLOR,
    FLUID_COLOR,
    KOZENY_CARMAN_COLOR,
    LINEAR_COLOR,
    OTHER_COLOR,
    PALETTES,
    POROSITY_CMAP,
    model_style,
    palette,
)
from poromech.plot.sweeps import sweep_curves, sweep_result

__all__ = [
    "CONSTANT_K_COLOR",
    "DEFAULT_FIELDS",
    "EDGE_COLOR",
    "FLUID_COLOR",
    "HISTORY_PANELS",
    "KOZENY_CARMAN_COLOR",
    "LINEAR_COLOR",
    "LOAD_LABELS",
    "OTHER_COLOR",
    "PALETTES",
    "PAPER_TIMES",
    "POROSITY_CMAP",
    "QUANTITIES",
    "SERIES",
    "SOLUTION_FIELDS",
    "STEADY_FIELDS",
    "UNITS",
    "animate",
    "axis_label",
    "close",
    "instrument_history",
    "default_times",
    "model_style",
    "modulus_spectrum",
    "mp4_available",
    "palette",
    "profiles",
    "relaxation_history",
    "save",
    "schematic",
    "solution_overview",
    "steady_profiles",
    "sweep_curves",
    "sweep_result",
    "isochrones",
    "radial_history",
    "radial_profiles",
    "settlement_curve",
]

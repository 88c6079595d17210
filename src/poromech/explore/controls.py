"""What the explorer solves for a set of control values: no browser, no drawing.

The page's controls are a :class:`Controls` (the model, phi0, the loading,
its level and drainage, a time scale and the duration); :func:`setup` turns
them into the model, the problem and the output times of :func:`poromech.solve`,
and :func:`outcome` runs it once per set of values (cached), catching the
library's errors so the page can show their messages. Runs are coarse, so
they follow a slider: a loose tolerance, and the engine (``method="engine"``)
for the constant loads, the moving grid on 40 cells for what the engine does
not run (imposed displacements, protocols) or where it fails. Everything is in the
paper's dimensionless groups: the default material (M = L = k0 = mu = 1) with
the chosen phi0, so times are t/T_pe, lengths x/L and stresses over M.

The loadings (:data:`LOADINGS`):

- creep: the effective stress sigma'*/M steps to the level at t = 0+ and is held;
- relaxation: the free edge is pushed to delta/L = level over the ramp time,
  then held (the load is the reaction);
- fluid-driven: a pressure drop Delta p*/M = level across the sample;
- cyclic: the load steps to half the level, then oscillates between 0 and the
  level with the given period (a :class:`~poromech.Protocol`);
- disc: a disc of radius L between frictionless platens, the platens pushed to
  delta/h = level over the ramp time, then held (:class:`~poromech.UnconfinedCompression`,
  the load its platens' force over the section);
- sphere: a solid sphere of radius L under a step of the total radial stress at its
  drained surface (:class:`~poromech.SphereConsolidation`, Cryer's problem).

The radial bodies run on their own collocation of the radius (:data:`RADIAL_NODES`
intervals), their finite volumes where it fails, and are drawn along their radius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Literal

import numpy as np

from poromech.material import Material
from poromech.models import MODELS, Model
from poromech.problems import (
    DRAINAGES,
    Consolidation,
    FluidDriven,
    SphereConsolidation,
    UnconfinedCompression,
)
from poromech.problems.histories import RampHold
from poromech.problems.protocols import Oscillate, Protocol, Step
from poromech.results import Solution
from poromech.solver import SolverError, solve
from poromech.solving.options import DEFAULT_METHOD, FINITE_VOLUME
from poromech.solving.options import ENGINE as ENGINE_METHOD

__all__ = [
    "CELLS",
    "ENGINE",
    "GRID",
    "LOADINGS",
    "OUTPUT_TIMES",
    "RTOL",
    "Controls",
    "Loading",
    "Outcome",
    "Setup",
    "Slider",
    "outcome",
    "setup",
]

#: Finite-volume cells of the explorer's runs on the moving grid: coarse, so a run follows
#: a slider.
CELLS = 40
#: Relative tolerance of the explorer's runs (the engine chooses its nodes by it).
RTOL = 1e-4
#: The methods of :func:`poromech.solve`: the engine (Chebyshev collocation, the default
#: method, 2-20x faster here for every loading), and the moving grid where the engine fails.
ENGINE, GRID = ENGINE_METHOD, FINITE_VOLUME
#: Output times per run: the frames of the time slider.
OUTPUT_TIMES = 61
#: The first positive output time of the log-spaced loadings, over the duration.
FIRST_TIME = 1e-3
#: Runs kept in memory, keyed by their control values.
CACHE_SIZE = 128


@dataclass(frozen=True)
class Slider:
    """A slider's title, range, step and starting value."""

    title: str
    start: float
    end: float
    step: float
    value: float

    def clamp(self, value) -> float:
        """``value`` held within the slider's range (its own value for one that is not a
        finite number): what the page may ask of the server is what its sliders can show,
        whatever a websocket message says."""
        try:
            v = float(value)
        except (TypeError, ValueError):
            return self.value
        if not math.isfinite(v):
            return self.value
        return min(max(v, self.start), self.end)


@dataclass(frozen=True)
class Loading:
    """One loading of the explorer: what its level means and which controls apply.

    Attributes
    ----------
    label : str
        What the page calls it.
    level : Slider
        The level's slider (in the paper's groups).
    timescale : Slider or None
        The time-scale slider (ramp time, period), None where it does not apply.
    drained : bool
        Whether the drainage (both faces or the piston only) applies.
    series : {"load", "pressure_drop"}
        The Solution series the "load" view draws.
    spacing : {"log", "linear"}
        Output times log-spaced (a step load: layers grow as sqrt t) or equally spaced.
    body : {"slab", "disc", "sphere"}
        The sample: the paper's confined slab, or a radial body (a disc between
        frictionless platens, a solid sphere), drawn along its radius.
    """

    label: str
    level: Slider
    timescale: Slider | None
    drained: bool
    series: Literal["load", "pressure_drop"]
    spacing: Literal["log", "linear"]
    body: Literal["slab", "disc", "sphere"] = "slab"


#: The loadings by name, in the order of the page.
LOADINGS = {
    "creep": Loading(
        "creep (step load)",
        Slider("applied stress σ′*/M (negative: compression)", -1.5, 0.5, 0.01, -0.5),
        None,
        True,
        "load",
        "log",
    ),
    "relaxation": Loading(
        "relaxation (ramp and hold)",
        Slider("piston displacement δ/L (positive: compression)", 0.0, 0.6, 0.01, 0.1),
        Slider("ramp time t₀/T_pe", 0.01, 2.0, 0.01, 0.2),
        True,
        "load",
        "linear",
    ),
    "fluid-driven": Loading(
        "fluid-driven (pressure drop)",
        Slider("pressure drop Δp*/M", -0.5, 1.5, 0.01, 0.5),
        None,
        False,
        "pressure_drop",
        "log",
    ),
    "cyclic": Loading(
        "cyclic (load between 0 and the level)",
        Slider("peak stress σ′*/M (negative: compression)", -1.5, 0.5, 0.01, -0.4),
        Slider("period t_c/T_pe", 0.05, 2.0, 0.01, 0.5),
        True,
        "load",
        "linear",
    ),
    "disc": Loading(
        "unconfined disc (ramp and hold)",
        Slider("platen displacement δ/h (positive: compression)", 0.0, 0.4, 0.01, 0.1),
        Slider("ramp time t₀/T_pe", 0.01, 2.0, 0.01, 0.2),
        False,
        "load",
        "linear",
        "disc",
    ),
    "sphere": Loading(
        "sphere (Cryer: step load)",
        Slider("surface stress σ*/M (negative: compression)", -1.0, 0.15, 0.01, -0.3),
        None,
        False,
        "load",
        "log",
        "sphere",
    ),
}
#: The Chebyshev intervals of a radial body's runs (its own collocation, coarse).
RADIAL_NODES = 12

#: The phi0 slider.
PHI0 = Slider("relaxed porosity φ_f,0", 0.05, 0.95, 0.05, 0.5)
#: The duration slider.
DURATION = Slider("duration t_end/T_pe", 0.1, 5.0, 0.1, 1.0)
#: What the page calls each drainage.
DRAINAGE_LABELS = {
    "both": "drained through both faces",
    "piston": "drained through the piston only",
}
#: The model shown first.
DEFAULT_MODEL = "nonlinear-kKC"


def _default(loading: str, which: str) -> float:
    slider = getattr(LOADINGS[loading], which)
    return math.nan if slider is None else slider.value


@dataclass(frozen=True)
class Controls:
    """The values of the page's controls (hashable: the key of the cache).

    ``level`` and ``timescale`` default to the loading's own; ``timescale``
    is NaN where the loading has none, and ``drainage`` is "both" where the
    loading is not drained through the piston.
    """

    model: str = DEFAULT_MODEL
    phi0: float = PHI0.value
    loading: str = "creep"
    level: float | None = None
    drainage: str = "both"
    timescale: float | None = None
    duration: float = DURATION.value

    def __post_init__(self):
        for name, table in (("model", MODELS), ("loading", LOADINGS)):
            if getattr(self, name) not in table:
                raise ValueError(
                    f"unknown {name} {getattr(self, name)!r}; valid values are: {', '.join(table)}"
                )
        if self.drainage not in DRAINAGES:
            raise ValueError(
                f"unknown drainage {self.drainage!r}; valid values are: {', '.join(DRAINAGES)}"
            )
        spec = LOADINGS[self.loading]
        if self.level is None:
            object.__setattr__(self, "level", spec.level.value)
        if spec.timescale is None:
            object.__setattr__(self, "timescale", math.nan)
        elif self.timescale is None:
            object.__setattr__(self, "timescale", spec.timescale.value)
        if not spec.drained:
            object.__setattr__(self, "drainage", "both")
        sliders = {"phi0": PHI0, "level": spec.level, "timescale": spec.timescale,
                   "duration": DURATION}  # fmt: skip
        for name, slider in sliders.items():
            if slider is not None:  # (a loading without a time scale keeps NaN)
                object.__setattr__(self, name, slider.clamp(getattr(self, name)))

    def with_loading(self, loading: str) -> Controls:
        """These controls under another loading, at its own level and time scale."""
        return replace(self, loading=loading, level=None, timescale=None)

    def describe(self) -> str:
        """The run in words, for the page's title line."""
        spec = LOADINGS[self.loading]
        words = [self.model, f"φ_f,0 = {self.phi0:.3g}", spec.label, f"level {self.level:.3g}"]
        if spec.timescale is not None:
            words.append(f"{spec.timescale.title.split()[0]} {self.timescale:.3g}")
        if spec.drained:
            words.append(DRAINAGE_LABELS[self.drainage])
        return ", ".join(words)


@dataclass(frozen=True)
class Setup:
    """What :func:`poromech.solve` is asked: the model, the problem, t_end and the output times."""

    model: Model
    problem: Consolidation | FluidDriven | Protocol | UnconfinedCompression | SphereConsolidation
    t_end: float
    t_eval: np.ndarray = field(compare=False)


def setup(controls: Controls) -> Setup:
    """The model, problem and output times of a set of control values.

    Raises
    ------
    ValueError
        For values the library refuses (phi0 outside (0, 1), a non-positive
        time), with its message.
    """
    c = controls
    model = MODELS[c.model].build(Material(phi0=c.phi0))
    t_end = c.duration
    if c.loading == "creep":
        problem = Consolidation(load=c.level, drainage=c.drainage)
    elif c.loading == "relaxation":
        problem = Consolidation(displacement=RampHold(c.level, c.timescale), drainage=c.drainage)
    elif c.loading == "fluid-driven":
        problem = FluidDriven(pressure_drop=c.level)
    elif c.loading == "disc":  # (of thickness L: delta/h is the level)
        problem = UnconfinedCompression(displacement=RampHold(c.level, c.timescale), thickness=1.0)
    elif c.loading == "sphere":
        problem = SphereConsolidation(load=c.level)
    else:  # cyclic: half the level, then between 0 and the level
        half = 0.5 * c.level
        omega = 2.0 * math.pi / c.timescale
        problem = Protocol(
            Step(load=half),
            Oscillate(load=half, frequency=omega, cycles=t_end / c.timescale),
            drainage=c.drainage,
        )
    if LOADINGS[c.loading].spacing == "log":
        t_eval = np.concatenate([[0.0], np.geomspace(FIRST_TIME * t_end, t_end, OUTPUT_TIMES - 1)])
    else:
        t_eval = np.linspace(0.0, t_end, OUTPUT_TIMES)
    return Setup(model, problem, t_end, t_eval)


@dataclass(frozen=True)
class Outcome:
    """A run of the explorer: its solution (or what was computed before it failed), and why.

    Attributes
    ----------
    controls : Controls
    solution : Solution or None
        The run; for a failed integration the part computed until then
        (``SolverError.partial``), None when nothing could be computed.
    message : str
        The library's message for a run that failed ("" otherwise).
    seconds : float
        Wall time of the solve (of both methods, where the engine failed first).
    method : str
        The method that gave the solution: :data:`ENGINE` or :data:`GRID`.
    """

    controls: Controls
    solution: Solution | None
    message: str = ""
    seconds: float = 0.0
    method: str = GRID

    @property
    def ok(self) -> bool:
        return not self.message

    def describe(self) -> str:
        """How the run was solved, in words (for the page): for a setting the library
        refused, that it was not run; for a failed run, where it stopped."""
        if self.solution is None and self.message:
            return "not run: the library refused this setting (see the message)"
        how = "the engine" if self.method == ENGINE else "the moving grid"
        if self.message:  # a failed integration: the part until then
            return f"failed on {how} after {self.seconds:.2f} s, at t = {self.solution.t[-1]:.4g} s"
        if self.solution is not None and self.solution.t.size:
            radial = hasattr(self.solution, "geometry")
            points = self.solution.R.size if radial else self.solution.x.shape[-1]
            how += f" ({points} points)" if self.method == ENGINE else f" ({CELLS} cells)"
        return f"solved by {how} in {self.seconds:.2f} s"


def _solve(s: Setup, method: str) -> Solution:
    options = {"cells": CELLS} if method == GRID else {}
    if isinstance(s.problem, UnconfinedCompression | SphereConsolidation) and method != GRID:
        options = {"nodes": RADIAL_NODES}
    return solve(s.model, s.problem, s.t_end, s.t_eval, rtol=RTOL, method=method, **options)


@lru_cache(maxsize=CACHE_SIZE)
def outcome(controls: Controls) -> Outcome:
    """Solve for a set of control values, once (the results are cached by the values).

    The engine, the library's default method, is tried first for every loading;
    where it fails the moving grid is tried. A setting the library refuses
    (ValueError: a load past the model's limits) or an integration that fails
    (SolverError: a sealed piston) is an Outcome with the library's message, and for the latter the
    partial solution.
    """
    import time

    t0 = time.perf_counter()
    method = DEFAULT_METHOD  # every entry point's (solving.options)
    try:
        s = setup(controls)
        try:
            solution = _solve(s, method)
        except SolverError:
            if method == GRID:
                raise
            method = GRID  # the engine failed: the moving grid may not
            solution = _solve(s, method)
    except SolverError as exc:
        partial = exc.partial if exc.partial is not None and exc.partial.t.size else None
        return Outcome(controls, partial, str(exc), time.perf_counter() - t0, method)
    except ValueError as exc:
        return Outcome(controls, None, str(exc), time.perf_counter() - t0, method)
    return Outcome(controls, solution, "", time.perf_counter() - t0, method)

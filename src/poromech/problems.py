"""The two problems of the paper: loads and boundary conditions, no numerics.

Signs follow the paper: a compressive effective stress is negative; a
positive pressure drop p(delta) - p(L) drives flow from the free edge toward
the wall and compresses the sample against it. Tension is the reverse.
Each load is a number, a numpy array (for vectorised steady states), or a
function of time (for :func:`poromech.solve`). A number or an array may
also be given as a pint Quantity or a string with units (``"-5 kPa"``,
``"1 um/s"``), converted to SI (:mod:`poromech.units`); plain numbers are SI.
A function of time takes seconds and returns SI numbers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar, Literal, NamedTuple

import numpy as np

from poromech import _validate, units

Loading = float | np.ndarray | Callable[[float], float]


class Loads(NamedTuple):
    """The loads at one instant; exactly one of pressure_drop and flux is set."""

    load: float
    pressure_drop: float | None
    flux: float | None


@dataclass(frozen=True)
class Consolidation:
    """Consolidation under an applied effective stress (paper Sec. IV).

    The effective stress ``load`` = sigma'* is applied at the free edge
    x = delta(t) (negative in compression); the fluid pressure is ambient at
    both edges, p(delta) = p(L) = 0 (Eq. 37 with Delta p = 0).

    Parameters
    ----------
    load : float, array or callable
        sigma'* [Pa], or a function sigma'*(t).
    """

    load: Loading
    name: ClassVar[str] = "consolidation"

    def __post_init__(self):
        load = units.to_si("load", self.load)
        object.__setattr__(self, "load", _validate.loading("load", load))

    @property
    def imposed(self) -> Literal["pressure_drop"]:
        """Which condition holds at the wall: the pressure there is imposed."""
        return "pressure_drop"

    @property
    def pressure_drop(self) -> float:
        return 0.0

    @property
    def flux(self) -> None:
        return None

    def at(self, t: float) -> Loads:
        """The loads at time t."""
        return Loads(_validate.evaluate("load", self.load, t), 0.0, None)

    def held_at(self, t: float) -> Consolidation:
        """The problem with its load held at its value at time t [s]."""
        return Consolidation(self.at(t).load)

    @property
    def is_constant(self) -> bool:
        return not callable(self.load)


@dataclass(frozen=True)
class FluidDriven:
    """Deformation driven by a fluid throughflow (paper Sec. V).

    Give exactly one of ``pressure_drop`` (Delta p* = p(delta) - p(L), a
    Dirichlet condition at the wall, Eq. 36) and ``flux`` (q*, the total
    volume flux, a Neumann condition at the wall).

    Parameters
    ----------
    pressure_drop : float, array or callable, optional
        Delta p* [Pa].
    flux : float, array or callable, optional
        q* [m/s].
    load : float, array or callable
        Effective stress sigma'* at the free edge [Pa]; 0 leaves it unconstrained.
    """

    pressure_drop: Loading | None = None
    flux: Loading | None = None
    load: Loading = 0.0
    name: ClassVar[str] = "fluid-driven"

    def __post_init__(self):
        if (self.pressure_drop is None) == (self.flux is None):
            raise ValueError(
                "give exactly one of pressure_drop and flux, got "
                f"pressure_drop={self.pressure_drop!r}, flux={self.flux!r}"
            )
        for name in ("pressure_drop", "flux"):
            value = getattr(self, name)
            if value is not None:
                value = units.to_si(name, value)
                object.__setattr__(self, name, _validate.loading(name, value))
        load = units.to_si("load", self.load)
        object.__setattr__(self, "load", _validate.loading("load", load))

    @property
    def imposed(self) -> Literal["pressure_drop", "flux"]:
        """Which condition holds at the wall."""
        return "pressure_drop" if self.pressure_drop is not None else "flux"

    def at(self, t: float) -> Loads:
        """The loads at time t."""
        load = _validate.evaluate("load", self.load, t)
        if self.imposed == "pressure_drop":
            return Loads(load, _validate.evaluate("pressure_drop", self.pressure_drop, t), None)
        return Loads(load, None, _validate.evaluate("flux", self.flux, t))

    def held_at(self, t: float) -> FluidDriven:
        """The problem with its loads held at their values at time t [s]."""
        loads = self.at(t)
        return FluidDriven(loads.pressure_drop, loads.flux, loads.load)

    @property
    def is_constant(self) -> bool:
        return not any(callable(v) for v in (self.load, self.pressure_drop, self.flux))


Problem = Consolidation | FluidDriven

#: The problems by name (run files, sweeps and the command line use these names).
PROBLEMS: dict[str, type] = {cls.name: cls for cls in (Consolidation, FluidDriven)}


# --- loading histories -------------------------------------------------------------------------


@dataclass(frozen=True)
class Ramp:
    """A load going linearly from ``start`` at t = 0 to ``end`` at t = ``duration``, then held.

    Values in SI units (Pa for stresses and pressure drops, m/s for fluxes),
    ``duration`` in s. A Ramp is a function of time, to give as a problem's load.
    """

    start: float
    end: float
    duration: float

    def __call__(self, t: float) -> float:
        s = min(max(float(t) / self.duration, 0.0), 1.0)
        return self.start + (self.end - self.start) * s

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """The times [s] where the history has a corner."""
        return (0.0, self.duration)


@dataclass(frozen=True)
class Table:
    """A piecewise-linear load through the points (t_i, value_i), held after the last.

    ``times`` start at 0 and increase strictly [s]; ``values`` are SI.
    A Table is a function of time, to give as a problem's load.
    """

    times: tuple[float, ...]
    values: tuple[float, ...]

    @cached_property
    def _arrays(self) -> tuple[np.ndarray, np.ndarray]:
        # once, so that a call costs a binary search, not a copy of the table
        return np.asarray(self.times, dtype=float), np.asarray(self.values, dtype=float)

    def __call__(self, t: float) -> float:
        times, values = self._arrays
        return float(np.interp(float(t), times, values))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """The times [s] where the history has a corner."""
        return self.times


History = Ramp | Table

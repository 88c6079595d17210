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
from dataclasses import dataclass, replace
from typing import ClassVar, Literal, NamedTuple

import numpy as np

from poromech import _validate, units
from poromech.problems import histories
from poromech.problems.body_force import BodyForce
from poromech.problems.geometry import SLAB, Geometry
from poromech.problems.histories import Ramp, RampHold, Sine, Table

__all__ = [
    "DRAINAGES",
    "PROBLEMS",
    "Consolidation",
    "FluidDriven",
    "History",
    "Loads",
    "Problem",
    "Ramp",
    "RampHold",
    "Sine",
    "Table",
]

Loading = float | np.ndarray | Callable[[float], float]


History = Ramp | RampHold | Sine | Table

#: Where the fluid leaves a consolidating sample: through both faces (the paper's, Sec. IV),
#: or through the piston at the free edge only, over an impermeable wall.
DRAINAGES = ("both", "piston")


class Loads(NamedTuple):
    """The loads at one instant; exactly one of pressure_drop and flux is set, and exactly one
    of load and displacement (under displacement control the load is an output)."""

    load: float | None
    pressure_drop: float | None
    flux: float | None
    displacement: float | None = None


def _exactly_one(problem, a: str, b: str) -> None:
    """Check that exactly one of the loads ``a`` and ``b`` is given, and convert it to SI."""
    if (getattr(problem, a) is None) == (getattr(problem, b) is None):
        raise ValueError(
            f"give exactly one of {a} and {b}, got "
            f"{a}={getattr(problem, a)!r}, {b}={getattr(problem, b)!r}"
        )
    for name in (a, b):
        value = getattr(problem, name)
        if value is not None:
            value = units.to_si(name, value)
            object.__setattr__(problem, name, _validate.loading(name, value))


def _check_body_force(body_force) -> None:
    if body_force is not None and not isinstance(body_force, BodyForce):
        raise ValueError(
            f"body_force must be a body force such as poromech.SelfWeight(unit_weight) "
            f"(or None), got {body_force!r}"
        )


@dataclass(frozen=True)
class Consolidation:
    """Consolidation under an applied effective stress or an imposed displacement (Sec. IV).

    Give exactly one of ``load`` and ``displacement``.

    - Load control (creep): the effective stress ``load`` = sigma'* is applied
      at the free edge x = delta(t) (negative in compression; Eq. 37).
    - Displacement control (stress relaxation): the position of the free edge,
      delta(t) = ``displacement`` (positive in compression), is imposed, and the
      load is an output: the reaction effective stress at the piston
      (``Solution.load``), equal to the total stress there as p = 0 at a
      drained piston. A saturated sample of incompressible constituents cannot
      be displaced instantly, so that a displacement is a history starting
      from 0 (:class:`~poromech.RampHold`, :class:`~poromech.Table`,
      :class:`~poromech.Sine`, a function of time); a constant is a steady
      state's.

    ``drainage`` says where the fluid leaves: ``"both"`` (the paper's: the
    pressure is ambient at both faces, p(delta) = p(L) = 0, Eq. 37 with
    Delta p = 0) or ``"piston"`` (through the free edge only: the wall at
    x = L is impermeable, no flux through it, as in a confined-compression
    chamber over a solid base; the same as ``FluidDriven(flux=0, load=...)``).

    Parameters
    ----------
    load : float, array or callable
        sigma'* [Pa], or a function sigma'*(t).
    displacement : float, array or callable
        delta [m], or a history delta(t).
    drainage : {"both", "piston"}
    body_force : BodyForce, optional
        A force on the solid along +x, toward the wall: :class:`~poromech.SelfWeight`
        for a layer under its own weight (:mod:`poromech.problems.body_force`); the
        pore pressure is then the excess over the hydrostatic one. None: the paper's.
    """

    load: Loading | None = None
    displacement: Loading | None = None
    drainage: str = "both"
    body_force: BodyForce | None = None
    name: ClassVar[str] = "consolidation"
    geometry: ClassVar[Geometry] = SLAB

    def __post_init__(self):
        _exactly_one(self, "load", "displacement")
        for name in ("load", "displacement"):
            histories.check_unit(name, getattr(self, name))
        _check_body_force(self.body_force)
        if self.drainage not in DRAINAGES:
            raise ValueError(
                f"unknown drainage {self.drainage!r}; valid values are: {', '.join(DRAINAGES)}"
            )

    @property
    def control(self) -> Literal["load", "displacement"]:
        """What is imposed at the free edge: the load or the displacement."""
        return "load" if self.load is not None else "displacement"

    @property
    def imposed(self) -> Literal["pressure_drop", "flux"]:
        """Which condition holds at the wall: its pressure (drained) or no flux (sealed)."""
        return "pressure_drop" if self.drainage == "both" else "flux"

    @property
    def pressure_drop(self) -> float | None:
        return 0.0 if self.drainage == "both" else None

    @property
    def flux(self) -> float | None:
        return None if self.drainage == "both" else 0.0

    def at(self, t: float) -> Loads:
        """The loads at time t."""
        name = self.control
        value = _validate.evaluate(name, getattr(self, name), t)
        if name == "load":
            return Loads(value, self.pressure_drop, self.flux)
        return Loads(None, self.pressure_drop, self.flux, value)

    def held_at(self, t: float) -> Consolidation:
        """The problem with its load (or displacement) held at its value at time t [s]."""
        loads = self.at(t)
        return replace(self, load=loads.load, displacement=loads.displacement)

    def piece(self, t0: float, t1: float, scale: float = 1.0) -> Consolidation:
        """The problem with its histories replaced by their smooth pieces on [t0, t1]."""
        name = self.control
        return replace(self, **{name: histories.piece(getattr(self, name), t0, t1, scale)})

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """The times [s] where a history of the problem has a corner."""
        return histories.breakpoints(getattr(self, self.control))

    @property
    def is_constant(self) -> bool:
        return not callable(getattr(self, self.control))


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
    body_force : BodyForce, optional
        A force on the solid along +x (see :class:`Consolidation`).
    """

    pressure_drop: Loading | None = None
    flux: Loading | None = None
    load: Loading = 0.0
    body_force: BodyForce | None = None
    name: ClassVar[str] = "fluid-driven"
    geometry: ClassVar[Geometry] = SLAB

    def __post_init__(self):
        _exactly_one(self, "pressure_drop", "flux")
        _check_body_force(self.body_force)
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
        return replace(self, pressure_drop=loads.pressure_drop, flux=loads.flux, load=loads.load)

    def piece(self, t0: float, t1: float, scale: float = 1.0) -> FluidDriven:
        """The problem with its histories replaced by their smooth pieces on [t0, t1]."""
        names = ("pressure_drop", "flux", "load")
        return replace(
            self,
            **{
                n: histories.piece(getattr(self, n), t0, t1, scale)
                for n in names
                if getattr(self, n) is not None
            },
        )

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """The times [s] where a history of the problem has a corner."""
        names = ("pressure_drop", "flux", "load")
        return tuple(sorted({t for n in names for t in histories.breakpoints(getattr(self, n))}))

    @property
    def control(self) -> Literal["load"]:
        """What is imposed at the free edge: the load."""
        return "load"

    @property
    def is_constant(self) -> bool:
        return not any(callable(v) for v in (self.load, self.pressure_drop, self.flux))


Problem = Consolidation | FluidDriven

#: The problems by name (run files, sweeps and the command line use these names).
PROBLEMS: dict[str, type] = {cls.name: cls for cls in (Consolidation, FluidDriven)}

"""The estimated error of a :class:`~poromech.Solution` made to a tolerance (its
``error``): what :mod:`poromech.solving.accuracy` measures, as a result object."""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

__all__ = ["FLOOR", "NATURAL_FLOOR", "SERIES", "ErrorEstimate"]

#: delta's relative error is taken over max(|delta(t)|, FLOOR * max |delta|).
FLOOR = 1e-3
#: No scale is below this fraction of the series' natural one (L, k0 M/(mu L), M): at
#: tol = 1e-6, errors below 1e-10 M count as none (the edge values' round-off is 1e-12 M).
NATURAL_FLOOR = 1e-4
#: The series an estimate covers.
SERIES = ("delta", "flux", "pressure_drop", "load")


@dataclass(frozen=True, eq=False)
class ErrorEstimate:
    """The estimated error of a :class:`~poromech.Solution` made to a tolerance.

    Attributes
    ----------
    tol : float
        The tolerance asked for (relative).
    t_from : float
        The tolerance applies from this time on [s] (``TOL_FROM`` T_pe).
    counted : ndarray of bool
        The output times the tolerance applies to (from ``t_from`` on, and not within
        ``t_from`` after a breakpoint of the loading).
    delta, flux, pressure_drop, load : ndarray
        Estimated absolute errors at the output times, in the series' units.
    relative : dict
        The same, relative (see :mod:`poromech.solving.accuracy`), at the counted times:
        name -> array.
    rtol, nodes : float, int
        The settings of the run reported.
    check_rtol, check_nodes : float, int
        The settings of the tighter run it was checked against.
    rounds : int
        How many runs were reported in turn (1: the first met the tolerance).
    """

    tol: float
    t_from: float
    counted: np.ndarray
    delta: np.ndarray
    flux: np.ndarray
    pressure_drop: np.ndarray
    load: np.ndarray
    relative: dict
    rtol: float
    nodes: int
    check_rtol: float
    check_nodes: int
    rounds: int = 1

    #: The fields that are settings (numbers), not arrays.
    settings = ("tol", "t_from", "rtol", "nodes", "check_rtol", "check_nodes", "rounds")

    def __post_init__(self):
        counted = np.array(self.counted, dtype=bool)
        counted.flags.writeable = False
        object.__setattr__(self, "counted", counted)
        relative = {}
        for name, value in dict(self.relative).items():
            relative[name] = np.array(value, dtype=float)
            relative[name].flags.writeable = False
        object.__setattr__(self, "relative", MappingProxyType(relative))
        for name in SERIES:
            value = np.array(getattr(self, name), dtype=float)
            value.flags.writeable = False
            object.__setattr__(self, name, value)

    @property
    def largest(self) -> float:
        """The largest relative error estimate of any series at the counted times."""
        return max((float(np.max(r)) for r in self.relative.values() if r.size), default=0.0)

    @property
    def met(self) -> bool:
        """Whether the estimate is within the tolerance."""
        return self.largest <= self.tol

    @classmethod
    def of(cls, solution, absolute: dict, counted, **settings) -> ErrorEstimate:
        """The estimate of ``solution`` from its absolute errors (name -> array at its output
        times), made relative as :mod:`poromech.solving.accuracy` says, at the ``counted`` times."""
        counted = np.asarray(counted, dtype=bool)
        mat = solution.model.material
        natural = {"delta": mat.L, "flux": mat.flux_scale, "pressure_drop": mat.M, "load": mat.M}
        relative = {}
        for name in SERIES:
            value, error = getattr(solution, name), np.asarray(absolute[name], dtype=float)
            largest = float(np.max(np.abs(value[counted]), initial=0.0))
            floor = max(NATURAL_FLOOR * natural[name], FLOOR * largest if name == "delta" else 0)
            scale = np.abs(value) if name == "delta" else np.full_like(value, largest)
            relative[name] = (error / np.maximum(scale, floor))[counted]
        return cls(
            **{k: absolute[k] for k in SERIES}, counted=counted, relative=relative, **settings
        )

    def __eq__(self, other):
        if not isinstance(other, ErrorEstimate):
            return NotImplemented
        return all(getattr(self, k) == getattr(other, k) for k in self.settings) and all(
            np.array_equal(getattr(self, k), getattr(other, k)) for k in (*SERIES, "counted")
        )

    __hash__ = None

    def __repr__(self) -> str:
        return (
            f"ErrorEstimate(largest={self.largest:.2g}, tol={self.tol:g}, met={self.met}, "
            f"rtol={self.rtol:g}, nodes={self.nodes})"
        )

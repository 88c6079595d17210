"""The option rules of a solve, and the one default method: the single owner of both.

Every entry point asks here: :func:`poromech.solve`, run files (``[run]`` and ``[fit]``),
``poromech run``, ``poromech fit``, sweeps' :class:`~poromech.sweep.tasks.Dynamics`, the
fits' forward runs and the explorer. :func:`resolve` turns the options as given (None: not
given) into a :class:`SolveOptions` with the method chosen and every rule checked, and
:meth:`SolveOptions.settings` gives the settings the run used, defaults filled in.

The methods
-----------
``"engine"`` (the default, :mod:`poromech.engine`)
    Chebyshev collocation in the material coordinate with Radau IIA; to the accuracy
    ``tol`` (default 1e-6, estimated and checked), or, for experts, to the integration
    tolerances ``rtol`` and ``atol`` with optional ``nodes`` (Chebyshev intervals).
    ``compiled`` chooses its numba kernels (default: where numba is installed).
``"finite-volume"`` (:mod:`poromech.finite_volume`, paper App. C)
    The paper's moving grid: ``cells`` (default 500), ``grading`` and ``relax`` of the
    grid, ``rtol`` and ``atol`` of scipy's BDF. It is the method when ``cells``,
    ``grading`` or ``relax`` is given and no method is named.

``"lagrangian"``, the engine's former name, is accepted with a DeprecationWarning.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "DEFAULT_METHOD",
    "ENGINE",
    "FINITE_VOLUME",
    "METHODS",
    "OptionError",
    "SolveOptions",
    "canonical",
    "finite_volume_tolerances",
    "resolve",
]

#: The methods by name, and the default of every entry point.
ENGINE = "engine"
FINITE_VOLUME = "finite-volume"
METHODS = (ENGINE, FINITE_VOLUME)
DEFAULT_METHOD = ENGINE
#: Former names still accepted (with a DeprecationWarning).
ALIASES = {"lagrangian": ENGINE}

#: Default relative and absolute tolerances of the time integration (atol: porosity units
#: for the finite volumes, J for the engine), and the range of rtol accepted.
DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-8
#: The finite volumes' default tolerances are scaled by the solid fraction 1 - phi0 over
#: this, where it is smaller: their unknowns are the cells' lengths, and as the solid
#: fraction falls a step's error in a length is a larger error in the porosity's
#: departure from 1, which sets the permeability and the stress (measured at phi0 = 0.999
#: under a pressure drop: 2e-4 off at steady state with the unscaled rtol = 1e-6, 1e-6
#: scaled; the engine's J is not so amplified).
SOLID_REFERENCE = 0.1
#: The largest atol: J and the porosity are of order 1, so an absolute tolerance above this
#: would let a step's error be as large as the solution itself.
MAX_ATOL = 1e-2
MIN_RTOL, MAX_RTOL = 1e-13, 0.1
#: The engine's accuracy: default and range (relative, :mod:`poromech.solving.accuracy`).
DEFAULT_TOL = 1e-6
MIN_TOL, MAX_TOL = 1e-10, 1e-2
#: The finite volumes' grid: default cells and grading, and the range of cells.
DEFAULT_CELLS = 500
DEFAULT_GRADING = 6.0
MIN_CELLS, MAX_CELLS = 3, 100_000
#: The engine's Chebyshev intervals, when given.
MIN_NODES, MAX_NODES = 2, 512
#: The environment variable that turns the compiled kernels off ("0") by default.
KERNELS_VARIABLE = "POROMECH_KERNELS"

_ENGINE_ONLY = ("tol", "nodes", "compiled")
_GRID_ONLY = ("cells", "grading", "relax")


class OptionError(ValueError):
    """A solve option refused: ``option`` names it (as :func:`resolve` takes it), ``value``
    is what was given; the message says what is valid."""

    def __init__(self, message: str, option: str, value: Any):
        super().__init__(message)
        self.option, self.value = option, value


def check_geometry(problem, method: str) -> None:
    """A ValueError unless ``method`` takes the problem's geometry (today: the slab)."""
    geometry = getattr(problem, "geometry", None)
    if geometry is not None and geometry.metric != 0:
        raise ValueError(
            f"method {method!r} solves the slab only, not the {geometry.name} of {problem!r}"
        )


def canonical(method: str | None) -> str | None:
    """``method`` by its current name (None stays None), or a ValueError naming the choices."""
    if method is None or method in METHODS:
        return method
    if method in ALIASES:
        warnings.warn(
            f"method {method!r} is now called {ALIASES[method]!r}",
            DeprecationWarning,
            stacklevel=3,
        )
        return ALIASES[method]
    raise OptionError(
        f"unknown method {method!r}; choose one of {', '.join(map(repr, METHODS))}",
        "method",
        method,
    )


def compiled_default() -> bool:
    """Whether the engine runs its compiled kernels when ``compiled`` is not given: where
    numba is installed, unless the environment variable POROMECH_KERNELS is "0"."""
    import importlib.util

    if os.environ.get(KERNELS_VARIABLE, "1") == "0":
        return False
    return importlib.util.find_spec("numba") is not None


@dataclass(frozen=True)
class SolveOptions:
    """A method and its options as given, every rule checked (by :func:`resolve`).

    Attributes
    ----------
    method : {"engine", "finite-volume"}
    tol : float or None
        The engine's accuracy; None with the finite volumes or the engine's expert settings.
    rtol, atol, nodes, compiled, cells, grading, relax
        As given (None: the default, which :meth:`settings` fills in).
    """

    method: str
    tol: float | None = None
    rtol: float | None = None
    atol: float | None = None
    nodes: int | None = None
    compiled: bool | None = None
    cells: int | None = None
    grading: float | None = None
    relax: float | None = None

    @property
    def experts(self) -> bool:
        """The engine run to its integration tolerances, with no accuracy estimate."""
        return self.method == ENGINE and self.tol is None

    def given(self) -> dict[str, Any]:
        """The options given, as keyword arguments of :func:`poromech.solve`."""
        out = {"method": self.method}
        for f in dataclasses.fields(self)[1:]:
            value = getattr(self, f.name)
            if value is not None:
                out[f.name] = value
        return out

    def settings(self) -> dict[str, Any]:
        """The settings of the run, defaults filled in (the ones that name the run: a
        stored point's key, a run file's record), but for the finite volumes' tolerances,
        named only when given (their defaults depend on the model's phi0). ``compiled``
        is not among them: it changes the last bits, not the answer."""
        if self.method == FINITE_VOLUME:  # (their default tolerances depend on the model:
            # finite_volume_tolerances; left out here, as not given, they are the defaults)
            out: dict[str, Any] = {
                "method": self.method,
                "cells": DEFAULT_CELLS if self.cells is None else self.cells,
            }
            for name in ("rtol", "atol", "grading", "relax"):
                if getattr(self, name) is not None:
                    out[name] = getattr(self, name)
            return out
        if self.tol is not None:
            return {"method": self.method, "tol": self.tol}
        out = {
            "method": self.method,
            "rtol": DEFAULT_RTOL if self.rtol is None else self.rtol,
            "atol": DEFAULT_ATOL if self.atol is None else self.atol,
        }
        return out if self.nodes is None else {**out, "nodes": self.nodes}

    def use_compiled(self) -> bool:
        """Whether the engine runs its compiled kernels (resolved once, here)."""
        return compiled_default() if self.compiled is None else self.compiled


def finite_volume_tolerances(phi0: float, rtol: float | None, atol: float | None):
    """The finite volumes' (rtol, atol) for a relaxed porosity phi0: the ones given, and
    for the ones not given the defaults scaled by ``min(1, (1 - phi0) / SOLID_REFERENCE)``."""
    scale = min(1.0, (1.0 - phi0) / SOLID_REFERENCE)
    return (
        DEFAULT_RTOL * scale if rtol is None else rtol,
        DEFAULT_ATOL * scale if atol is None else atol,
    )


def resolve(
    method: str | None = None,
    *,
    tol: float | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    nodes: int | None = None,
    compiled: bool | None = None,
    cells: int | None = None,
    grading: float | None = None,
    relax: float | None = None,
    spell: Callable[[str], str] = str,
) -> SolveOptions:
    """The method these options run, and the options checked.

    ``method=None`` is :data:`DEFAULT_METHOD` (the engine) unless ``cells``, ``grading`` or
    ``relax`` is given (the finite volumes). With the engine, ``tol`` defaults to
    :data:`DEFAULT_TOL` unless ``rtol``, ``atol`` or ``nodes`` is given (the experts'
    alternative). ``spell`` writes an option's name as the entry point spells it (``--tol``,
    ``run.tol``) in the error messages.

    Raises
    ------
    ValueError
        For an unknown method, an option the method does not take, ``tol`` with ``rtol``,
        ``atol`` or ``nodes``, or a value out of its range; the message names the option,
        its value and the valid range.
    """
    values = dict(
        tol=tol, rtol=rtol, atol=atol, nodes=nodes, compiled=compiled,
        cells=cells, grading=grading, relax=relax,
    )  # fmt: skip
    given = {k: v for k, v in values.items() if v is not None}
    grid = [k for k in _GRID_ONLY if k in given]
    method = canonical(method)
    if method is None:
        method = FINITE_VOLUME if grid else DEFAULT_METHOD
    names = ", ".join
    if method == ENGINE and grid:
        raise OptionError(
            f"{names(spell(k) for k in grid)} applies to the finite volumes only; the engine "
            f"takes {spell('tol')}, or {spell('rtol')}, {spell('atol')} and {spell('nodes')}",
            grid[0],
            given[grid[0]],
        )
    if method == FINITE_VOLUME:
        wrong = [k for k in _ENGINE_ONLY if k in given]
        if wrong:
            raise OptionError(
                f"{names(spell(k) for k in wrong)} applies to the engine only; the finite "
                f"volumes take {spell('cells')}, {spell('rtol')} and {spell('atol')}",
                wrong[0],
                given[wrong[0]],
            )
    experts = [k for k in ("rtol", "atol", "nodes") if k in given]
    if method == ENGINE and tol is not None and experts:
        raise OptionError(
            f"{spell('tol')} chooses rtol, atol and nodes itself; give either {spell('tol')} "
            f"or {names(spell(k) for k in experts)}",
            "tol",
            tol,
        )
    if method == ENGINE and tol is None and not experts:
        tol = DEFAULT_TOL
    if compiled and not compiled_default() and os.environ.get(KERNELS_VARIABLE) != "0":
        raise OptionError(
            f"{spell('compiled')} = True needs numba, which is not installed "
            "(pip install 'poromech[fast]')",
            "compiled",
            compiled,
        )
    values.update(tol=tol)
    checked = {k: None if v is None else check(k, v, spell) for k, v in values.items()}
    return SolveOptions(method=method, **checked)


#: The range of each option's value, by name (the combinations: :func:`resolve`).
_RULES = {
    "tol": lambda name, v: _within(name, v, MIN_TOL, MAX_TOL),
    "rtol": lambda name, v: _within(name, v, MIN_RTOL, MAX_RTOL),
    "atol": lambda name, v: _absolute(name, v),
    "nodes": lambda name, v: _count(name, v, MIN_NODES, MAX_NODES),
    "cells": lambda name, v: _count(name, v, MIN_CELLS, MAX_CELLS),
    "grading": lambda name, v: _at_least_zero(name, v),
    "relax": lambda name, v: _positive(name, v, inf=True),
    "compiled": lambda name, v: _flag(name, v),
}


def check(option: str, value, spell: Callable[[str], str] = str):
    """``value`` of ``option`` checked against its range (an :class:`OptionError` naming
    it, its value and the valid range), as :func:`resolve` checks it."""
    try:
        return _RULES[option](spell(option), value)
    except ValueError as exc:
        raise OptionError(str(exc), option, value) from None


def _number(name: str, value) -> float:
    if not _isnum(value):
        raise ValueError(f"{name} must be a number, got {value!r}")
    return float(value)


def _within(name: str, value, lo: float, hi: float) -> float:
    v = _number(name, value)
    if not lo <= v <= hi:
        raise ValueError(f"{name} must lie in [{lo:g}, {hi:g}] (a relative tolerance), got {v!r}")
    return v


def _positive(name: str, value, inf: bool = False) -> float:
    v = _number(name, value)
    if not v > 0 or (math.isinf(v) and not inf) or math.isnan(v):
        valid = "(0, inf]" if inf else "(0, inf)"
        raise ValueError(f"{name} must be > 0 (valid range: {valid}), got {value!r}")
    return v


def _absolute(name: str, value) -> float:
    v = _positive(name, value)
    if v > MAX_ATOL:
        raise ValueError(
            f"{name} must be > 0 and at most {MAX_ATOL:g} (valid range: (0, {MAX_ATOL:g}]; an "
            f"absolute tolerance on J or the porosity, which are of order 1), got {value!r}"
        )
    return v


def _at_least_zero(name: str, value) -> float:
    v = _number(name, value)
    if not (v >= 0 and math.isfinite(v)):
        raise ValueError(f"{name} must be >= 0 and finite (valid range: [0, inf)), got {value!r}")
    return v


def _count(name: str, value, lo: int, hi: int) -> int:
    if not isinstance(value, numbers.Integral) or isinstance(value, bool):
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    v = int(value)
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {v}")
    return v


def _isnum(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _flag(name: str, value) -> bool:
    if not isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)

"""The free parameters of a fit: their names, the coordinates they are fitted in, their bounds.

A free parameter is a field of the :class:`~poromech.Material` (``phi0``, ``M``, ``k0``,
``mu``, ``L``, and ``poisson``, the drained Poisson ratio) or a shape parameter of one of
the model's laws (``kappa`` and ``m_k`` of Holmes-Mow permeability, ``beta`` of Holmes-Mow
elasticity, ``m_k`` of the exponential permeability, or a field of a user law that is a
dataclass). The positive scales ``M``, ``k0``, ``mu`` and ``L`` are fitted in log space,
the others as they are, within their ranges.

When ``M`` is free and ``poisson`` is not, the Poisson ratio is held (``Lambda`` follows
``M``), so that every trial material is valid.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from poromech import units
from poromech.material import RANGES

__all__ = ["FreeParameter", "apply", "free_parameters"]

#: The material's parameters that can be fitted, and their natural (open) ranges.
MATERIAL_RANGES = {name: RANGES[name] for name in ("phi0", "M", "k0", "mu", "L", "poisson")}
#: Fitted in log space.
LOG_PARAMETERS = ("M", "k0", "mu", "L")
#: How far inside an open range a fitted value is kept (relative to the range's width).
RANGE_MARGIN = 1e-6

Owner = Literal["material", "elasticity", "permeability"]


@dataclass(frozen=True)
class FreeParameter:
    """One free parameter: where it lives, its fitted coordinate, its bounds (SI).

    Attributes
    ----------
    name : str
    owner : {"material", "elasticity", "permeability"}
    log : bool
        Fitted as ln(value) (the positive scales) rather than as the value.
    lower, upper : float
        Bounds of the value, SI (possibly infinite).
    unit : str
        Its SI unit, as written in reports ("" for a dimensionless one).
    """

    name: str
    owner: Owner
    log: bool
    lower: float
    upper: float
    unit: str

    def to_fitted(self, value):
        """The fitted coordinate of a value."""
        return np.log(value) if self.log else np.asarray(value, dtype=float)

    def from_fitted(self, u):
        """The value of a fitted coordinate (inf beyond the floats' range, which the material
        refuses: a trial that fails, an interval without an end)."""
        if not self.log:
            return np.asarray(u, dtype=float)
        with np.errstate(over="ignore"):
            return np.exp(u)

    @property
    def fitted_bounds(self) -> tuple[float, float]:
        """The bounds in the fitted coordinate, kept inside open natural ranges."""
        lo, hi = self.lower, self.upper
        if self.log:
            return (math.log(lo) if lo > 0 else -math.inf, math.log(hi) if hi < math.inf else hi)
        return lo, hi

    @property
    def typical_step(self) -> float:
        """The size of a change of the fitted coordinate that matters: 1 in log space (a
        factor e), else a tenth of a finite range or 1."""
        if self.log:
            return 1.0
        width = self.upper - self.lower
        return 0.1 * width if math.isfinite(width) else 1.0


def _law_fields(law) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(law)) if dataclasses.is_dataclass(law) else ()


def model_parameters(model) -> dict[str, Owner]:
    """Every parameter of a model that can be fitted, by name, with its owner."""
    names: dict[str, Owner] = {name: "material" for name in MATERIAL_RANGES}
    for owner in ("elasticity", "permeability"):
        for name in _law_fields(getattr(model, owner)):
            names.setdefault(name, owner)
    return names


def current(model, name: str, owner: Owner) -> float:
    """The model's value of a parameter."""
    if owner == "material":
        mat = model.material
        return mat.poisson_ratio if name == "poisson" else float(getattr(mat, name))
    return float(getattr(getattr(model, owner), name))


def free_parameters(model, free, bounds=None) -> tuple[FreeParameter, ...]:
    """The free parameters of a fit of ``model``, checked.

    Parameters
    ----------
    model : Model
    free : sequence of str
        Names of :func:`model_parameters`.
    bounds : dict, optional
        ``name -> (lower, upper)`` in SI (or quantities / strings with units for the
        material's parameters); ``None`` for no bound on a side. Default: the natural
        ranges (positive scales, porosity in (0, 1), Poisson ratio in (-1, 1/2), shape
        parameters of the shipped laws >= 0).

    Raises
    ------
    ValueError
        Naming the parameter: an unknown name (listing the model's parameters), one
        given twice, ``Lambda`` (fit ``poisson``), bounds for a parameter that is not
        free, bounds out of order or outside the natural range, or a starting value
        outside the bounds.
    """
    if isinstance(free, str):
        free = [free]
    free = list(free)
    if not free:
        raise ValueError("free must name at least one parameter to fit")
    known = model_parameters(model)
    bounds = dict(bounds or {})
    out = []
    for name in free:
        if name == "Lambda":
            raise ValueError(
                "free parameter 'Lambda': fit 'poisson' instead (Lambda = M nu/(1 - nu); the "
                "Poisson ratio keeps its range as M changes)"
            )
        if name not in known:
            raise ValueError(
                f"free parameter {name!r} is not a parameter of model {model.name!r}; its "
                f"parameters are: {', '.join(known)}"
            )
        if free.count(name) > 1:
            raise ValueError(f"free parameter {name!r} is given more than once")
        owner = known[name]
        if owner == "material":
            lo, hi = MATERIAL_RANGES[name]
            unit = units.SI_UNITS[name]
        else:  # the shipped laws' shape parameters are >= 0 (or their ``ranges``); a user
            # law's are unbounded
            from poromech.laws import ELASTICITY, PERMEABILITY

            law = getattr(model, owner)
            shipped = type(law) in (*ELASTICITY.values(), *PERMEABILITY.values())
            lo, hi = (0.0, math.inf) if shipped else (-math.inf, math.inf)
            lo, hi = getattr(law, "ranges", {}).get(name, (lo, hi))  # (a law's own)
            unit = "dimensionless"
        if name in bounds:
            lo, hi = _bounds(name, bounds.pop(name), unit, lo, hi)
        value = current(model, name, owner)
        if not lo <= value <= hi:
            raise ValueError(
                f"the starting value of {name}, {value:g}, lies outside its bounds [{lo:g}, {hi:g}]"
            )
        symbol = units.UNIT_SYMBOLS.get(unit, unit)
        out.append(FreeParameter(name, owner, name in LOG_PARAMETERS, lo, hi, symbol))
    if bounds:
        raise ValueError(
            f"bounds given for {', '.join(bounds)}, which {'is' if len(bounds) == 1 else 'are'} "
            f"not free (free: {', '.join(free)})"
        )
    return tuple(out)


def _bounds(name, pair, unit, lo, hi) -> tuple[float, float]:
    try:
        a, b = pair
    except (TypeError, ValueError):
        raise ValueError(f"bounds of {name} must be a pair (lower, upper), got {pair!r}") from None
    a = lo if a is None else float(units.to_si(f"lower bound of {name}", a, unit))
    b = hi if b is None else float(units.to_si(f"upper bound of {name}", b, unit))
    if not (lo <= a < b <= hi):
        raise ValueError(
            f"bounds of {name} must satisfy {lo:g} <= lower < upper <= {hi:g}, got ({a:g}, {b:g})"
        )
    return a, b


def apply(model, params: tuple[FreeParameter, ...], values) -> object:
    """The model with the free parameters set to ``values`` (SI, in the order of ``params``).

    Raises
    ------
    ValueError
        As the Material, the laws and the Model raise for values they refuse.
    """
    changes: dict[str, dict[str, float]] = {"material": {}, "elasticity": {}, "permeability": {}}
    for p, v in zip(params, values, strict=True):
        v = float(v)
        if not p.log and p.owner == "material":  # open ranges: keep strictly inside
            lo, hi = MATERIAL_RANGES[p.name]
            pad = RANGE_MARGIN * (hi - lo)
            v = min(max(v, lo + pad), hi - pad)
        changes[p.owner][p.name] = v
    material = model.material
    if changes["material"]:
        mat = changes["material"]
        if "M" in mat and "poisson" not in mat:  # hold the Poisson ratio
            mat["poisson"] = material.poisson_ratio
        material = material.replace(**mat)
    laws = {
        owner: dataclasses.replace(getattr(model, owner), **changes[owner])
        for owner in ("elasticity", "permeability")
        if changes[owner]
    }
    return model.replace(material=material, **laws)

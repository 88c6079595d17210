"""Input checks of the steady states: loads, methods, points, and the limits of the laws."""

from __future__ import annotations

import numpy as np

from poromech import fields
from poromech._validate import distinct
from poromech.models import Model
from poromech.problems import Consolidation, FluidDriven

_METHODS = ("auto", "closed", "quadrature")


# --- checks -------------------------------------------------------------------------------------


def _short(v) -> str:
    arr = np.asarray(v, dtype=float)
    if arr.ndim == 0:
        return f"{float(arr):g}"
    return f"array(min={arr.min():g}, max={arr.max():g})" if arr.size else "array([])"


def _first(mask, *arrays):
    """The first element of each array where ``mask`` holds (for error messages)."""
    i = int(np.flatnonzero(mask)[0])
    return tuple(float(np.ravel(a)[i]) for a in arrays)


def _check_method(method) -> str:
    if method not in _METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, _METHODS))}, got {method!r}")
    return method


#: The most points of the fields of a steady state (checked before anything is allocated).
MAX_POINTS = 1_000_000


def _fractions(points) -> np.ndarray:
    """The fractions s in [0, 1] across the sample at which the fields are given."""
    if isinstance(points, bool):
        raise ValueError(f"points must be an int >= 2 or a 1-D array in [0, 1], got {points!r}")
    if isinstance(points, int | np.integer):
        if points < 2 or points > MAX_POINTS:
            raise ValueError(f"points must lie in [2, {MAX_POINTS}] (valid range), got {points}")
        return np.linspace(0.0, 1.0, int(points))
    try:
        s = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"points must be an int >= 2 or a 1-D array of fractions in [0, 1], got {points!r}"
        ) from None
    if s.ndim != 1 or s.size == 0:
        raise ValueError(
            f"points must be an int >= 2 or a non-empty 1-D array of fractions in [0, 1], "
            f"got an array of shape {s.shape}"
        )
    if not np.all(np.isfinite(s)) or s.min() < 0.0 or s.max() > 1.0:
        raise ValueError(f"points must be fractions in [0, 1], got {_short(s)}")
    return s


def _constant(name: str, value) -> np.ndarray:
    if callable(value):
        raise ValueError(
            f"{name} is a function of time, but a steady state needs constant loads; "
            f"give {name} as a number or an array (or use poromech.solve for time-dependent loads)"
        )
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {_short(arr)}")
    return arr


def _loads(problem):
    """(load, drive, imposed) of a problem, checked to be constant."""
    if isinstance(problem, Consolidation):
        if problem.control == "displacement":
            raise TypeError("a displacement-controlled problem needs its model: displacement_load")
        return _constant("load", problem.load), np.asarray(0.0), "pressure_drop"
    if isinstance(problem, FluidDriven):
        imposed = problem.imposed
        drive = problem.pressure_drop if imposed == "pressure_drop" else problem.flux
        return _constant("load", problem.load), _constant(imposed, drive), imposed
    raise ValueError(
        f"problem must be a Consolidation or a FluidDriven problem, got {type(problem).__name__}"
    )


def displacement_load(model: Model, displacement) -> np.ndarray:
    """The load that holds the free edge at ``displacement`` = delta at equilibrium [Pa].

    At rest the state is uniform (J = 1 - delta/L under the exact kinematics, by the
    solid volume, Eq. 41; :func:`poromech.fields.uniform_porosity`), and the load is
    its effective stress whatever the drainage. delta must leave some porosity and
    keep the stress on its stable branch in tension.
    """
    delta = _constant("displacement", displacement)
    lo, hi = displacement_range(model)
    bad = (delta >= hi) | (delta < lo)
    if np.any(bad):
        (v,) = _first(bad, delta)
        shown_lo, shown_hi = distinct(lo, hi)
        raise ValueError(
            f"displacement = {v:g} m lies outside what model {model.name!r} can hold at rest: "
            f"at {shown_hi} m the pores close, and below {shown_lo} m the stress leaves its "
            f"stable branch in tension (valid range: [{shown_lo}, {shown_hi}) m)"
        )
    with np.errstate(all="ignore"):
        return np.asarray(model.stress(fields.uniform_porosity(model, delta)), dtype=float)


def displacement_range(model: Model) -> tuple[float, float]:
    """The displacements [m] a model can hold at rest, [lo, hi): the limits of
    displacement control, as :func:`max_values` gives those of a throughflow.

    At ``hi`` the pores close (phi = 0 in the uniform state, delta = phi0 L under
    the exact kinematics); below ``lo`` (negative: tension) the stress leaves its
    stable branch (J past the tension limit, delta = (1 - e) L for Hencky).
    """
    phi_top = float(model.phi_of_J(model.tension_limit_J)) if model.exact else 1.0
    hi = float(fields.uniform_displacement(model, 0.0))
    return float(fields.uniform_displacement(model, phi_top)), hi


def _compression_limit(model: Model) -> float:
    """The effective stress at which the porosity vanishes, sigma'_xx(phi = 0) [Pa]."""
    with np.errstate(all="ignore"):
        return float(model.stress_of_J(1.0 - model.phi0))


def _J_of_stress(model: Model, s, name: str, value, s_min: float):
    """J at effective stress ``s`` (Eq. 38), naming ``name = value`` in errors."""
    el = model.elasticity
    max_stress = model.max_stress
    if max_stress is not None and np.any(s > max_stress):
        v, si = _first(s > max_stress, value, s)
        shown, limit = distinct(si, max_stress)
        raise ValueError(
            f"{name} = {distinct(v, max_stress)[0]} gives an effective stress {shown} beyond the "
            f"largest tensile stress {limit} that the elasticity law {type(el).__name__} of "
            f"model {model.name!r} can carry (valid range: effective stress in ({s_min:g}, "
            f"{limit}])"
        )
    try:
        J = np.asarray(model.J_of_stress(s), dtype=float)
    except ValueError as exc:
        raise ValueError(f"{name} = {_short(value)}: {exc}") from None
    return J


def _edge_J(model: Model, load, s_min: float):
    """J at the free edge, where sigma'_xx = load (Eq. 37), with the load checked."""
    if np.any(load <= s_min):
        (v,) = _first(load <= s_min, load)
        raise ValueError(
            f"load = {v:g} would close the pores at the free edge of model {model.name!r} with "
            f"phi0 = {model.phi0:g}: the porosity vanishes at an effective stress of {s_min:g} "
            f"(valid range: load > {s_min:g})"
        )
    return _J_of_stress(model, load, "load", load, s_min)

"""Points of a sweep: plain parameter values, the grid of them, their keys, their case.

A point is a dict of plain values (numbers, strings, bools), never closures,
so that it can be sent to other processes and machines. :func:`split_parameters`
turns a sweep's keywords into swept axes and fixed values, :func:`grid` lists
every point, :func:`point_key` names a point in a store, and :func:`make_case`
turns the parameters of the built-in tasks into a Model and a problem.
"""

from __future__ import annotations

import hashlib
import json
import math
import numbers
import typing
from collections.abc import Mapping
from typing import Any

import numpy as np

from poromech.laws import ELASTICITY, PERMEABILITY
from poromech.material import Material
from poromech.models import MATERIAL_PARAMETERS, MODELS, Kinematics, Model, model_from_parts
from poromech.problems import PROBLEMS, Consolidation, FluidDriven, Problem
from poromech.units import PARAMETERS as PARAMETERS_TABLE
from poromech.units import attribute_unit

#: Model of a point that names none (the command line's default).
DEFAULT_MODEL = "nonlinear-kKC"

#: The values of a parameter with a choice of names, from the registries.
CHOICES: dict[str, tuple[str, ...]] = {
    "model": tuple(MODELS),
    "elasticity": tuple(ELASTICITY),
    "permeability": tuple(PERMEABILITY),
    "kinematics": typing.get_args(Kinematics),
    "problem": tuple(PROBLEMS),
}


def _one_of(name: str) -> str:
    return " or ".join(map(repr, CHOICES[name]))


_QUANTITIES = (
    "phi0", "M", "Lambda", "poisson", "k0", "mu", "L", "area", "load", "pressure_drop", "flux"
)  # fmt: skip

#: The parameters that the built-in tasks understand: name -> (units, meaning); the units
#: and meanings are :data:`poromech.units.PARAMETERS`' (the units as attributes spell
#: them), "" for the names.
PARAMETERS: dict[str, tuple[str, str]] = {
    "model": ("", "model name: " + ", ".join(MODELS)),
    "elasticity": ("", "elasticity law: " + _one_of("elasticity")),
    "permeability": ("", "permeability law: " + _one_of("permeability")),
    "kinematics": ("", "kinematics: " + _one_of("kinematics")),
    "problem": ("", "problem: " + _one_of("problem")),
} | {name: (attribute_unit(name), PARAMETERS_TABLE[name].description) for name in _QUANTITIES}

Scalar = str | bool | int | float


# --- parameters -> model and problem ---


def make_case(**parameters: Scalar) -> tuple[Model, Problem]:
    """The model and the problem that a point's parameters describe.

    Parameters
    ----------
    **parameters
        Any of :data:`PARAMETERS`. ``model`` (default ``"nonlinear-kKC"``)
        names one of the paper's five models; ``elasticity``,
        ``permeability`` and ``kinematics`` replace its parts (a combination
        that is one of the five gets that name, any other is ``"custom"``).
        The material parameters default to :class:`~poromech.material.Material`'s.
        ``problem`` defaults to ``"fluid-driven"`` when ``pressure_drop`` or
        ``flux`` is given and to ``"consolidation"`` otherwise; ``load``
        defaults to 0.

    Returns
    -------
    (Model, Consolidation or FluidDriven)

    Raises
    ------
    ValueError
        For an unknown parameter or choice, an inconsistent problem, or
        parameters out of range (raised by Material and the problems).
    """
    errors = case_errors(parameters)
    if errors:
        raise ValueError("; ".join(errors))
    material = Material(**{k: parameters[k] for k in MATERIAL_PARAMETERS if k in parameters})
    base = parameters.get("model", DEFAULT_MODEL)
    parts = list(MODELS[base].parts)
    for i, name in enumerate(("elasticity", "permeability", "kinematics")):
        parts[i] = parameters.get(name, parts[i])
    mdl = model_from_parts(*parts, material=material)
    load = parameters.get("load", 0.0)
    if _problem_kind(parameters) == "consolidation":
        return mdl, Consolidation(load)
    return mdl, FluidDriven(
        pressure_drop=parameters.get("pressure_drop"), flux=parameters.get("flux"), load=load
    )


def _problem_kind(parameters: Mapping[str, Any]) -> str:
    if "problem" in parameters:
        return parameters["problem"]
    driven = "pressure_drop" in parameters or "flux" in parameters
    return "fluid-driven" if driven else "consolidation"


def case_errors(parameters: Mapping[str, Any]) -> list[str]:
    """What is wrong with a point's parameters for the built-in tasks, short of numerical ranges."""
    errors = []
    for name, value in parameters.items():
        if name not in PARAMETERS:
            errors.append(
                f"unknown parameter {name!r}; the built-in tasks take: {', '.join(PARAMETERS)}"
            )
        elif name in CHOICES:
            if value not in CHOICES[name]:
                errors.append(
                    f"{name} = {value!r} is not one of: {', '.join(map(repr, CHOICES[name]))}"
                )
        elif isinstance(value, bool) or not isinstance(value, numbers.Real):
            errors.append(f"{name} = {value!r} must be a real number")
    if errors:
        return errors
    kind = _problem_kind(parameters)
    given = [n for n in ("pressure_drop", "flux") if n in parameters]
    if kind == "consolidation" and given:
        errors.append(
            f"a consolidation problem takes no {' or '.join(given)}; "
            "set problem = 'fluid-driven' or leave them out"
        )
    if kind == "fluid-driven" and len(given) != 1:
        errors.append(
            "a fluid-driven problem needs exactly one of pressure_drop and flux, "
            f"got {', '.join(given) if given else 'neither'}"
        )
    return errors


# --- a sweep's keywords -> axes, fixed values and points ---


def split_parameters(parameters: Mapping[str, Any]) -> tuple[dict[str, list], dict[str, Scalar]]:
    """Split point parameters into swept axes (lists of values) and fixed values.

    Returns
    -------
    axes : dict of str to list
        The swept parameters, in order, with their values as Python scalars.
    fixed : dict of str to scalar
        The parameters held fixed.

    Raises
    ------
    ValueError
        For an empty axis, repeated or mixed-type values, an array of more
        than one dimension, or a value that is not a number, a string or a bool.
    """
    axes, fixed = {}, {}
    for name, value in parameters.items():
        if isinstance(value, list | tuple | range) or (
            isinstance(value, np.ndarray) and value.ndim > 0
        ):
            try:
                arr = np.asarray(value)
            except ValueError:
                raise ValueError(
                    f"{name} = {value!r}: a swept parameter is a flat list of values"
                ) from None
            if arr.ndim != 1:
                raise ValueError(f"{name}: a swept parameter must be 1-D, got shape {arr.shape}")
            values = [_scalar(name, v) for v in value]
            if not values:
                raise ValueError(f"{name}: a swept parameter needs at least one value, got []")
            kinds = {_kind(v) for v in values}
            if len(kinds) > 1:
                raise ValueError(
                    f"{name}: the swept values must all be numbers, all strings or all bools, "
                    f"got {values!r}"
                )
            if len({point_key({name: v}) for v in values}) != len(values):
                raise ValueError(f"{name}: the swept values repeat, got {values!r}")
            axes[name] = values
        else:
            fixed[name] = _scalar(name, value)
    return axes, fixed


def _kind(value: Scalar) -> type:
    return str if isinstance(value, str) else bool if isinstance(value, bool) else float


def _scalar(name: str, value) -> Scalar:
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, str | bool):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        if not math.isfinite(value):
            raise ValueError(f"{name} = {value!r} must be finite")
        return float(value)
    raise ValueError(
        f"{name} = {value!r}: a parameter value must be a number, a string or a bool "
        "(or a list of them to sweep it)"
    )


def grid(
    axes: Mapping[str, list], fixed: Mapping[str, Scalar]
) -> list[tuple[tuple[int, ...], dict[str, Scalar]]]:
    """Every point, in C order: (its index along each axis, its parameters)."""
    points = []
    for index in np.ndindex(*(len(v) for v in axes.values())):
        p = {n: axes[n][i] for n, i in zip(axes, index, strict=True)}
        p.update(fixed)
        points.append((index, p))
    return points


# --- point keys ---


def _canonical(value: Scalar):
    if isinstance(value, str | bool):
        return value
    return float(value)


def point_key(parameters: Mapping[str, Scalar]) -> str:
    """The key of a point in a store: a hash of its parameter values.

    The first 24 hex digits of the SHA-256 of the parameters as compact JSON
    with sorted keys; numbers are compared as floats (``0`` and ``0.0`` are
    the same point). Part of the store format: stores written before stay
    resumable only while it is unchanged.
    """
    text = json.dumps(
        {k: _canonical(v) for k, v in parameters.items()}, sort_keys=True, separators=(",", ":")
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]

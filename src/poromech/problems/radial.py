"""What each radial problem imposes on its body, read once for the methods that solve it
(the collocation of :mod:`poromech.engine.radial`, the finite volumes of
:mod:`poromech.finite_volume.radial`): the body, its outer edge's effective radial stress
(or held), the fluid injected through its inner edge, and a cylinder's axial condition.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

from poromech.problems.cavity import CavityInjection, SphereConsolidation, UnconfinedCompression
from poromech.problems.geometry import Cylinder, Radial
from poromech.problems.swelling import FreeSwelling

__all__ = ["RadialConditions", "radial_conditions"]


class RadialConditions(NamedTuple):
    """A radial problem's conditions.

    Attributes
    ----------
    geometry : Cylinder or Sphere
    load : float or None
        sigma'_r at the outer edge [Pa] (p = 0 there), or None: the edge held.
    C : float
        r^a w, the fluid injected through the inner edge per radian or steradian [m^a m/s]
        (0 through a centre).
    axial : callable or None
        t -> a cylinder's imposed lambda_z (a disc's platens).
    axial_force : callable or None
        t -> the axial force [N] a cylinder carries, its lambda_z then the balance's root
        (a disc under a load; a cylinder free to lengthen, 0).
    bath : float
        The pore pressure at the surface over the total stress there [Pa] (a swelling
        body's): added to the pressure in a cylinder's axial total stress.
    """

    geometry: Radial
    load: float | None
    C: float
    axial: Callable[[float], float] | None
    axial_force: Callable[[float], float] | None
    bath: float


def radial_conditions(model, problem) -> RadialConditions:
    """The conditions of a :class:`~poromech.SphereConsolidation`, a
    :class:`~poromech.FreeSwelling`, an :class:`~poromech.UnconfinedCompression` or a
    :class:`~poromech.CavityInjection` at an imposed flux (``model``: the material's L,
    a body's radius by default)."""
    if isinstance(problem, SphereConsolidation):
        return RadialConditions(problem.sphere(model), problem.load, 0.0, None, None, 0.0)
    if isinstance(problem, FreeSwelling):
        free = isinstance(problem.geometry, Cylinder) and problem.axial == "free"
        force = (lambda t: 0.0) if free else None
        pressure = problem.bath_pressure
        return RadialConditions(problem.geometry, pressure, 0.0, None, force, pressure)
    if isinstance(problem, UnconfinedCompression):
        disc = problem.cylinder(model)
        if problem.controlled == "displacement":
            return RadialConditions(disc, 0.0, 0.0, problem.axial, None, 0.0)
        area = math.pi * disc.outer**2

        def force(t: float) -> float:
            return problem.value(t) * area

        return RadialConditions(disc, 0.0, 0.0, None, force, 0.0)
    if isinstance(problem, CavityInjection) and problem.imposed == "flux":
        g = problem.geometry
        load = 0.0 if problem.outer == "free" else None
        return RadialConditions(g, load, problem.flux * g.inner**g.metric, None, None, 0.0)
    raise ValueError(
        f"{problem!r} is not a radial problem in time (a cavity's transient takes its flux)"
    )

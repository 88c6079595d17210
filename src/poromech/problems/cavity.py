r"""Fluid injected from a cavity: a hollow cylinder or sphere drained at its outer surface.

The body lies between the reference radii A (the cavity's wall) and B
(:class:`~poromech.Cylinder` in plane strain or :class:`~poromech.Sphere`); fluid enters
through the cavity's wall at the pressure ``pressure_drop`` above the outer surface's
(drained, p = 0), or at an imposed rate, and the outer surface is traction-free
(``outer="free"``) or held in place (``"fixed"``). The cavity's wall carries the fluid's
pressure only, so the effective radial stress vanishes there; so it does at a free outer
surface (Terzaghi's total stress :math:`\sigma = \sigma' - p\,\mathbf{I}`, incompressible
constituents, the paper's Eq. 6 in each principal direction).

At steady state the solid is at rest and the fluid's flux through each shell is the same,
:math:`r^a w = C` (a = 1 cylinder, 2 sphere; w the Darcy flux, Eq. 29's
:math:`w = -(k/\mu)\,\partial p/\partial r`), and equilibrium (Eq. 10 in the radius),

.. math:: \frac{\partial\sigma'_r}{\partial r} + a\,\frac{\sigma'_r-\sigma'_\theta}{r}
          = \frac{\partial p}{\partial r},

holds with the principal effective stresses of the law at the stretches
:math:`\lambda_r = \partial r/\partial R`, :math:`\lambda_\theta = r/R`
(:func:`poromech.laws.principal.principal_stresses`). :func:`poromech.steady_state` solves
it (:mod:`poromech.steady.radial`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from poromech import units
from poromech.problems import histories
from poromech.problems.geometry import Cylinder, Radial, Sphere

__all__ = ["OUTER_CONDITIONS", "CavityInjection", "SphereConsolidation", "UnconfinedCompression"]

#: The outer surface's conditions.
OUTER_CONDITIONS = ("free", "fixed")


def si(name: str, value, unit: str) -> float:
    """``value`` in SI units as a float; NaN for what is not a number (None, a list), which
    the caller's own check then names."""
    try:
        return float(units.to_si(name, value, unit))
    except TypeError:
        return math.nan


@dataclass(frozen=True, kw_only=True)
class CavityInjection:
    """Fluid injected from the cavity of a hollow cylinder or sphere, drained outside.

    Parameters
    ----------
    geometry : Cylinder or Sphere
        Hollow (``inner > 0``): the cavity's wall is at the reference radius ``inner``.
    pressure_drop : float or Quantity, optional
        The fluid's pressure at the cavity over that at the outer surface [Pa] (positive
        injects, negative draws fluid in).
    flux : float or Quantity, optional
        Instead: the volume injected per unit time per unit of the cavity wall's reference
        area [m/s] (so :math:`r^a w = \\text{flux}\\,A^a` through every shell). Give one of
        the two.
    outer : {"free", "fixed"}
        The outer surface traction-free, or held at its reference radius.
    """

    geometry: Radial
    pressure_drop: float | None = None
    flux: float | None = None
    outer: str = "free"

    def __post_init__(self):
        if not isinstance(self.geometry, Cylinder | Sphere):
            raise ValueError(
                f"geometry must be a poromech.Cylinder or poromech.Sphere, got "
                f"{type(self.geometry).__name__}"
            )
        if not self.geometry.hollow:
            raise ValueError(
                f"a cavity injection needs a hollow {self.geometry.name}: give its inner "
                f"radius (inner > 0; got inner = {self.geometry.inner:g} m)"
            )
        if (self.pressure_drop is None) == (self.flux is None):
            raise ValueError("give exactly one of pressure_drop [Pa] and flux [m/s]")
        for name, unit in (("pressure_drop", "Pa"), ("flux", "m/s")):
            value = getattr(self, name)
            if value is None:
                continue
            given, value = value, si(name, value, unit)
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {given!r}")
            object.__setattr__(self, name, value)
        if self.outer not in OUTER_CONDITIONS:
            raise ValueError(
                f"unknown outer condition {self.outer!r}; valid values are: "
                f"{', '.join(OUTER_CONDITIONS)}"
            )

    @property
    def imposed(self) -> str:
        """``"pressure_drop"`` or ``"flux"``: what is given."""
        return "flux" if self.pressure_drop is None else "pressure_drop"


@dataclass(frozen=True, kw_only=True)
class SphereConsolidation:
    r"""A solid sphere under a sudden total radial stress at its drained surface (Cryer
    1963): the fluid leaves through the surface, and the pressure at the centre first rises
    above its initial value (the Mandel-Cryer effect) before it falls.

    The solid moves radially, :math:`r(R, t)`; with the mixture's volume conserved and no
    flux through the centre, the solid's velocity is minus the Darcy flux,

    .. math:: \frac{\partial r}{\partial t}\Big|_R = \frac{k(\phi_f)}{\mu\,\lambda_r}
              \left[\frac{\partial\sigma'_r}{\partial R}
              + 2\lambda_r\frac{\sigma'_r - \sigma'_\theta}{r}\right],

    (Eqs. 27, 29 and equilibrium, Eq. 10, in the radius; a = 2), with r(0) = 0 and, at the
    drained surface, :math:`\sigma'_r = ` ``load`` (p = 0 there). The pressure follows from
    equilibrium, :math:`p = \sigma'_r - \text{load} - \int_R^B 2\lambda_r
    (\sigma'_r-\sigma'_\theta)/r\,\mathrm{d}R'`; at t = 0+ it is -load throughout.

    Parameters
    ----------
    load : float or Quantity
        The total radial stress applied at the surface from t = 0 [Pa], the paper's sign
        (negative compresses), nonzero.
    radius : float or Quantity, optional
        The sphere's reference radius [m]; by default the material's L.
    """

    load: float
    radius: float | None = None

    def __post_init__(self):
        load = si("load", self.load, "Pa")
        if not math.isfinite(load) or load == 0.0:
            raise ValueError(f"load must be a finite, nonzero stress [Pa], got {self.load!r}")
        object.__setattr__(self, "load", load)
        if self.radius is not None:
            object.__setattr__(self, "radius", float(Sphere(outer=self.radius).outer))

    def sphere(self, model) -> Sphere:
        """The sphere: of ``radius``, or of the model's L."""
        return Sphere(outer=model.material.L if self.radius is None else self.radius)


@dataclass(frozen=True, kw_only=True)
class UnconfinedCompression:
    r"""A disc compressed between impermeable, frictionless platens, free and drained at its
    side (the cartilage test of Armstrong, Lai & Mow 1984), under an imposed displacement of
    the platens (stress relaxation) or an imposed load on them (creep).

    The disc's axial stretch is uniform, :math:`\lambda_z = 1 - \delta(t)/h`, and the fluid
    leaves radially; with the mixture's volume conserved,

    .. math:: \frac{\partial r}{\partial t}\Big|_R = -\frac{\dot\lambda_z}{\lambda_z}
              \frac{r}{2} + \frac{k(\phi_f)}{\mu\,\lambda_r}
              \left[\frac{\partial\sigma'_r}{\partial R}
              + \lambda_r\frac{\sigma'_r - \sigma'_\theta}{r}\right],

    with r(0) = 0 and, at the side, p = 0 and :math:`\sigma'_r = 0`. The platens carry the
    force :math:`F = \int (\sigma'_z - p)\,2\pi r\,\mathrm{d}r` (negative in
    compression); by radial equilibrium with the side free,
    :math:`\int(\sigma_r+\sigma_\theta)\,r\,\mathrm{d}r = 0` for the total stresses, so
    :math:`F = 2\pi\int(\sigma'_z - (\sigma'_r+\sigma'_\theta)/2)\,r\,\mathrm{d}r`, and under
    an imposed load that condition fixes :math:`\lambda_z` at each instant.

    Parameters
    ----------
    displacement : float, Quantity or history, optional
        delta(t) [m], positive in compression (the paper's sign for an imposed edge
        displacement): a number is a step at t = 0+ (the disc then deforms at constant
        volume at once, lambda_r = lambda_z^-1/2), or a history from 0 such as
        :class:`~poromech.RampHold`; below the thickness.
    load : float, Quantity or history, optional
        Instead (creep): the platens' force over the disc's reference section,
        :math:`F/(\pi B^2)` [Pa], the paper's sign (negative compresses); a number is a
        step at t = 0+ (undrained at once, as for a displacement), or a history from 0.
        Give one of the two.
    thickness : float or Quantity
        h [m], > 0.
    radius : float or Quantity, optional
        The disc's reference radius [m]; by default the material's L.
    """

    displacement: object = None
    load: object = None
    thickness: float
    radius: float | None = None

    name: ClassVar[str] = "unconfined compression"

    def __post_init__(self):
        h = si("thickness", self.thickness, "m")
        if not (math.isfinite(h) and h > 0.0):
            raise ValueError(f"thickness must be a positive length [m], got {self.thickness!r}")
        object.__setattr__(self, "thickness", h)
        if (self.displacement is None) == (self.load is None):
            raise ValueError(
                "give exactly one of displacement [m] (stress relaxation) and load [Pa] (creep)"
            )
        name, unit = ("displacement", "m") if self.load is None else ("load", "Pa")
        values = self._imposed(name, unit)
        bad = [v for v in values if not v < h]
        if name == "displacement" and bad:
            raise ValueError(
                f"displacement = {bad[0]:g} m closes the disc (thickness {h:g} m; valid range: "
                "displacement < thickness)"
            )
        if self.radius is not None:
            object.__setattr__(self, "radius", float(Cylinder(outer=self.radius).outer))

    def _imposed(self, name: str, unit: str) -> list[float]:
        """The imposed quantity checked (a history from 0, or a finite nonzero step), in SI
        units; its values at t = 0 and at the history's corners."""
        d = getattr(self, name)
        if callable(d):
            histories.check_unit(name, d)  # (a RampHold's peak in Pa given as a displacement)
            corners = [0.0, *getattr(d, "breakpoints", ())]
            values = [float(d(t)) for t in corners]
            if abs(values[0]) > 0.0:
                raise ValueError(
                    f"{name} history starts at {values[0]:g} {unit}: it starts at 0 (give a "
                    "number for a step)"
                )
            return values
        d = si(name, d, unit)
        if not math.isfinite(d) or d == 0.0:
            raise ValueError(f"{name} must be finite and nonzero, got {getattr(self, name)!r}")
        object.__setattr__(self, name, d)
        return [d]

    @property
    def controlled(self) -> str:
        """``"displacement"`` (stress relaxation) or ``"load"`` (creep): what is imposed."""
        return "displacement" if self.load is None else "load"

    @property
    def imposed(self):
        """The imposed displacement [m] or load [Pa]: a number (a step) or a history."""
        return self.displacement if self.load is None else self.load

    @property
    def step(self) -> bool:
        """Whether the imposed quantity is a step at t = 0+ (a number)."""
        return not callable(self.imposed)

    def cylinder(self, model) -> Cylinder:
        """The disc: of ``radius``, or of the model's L."""
        return Cylinder(outer=model.material.L if self.radius is None else self.radius)

    def value(self, t: float) -> float:
        """The imposed displacement [m] or load [Pa] at t (a step's from t = 0+)."""
        return self.imposed if self.step else float(self.imposed(t))

    def axial(self, t: float) -> float:
        """lambda_z at t under an imposed displacement, 1 - delta(t)/h."""
        if self.load is not None:
            raise ValueError("a disc under a load has its axial stretch from the force balance")
        return 1.0 - self.value(t) / self.thickness

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return () if self.step else tuple(getattr(self.imposed, "breakpoints", ()))

    def measured(self, solution, observed: str):
        """What a test measures from a run of it: the platens' displacement ``"delta"`` [m],
        h (1 - lambda_z), or their force over the reference section ``"load"`` [Pa] (the
        sign of :attr:`load`). A run of another body (not a solid cylinder, or, where this
        disc's radius is given, of another radius) is refused."""
        import numpy as np

        body = solution.geometry
        if not (isinstance(body, Cylinder) and body.inner == 0.0) or (
            self.radius is not None and not math.isclose(body.outer, self.radius, rel_tol=1e-12)
        ):
            raise ValueError(
                f"the run is of a {body.name} of radius {body.outer:g} m, not of this disc"
                f"{'' if self.radius is None else f' (radius {self.radius:g} m)'}"
            )

        if observed == "delta":
            return self.thickness * (1.0 - np.asarray(solution.lambda_z))
        if observed == "load":
            return np.asarray(solution.force) / (np.pi * float(solution.geometry.outer) ** 2)
        raise ValueError(f"an unconfined compression test measures delta or load, not {observed!r}")

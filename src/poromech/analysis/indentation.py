r"""Poroelastic relaxation indentation of a gel: the force on an indenter held at a depth.

An indenter pressed quickly to a depth :math:`h` into a gel and held there feels a force
that relaxes as the solvent migrates: at first the gel responds undrained (incompressible),
at last drained. In linear poroelasticity at small strain (:math:`h` small against the
contact radius :math:`a`, and :math:`a` small against the sample), Hu, Zhao, Vlassak &
Suo (2010, *Appl. Phys. Lett.* 96, 121904) showed that the force obeys

.. math::

    \frac{F(t) - F(\infty)}{F(0) - F(\infty)} = g(\tau), \qquad \tau = \frac{D t}{a^2},
    \qquad \frac{F(0)}{F(\infty)} = 2 (1 - \nu),

with one master curve :math:`g` per indenter shape, independent of the material; the
instantaneous force :math:`F(0)` depends on the shear modulus :math:`G` alone, the ratio
on the drained Poisson ratio :math:`\nu`, and the time scale on the diffusivity
:math:`D = \frac{2 (1 - \nu)}{1 - 2 \nu} \frac{G k}{\mu}`.

==============================  ===================  ==========  ================
indenter                        contact radius a     F(0)        g(tau)
==============================  ===================  ==========  ================
:class:`SphericalIndenter` R    sqrt(R h)            16/3 G h a  Hu et al. (2010)
:class:`ConicalIndenter` theta  (2/pi) h tan(theta)  4 G h a     Hu et al. (2010)
:class:`FlatPunch` a            a                    8 G h a     Lai & Hu (2017)
==============================  ===================  ==========  ================

The curves are the authors' fits to their finite-element solutions, as sums of
exponentials (:data:`MASTER_CURVES`): for the sphere
:math:`g = 0.491 e^{-0.908 \sqrt\tau} + 0.509 e^{-1.679 \tau}`, for the cone
:math:`g = 0.493 e^{-0.822 \sqrt\tau} + 0.507 e^{-1.348 \tau}`, and for the flat punch
Lai & Hu's (2017, *Soft Matter* 13, 852) four-term curve. Their coefficients are given to
three digits, so :math:`g(0) = 1` holds to 1e-3 (the flat punch's: 1.001); they hold
within the small-strain assumptions above, not at large indentation depths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from poromech import _validate, units

__all__ = [
    "MASTER_CURVES",
    "ConicalIndenter",
    "FlatPunch",
    "Indenter",
    "SphericalIndenter",
    "diffusivity",
    "indentation_force",
]

#: The master curves, by shape: terms (coefficient, rate, power) of
#: g(tau) = sum coefficient exp(-rate tau^power).
MASTER_CURVES: dict[str, tuple[tuple[float, float, float], ...]] = {
    "sphere": ((0.491, 0.908, 0.5), (0.509, 1.679, 1.0)),  # Hu et al. 2010
    "cone": ((0.493, 0.822, 0.5), (0.507, 1.348, 1.0)),  # Hu et al. 2010
    "flat punch": (  # Lai & Hu 2017
        (0.242, 3.13, 1.0),
        (0.536, 1.71, 0.5),
        (-0.043, 12.8, 1.0 / 3.0),
        (0.266, 0.892, 0.25),
    ),
}


class Indenter:
    """An indenter's shape: its contact radius and instantaneous force at a depth."""

    shape: str
    #: F(0) = factor G h a.
    factor: float

    def contact_radius(self, depth: float) -> float:  # pragma: no cover - each shape's own
        raise NotImplementedError

    def relaxation(self, tau) -> np.ndarray:
        """The master curve g(tau) (:data:`MASTER_CURVES`)."""
        tau = np.asarray(tau, dtype=float)
        if np.any(tau < 0):
            raise ValueError("tau must be >= 0")
        return sum(c * np.exp(-r * tau**p) for c, r, p in MASTER_CURVES[self.shape])


@dataclass(frozen=True)
class SphericalIndenter(Indenter):
    """A spherical indenter of radius ``radius`` [m] (a string with units is converted)."""

    radius: float
    shape = "sphere"
    factor = 16.0 / 3.0

    def __post_init__(self):
        r = _validate.positive("radius", units.to_si("radius", self.radius, "m"))
        object.__setattr__(self, "radius", r)

    def contact_radius(self, depth: float) -> float:
        return math.sqrt(self.radius * depth)


@dataclass(frozen=True)
class ConicalIndenter(Indenter):
    """A conical indenter of half-angle ``half_angle`` [degrees] (between its axis and its
    side), in (0, 90)."""

    half_angle: float
    shape = "cone"
    factor = 4.0

    def __post_init__(self):
        angle = _validate.finite("half_angle", self.half_angle)
        if np.ndim(angle) != 0 or not 0.0 < float(angle) < 90.0:
            raise ValueError(f"half_angle must lie in (0, 90) degrees, got {self.half_angle!r}")
        object.__setattr__(self, "half_angle", float(angle))

    def contact_radius(self, depth: float) -> float:
        return 2.0 / math.pi * depth * math.tan(math.radians(self.half_angle))


@dataclass(frozen=True)
class FlatPunch(Indenter):
    """A flat-ended cylindrical punch of radius ``radius`` [m]."""

    radius: float
    shape = "flat punch"
    factor = 8.0

    def __post_init__(self):
        r = _validate.positive("radius", units.to_si("radius", self.radius, "m"))
        object.__setattr__(self, "radius", r)

    def contact_radius(self, depth: float) -> float:
        return self.radius


def diffusivity(shear_modulus: float, poisson: float, permeability: float, mu: float) -> float:
    """D = 2 (1 - nu) / (1 - 2 nu) G k / mu [m^2/s] (Hu et al. 2010)."""
    return 2.0 * (1.0 - poisson) / (1.0 - 2.0 * poisson) * shear_modulus * permeability / mu


def indentation_force(indenter: Indenter, depth, t, shear_modulus, poisson, diffusivity):
    """The force [N] on ``indenter`` held at ``depth`` [m] at times ``t`` [s] (module
    docstring), for a gel of shear modulus [Pa], drained Poisson ratio in (-1, 1/2) and
    diffusivity [m^2/s]; quantities and strings with units are converted.

    Raises
    ------
    ValueError
        Naming the argument: a depth, modulus or diffusivity not > 0, a Poisson ratio
        outside (-1, 1/2), times negative or not finite, an indenter that is not one.
    """
    if not isinstance(indenter, Indenter):
        raise ValueError(
            f"indenter must be a SphericalIndenter, ConicalIndenter or FlatPunch, got {indenter!r}"
        )
    h = _validate.positive("depth", units.to_si("depth", depth, "m"))
    G = _validate.positive("shear_modulus", units.to_si("shear_modulus", shear_modulus, "Pa"))
    D = _validate.positive("diffusivity", units.to_si("diffusivity", diffusivity, "m^2/s"))
    nu = _validate.finite("poisson", poisson)
    if np.ndim(nu) != 0 or not -1.0 < float(nu) < 0.5:
        raise ValueError(f"poisson must lie in (-1, 1/2), got {poisson!r}")
    t = np.asarray(_validate.finite("t", units.to_si("t", t, "s")), dtype=float)
    if np.any(t < 0):
        raise ValueError("t must be >= 0")
    return relaxing_force(indenter, h, t, G, float(nu), D)


def relaxing_force(indenter: Indenter, h: float, t: np.ndarray, G: float, nu: float, D: float):
    """:func:`indentation_force` of checked SI arguments (the fits' forward model)."""
    a = indenter.contact_radius(h)
    f0 = indenter.factor * G * h * a
    f_inf = f0 / (2.0 * (1.0 - nu))
    return f_inf + (f0 - f_inf) * indenter.relaxation(D * t / a**2)

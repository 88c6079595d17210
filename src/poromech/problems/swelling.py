r"""Free swelling and drying of a solid sphere or cylinder after a step of the pressure of
the fluid at its surface.

The body's surface is drained and free of total traction (:math:`\sigma_r = 0` there, the
paper's Terzaghi stress :math:`\sigma = \sigma' - p\,\mathbf{I}`, Eq. 6); from t = 0 the
fluid's pressure there is ``bath_pressure`` above the total normal stress (0 before), so
that the skeleton carries :math:`\sigma'_r = ` ``bath_pressure`` at the surface. A positive
step pushes fluid in and swells the body; a negative one dries it: a suction, or the
osmotic pressure of a bath whose solute cannot enter the pores (the osmotic stress
technique), with the sign flipped. A hydrostatic step of the bath alone (traction and
pore pressure together) does nothing to incompressible constituents.

In time the body moves radially as a consolidating one does (Eqs. 27, 29 and equilibrium,
Eq. 10, in the radius; :mod:`poromech.engine.radial`): the fluid enters or leaves through the
surface only, and the body settles on a uniform rest where every effective principal
stress the surface's: isotropic for a sphere and for a cylinder free to lengthen
(``axial="free"``: no net axial force, its ends far away or sealed), the radial and hoop
ones for a cylinder held at its length (``axial="fixed"``, plane strain).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from poromech.problems.cavity import si
from poromech.problems.geometry import Cylinder, Radial, Sphere

__all__ = ["AXIAL_CONDITIONS", "FreeSwelling"]

#: A cylinder's axial conditions: free to lengthen (no net axial force) or held.
AXIAL_CONDITIONS = ("free", "fixed")


@dataclass(frozen=True, kw_only=True)
class FreeSwelling:
    """A solid sphere or cylinder swelling (or drying) after a step of the pressure of the
    fluid at its drained, traction-free surface.

    Parameters
    ----------
    geometry : Sphere or Cylinder
        Solid (``inner = 0``), of reference radius ``outer``.
    bath_pressure : float or Quantity
        The fluid's pressure at the surface over the total normal stress on it, from
        t = 0+ [Pa]: the effective radial stress the surface carries; positive swells,
        negative dries; nonzero.
    axial : {"free", "fixed"}
        A cylinder's length: free (no net axial force, the default) or held (plane
        strain). A sphere takes "free" only.
    """

    geometry: Radial
    bath_pressure: float
    axial: str = "free"

    name: ClassVar[str] = "free swelling"

    def __post_init__(self):
        if not isinstance(self.geometry, Cylinder | Sphere):
            raise ValueError(
                f"geometry must be a poromech.Cylinder or poromech.Sphere, got "
                f"{type(self.geometry).__name__}"
            )
        if self.geometry.hollow:
            raise ValueError(
                f"free swelling takes a solid {self.geometry.name} (inner = 0; got inner = "
                f"{self.geometry.inner:g} m)"
            )
        value = si("bath_pressure", self.bath_pressure, "Pa")
        if not math.isfinite(value) or value == 0.0:
            raise ValueError(
                f"bath_pressure must be a finite, nonzero stress [Pa], got {self.bath_pressure!r}"
            )
        object.__setattr__(self, "bath_pressure", value)
        if self.axial not in AXIAL_CONDITIONS:
            raise ValueError(
                f"unknown axial condition {self.axial!r}; valid values are: "
                f"{', '.join(AXIAL_CONDITIONS)}"
            )
        if isinstance(self.geometry, Sphere) and self.axial != "free":
            raise ValueError('a sphere has no axial direction: axial = "free" only')

    @property
    def isotropic(self) -> bool:
        """Whether the rest is isotropic (a sphere, or a cylinder free to lengthen)."""
        return self.axial == "free"

r"""Body forces on the solid: the extension point through which gravity enters a problem.

The paper neglects gravity. With the buoyant unit weight of the grains
:math:`\gamma' = (\rho_s - \rho_f)\,g` acting along +x (toward the wall: the layer rests on
the wall, its free edge is the top), equilibrium of the mixture and Darcy's law, written
for the pore pressure :math:`p_e` in excess of the hydrostatic one, become

.. math:: \frac{\partial\sigma'_{xx}}{\partial x} = \frac{\partial p_e}{\partial x}
          - (1-\phi_f)\,\gamma', \qquad
          w = -\frac{k}{\mu}\frac{\partial p_e}{\partial x}
            = -\frac{k}{\mu}\Big(\frac{\partial\sigma'_{xx}}{\partial x}
              + (1-\phi_f)\,\gamma'\Big)

(Eqs. 10 and 30 with a body force). A body force thus adds a *drift* to the Darcy flux,
:math:`w = -(k/\mu)\,\partial_x\sigma'_{xx} - b(\phi_f)` with
:math:`b = (k/\mu)(1-\phi_f)\gamma'`, and the effective stress at the wall carries the
weight of the layer, :math:`\sigma'(L) = \sigma'^* - \Delta p - W` with
:math:`W = (1-\phi_{f,0})\,\gamma' L` (the solid volume per unit area, Eq. 41, is
:math:`(1-\phi_{f,0})L`). At rest the effective stress grows linearly in the material
coordinate, :math:`\sigma'(X) = \sigma'^* - (1-\phi_{f,0})\gamma' X`, for every law.

A body force is an object with :meth:`BodyForce.drift` and :meth:`BodyForce.weight`; the
methods ask nothing else of it. :class:`SelfWeight` is the one shipped; a problem without
one (``body_force=None``) is the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from poromech import _validate, units

__all__ = ["BodyForce", "SelfWeight"]


@runtime_checkable
class BodyForce(Protocol):
    """What the methods ask of a body force acting on the solid along +x."""

    def drift(self, model, phi):
        """b(phi) [m/s]: the Darcy flux the force drives, w = -(k/mu) d sigma'/dx - b."""
        ...

    def ddrift(self, model, phi):
        """db/dphi [m/s]."""
        ...

    def weight(self, model) -> float:
        """W [Pa]: the force on the whole layer per unit area, carried at the wall."""
        ...

    def per_length(self, model) -> float:
        """dW/dX [Pa/m]: the force per unit length of the material coordinate."""
        ...


@dataclass(frozen=True)
class SelfWeight:
    """The weight of the solid in the fluid, acting along +x (toward the wall).

    Parameters
    ----------
    unit_weight : float or Quantity
        gamma' = (rho_s - rho_f) g [N/m^3 = Pa/m], the buoyant unit weight of the grains
        (not of the mixture); positive when the grains are denser than the fluid, as for
        soils (about 1.6e4 Pa/m for quartz in water).
    """

    unit_weight: float

    def __post_init__(self):
        value = units.to_si("unit_weight", self.unit_weight, "Pa/m")
        object.__setattr__(self, "unit_weight", float(_validate.finite("unit_weight", value)))

    def drift(self, model, phi):
        """b = (k/mu)(1 - phi) gamma'; under linear kinematics k and 1 - phi are frozen at
        phi0 (Eq. 43a), so that b is uniform."""
        phi = np.asarray(phi, dtype=float)
        solid = 1.0 - (phi if model.exact else np.full_like(phi, model.phi0))
        return model.k(phi) * solid * self.unit_weight / model.material.mu

    def ddrift(self, model, phi):
        """db/dphi = (dk/dphi (1 - phi) - k) gamma' / mu; 0 under linear kinematics."""
        phi = np.asarray(phi, dtype=float)
        if not model.exact:
            return np.zeros_like(phi)
        slope = model.dk(phi) * (1.0 - phi) - model.k(phi)
        return slope * self.unit_weight / model.material.mu

    def per_length(self, model) -> float:
        """(1 - phi0) gamma' [Pa/m]."""
        return (1.0 - model.phi0) * self.unit_weight

    def weight(self, model) -> float:
        """W = (1 - phi0) gamma' L [Pa]."""
        return self.per_length(model) * model.material.L

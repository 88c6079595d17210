r"""The geometry of a problem: the extension point for cylinders and spheres.

A geometry supplies what the balance laws need of it: the *metric* of the divergence,
:math:`\nabla\cdot\mathbf{w} = r^{-a}\,\partial_r(r^a w)` with :math:`a` = 0 for the slab,
1 for a cylinder and 2 for a sphere, and the *kinematics*, the principal stretches of the
skeleton from its motion (for the slab, :math:`(J, 1, 1)`, Eq. 28), which the laws turn
into principal stresses (:func:`poromech.laws.principal.principal_stresses`).

Today's problems are all the paper's uniaxial slab, :data:`SLAB`; the methods check
``problem.geometry`` and take that one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from poromech.laws.principal import uniaxial

__all__ = ["SLAB", "Geometry", "Slab"]


@runtime_checkable
class Geometry(Protocol):
    """What a method asks of a geometry."""

    #: a in the divergence r^-a d(r^a w)/dr: 0 slab, 1 cylinder, 2 sphere.
    metric: int

    def stretches(self, J) -> np.ndarray:
        """The principal stretches (3, ...) where the skeleton's volume ratio is J."""
        ...


@dataclass(frozen=True)
class Slab:
    """The paper's slab between a free edge and a wall: uniaxial confined deformation."""

    metric: ClassVar[int] = 0
    name: ClassVar[str] = "slab"

    def stretches(self, J) -> np.ndarray:
        """(J, 1, 1): the skeleton moves along x only (Eq. 28)."""
        return uniaxial(J)


#: The one geometry the methods take today.
SLAB = Slab()

r"""Permeability laws k(phi_f) of the deforming pore space.

The permeability is a function of the true (Eulerian) porosity
:math:`\phi_f` (paper Sec. II.D). Permeabilities are in m^2 (or in units of
:math:`k_0` with the default material).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Permeability(Protocol):
    """What a permeability law must provide to be used anywhere in poromech.

    A law holds only its own shape parameters; the relaxed permeability ``k0``
    [m^2] and porosity ``phi0`` belong to the :class:`~poromech.Material`, which
    every method receives (a law must not carry them: :class:`~poromech.Model`
    refuses such a law). A user-defined law is any object with these two
    methods, elementwise on numpy arrays of porosity ``phi`` in (0, 1):

    ``k(phi, material)``
        Permeability [m^2]; positive for 0 < phi < 1, and equal to
        ``material.k0`` at ``phi = material.phi0``.
    ``dk(phi, material)``
        Its derivative d k / d phi [m^2].
    """

    def k(self, phi, material): ...

    def dk(self, phi, material): ...


@dataclass(frozen=True)
class Constant:
    """Constant permeability, k = k0 of the material (the paper's k0 models).

    The law has no parameters of its own.
    """

    name: ClassVar[str] = "constant"
    label: ClassVar[str] = "constant"

    def k(self, phi, material):
        return np.full_like(np.asarray(phi, dtype=float), material.k0)

    def dk(self, phi, material):
        return np.zeros_like(np.asarray(phi, dtype=float))


@dataclass(frozen=True)
class KozenyCarman:
    r"""Normalized Kozeny-Carman permeability (paper Eq. 12).

    .. math:: k(\phi_f) = k_0\,\frac{(1-\phi_{f,0})^2}{\phi_{f,0}^3}\,
              \frac{\phi_f^3}{(1-\phi_f)^2},

    with the relaxed permeability :math:`k_0` [m^2] and porosity
    :math:`\phi_{f,0}` of the material, so that :math:`k(\phi_{f,0}) = k_0`; it
    vanishes as the porosity vanishes and diverges as it tends to one. The law
    has no parameters of its own.
    """

    name: ClassVar[str] = "kozeny-carman"
    label: ClassVar[str] = "Kozeny-Carman"

    @staticmethod
    def _c(material) -> float:
        phi0 = material.phi0
        return material.k0 * (1.0 - phi0) ** 2 / phi0**3

    def k(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        return self._c(material) * phi**3 / (1.0 - phi) ** 2

    def dk(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        c = self._c(material)
        return c * (3.0 * phi**2 / (1.0 - phi) ** 2 + 2.0 * phi**3 / (1.0 - phi) ** 3)

r"""Permeability laws k(phi_f) of the deforming pore space.

The permeability is a function of the true (Eulerian) porosity
:math:`\phi_f` (paper Sec. II.D). Permeabilities are in m^2 (or in units of
:math:`k_0` with the default material).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from poromech import _validate


@runtime_checkable
class Permeability(Protocol):
    """What a permeability law must provide to be used anywhere in poromech.

    A user-defined law is any object with these two methods, elementwise on
    numpy arrays of porosity ``phi`` in (0, 1):

    ``k(phi)``
        Permeability [m^2]; positive for 0 < phi < 1.
    ``dk(phi)``
        Its derivative d k / d phi [m^2].
    """

    def k(self, phi): ...

    def dk(self, phi): ...


@dataclass(frozen=True)
class Constant:
    """Constant permeability, k = k0 (the paper's k0 models).

    Parameters
    ----------
    k0 : float
        Permeability [m^2].
    """

    k0: float = 1.0

    def __post_init__(self):
        _validate.positive("k0", self.k0)

    def k(self, phi):
        return np.full_like(np.asarray(phi, dtype=float), self.k0)

    def dk(self, phi):
        return np.zeros_like(np.asarray(phi, dtype=float))


@dataclass(frozen=True)
class KozenyCarman:
    r"""Normalized Kozeny-Carman permeability (paper Eq. 12).

    .. math:: k(\phi_f) = k_0\,\frac{(1-\phi_{f,0})^2}{\phi_{f,0}^3}\,
              \frac{\phi_f^3}{(1-\phi_f)^2},

    so that :math:`k(\phi_{f,0}) = k_0`; it vanishes as the porosity vanishes and
    diverges as it tends to one.

    Parameters
    ----------
    k0 : float
        Relaxed permeability [m^2].
    phi0 : float
        Relaxed porosity [-], in (0, 1).
    """

    k0: float = 1.0
    phi0: float = 0.5

    def __post_init__(self):
        _validate.positive("k0", self.k0)
        _validate.in_open_interval("phi0", self.phi0, 0.0, 1.0)

    @property
    def _c(self) -> float:
        return self.k0 * (1.0 - self.phi0) ** 2 / self.phi0**3

    def k(self, phi):
        phi = np.asarray(phi, dtype=float)
        return self._c * phi**3 / (1.0 - phi) ** 2

    def dk(self, phi):
        phi = np.asarray(phi, dtype=float)
        return self._c * (3.0 * phi**2 / (1.0 - phi) ** 2 + 2.0 * phi**3 / (1.0 - phi) ** 3)

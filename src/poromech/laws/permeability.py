r"""Permeability laws k(phi_f) of the deforming pore space.

The permeability is a function of the true (Eulerian) porosity
:math:`\phi_f` (paper Sec. II.D). Permeabilities are in m^2 (or in units of
:math:`k_0` with the default material).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from poromech.laws._parameters import shape_parameter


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
        solid = 1.0 - phi
        return self._c(material) * (phi * phi * phi) / (solid * solid)

    def dk(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        c = self._c(material)
        return c * (3.0 * phi**2 / (1.0 - phi) ** 2 + 2.0 * phi**3 / (1.0 - phi) ** 3)


def _stretch(phi, material):
    """J = (1 - phi0)/(1 - phi) (Eq. 27): the volume ratio at porosity phi."""
    return (1.0 - material.phi0) / (1.0 - phi)


@dataclass(frozen=True)
class Exponential:
    r"""Exponential strain-dependent permeability (Lai & Mow 1980).

    .. math:: k = k_0\,e^{m_k\varepsilon}, \qquad
              \varepsilon = J - 1 = \frac{\phi_f - \phi_{f,0}}{1 - \phi_f},

    with the dilatation :math:`\varepsilon` of the solid matrix, here the volumetric
    strain :math:`J - 1` of uniaxial confined deformation (Eq. 27), and the relaxed
    permeability :math:`k_0` [m^2] and porosity :math:`\phi_{f,0}` of the material, so
    that :math:`k(\phi_{f,0}) = k_0`. Its derivative is

    .. math:: \frac{\mathrm{d}k}{\mathrm{d}\phi_f} = m_k\,k\,\frac{1-\phi_{f,0}}{(1-\phi_f)^2}.

    The permeability stays positive as the pores close, :math:`k(0) = k_0 e^{-m_k\phi_{f,0}}`,
    so it does not by itself keep a flow from closing them.

    Parameters
    ----------
    m_k : float
        The strain-dependence coefficient :math:`M` of Lai & Mow [-], >= 0 (named
        ``m_k`` apart from the material's modulus ``M``). The default, 1.5, is an
        illustrative value (that of the FEBio user manual's example), not a fit to a
        material: fit it or give it.

    Raises
    ------
    ValueError
        For an ``m_k`` that is not a finite number >= 0.

    References
    ----------
    Lai & Mow (1980), "Drag-induced compression of articular cartilage during a
    permeation experiment", Biorheology 17(1-2), 111-123.
    """

    m_k: float = 1.5

    name: ClassVar[str] = "exponential"
    label: ClassVar[str] = "exponential (Lai-Mow)"

    def __post_init__(self):
        shape_parameter(self, "m_k", "strain-dependence coefficient")

    def k(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        return material.k0 * np.exp(self.m_k * (phi - material.phi0) / (1.0 - phi))

    def dk(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        return self.m_k * self.k(phi, material) * (1.0 - material.phi0) / (1.0 - phi) ** 2


@dataclass(frozen=True)
class HolmesMowPermeability:
    r"""Holmes-Mow strain-dependent permeability (Holmes & Mow 1990).

    .. math:: k = k_0\left(\frac{J-\phi_{s,0}}{1-\phi_{s,0}}\right)^{\kappa}
              e^{m_k(J^2-1)/2}
              = k_0\left(\frac{J\phi_f}{\phi_{f,0}}\right)^{\kappa} e^{m_k(J^2-1)/2},

    with the relaxed solid fraction :math:`\phi_{s,0} = 1-\phi_{f,0}`, the volume ratio
    :math:`J = (1-\phi_{f,0})/(1-\phi_f)` (Eq. 27; then
    :math:`(J-\phi_{s,0})/(1-\phi_{s,0}) = J\phi_f/\phi_{f,0}`, the pore volume over its
    relaxed value), and the relaxed permeability :math:`k_0` [m^2] and porosity
    :math:`\phi_{f,0}` of the material, so that :math:`k(\phi_{f,0}) = k_0`. Its derivative is

    .. math:: \frac{\mathrm{d}k}{\mathrm{d}\phi_f} = k\left[\frac{\kappa}{\phi_f(1-\phi_f)}
              + \frac{m_k J^2}{1-\phi_f}\right].

    For :math:`\kappa > 0` the permeability vanishes as the pores close, like the
    Kozeny-Carman law (Eq. 12); :math:`\kappa = m_k = 0` gives a constant permeability.

    Parameters
    ----------
    kappa : float
        The power-law exponent :math:`\kappa` [-], >= 0. Default 2.
    m_k : float
        The exponential strain-dependence coefficient :math:`M` of Holmes & Mow [-],
        >= 0 (named ``m_k`` apart from the material's modulus ``M``). Default 1.5.
        Both defaults are illustrative values (those of the FEBio user manual's
        example), not a fit to a material: fit them or give them.

    Raises
    ------
    ValueError
        For a ``kappa`` or an ``m_k`` that is not a finite number >= 0.

    References
    ----------
    Holmes & Mow (1990), "The nonlinear characteristics of soft gels and hydrated
    connective tissues in ultrafiltration", J. Biomech. 23(11), 1145-1156.
    """

    kappa: float = 2.0
    m_k: float = 1.5

    name: ClassVar[str] = "holmes-mow"
    label: ClassVar[str] = "Holmes-Mow"

    def __post_init__(self):
        shape_parameter(self, "kappa", "power-law exponent")
        shape_parameter(self, "m_k", "exponential strain-dependence coefficient")

    def _exponential(self, J):
        return np.exp(0.5 * self.m_k * (J * J - 1.0))

    def k(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        J = _stretch(phi, material)
        return material.k0 * (J * phi / material.phi0) ** self.kappa * self._exponential(J)

    def dk(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        J = _stretch(phi, material)
        ratio = J / material.phi0
        # k [m_k J^2 + kappa/phi]/(1 - phi), with k kappa/phi written without dividing by phi,
        # so that it is finite (zero) at phi = 0 for kappa >= 1 and absent for kappa = 0.
        out = self.m_k * J * J * (ratio * phi) ** self.kappa
        if self.kappa != 0.0:
            out = out + self.kappa * ratio**self.kappa * phi ** (self.kappa - 1.0)
        return material.k0 * self._exponential(J) * out / (1.0 - phi)

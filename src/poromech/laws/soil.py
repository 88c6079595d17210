r"""The void-ratio laws of geotechnics, as poromech's elasticity and permeability laws.

Soils are described by their void ratio :math:`e = \phi_f/(1-\phi_f)` against the
effective stress :math:`\sigma'_c = -\sigma'_{xx}` (compression positive, as geotechnics
writes it) and their hydraulic conductivity against e. In uniaxial confined deformation
the void ratio follows the volume ratio of Eq. 27,

.. math:: 1 + e = (1 + e_0)\,J, \qquad \frac{e}{e_0} = \frac{J - 1 + \phi_{f,0}}{\phi_{f,0}},

so a compression curve :math:`e(\sigma'_c)` is an elasticity law. poromech's laws vanish
at the relaxed state J = 1; for a soil that is the state the layer starts from, under
the effective stress :math:`\sigma'_0` (a surcharge). The laws here are the increments
from it, :math:`\sigma'_{xx}(J) = -[\sigma'_c(e(J)) - \sigma'_0]`, which is exact for a
uniform initial state: only the stress's changes and its slope enter Eqs. 30-31. Written
so, a law's only own parameter is dimensionless; the material's ``M`` is the tangent
constrained modulus at the initial state and its ``phi0`` the initial porosity
(:func:`poromech.soil_model` makes both from a soil's curves in geotechnical units).

- :class:`LogVoidRatio`: the normal compression line
  :math:`e = e_0 - C_c\log_{10}(\sigma'_c/\sigma'_0)`;
- :class:`PowerVoidRatio`: :math:`e = A(\sigma'_c + Z)^B` (tailings, soft clays);
- :class:`LogPermeability`: :math:`k = k_0\,10^{(e - e_0)/C_k}`;
- :class:`PowerPermeability`: :math:`k = k_0\,(e/e_0)^D` (from :math:`K = C e^D`).

- :class:`RecompressionVoidRatio`: the normal compression line with a recompression line
  below the past maximum stress, for a path that is monotone at every point from a
  uniform state (a loading, or an unloading, from rest): the law of each stage of an
  oedometer test held to its end (:func:`poromech.analysis.oedometer.run_oedometer`).

A law is a function of the present J alone: a path that reverses at a point (an
unloading before the layer has come to rest) is not followed along its recompression
line there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from poromech._validate import distinct
from poromech.laws._parameters import shape_parameter

__all__ = [
    "LogPermeability",
    "LogVoidRatio",
    "PowerPermeability",
    "PowerVoidRatio",
    "RecompressionVoidRatio",
]

LN10 = math.log(10.0)


def _tension_error(law, s, limit: float) -> ValueError:
    bad, top = distinct(float(np.max(s)), limit)
    return ValueError(
        f"effective stress {bad} is at or beyond the largest tensile stress of the "
        f"{law.label} law, {top} (where the soil's effective stress vanishes; valid range: "
        f"stress < {top})"
    )


@dataclass(frozen=True)
class LogVoidRatio:
    r"""The normal compression line, :math:`e = e_0 - C_c \log_{10}(\sigma'_c/\sigma'_0)`.

    With :math:`\beta = \ln 10\,(1 + e_0)/C_c = \ln 10/[(1-\phi_{f,0})\,C_c]` and the
    constrained modulus of the initial state
    :math:`\mathcal{M} = \ln 10\,(1 + e_0)\,\sigma'_0/C_c = \beta\sigma'_0`,

    .. math:: \sigma'_{xx} = \frac{\mathcal{M}}{\beta}\left(1 - e^{-\beta(J-1)}\right),
              \qquad \frac{\mathrm{d}\sigma'_{xx}}{\mathrm{d}J} = \mathcal{M}\,e^{-\beta(J-1)},

    and the lateral stress :math:`(\Lambda/\mathcal{M})\,\sigma'_{xx}`. In tension the
    stress tends to :math:`\mathcal{M}/\beta = \sigma'_0` (the soil's effective stress
    vanishing) as :math:`J \to \infty`; in compression it grows without limit, and the
    pores close (e = 0) at :math:`J = 1 - \phi_{f,0}` under a finite stress.

    Parameters
    ----------
    Cc : float
        The compression index :math:`C_c` [-], > 0. The default, 0.5, is an illustrative
        value (a soft clay's), not a fit: give it.
    """

    Cc: float = 0.5

    name: ClassVar[str] = "log-void-ratio"
    label: ClassVar[str] = "log void ratio"

    def __post_init__(self):
        shape_parameter(self, "Cc", "compression index", minimum=1e-12)

    def beta(self, material) -> float:
        """beta = ln 10 (1 + e0)/Cc [-]."""
        return LN10 / ((1.0 - material.phi0) * self.Cc)

    def max_stress(self, material) -> float:
        """The tensile stress approached as J -> inf, M/beta (the initial stress) [Pa]."""
        return material.M / self.beta(material)

    def stress(self, J, material):
        b = self.beta(material)
        return -(material.M / b) * np.expm1(-b * (np.asarray(J, dtype=float) - 1.0))

    def lateral_stress(self, J, material):
        return (material.Lambda / material.M) * self.stress(J, material)

    def dstress(self, J, material):
        b = self.beta(material)
        return material.M * np.exp(-b * (np.asarray(J, dtype=float) - 1.0))

    def J_of_stress(self, s, material):
        """Inverse of :meth:`stress`: J = 1 - ln(1 - beta s/M)/beta, for s < M/beta."""
        s = np.asarray(s, dtype=float)
        b, top = self.beta(material), self.max_stress(material)
        if np.any(s >= top):
            raise _tension_error(self, s, top)
        out = 1.0 - np.log1p(-b * s / material.M) / b
        return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class RecompressionVoidRatio:
    r"""The normal compression line with a recompression line below the past maximum stress.

    From a uniform state at :math:`\sigma'_0` whose past maximum is
    :math:`\sigma'_p = r\,\sigma'_0` (``ratio`` r >= 1), with
    :math:`\beta_c = \ln 10/[(1-\phi_{f,0})C_c]` and :math:`\beta_r = \ln 10/[(1-\phi_{f,0})C_r]`,
    the compressive stress is

    .. math:: \sigma'_c = \sigma'_0\,e^{\beta_r(1 - J)} \quad (J \ge J_p), \qquad
              \sigma'_c = \sigma'_p\,e^{\beta_c(J_p - J)} \quad (J < J_p),

    :math:`J_p = 1 - \ln r/\beta_r`, where the recompression line meets the normal
    compression line, and :math:`\sigma'_{xx} = \sigma'_0 - \sigma'_c`. The material's M is
    the tangent modulus of loading at the start: :math:`\beta_r\sigma'_0` on the
    recompression line (r > 1), :math:`\beta_c\sigma'_0` on the normal compression line
    (r = 1, where unloading, J > 1, follows the recompression line). The stress's slope
    jumps where the lines meet. Lateral stress as :class:`LogVoidRatio`'s.

    Parameters
    ----------
    Cc, Cr : float
        The compression and recompression indices [-], 0 < Cr <= Cc (defaults 0.5 and
        0.05, illustrative: give them).
    ratio : float
        The past maximum stress over the present one [-], >= 1 (default 2, illustrative).
    """

    Cc: float = 0.5
    Cr: float = 0.05
    ratio: float = 2.0

    name: ClassVar[str] = "recompression-void-ratio"
    label: ClassVar[str] = "log void ratio with recompression"
    ranges: ClassVar[dict] = {"ratio": (1.0, math.inf)}

    def __post_init__(self):
        shape_parameter(self, "Cc", "compression index", minimum=1e-12)
        shape_parameter(self, "Cr", "recompression index", minimum=1e-12)
        shape_parameter(self, "ratio", "overconsolidation ratio", minimum=1.0)
        if self.Cr > self.Cc:
            raise ValueError(
                f"RecompressionVoidRatio: the recompression index Cr = {self.Cr!r} exceeds the "
                f"compression index Cc = {self.Cc!r} (valid range: 0 < Cr <= Cc)"
            )

    def _betas(self, material) -> tuple[float, float]:
        solid = 1.0 - material.phi0
        return LN10 / (solid * self.Cc), LN10 / (solid * self.Cr)

    def max_stress(self, material) -> float:
        """The tensile stress approached as J -> inf: the initial stress [Pa]."""
        b_c, b_r = self._betas(material)
        return material.M / (b_r if self.ratio > 1.0 else b_c)

    def _compressive(self, J, material):
        """(sigma'_c, its slope -d sigma'_c/dJ) at J."""
        J = np.asarray(J, dtype=float)
        b_c, b_r = self._betas(material)
        s0 = self.max_stress(material)
        J_p = 1.0 - math.log(self.ratio) / b_r
        with np.errstate(over="ignore"):
            recompression = s0 * np.exp(b_r * (1.0 - J))
            virgin = s0 * self.ratio * np.exp(b_c * (J_p - J))
        on = J > J_p  # (at J = 1 on the loading branch: the start's slope is M)
        return np.where(on, recompression, virgin), np.where(on, b_r * recompression, b_c * virgin)

    def stress(self, J, material):
        return self.max_stress(material) - self._compressive(J, material)[0]

    def lateral_stress(self, J, material):
        return (material.Lambda / material.M) * self.stress(J, material)

    def dstress(self, J, material):
        return self._compressive(J, material)[1]

    def J_of_stress(self, s, material):
        """Inverse of :meth:`stress`, branch by branch, for s below the initial stress."""
        s = np.asarray(s, dtype=float)
        s0 = self.max_stress(material)
        if np.any(s >= s0):
            raise _tension_error(self, s, s0)
        b_c, b_r = self._betas(material)
        J_p = 1.0 - math.log(self.ratio) / b_r
        c = s0 - s
        with np.errstate(divide="ignore"):
            out = np.where(
                c <= s0 * self.ratio,
                1.0 - np.log(c / s0) / b_r,
                J_p - np.log(c / (s0 * self.ratio)) / b_c,
            )
        return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class PowerVoidRatio:
    r"""A power-law compression curve, :math:`e = A(\sigma'_c + Z)^B` with B < 0.

    From the initial state, :math:`e/e_0 = [(\sigma'_c+Z)/(\sigma'_0+Z)]^B`, the constrained
    modulus :math:`\mathcal{M} = -(1+e_0)(\sigma'_0+Z)/(B e_0)`, and with
    :math:`r = e/e_0 = (J - 1 + \phi_{f,0})/\phi_{f,0}`

    .. math:: \sigma'_{xx} = -\mathcal{M} B \phi_{f,0}\left(1 - r^{1/B}\right), \qquad
              \frac{\mathrm{d}\sigma'_{xx}}{\mathrm{d}J} = \mathcal{M}\,r^{1/B - 1};

    A and Z enter through the material's M alone. The stress tends to
    :math:`-\mathcal{M}B\phi_{f,0} = \sigma'_0 + Z` in tension, and without limit in
    compression: the pores never close at a finite stress. Lateral stress as
    :class:`LogVoidRatio`'s.

    Parameters
    ----------
    B : float
        The exponent [-], < 0. The default, -0.2, is illustrative, not a fit: give it.
    """

    B: float = -0.2

    name: ClassVar[str] = "power-void-ratio"
    label: ClassVar[str] = "power-law void ratio"
    #: The range of the shape parameter, for fits (the shipped laws' others are >= 0).
    ranges: ClassVar[dict] = {"B": (-math.inf, 0.0)}

    def __post_init__(self):
        value = self.B
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
            raise ValueError(
                f"PowerVoidRatio: the exponent B [-] must be a real number, got {value!r} "
                "(valid range: B < 0)"
            )
        if not (math.isfinite(value) and value < 0):
            raise ValueError(
                f"PowerVoidRatio: the exponent B [-] is {value!r}, out of range (valid range: "
                "B < 0, the void ratio falling as the stress grows)"
            )
        object.__setattr__(self, "B", float(value))

    def max_stress(self, material) -> float:
        """The tensile stress approached as J -> inf, -M B phi0 [Pa]."""
        return -material.M * self.B * material.phi0

    @staticmethod
    def _ratio(J, material):
        phi0 = material.phi0
        return (np.asarray(J, dtype=float) - (1.0 - phi0)) / phi0  # (0 at the closed pores)

    def stress(self, J, material):
        r = self._ratio(J, material)
        return self.max_stress(material) * (1.0 - r ** (1.0 / self.B))

    def lateral_stress(self, J, material):
        return (material.Lambda / material.M) * self.stress(J, material)

    def dstress(self, J, material):
        r = self._ratio(J, material)
        return material.M * r ** (1.0 / self.B - 1.0)

    def J_of_stress(self, s, material):
        """Inverse of :meth:`stress`: r = (1 - s/s_max)^B, J = 1 - phi0 + phi0 r."""
        s = np.asarray(s, dtype=float)
        top = self.max_stress(material)
        if np.any(s >= top):
            raise _tension_error(self, s, top)
        phi0 = material.phi0
        out = 1.0 - phi0 + phi0 * (1.0 - s / top) ** self.B
        return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class LogPermeability:
    r"""The log-linear conductivity of geotechnics, :math:`k = k_0\,10^{(e - e_0)/C_k}`.

    With :math:`e = \phi_f/(1-\phi_f)`:
    :math:`\mathrm{d}k/\mathrm{d}\phi_f = k\,\ln 10/[C_k (1-\phi_f)^2]`. The permeability
    stays positive as the pores close.

    Parameters
    ----------
    Ck : float
        The conductivity index :math:`C_k` [-] (the change of e per decade of k), > 0. The
        default, 0.5, is illustrative, not a fit: give it.
    """

    Ck: float = 0.5

    name: ClassVar[str] = "log-conductivity"
    label: ClassVar[str] = "log conductivity"

    def __post_init__(self):
        shape_parameter(self, "Ck", "conductivity index", minimum=1e-12)

    def k(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        phi0 = material.phi0
        e_minus_e0 = (phi - phi0) / ((1.0 - phi) * (1.0 - phi0))
        return material.k0 * np.exp(LN10 * e_minus_e0 / self.Ck)

    def dk(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        return self.k(phi, material) * LN10 / (self.Ck * (1.0 - phi) ** 2)


@dataclass(frozen=True)
class PowerPermeability:
    r"""A power-law conductivity :math:`K = C e^D`, as :math:`k = k_0\,(e/e_0)^D`.

    :math:`\mathrm{d}k/\mathrm{d}\phi_f = k\,D/[\phi_f(1-\phi_f)]`; for D > 0 the
    permeability vanishes as the pores close.

    Parameters
    ----------
    D : float
        The exponent [-], >= 0. The default, 4, is illustrative, not a fit: give it.
    """

    D: float = 4.0

    name: ClassVar[str] = "power-conductivity"
    label: ClassVar[str] = "power-law conductivity"

    def __post_init__(self):
        shape_parameter(self, "D", "exponent")

    def k(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        phi0 = material.phi0
        ratio = phi * (1.0 - phi0) / ((1.0 - phi) * phi0)  # e / e0
        return material.k0 * ratio**self.D

    def dk(self, phi, material):
        phi = np.asarray(phi, dtype=float)
        phi0 = material.phi0
        # k D / (phi (1 - phi)), written without dividing by phi (finite at phi = 0, D >= 1)
        base = (1.0 - phi0) / ((1.0 - phi) * phi0)
        out = self.D * base * (phi * base) ** (self.D - 1.0) if self.D else 0.0 * phi
        return material.k0 * out / (1.0 - phi)

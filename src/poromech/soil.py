r"""Soils in geotechnical terms: compression and conductivity curves, and the model they make.

Geotechnics describes a soil by its void ratio e against the effective stress
:math:`\sigma'` (compression positive here, as geotechnics writes it; everywhere else
poromech keeps the paper's sign, compression negative) and its hydraulic conductivity K
[m/s] against e:

- :class:`LogCompression`: the normal compression line,
  :math:`e = e_\mathrm{ref} - C_c\log_{10}(\sigma'/\sigma'_\mathrm{ref})`;
- :class:`PowerCompression`: :math:`e = A(\sigma' + Z)^B`;
- :class:`LogConductivity`: :math:`K = K_\mathrm{ref}\,10^{(e - e_\mathrm{ref})/C_k}`;
- :class:`PowerConductivity`: :math:`K = C e^D`.

:func:`soil_model` makes the poromech :class:`~poromech.Model` of a layer of such a soil,
of a given height, in equilibrium under a uniform initial effective stress
:math:`\sigma'_0`: the material's porosity is that of :math:`e_0 = e(\sigma'_0)`, its M the
tangent constrained modulus there, its k0 the permeability of :math:`K(e_0)`, with
:math:`k = K\mu/\gamma_w` (the fluid's unit weight and viscosity), and its laws the
curves' increments from that state (:mod:`poromech.laws.soil`). A surcharge from
:math:`\sigma'_0` to :math:`\sigma'_1` is then a :class:`~poromech.Consolidation` of load
:math:`\sigma'_0 - \sigma'_1` (:class:`~poromech.Surcharge`), and its settlement
``Solution.settlement``. Gibson's finite-strain consolidation (Gibson, England & Hussey
1967) is this problem: the exact kinematics of Eqs. 30-31 with Darcy's law relative to
the solid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from poromech import _validate, units
from poromech.laws.soil import (
    LogPermeability,
    LogVoidRatio,
    PowerPermeability,
    PowerVoidRatio,
    RecompressionVoidRatio,
)
from poromech.material import Material
from poromech.models import Model
from poromech.problems.body_force import SelfWeight
from poromech.problems.rest import at_rest

__all__ = [
    "WATER_UNIT_WEIGHT",
    "WATER_VISCOSITY",
    "LogCompression",
    "LogConductivity",
    "PowerCompression",
    "PowerConductivity",
    "checked_specific_gravity",
    "permeability_of_conductivity",
    "self_weight",
    "soil_model",
]

#: The unit weight of water geotechnics takes, 9.81 kN/m^3 [Pa/m].
WATER_UNIT_WEIGHT = 9.81e3
#: The viscosity of water near 20 C [Pa s]; with the unit weight, it turns a hydraulic
#: conductivity into a permeability (only their ratio enters a consolidation).
WATER_VISCOSITY = 1.0e-3


def _positive(name: str, value, unit: str) -> float:
    return _validate.positive(name, units.to_si(name, value, unit))


def _stresses(stress) -> np.ndarray:
    s = np.asarray(units.to_si("stress", stress, "Pa"), dtype=float)
    if not np.all(np.isfinite(s) & (s > 0)):
        bad = s[~(np.isfinite(s) & (s > 0))].flat[0]
        raise ValueError(
            f"stress must be a positive effective stress (compression positive, as in "
            f"geotechnics) [Pa], got {bad!r}"
        )
    return s


def _checked_void_ratio(curve, stress, e) -> np.ndarray:
    if np.any(e <= 0):
        bad = float(np.asarray(stress).flat[int(np.argmin(e))])
        raise ValueError(
            f"{type(curve).__name__} gives a void ratio {float(np.min(e)):.6g} <= 0 at the "
            f"stress {bad:.6g} Pa: the curve holds only where e > 0 (valid range: stress < "
            f"{curve.closing_stress():.6g} Pa)"
        )
    return e


def _out(x):
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x


@dataclass(frozen=True)
class LogCompression:
    r"""The normal compression line,
    :math:`e = e_\mathrm{ref} - C_c\log_{10}(\sigma'/\sigma'_\mathrm{ref})`, and, with ``Cr``,
    the recompression line below the past maximum stress :math:`\sigma'_p`,
    :math:`e = e_n(\sigma'_p) + C_r\log_{10}(\sigma'_p/\sigma')`.

    Parameters
    ----------
    Cc : float
        The compression index [-], > 0.
    e_ref : float
        The void ratio at the reference stress [-], > 0.
    sigma_ref : float or Quantity
        The reference effective stress [Pa], > 0 (compression positive).
    Cr : float, optional
        The recompression (swelling) index [-], 0 < Cr <= Cc: unloading and reloading
        below the past maximum follow its line. None: the normal compression line both ways.
    preconsolidation : float or Quantity, optional
        The past maximum effective stress sigma'_p [Pa], > 0 (needs ``Cr``): below it the
        soil is on its recompression line. None: normally consolidated (the past maximum is
        the present stress).
    """

    Cc: float
    e_ref: float
    sigma_ref: float
    Cr: float | None = None
    preconsolidation: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "Cc", _positive("Cc", self.Cc, ""))
        object.__setattr__(self, "e_ref", _positive("e_ref", self.e_ref, ""))
        object.__setattr__(self, "sigma_ref", _positive("sigma_ref", self.sigma_ref, "Pa"))
        if self.Cr is not None:
            Cr = _positive("Cr", self.Cr, "")
            if Cr > self.Cc:
                raise ValueError(
                    f"Cr = {Cr!r} exceeds Cc = {self.Cc!r}: the recompression line is flatter "
                    "than the normal compression line (valid range: 0 < Cr <= Cc)"
                )
            object.__setattr__(self, "Cr", Cr)
        if self.preconsolidation is not None:
            if self.Cr is None:
                raise ValueError(
                    "preconsolidation needs Cr, the recompression index of the line below it"
                )
            p = _positive("preconsolidation", self.preconsolidation, "Pa")
            if p >= self.closing_stress():
                raise ValueError(
                    f"preconsolidation = {p:g} Pa is past the normal compression line's end, "
                    f"where e = 0 (valid range: preconsolidation < {self.closing_stress():g} Pa)"
                )
            object.__setattr__(self, "preconsolidation", p)

    def _virgin(self, s):
        return self.e_ref - self.Cc * np.log10(s / self.sigma_ref)

    def _past(self, s) -> np.ndarray:
        """The past maximum stress at each stress s (s itself above it)."""
        p = self.preconsolidation
        return s if p is None else np.maximum(s, p)

    def closing_stress(self) -> float:
        """The stress at which the line reaches e = 0 [Pa]."""
        return self.sigma_ref * 10.0 ** (self.e_ref / self.Cc)

    def void_ratio(self, stress):
        """e at the effective stress(es) [Pa]: on the recompression line below the
        preconsolidation stress, on the normal compression line above it."""
        s = _stresses(stress)
        past = self._past(s)
        e = self._virgin(past)
        if self.Cr is not None:
            e = e + self.Cr * np.log10(past / s)
        return _out(_checked_void_ratio(self, s, e))

    def stress(self, e):
        """The effective stress [Pa] at the void ratio(s) e."""
        return _out(self.sigma_ref * 10.0 ** ((self.e_ref - np.asarray(e, dtype=float)) / self.Cc))

    def modulus(self, stress):
        """The tangent constrained modulus of loading, d sigma'/d(-strain) =
        ln 10 (1 + e) sigma'/C [Pa], C the index of the line loading follows (Cr below the
        preconsolidation stress, Cc on the normal compression line)."""
        s = _stresses(stress)
        below = self._past(s) > s
        index = np.where(below, self.Cr if self.Cr is not None else self.Cc, self.Cc)
        return _out(math.log(10.0) * (1.0 + np.asarray(self.void_ratio(s))) * s / index)

    def law(self, stress=None):
        """The elasticity law of the increments from the state at ``stress`` [Pa]:
        :class:`~poromech.laws.soil.LogVoidRatio` without ``Cr``, else
        :class:`~poromech.laws.soil.RecompressionVoidRatio` (its ratio the past maximum
        over the stress)."""
        if self.Cr is None:
            return LogVoidRatio(Cc=self.Cc)
        if stress is None:
            raise ValueError("the law of a soil with Cr is that of a state: give its stress")
        s = float(_stresses(stress))
        return RecompressionVoidRatio(Cc=self.Cc, Cr=self.Cr, ratio=float(self._past(s)) / s)


@dataclass(frozen=True)
class PowerCompression:
    r"""A power-law compression curve :math:`e = A(\sigma' + Z)^B`, B < 0.

    Parameters
    ----------
    A : float
        The coefficient, in SI units (the void ratio at :math:`\sigma' + Z` = 1 Pa), > 0.
    B : float
        The exponent [-], < 0.
    Z : float or Quantity, optional
        The stress offset [Pa], >= 0 (default 0), which keeps e finite at zero stress.
    """

    A: float
    B: float
    Z: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "A", _positive("A", self.A, ""))
        PowerVoidRatio(B=self.B)  # (its check: a real B < 0)
        object.__setattr__(self, "B", float(self.B))
        Z = float(_validate.finite("Z", units.to_si("Z", self.Z, "Pa")))
        if Z < 0:
            raise ValueError(f"Z must be a stress offset >= 0 [Pa], got {self.Z!r}")
        object.__setattr__(self, "Z", Z)

    def void_ratio(self, stress):
        s = _stresses(stress)
        return _out(self.A * (s + self.Z) ** self.B)

    def stress(self, e):
        return _out((np.asarray(e, dtype=float) / self.A) ** (1.0 / self.B) - self.Z)

    def modulus(self, stress):
        """The tangent constrained modulus -(1 + e)(sigma' + Z)/(B e) [Pa]."""
        s = _stresses(stress)
        e = np.asarray(self.void_ratio(s))
        return _out(-(1.0 + e) * (s + self.Z) / (self.B * e))

    def law(self) -> PowerVoidRatio:
        return PowerVoidRatio(B=self.B)


@dataclass(frozen=True)
class LogConductivity:
    r"""The log-linear conductivity :math:`K = K_\mathrm{ref}\,10^{(e - e_\mathrm{ref})/C_k}`.

    Parameters
    ----------
    K_ref : float or Quantity
        The hydraulic conductivity at the reference void ratio [m/s], > 0.
    e_ref : float
        The reference void ratio [-], > 0.
    Ck : float
        The conductivity index [-], > 0.
    """

    K_ref: float
    e_ref: float
    Ck: float

    def __post_init__(self):
        object.__setattr__(self, "K_ref", _positive("K_ref", self.K_ref, "m/s"))
        object.__setattr__(self, "e_ref", _positive("e_ref", self.e_ref, ""))
        object.__setattr__(self, "Ck", _positive("Ck", self.Ck, ""))

    def conductivity(self, e):
        """K [m/s] at the void ratio(s) e."""
        return _out(self.K_ref * 10.0 ** ((np.asarray(e, dtype=float) - self.e_ref) / self.Ck))

    def law(self) -> LogPermeability:
        return LogPermeability(Ck=self.Ck)


@dataclass(frozen=True)
class PowerConductivity:
    r"""A power-law conductivity :math:`K = C e^D`.

    Parameters
    ----------
    C : float or Quantity
        The conductivity at e = 1 [m/s], > 0.
    D : float
        The exponent [-], >= 0.
    """

    C: float
    D: float

    def __post_init__(self):
        object.__setattr__(self, "C", _positive("C", self.C, "m/s"))
        object.__setattr__(self, "D", PowerPermeability(D=self.D).D)

    def conductivity(self, e):
        return _out(self.C * np.asarray(e, dtype=float) ** self.D)

    def law(self) -> PowerPermeability:
        return PowerPermeability(D=self.D)


def permeability_of_conductivity(
    K, unit_weight_water=WATER_UNIT_WEIGHT, viscosity=WATER_VISCOSITY
) -> float:
    """The permeability k = K mu / gamma_w [m^2] of a hydraulic conductivity K [m/s]."""
    K = _positive("K", K, "m/s")
    gamma = _positive("unit_weight_water", unit_weight_water, "Pa/m")
    mu = _positive("viscosity", viscosity, "Pa*s")
    return K * mu / gamma


def soil_model(
    compression,
    conductivity,
    stress,
    height,
    *,
    unit_weight_water=WATER_UNIT_WEIGHT,
    viscosity=WATER_VISCOSITY,
    specific_gravity: float | None = None,
    poisson: float | None = None,
    area=None,
) -> Model:
    """The model of a layer of soil in equilibrium under a uniform effective stress.

    Parameters
    ----------
    compression : LogCompression or PowerCompression
    conductivity : LogConductivity or PowerConductivity
    stress : float or Quantity
        The initial effective stress sigma'_0 [Pa], > 0, compression positive (as in
        geotechnics): the surcharge the layer is in equilibrium under.
    height : float or Quantity
        The layer's height at that state [m] (the material's L); with a
        ``specific_gravity``, its height at rest under its own weight and ``stress`` at
        its top.
    unit_weight_water, viscosity : float or Quantity, optional
        The pore fluid's unit weight [Pa/m] (default 9.81 kN/m^3) and viscosity [Pa s]
        (default 1e-3), which turn the conductivity into a permeability.
    specific_gravity : float, optional
        G_s of the solids, >= 1, for a layer under its own weight: the material is then the
        top's state (e0 = e(stress)) over the length L that holds the layer's solids,
        L = (1 + e0) times their height, found so that the layer at rest under its weight
        (:func:`poromech.problems.rest.at_rest`) is ``height`` high. Give the same to
        :class:`~poromech.Surcharge`.
    poisson, area : optional
        As :class:`~poromech.Material` (the lateral stress; an area for forces).

    Returns
    -------
    Model
        Exact kinematics; the material's phi0 = e0/(1 + e0), M the tangent constrained
        modulus at sigma'_0, k0 = K(e0) mu / gamma_w; the laws of the curves' increments.

    Raises
    ------
    ValueError
        For a stress at which the compression curve gives e <= 0, and for bad values of
        the others, naming the parameter.
    """
    if not isinstance(compression, LogCompression | PowerCompression):
        raise ValueError(
            f"compression must be a pm.LogCompression or pm.PowerCompression, got {compression!r}"
        )
    if not isinstance(conductivity, LogConductivity | PowerConductivity):
        raise ValueError(
            "conductivity must be a pm.LogConductivity or pm.PowerConductivity, got "
            f"{conductivity!r}"
        )
    s0 = _stresses(stress)
    if s0.ndim:
        raise ValueError(f"stress must be one effective stress [Pa], got {stress!r}")
    s0 = float(s0)
    e0 = float(compression.void_ratio(s0))
    mu = _positive("viscosity", viscosity, "Pa*s")
    k0 = permeability_of_conductivity(conductivity.conductivity(e0), unit_weight_water, mu)
    H = _positive("height", height, "m")
    gamma_w = _positive("unit_weight_water", unit_weight_water, "Pa/m")

    def make(L: float) -> Model:
        material = Material(
            phi0=e0 / (1.0 + e0),
            M=float(compression.modulus(s0)),
            k0=k0,
            mu=mu,
            L=L,
            poisson=poisson,
            area=area,
        )
        elasticity = (
            compression.law(s0) if isinstance(compression, LogCompression) else compression.law()
        )
        return Model(material, elasticity, conductivity.law(), "exact", name="soil")

    weight = self_weight(specific_gravity, gamma_w)
    return make(H if weight is None else _length_at_rest(make, H, weight))


def checked_specific_gravity(value) -> float | None:
    """G_s as a float >= 1 (solids no lighter than the water), or None; a ValueError
    naming it otherwise."""
    if value is None:
        return None
    gs = float(_validate.finite("specific_gravity", value))
    if gs < 1.0:
        raise ValueError(
            f"specific_gravity must be >= 1 (solids no lighter than the water), got {value!r}"
        )
    return gs


def self_weight(specific_gravity, unit_weight_water: float) -> SelfWeight | None:
    """The buoyant weight of the grains, (G_s - 1) gamma_w, as a body force; None for no
    G_s or G_s = 1 (no weight)."""
    gs = checked_specific_gravity(specific_gravity)
    if gs is None or gs == 1.0:
        return None
    return SelfWeight((gs - 1.0) * unit_weight_water)


def _length_at_rest(make, height: float, weight) -> float:
    """The material's L whose layer at rest under ``weight`` is ``height`` high."""
    from scipy.optimize import brentq

    def excess(L: float) -> float:
        model = make(L)
        return (L - at_rest(model, weight).delta) - height

    lo = hi = height
    while excess(hi) < 0:  # (the layer settles under its weight: L above its height)
        lo, hi = hi, 2.0 * hi
    if hi == height:  # (no weight: the layer is its own reference)
        return height
    return float(brentq(excess, lo, hi, xtol=1e-14 * height, rtol=4 * np.finfo(float).eps))

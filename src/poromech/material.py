"""Material parameters and the paper's scales.

With the default material (M = L = k0 = mu = 1) every input and output of
poromech is exactly the paper's dimensionless group (Sec. III.D): x/L,
t/T_pe, stresses over M, flux as mu q L/(k0 M).
"""

from __future__ import annotations

import dataclasses
from dataclasses import InitVar, dataclass

import numpy as np

from poromech import _validate, units

#: Drained Poisson ratio used when neither Lambda nor poisson is given.
DEFAULT_POISSON = 0.25
#: The open range of each parameter a material is given by (from
#: :data:`poromech.units.PARAMETERS`, their one owner; run files and fits read it here).
#: Lambda's, (-M/2, M), follows from the Poisson ratio's.
RANGES = {
    name: units.PARAMETERS[name].range for name in ("phi0", "M", "k0", "mu", "L", "area", "poisson")
}


def describe_range(name: str) -> str:
    """A parameter's range as the error messages write it: "in (0, 1)", "> 0"."""
    lo, hi = RANGES[name]
    if hi == np.inf:
        return f"> {lo:g}"
    if hi == 0.5:
        upper = "1/2"
    elif 0.99 < hi < 1:
        upper = f"1 - {1 - hi:.3g}"
    else:
        upper = f"{hi:g}"
    return f"in ({lo:g}, {upper})"


def in_range(name: str, value: float) -> bool:
    """Whether ``value`` lies in the open range of parameter ``name``."""
    lo, hi = RANGES[name]
    return bool(lo < value < hi)


@dataclass(frozen=True)
class Material:
    """A soft porous material, in SI units.

    Each parameter may also be a pint Quantity or a string with units
    (``M="10 kPa"``, ``k0="1e-12 m^2"``, ``mu="1 mPa s"``, ``L="5 mm"``),
    converted to SI (see :mod:`poromech.units`); plain numbers are SI.

    Parameters
    ----------
    phi0 : float
        Relaxed porosity phi_{f,0} [-], in (1e-6, 1 - 1e-6): closer to 0 or 1 the
        fluid or solid fraction would keep fewer than 10 digits (units.PHI0_MARGIN).
    M : float
        Drained oedometric (p-wave) modulus M = K + 4G/3 [Pa], > 0.
    Lambda : float, optional
        Drained Lame first parameter Lambda = K - 2G/3 [Pa]; it sets only the
        lateral stress on the confining walls. Give ``Lambda`` or ``poisson``,
        not both; with neither, ``poisson = 0.25``.
    k0 : float
        Relaxed permeability k(phi0) [m^2], > 0.
    mu : float
        Dynamic viscosity of the pore fluid [Pa s], > 0.
    L : float
        Relaxed length of the sample [m], > 0.
    poisson : float, optional
        Drained Poisson ratio nu in (-1, 1/2); Lambda = M nu / (1 - nu).
    area : float, optional
        Cross-section of the sample (the piston's area) [m^2], > 0. Results then
        give forces and volumes as the instrument measures them (the reaction
        force, the fluid volume expelled); without it they stay per unit area.

    Raises
    ------
    ValueError
        Naming the parameter, for a value out of range or a quantity of the
        wrong dimension (a length given as a stress).

    Examples
    --------
    >>> Material(phi0=0.3, M=10e3, poisson=0.2, k0=1e-12, mu=1e-3, L=5e-3).T_pe
    2.5
    """

    phi0: float = 0.5
    M: float = 1.0
    Lambda: float | None = None
    k0: float = 1.0
    mu: float = 1.0
    L: float = 1.0
    poisson: InitVar[float | None] = None
    area: float | None = None

    def __post_init__(self, poisson):
        # quantities and strings with units ("10 kPa") to SI numbers; plain numbers are SI
        for name in ("phi0", "M", "Lambda", "k0", "mu", "L"):
            object.__setattr__(self, name, units.to_si(name, getattr(self, name)))
        poisson = units.to_si("poisson", poisson)
        if self.area is not None:
            area = _validate.positive("area", units.to_si("area", self.area))
            object.__setattr__(self, "area", area)
        phi0 = _validate.finite("phi0", self.phi0)
        if np.ndim(phi0) != 0 or not in_range("phi0", phi0):
            raise ValueError(
                f"phi0 must lie {describe_range('phi0')} (closer to 0 or 1 the fluid or solid "
                f"fraction keeps fewer than 10 digits), got {self.phi0!r}"
            )
        for name in ("M", "k0", "mu", "L"):
            object.__setattr__(self, name, _validate.positive(name, getattr(self, name)))
        object.__setattr__(self, "phi0", float(self.phi0))
        if poisson is not None and self.Lambda is not None:
            raise ValueError(
                "give Lambda or poisson, not both "
                f"(got Lambda={self.Lambda!r}, poisson={poisson!r})"
            )
        if self.Lambda is None:
            nu = DEFAULT_POISSON if poisson is None else poisson
            nu = _validate.in_open_interval("poisson", nu, *RANGES["poisson"])
            object.__setattr__(self, "Lambda", self.M * nu / (1.0 - nu))
        else:
            lam = _validate.finite("Lambda", self.Lambda)
            if not -0.5 * self.M < lam < self.M:
                raise ValueError(
                    f"Lambda must lie in (-M/2, M) = ({-0.5 * self.M:g}, {self.M:g}) so that the "
                    f"Poisson ratio lies in (-1, 1/2), got {self.Lambda!r}"
                )
            object.__setattr__(self, "Lambda", float(lam))
        for scale in ("T_pe", "flux_scale"):
            try:
                with np.errstate(all="ignore"):
                    value = float(np.float64(getattr(self, scale)))
            except (OverflowError, ZeroDivisionError):
                value = float("inf")
            if not (np.isfinite(value) and value > 0):
                raise ValueError(
                    f"the material's {scale} = {value!r} (from M = {self.M!r} Pa, k0 = "
                    f"{self.k0!r} m^2, mu = {self.mu!r} Pa s, L = {self.L!r} m) is not a "
                    "positive finite number: the parameters are too extreme for double "
                    "precision; give them in units closer to each other"
                )

    def _repr_html_(self) -> str:
        """The material as an HTML table, for Jupyter."""
        from poromech import display

        return display.material_html(self)

    def replace(self, **changes) -> Material:
        """A copy with some parameters changed (``dataclasses.replace``)."""
        if "poisson" in changes and "Lambda" not in changes:
            changes["Lambda"] = None
        return dataclasses.replace(self, **changes)

    @property
    def is_paper_scale(self) -> bool:
        """Whether M = L = k0 = mu = 1: the values are then the paper's dimensionless groups
        (stresses in M, lengths in L, times in T_pe), as shown and printed."""
        return (self.M, self.L, self.k0, self.mu) == (1.0, 1.0, 1.0, 1.0)

    @property
    def poisson_ratio(self) -> float:
        """Drained Poisson ratio nu = Lambda / (M + Lambda) [-]."""
        return self.Lambda / (self.M + self.Lambda)

    @property
    def T_pe(self) -> float:
        """Poroelastic time scale T_pe = mu L^2 / (k0 M) [s] (Sec. III.D)."""
        return self.mu * self.L * self.L / (self.k0 * self.M)

    @property
    def stress_scale(self) -> float:
        """Scale of stresses and pressures, M [Pa]."""
        return self.M

    @property
    def length_scale(self) -> float:
        """Scale of lengths and displacements, L [m]."""
        return self.L

    @property
    def time_scale(self) -> float:
        """Scale of times, T_pe [s]."""
        return self.T_pe

    @property
    def flux_scale(self) -> float:
        """Scale of fluxes and velocities, k0 M / (mu L) [m/s]."""
        return self.k0 * self.M / (self.mu * self.L)

"""Models: kinematics + an elasticity law + a permeability law (paper Sec. III.A).

The paper's five models are available by name through :func:`model`; any
other combination, with user-defined laws, is assembled with :class:`Model`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from poromech.laws.elasticity import Elasticity, Hencky, LinearElastic, invert_stress
from poromech.laws.permeability import Constant, KozenyCarman, Permeability
from poromech.material import Material

Kinematics = Literal["linear", "exact"]


@dataclass(frozen=True)
class Model:
    """A poroelastic model of uniaxial confined deformation.

    Parameters
    ----------
    material : Material
        Relaxed porosity, viscosity and length (and the scales).
    elasticity : Elasticity
        Any object following the :class:`~poromech.laws.Elasticity` protocol.
    permeability : Permeability
        Any object following the :class:`~poromech.laws.Permeability` protocol.
    kinematics : {"exact", "linear"}
        ``"exact"``: large-deformation kinematics on the moving domain
        [delta(t), L] (Eqs. 30-31). ``"linear"``: linear poroelasticity on the
        fixed domain [0, L] (Eqs. 42-43), with the permeability frozen at
        k(phi0).
    name : str, optional
        A label; the paper's names for the five models built by :func:`model`.
    """

    material: Material
    elasticity: Elasticity
    permeability: Permeability
    kinematics: Kinematics = "exact"
    name: str = field(default="custom")

    def __post_init__(self):
        if self.kinematics not in ("exact", "linear"):
            raise ValueError(f"kinematics must be 'exact' or 'linear', got {self.kinematics!r}")
        for attr in ("stress", "lateral_stress", "dstress"):
            if not callable(getattr(self.elasticity, attr, None)):
                raise ValueError(
                    f"elasticity law {self.elasticity!r} has no method {attr}(J); see "
                    "poromech.laws.Elasticity for what a law must provide"
                )
        for attr in ("k", "dk"):
            if not callable(getattr(self.permeability, attr, None)):
                raise ValueError(
                    f"permeability law {self.permeability!r} has no method {attr}(phi); see "
                    "poromech.laws.Permeability for what a law must provide"
                )

    def replace(self, **changes) -> Model:
        """A copy with some parts changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)

    @property
    def phi0(self) -> float:
        return self.material.phi0

    @property
    def exact(self) -> bool:
        """True for large-deformation kinematics on the moving domain."""
        return self.kinematics == "exact"

    # --- porosity <-> Jacobian <-> stress (Eqs. 27, 38) -------------------------
    def J_of_phi(self, phi):
        """J = (1 - phi0)/(1 - phi) (Eq. 27)."""
        return (1.0 - self.phi0) / (1.0 - np.asarray(phi, dtype=float))

    def phi_of_J(self, J):
        """phi = 1 - (1 - phi0)/J (Eq. 27)."""
        return 1.0 - (1.0 - self.phi0) / np.asarray(J, dtype=float)

    def stress(self, phi):
        """Axial effective stress sigma'_xx(phi) [Pa]."""
        return self.elasticity.stress(self.J_of_phi(phi))

    def lateral_stress(self, phi):
        """Lateral effective stress sigma'_yy(phi) = sigma'_zz(phi) [Pa]."""
        return self.elasticity.lateral_stress(self.J_of_phi(phi))

    def dstress(self, phi):
        """d sigma'_xx / d phi = (d sigma'/dJ) J^2/(1 - phi0) [Pa]."""
        J = self.J_of_phi(phi)
        return self.elasticity.dstress(J) * J**2 / (1.0 - self.phi0)

    def phi_of_stress(self, s, name: str = "stress"):
        """Porosity at which sigma'_xx = s (Eq. 38 for Hencky), checked to lie in (0, 1).

        Raises
        ------
        ValueError
            Naming ``name`` if the law cannot carry ``s`` or if the porosity
            would leave (0, 1).
        """
        try:
            J = invert_stress(self.elasticity, s)
        except ValueError as exc:
            raise ValueError(f"{name}: {exc}") from None
        phi = self.phi_of_J(J)
        if np.any(phi <= 0.0) or np.any(phi >= 1.0):
            s_lo = float(self.stress(0.0))
            raise ValueError(
                f"{name} = {_short(s)} would drive the porosity out of (0, 1) in model "
                f"{self.name!r} with phi0 = {self.phi0:g}: the porosity vanishes at an effective "
                f"stress of {s_lo:g} (valid range: stress > {s_lo:g})"
            )
        return float(phi) if np.ndim(phi) == 0 else phi

    # --- permeability --------------------------------------------------------------
    def k(self, phi):
        """Permeability [m^2]; frozen at k(phi0) under linear kinematics (Eq. 43a)."""
        if not self.exact:
            return np.full_like(np.asarray(phi, dtype=float), float(self.permeability.k(self.phi0)))
        return self.permeability.k(phi)

    def dk(self, phi):
        """d k / d phi [m^2]; zero under linear kinematics."""
        if not self.exact:
            return np.zeros_like(np.asarray(phi, dtype=float))
        return self.permeability.dk(phi)


def _short(v) -> str:
    arr = np.asarray(v)
    return f"{float(arr):g}" if arr.ndim == 0 else f"array(min={arr.min():g}, max={arr.max():g})"


_Factory = Callable[[Material], tuple[Elasticity, Permeability, Kinematics]]

#: The paper's five models (Sec. III.A), by name.
MODELS: dict[str, _Factory] = {
    "linear": lambda m: (LinearElastic(m.M, m.Lambda), Constant(m.k0), "linear"),
    "nonlinear-k0": lambda m: (Hencky(m.M, m.Lambda), Constant(m.k0), "exact"),
    "nonlinear-kKC": lambda m: (Hencky(m.M, m.Lambda), KozenyCarman(m.k0, m.phi0), "exact"),
    "intermediate-k0": lambda m: (LinearElastic(m.M, m.Lambda), Constant(m.k0), "exact"),
    "intermediate-kKC": lambda m: (
        LinearElastic(m.M, m.Lambda),
        KozenyCarman(m.k0, m.phi0),
        "exact",
    ),
}


def model(name: str, phi0: float | None = None, material: Material | None = None) -> Model:
    """One of the paper's five models by name (Sec. III.A).

    Parameters
    ----------
    name : str
        ``"linear"``, ``"nonlinear-k0"``, ``"nonlinear-kKC"``,
        ``"intermediate-k0"`` or ``"intermediate-kKC"``.
    phi0 : float, optional
        Relaxed porosity; overrides the material's.
    material : Material, optional
        Defaults to :class:`Material()` (the paper's dimensionless units).

    Raises
    ------
    ValueError
        For an unknown name (the message lists the valid ones) or bad parameters.
    """
    if name not in MODELS:
        raise ValueError(f"unknown model name {name!r}; valid names are: {', '.join(MODELS)}")
    material = Material() if material is None else material
    if phi0 is not None:
        material = material.replace(phi0=phi0)
    elasticity, permeability, kinematics = MODELS[name](material)
    return Model(material, elasticity, permeability, kinematics, name=name)

"""Models: kinematics + an elasticity law + a permeability law (paper Sec. III.A).

The paper's five models are available by name through :func:`model`; any
other combination, with user-defined laws, is assembled with :class:`Model`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import Literal

import numpy as np

from poromech.laws import (
    ELASTICITY,
    PERMEABILITY,
    elasticity_law,
    invert_stress,
    law_name,
    permeability_law,
    split_law_parameters,
)
from poromech.laws.elasticity import JMAX_SEARCH, Elasticity
from poromech.laws.permeability import Permeability
from poromech.material import Material

Kinematics = Literal["linear", "exact"]

#: Points of the scan for the largest tensile J of a law that gives no ``max_stress``.
TENSION_SCAN_POINTS = 481

#: Parameters the Material owns; a law that carries one of them is refused.
MATERIAL_PARAMETERS = tuple(f.name for f in fields(Material)) + ("poisson",)


@dataclass(frozen=True)
class Model:
    """A poroelastic model of uniaxial confined deformation.

    Parameters
    ----------
    material : Material
        Every physical parameter: porosity, moduli, permeability, viscosity and
        length (and the scales). The laws are evaluated with it.
    elasticity : Elasticity
        Any object following the :class:`~poromech.laws.Elasticity` protocol.
    permeability : Permeability
        Any object following the :class:`~poromech.laws.Permeability` protocol.
    kinematics : {"exact", "linear"}
        ``"exact"``: large-deformation kinematics on the moving domain
        [delta(t), L] (Eqs. 30-31). ``"linear"``: linear poroelasticity on the
        fixed reference domain X in [0, L] (Eqs. 42-43, read in X as the paper's
        Lagrangian interpretation), with the permeability frozen at k(phi0).
    name : str, optional
        A label; the paper's names for the five models built by :func:`model`.

    Raises
    ------
    ValueError
        For a law that lacks a method of its protocol, or that carries a
        parameter the material owns (``M``, ``k0``, ...), which would give the
        model two values of one parameter.
    """

    material: Material
    elasticity: Elasticity
    permeability: Permeability
    kinematics: Kinematics = "exact"
    name: str = field(default="custom")

    def __post_init__(self):
        if self.kinematics not in ("exact", "linear"):
            raise ValueError(f"kinematics must be 'exact' or 'linear', got {self.kinematics!r}")
        for law in (self.elasticity, self.permeability):
            owned = [p for p in MATERIAL_PARAMETERS if hasattr(law, p)]
            if owned:
                raise ValueError(
                    f"the law {law!r} carries {', '.join(owned)}, which the Material owns; "
                    "give it in the Material and read it in the law's methods from the "
                    "material they receive (see poromech.laws.Elasticity and Permeability)"
                )
        for attr in ("stress", "lateral_stress", "dstress"):
            if not callable(getattr(self.elasticity, attr, None)):
                raise ValueError(
                    f"elasticity law {self.elasticity!r} has no method {attr}(J, material); see "
                    "poromech.laws.Elasticity for what a law must provide"
                )
        for attr in ("k", "dk"):
            if not callable(getattr(self.permeability, attr, None)):
                raise ValueError(
                    f"permeability law {self.permeability!r} has no method {attr}(phi, material); "
                    "see poromech.laws.Permeability for what a law must provide"
                )
        self._check_relaxed_state()

    def _check_relaxed_state(self) -> None:
        """The laws at the relaxed state: no stress, a positive stiffness and permeability."""
        mat = self.material
        with np.errstate(all="ignore"):
            s0 = float(np.asarray(self.elasticity.stress(1.0, mat)))
            d0 = float(np.asarray(self.elasticity.dstress(1.0, mat)))
            k0 = float(np.asarray(self.permeability.k(mat.phi0, mat)))
        if not (np.isfinite(s0) and abs(s0) <= 1e-9 * mat.M):
            raise ValueError(
                f"the elasticity law {self.elasticity!r} gives a stress {s0:.6g} Pa at the "
                "relaxed state J = 1, where it must vanish (see poromech.laws.Elasticity)"
            )
        if not (np.isfinite(d0) and d0 > 0):
            raise ValueError(
                f"the elasticity law {self.elasticity!r} is not stable at the relaxed state: "
                f"d sigma'/dJ at J = 1 is {d0:.6g} Pa, where it must be positive (the stress "
                "must increase with J; see poromech.laws.Elasticity)"
            )
        if not (np.isfinite(k0) and k0 > 0):
            raise ValueError(
                f"the permeability law {self.permeability!r} gives k = {k0:.6g} m^2 at the "
                f"relaxed porosity {mat.phi0:g}, where it must be positive and finite (see "
                "poromech.laws.Permeability)"
            )
        self._check_derivatives(k0)
        self._check_monotone()

    def _check_monotone(self) -> None:
        """A user's elasticity law increases with J over the compressive branch (1 - phi0, 1]:
        a stress that falls there has no unique porosity, so the compressive limit, dp_max
        and q_max the library computes from the law would be wrong, and the diffusion
        backward; refused here, saying where it falls. (In tension a law may peak, as Hencky
        does at J = e: the stable branch ends there, :attr:`tension_limit_J`.)"""
        if type(self.elasticity) in _SHIPPED:  # (monotone: the tests check them)
            return
        mat = self.material
        low = 1.0 - mat.phi0
        J = 1.0 - mat.phi0 * np.geomspace(1.0 - MONOTONE_FIRST, MONOTONE_FIRST, MONOTONE_POINTS)
        try:
            with np.errstate(all="ignore"):
                s = np.asarray(self.elasticity.stress(J, mat), dtype=float) * np.ones_like(J)
        except Exception:  # a law that raises here is the solvers' to report, in place
            return
        ok = np.isfinite(s)
        with np.errstate(invalid="ignore"):  # (inf - inf where a law overflows: not ok)
            falls = np.flatnonzero(ok[:-1] & ok[1:] & (np.diff(s) < 0))
        if falls.size:
            i = int(falls[0])
            raise ValueError(
                f"the elasticity law {self.elasticity!r} is not monotone in compression: its "
                f"stress falls from {s[i]:.6g} Pa at J = {J[i]:.6g} to {s[i + 1]:.6g} Pa at "
                f"J = {J[i + 1]:.6g}, where it must increase with J over (1 - phi0, 1] = "
                f"({low:g}, 1] (one porosity for each stress: the model's limits and its "
                "diffusivity depend on it; see poromech.laws.Elasticity)"
            )

    def _check_derivatives(self, k_relaxed: float) -> None:
        """Each law's derivative against central differences of the law itself, about the
        relaxed state: a dstress or dk that is not the derivative (both methods step with
        it) is refused here, naming the law and where they differ; ``k_relaxed``, the
        permeability at the relaxed porosity, is the scale of its floor."""
        mat = self.material
        el, perm = self.elasticity, self.permeability
        pairs = (
            ("elasticity", el.stress, el.dstress, "J", 1.0, mat.M, "Pa"),
            ("permeability", perm.k, perm.dk, "phi", mat.phi0, k_relaxed, "m^2"),
        )
        spread = DERIVATIVE_SPREAD * min(mat.phi0, 1.0 - mat.phi0)
        for kind, f, df, var, x0, scale, unit in pairs:
            if type(getattr(self, kind)) in _SHIPPED:  # (their derivatives are tested)
                continue
            for x in (x0 - spread, x0, x0 + spread):
                # the step within the variable's range: J > 1 - phi0, phi in (0, 1)
                room = x - (1.0 - mat.phi0) if var == "J" else min(x, 1.0 - x)
                try:
                    fd = _central_difference(f, x, DERIVATIVE_STEP * room, mat)
                    with np.errstate(all="ignore"):
                        d = float(np.asarray(df(x, mat)))
                except Exception:  # a law that raises here is the solvers' to report, in place
                    continue
                if not (np.isfinite(fd) and np.isfinite(d)):
                    continue  # (the law's own range: the relaxed-state checks speak of it)
                if abs(d - fd) > DERIVATIVE_RTOL * max(abs(fd), abs(d), DERIVATIVE_FLOOR * scale):
                    law = getattr(self, kind)
                    name = "dstress" if kind == "elasticity" else "dk"
                    raise ValueError(
                        f"the {kind} law {law!r} gives {name} = {d:.6g} {unit} at {var} = {x:.6g}, "
                        f"but its values change at {fd:.6g} {unit} there (central differences): "
                        f"{name} must be the derivative of the law (see poromech.laws)"
                    )

    def _repr_html_(self) -> str:
        """The model as an HTML table, for Jupyter."""
        from poromech import display

        return display.model_html(self)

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

    @property
    def parts(self) -> tuple[str | None, str | None, Kinematics]:
        """(elasticity name, permeability name, kinematics); None for a user-defined law."""
        return law_name(self.elasticity), law_name(self.permeability), self.kinematics

    @property
    def spec(self) -> ModelSpec | None:
        """The paper's model with these parts (:data:`MODELS`), or None."""
        return next((s for s in MODELS.values() if s.parts == self.parts), None)

    # --- the laws evaluated with the material (Eqs. 27, 38) ---------------------------
    def stress_of_J(self, J):
        """Axial effective stress sigma'_xx(J) [Pa]."""
        return self.elasticity.stress(J, self.material)

    def lateral_stress_of_J(self, J):
        """Lateral effective stress sigma'_yy(J) [Pa]."""
        return self.elasticity.lateral_stress(J, self.material)

    def dstress_dJ(self, J):
        """d sigma'_xx / d J [Pa]."""
        return self.elasticity.dstress(J, self.material)

    def J_of_stress(self, s):
        """J at which sigma'_xx = s (Eq. 38 for Hencky), closed form or numerical."""
        return invert_stress(self.elasticity, s, self.material)

    @cached_property
    def tension_limit_J(self) -> float:
        """The largest J the stress reaches while it still increases: the end of the stable
        branch in tension (J = e for Hencky; JMAX_SEARCH if the law stiffens for ever)."""
        max_stress = self.max_stress
        if max_stress is not None:
            try:
                return min(float(self.J_of_stress(max_stress)), JMAX_SEARCH)
            except ValueError:
                pass
        J = np.geomspace(1.0, JMAX_SEARCH, TENSION_SCAN_POINTS)
        with np.errstate(all="ignore"):
            d = np.asarray(self.dstress_dJ(J), dtype=float)
            s = np.asarray(self.stress_of_J(J), dtype=float)
        bad = ~(np.isfinite(d) & np.isfinite(s) & (d > 0))
        if not bad.any():
            return JMAX_SEARCH
        i = int(np.argmax(bad))
        return float(J[max(i - 1, 0)])

    @property
    def max_stress(self) -> float | None:
        """The largest tensile stress the elasticity law gives [Pa], or None if it gives none."""
        f = getattr(self.elasticity, "max_stress", None)
        return None if f is None else float(f(self.material))

    def stress(self, phi):
        """Axial effective stress sigma'_xx(phi) [Pa]."""
        return self.stress_of_J(self.J_of_phi(phi))

    def lateral_stress(self, phi):
        """Lateral effective stress sigma'_yy(phi) = sigma'_zz(phi) [Pa]."""
        return self.lateral_stress_of_J(self.J_of_phi(phi))

    def dstress(self, phi):
        """d sigma'_xx / d phi = (d sigma'/dJ) J^2/(1 - phi0) [Pa]."""
        J = self.J_of_phi(phi)
        return self.dstress_dJ(J) * J**2 / (1.0 - self.phi0)

    def phi_of_stress(self, s, name: str = "stress"):
        """Porosity at which sigma'_xx = s (Eq. 38 for Hencky), checked to lie in (0, 1).

        Raises
        ------
        ValueError
            Naming ``name`` if the law cannot carry ``s`` or if the porosity
            would leave (0, 1).
        """
        try:
            J = self.J_of_stress(s)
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
            k0 = float(self.permeability.k(self.phi0, self.material))
            return np.full_like(np.asarray(phi, dtype=float), k0)
        return self.permeability.k(phi, self.material)

    def dk(self, phi):
        """d k / d phi [m^2]; zero under linear kinematics."""
        if not self.exact:
            return np.zeros_like(np.asarray(phi, dtype=float))
        return self.permeability.dk(phi, self.material)


def _short(v) -> str:
    arr = np.asarray(v)
    return f"{float(arr):g}" if arr.ndim == 0 else f"array(min={arr.min():g}, max={arr.max():g})"


@dataclass(frozen=True)
class ModelSpec:
    """One of the paper's models (Sec. III.A) as its parts, by registry name.

    Attributes
    ----------
    name : str
        The paper's name.
    elasticity, permeability : str
        Keys of :data:`poromech.laws.ELASTICITY` and :data:`poromech.laws.PERMEABILITY`.
    kinematics : {"exact", "linear"}
    """

    name: str
    elasticity: str
    permeability: str
    kinematics: Kinematics

    @property
    def parts(self) -> tuple[str, str, Kinematics]:
        return self.elasticity, self.permeability, self.kinematics

    def build(self, material: Material) -> Model:
        """The model with this spec's laws and kinematics for ``material``."""
        return Model(
            material,
            elasticity_law(self.elasticity),
            permeability_law(self.permeability),
            self.kinematics,
            name=self.name,
        )


#: The paper's five models (Sec. III.A), by name: the one place they are defined.
MODELS: dict[str, ModelSpec] = {
    s.name: s
    for s in (
        ModelSpec("linear", "linear", "constant", "linear"),
        ModelSpec("nonlinear-k0", "hencky", "constant", "exact"),
        ModelSpec("nonlinear-kKC", "hencky", "kozeny-carman", "exact"),
        ModelSpec("intermediate-k0", "linear", "constant", "exact"),
        ModelSpec("intermediate-kKC", "linear", "kozeny-carman", "exact"),
    )
}


def _central_difference(f, x: float, h: float, material) -> float:
    """(f(x + h) - f(x - h)) / 2h, the step cut a hundredfold (up to twice) where f changes
    by more than ``STEEP`` of itself across it (a law steep on the step's scale, such as
    an exponential in the void ratio near phi = 1): NaN where even the smallest step
    cannot resolve it, or would be lost in the rounding of x."""
    for _ in range(3):
        with np.errstate(all="ignore"):
            up, down = (float(np.asarray(f(x + step, material))) for step in (h, -h))
        if abs(up - down) <= STEEP * max(abs(up), abs(down)) or abs(up - down) == 0.0:
            return (up - down) / (2 * h)
        h /= 100.0
        if h < 1e3 * np.spacing(x):
            break
    return float("nan")


#: The derivative check of the laws (Model._check_derivatives): relative step of the
#: central differences, the points' spread about the relaxed state (as a fraction of the
#: smaller of the porosity and the solid fraction), the relative tolerance, and the floor
#: of the scale it is relative to (of M for the stress, of k0 for the permeability).
DERIVATIVE_STEP = 1e-6
DERIVATIVE_SPREAD = 0.05
DERIVATIVE_RTOL = 1e-4
DERIVATIVE_FLOOR = 1e-6
#: A central difference across which the law changes by more than this fraction of itself
#: is taken again on a smaller step (:func:`_central_difference`).
STEEP = 0.01


#: The monotonicity check of a user's elasticity law (Model._check_monotone): the points
#: where the stress is evaluated, J = 1 - phi0 d with d geometrically spaced from 1 - this
#: down to this (the compressive branch inside (1 - phi0, 1): J = 1 - phi0, the closed
#: pores, left out).
MONOTONE_FIRST = 1e-6
MONOTONE_POINTS = 400


#: The shipped laws' classes (exactly: a subclass is a user's law), whose derivatives the
#: tests check against their values: the models skip the check for them.
_SHIPPED = frozenset((*ELASTICITY.values(), *PERMEABILITY.values()))


def check_model(value, name: str = "model") -> Model:
    """``value`` if it is a :class:`Model`; otherwise a ValueError naming the argument, what
    it got and how to make one (a model's name is not a model: ``pm.model(name)``)."""
    if isinstance(value, Model):
        return value
    if isinstance(value, str):
        hint = (
            f"make it with poromech.model({value!r})"
            if value in MODELS
            else (f"the models by name are {', '.join(MODELS)}")
        )
        raise ValueError(f"{name} must be a poromech Model, got the string {value!r}: {hint}")
    raise ValueError(
        f"{name} must be a poromech Model (see poromech.model), got {type(value).__name__}"
    )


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
    return MODELS[name].build(material)


def model_from_parts(
    elasticity: str,
    permeability: str,
    kinematics: Kinematics,
    material: Material | None = None,
    name: str | None = None,
    parameters: dict | None = None,
) -> Model:
    """A model from the registry names of its laws and its kinematics.

    The result carries the paper's name when the parts are one of
    :data:`MODELS`, else ``name`` (default ``"custom"``).

    Parameters
    ----------
    elasticity, permeability : str
        Keys of :data:`poromech.laws.ELASTICITY` and :data:`poromech.laws.PERMEABILITY`.
    kinematics : {"exact", "linear"}
    material : Material, optional
    name : str, optional
    parameters : dict, optional
        The laws' shape parameters by name (``beta`` of Holmes-Mow elasticity, ``kappa``
        and ``m_k`` of Holmes-Mow permeability, ``m_k`` of the exponential one), each
        given to the law that has it (:func:`poromech.laws.split_law_parameters`); the
        others keep their defaults.

    Raises
    ------
    ValueError
        For an unknown law name or kinematics (the message lists the valid ones), a
        parameter neither law has (the message lists theirs), or one out of its range.
    """
    material = Material() if material is None else material
    parts = (elasticity, permeability, kinematics)
    spec = next((s for s in MODELS.values() if s.parts == parts), None)
    if spec is not None and not parameters:
        built = spec.build(material)
        return built if name is None else built.replace(name=name)
    elasticity_law(elasticity), permeability_law(permeability)  # the names, checked first
    own_e, own_p = split_law_parameters(elasticity, permeability, dict(parameters or {}))
    return Model(
        material,
        elasticity_law(elasticity, **own_e),
        permeability_law(permeability, **own_p),
        kinematics,
        name="custom" if name is None else name,
    )

r"""Elasticity laws of the skeleton in uniaxial, laterally confined deformation.

In this geometry the deformation gradient is ``diag(J, 1, 1)`` (paper Eq. 28), so
every elasticity law reduces to functions of the Jacobian determinant

.. math:: J = \frac{1-\phi_{f,0}}{1-\phi_f}  \qquad \text{(Eq. 27)}

alone. A law gives the axial effective stress :math:`\sigma'_{xx}(J)`, the
lateral effective stress :math:`\sigma'_{yy}(J) = \sigma'_{zz}(J)` (the stress on
the confining walls), the stiffness :math:`\mathrm{d}\sigma'_{xx}/\mathrm{d}J` and
the inverse :math:`J(\sigma'_{xx})`. Stresses are in Pa (or in units of the
oedometric modulus with the default material); compression is negative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np
from scipy.special import lambertw

from poromech._validate import distinct
from poromech.laws import principal
from poromech.laws._parameters import shape_parameter

#: Iteration cap and tolerance of the generic numerical inverse.
INVERSE_MAX_ITER = 200
INVERSE_RTOL = 1e-15
#: The generic inverse searches J in [1/JMAX_SEARCH, JMAX_SEARCH].
JMAX_SEARCH = 1e6


@runtime_checkable
class Elasticity(Protocol):
    """What an elasticity law must provide to be used anywhere in poromech.

    A law holds only its own shape parameters (exponents and the like); the
    moduli belong to the :class:`~poromech.Material`, which every method receives,
    so that a model's stiffness has one owner. A law must not carry a parameter
    the material owns (``phi0``, ``M``, ``Lambda``, ``k0``, ``mu``, ``L``):
    :class:`~poromech.Model` refuses such a law. A user-defined law is any object
    (a frozen dataclass is best) with these methods, elementwise on numpy arrays
    (or floats) of the Jacobian determinant ``J`` [-] (Eq. 27):

    ``stress(J, material)``
        Axial effective stress :math:`\\sigma'_{xx}` [Pa]. Must be increasing in
        ``J`` over the states the problem visits and vanish at ``J = 1`` (the
        relaxed state); read the moduli as ``material.M`` and ``material.Lambda``
        [Pa].
    ``lateral_stress(J, material)``
        Lateral effective stress :math:`\\sigma'_{yy}=\\sigma'_{zz}` [Pa].
    ``dstress(J, material)``
        :math:`\\mathrm{d}\\sigma'_{xx}/\\mathrm{d}J` [Pa].

    Optionally ``J_of_stress(s, material)``, the closed-form inverse of ``stress``;
    where a law does not give one, :func:`invert_stress` inverts it numerically. A
    law may also give ``max_stress(material)`` [Pa], the largest tensile stress it
    can carry, for clearer error messages.
    """

    def stress(self, J, material): ...

    def lateral_stress(self, J, material): ...

    def dstress(self, J, material): ...


@dataclass(frozen=True)
class LinearElastic:
    r"""Linear elasticity in the Eulerian strain, uniaxial confined (paper Eq. 44, F1).

    .. math:: \sigma'_{xx} = \mathcal{M}\,\frac{\partial u_s}{\partial x}
              = \mathcal{M}\,\frac{\phi_f-\phi_{f,0}}{1-\phi_{f,0}}
              = \mathcal{M}\left(1-\frac{1}{J}\right),
              \qquad \sigma'_{yy} = \Lambda\left(1-\frac{1}{J}\right),

    with the oedometric modulus :math:`\mathcal{M}` and Lame's first parameter
    :math:`\Lambda` [Pa] of the material. The law has no parameters of its own.
    """

    name: ClassVar[str] = "linear"
    label: ClassVar[str] = "linear"

    def max_stress(self, material) -> float:
        """Tensile stress reached only as the porosity tends to one (J -> inf), M [Pa]."""
        return material.M

    def stress(self, J, material):
        return material.M * (1.0 - 1.0 / np.asarray(J, dtype=float))

    def lateral_stress(self, J, material):
        return material.Lambda * (1.0 - 1.0 / np.asarray(J, dtype=float))

    def dstress(self, J, material):
        return material.M / np.asarray(J, dtype=float) ** 2

    def principal_stresses(self, stretches, material):
        """The 3-D law (:func:`poromech.laws.principal.linear_elastic`)."""
        return principal.linear_elastic(np.asarray(stretches, dtype=float), material)

    def J_of_stress(self, s, material):
        """Inverse of :meth:`stress`: J = 1/(1 - s/M), for s < M."""
        s = np.asarray(s, dtype=float)
        M = material.M
        if np.any(s >= M):
            bad, limit = distinct(float(np.max(s)), M)
            raise ValueError(
                f"effective stress {bad} is at or beyond the largest tensile stress of "
                f"linear elasticity, M = {limit} (valid range: stress < M)"
            )
        out = 1.0 / (1.0 - s / M)
        return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class Hencky:
    r"""Hencky elasticity, uniaxial confined (paper Eqs. 20, 32, F2).

    .. math:: \sigma'_{xx} = \mathcal{M}\,\frac{\ln J}{J},
              \qquad \sigma'_{yy} = \Lambda\,\frac{\ln J}{J},

    with the moduli :math:`\mathcal{M}`, :math:`\Lambda` [Pa] of the material, and
    the inverse through the principal branch of the Lambert W function (Eqs. 38,
    53), :math:`J = \exp[-\mathrm{W}_0(-\sigma'_{xx}/\mathcal{M})]`, valid in
    compression and in tension up to the largest tensile stress
    :math:`\mathcal{M}/e`, reached at :math:`J = e`. The law has no parameters of
    its own.

    References
    ----------
    Anand (1979); MacMinn, Dufresne & Wettlaufer, Sec. III.B.2.
    """

    name: ClassVar[str] = "hencky"
    label: ClassVar[str] = "Hencky"

    def max_stress(self, material) -> float:
        """Largest tensile stress Hencky elasticity carries, M/e, at J = e [Pa]."""
        return material.M / math.e

    def stress(self, J, material):
        J = np.asarray(J, dtype=float)
        return material.M * np.log(J) / J

    def lateral_stress(self, J, material):
        J = np.asarray(J, dtype=float)
        return material.Lambda * np.log(J) / J

    def dstress(self, J, material):
        J = np.asarray(J, dtype=float)
        return material.M * (1.0 - np.log(J)) / J**2

    def principal_stresses(self, stretches, material):
        """The 3-D law (:func:`poromech.laws.principal.hencky`)."""
        return principal.hencky(np.asarray(stretches, dtype=float), material)

    def J_of_stress(self, s, material):
        """Inverse of :meth:`stress` via the Lambert W function (Eq. 38)."""
        s = np.asarray(s, dtype=float)
        M, s_max = material.M, self.max_stress(material)
        if np.any(s > s_max):
            bad, limit = distinct(float(np.max(s)), s_max)
            raise ValueError(
                f"effective stress {bad} exceeds the largest tensile stress of Hencky "
                f"elasticity, M/e = {limit} (valid range: stress <= M/e)"
            )
        z = np.minimum(-s / M, np.inf)
        z = np.maximum(z, -1.0 / math.e)  # round-off at the tensile limit
        # The float nearest -1/e lies just below the branch point, where lambertw gives nan;
        # W(-1/e) = -1 (J = e, the tensile limit).
        w = np.where(z <= -1.0 / math.e, -1.0, lambertw(z, 0).real)
        out = np.exp(-w)
        return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class NeoHookean:
    r"""Compressible neo-Hookean elasticity, uniaxial confined.

    The strain energy per unit reference volume (Bonet & Wood 2008, Sec. 6.4.3)

    .. math:: W = \frac{\mathcal{G}}{2}\,(I_1 - 3) - \mathcal{G}\ln J
              + \frac{\Lambda}{2}\,(\ln J)^2, \qquad I_1 = \operatorname{tr}\mathbf{B},

    gives the Cauchy effective stress

    .. math:: \boldsymbol{\sigma}' = \frac{\mathcal{G}}{J}(\mathbf{B}-\mathbf{I})
              + \Lambda\,\frac{\ln J}{J}\,\mathbf{I}.

    With :math:`\mathbf{F} = \mathrm{diag}(J, 1, 1)` (Eq. 28),
    :math:`\mathbf{B} = \mathrm{diag}(J^2, 1, 1)` and

    .. math:: \sigma'_{xx} = \mathcal{G}\left(J - \frac{1}{J}\right) + \Lambda\,\frac{\ln J}{J},
              \qquad \sigma'_{yy} = \sigma'_{zz} = \Lambda\,\frac{\ln J}{J},

    .. math:: \frac{\mathrm{d}\sigma'_{xx}}{\mathrm{d}J}
              = \mathcal{G}\left(1 + \frac{1}{J^2}\right) + \Lambda\,\frac{1-\ln J}{J^2},

    with the shear modulus :math:`\mathcal{G} = (\mathcal{M}-\Lambda)/2` and Lame's first
    parameter :math:`\Lambda` [Pa] from the material's oedometric modulus
    :math:`\mathcal{M} = \Lambda + 2\mathcal{G}`, so that the stress vanishes at
    :math:`J = 1` with slope :math:`\mathcal{M}` there, like linear and Hencky
    elasticity. The law has no parameters of its own.

    The stress increases with J for every J >= 1 unless the Poisson ratio exceeds
    about 0.488, and for every J <= 1 unless it is negative (:math:`\Lambda < 0`;
    e.g. for J < 0.31 at a Poisson ratio of -0.5). Past a turning point the material
    is unstable; poromech finds the end of the stable branch in tension numerically
    (:attr:`poromech.Model.tension_limit_J`). There is no closed-form inverse:
    :func:`invert_stress` inverts the stress numerically.

    References
    ----------
    Bonet & Wood (2008), *Nonlinear Continuum Mechanics for Finite Element
    Analysis*, 2nd ed., Cambridge University Press, Sec. 6.4.3.
    """

    name: ClassVar[str] = "neo-hookean"
    label: ClassVar[str] = "neo-Hookean"

    @staticmethod
    def shear_modulus(material) -> float:
        """G = (M - Lambda)/2 [Pa], positive for every valid material."""
        return 0.5 * (material.M - material.Lambda)

    def stress(self, J, material):
        J = np.asarray(J, dtype=float)
        return self.shear_modulus(material) * (J - 1.0 / J) + material.Lambda * np.log(J) / J

    def lateral_stress(self, J, material):
        J = np.asarray(J, dtype=float)
        return material.Lambda * np.log(J) / J

    def dstress(self, J, material):
        J = np.asarray(J, dtype=float)
        G, lam = self.shear_modulus(material), material.Lambda
        return G * (1.0 + 1.0 / J**2) + lam * (1.0 - np.log(J)) / J**2

    def principal_stresses(self, stretches, material):
        """The 3-D law (:func:`poromech.laws.principal.neo_hookean`)."""
        return principal.neo_hookean(np.asarray(stretches, dtype=float), material)


@dataclass(frozen=True)
class HolmesMowElasticity:
    r"""Holmes-Mow exponential elasticity of cartilage and gels, uniaxial confined.

    The strain energy per unit reference volume (Holmes & Mow 1990)

    .. math:: W = \frac{\mathcal{M}}{4\beta}\left(e^{Q} - 1\right), \qquad
              Q = \frac{\beta}{\mathcal{M}}\Big[(2\mathcal{G}-\Lambda)(I_1-3)
              + \Lambda(I_2-3)\Big] - \beta\ln I_3,

    with the invariants :math:`I_1, I_2, I_3 = J^2` of :math:`\mathbf{B}`, the shear
    modulus :math:`\mathcal{G} = (\mathcal{M}-\Lambda)/2` and Lame's first parameter
    :math:`\Lambda` [Pa] from the material (:math:`\mathcal{M} = \Lambda + 2\mathcal{G}`
    is the aggregate modulus :math:`H_A`). With :math:`\mathbf{F} = \mathrm{diag}(J, 1, 1)`
    (Eq. 28), :math:`I_1 = J^2 + 2`, :math:`I_2 = 2J^2 + 1`, so
    :math:`Q = \beta\,(J^2 - 1 - 2\ln J)` depends on the moduli no more, and the
    Cauchy effective stress
    :math:`\boldsymbol{\sigma}' = \frac{e^{Q}}{2J}\big[(2\mathcal{G} + \Lambda(I_1-1))\mathbf{B}
    - \Lambda\mathbf{B}^2 - \mathcal{M}\mathbf{I}\big]` is

    .. math:: \sigma'_{xx} = \frac{\mathcal{M}}{2}\left(J - \frac{1}{J}\right)
              \frac{e^{\beta(J^2-1)}}{J^{2\beta}}, \qquad
              \sigma'_{yy} = \sigma'_{zz} = \frac{\Lambda}{2}\left(J - \frac{1}{J}\right)
              \frac{e^{\beta(J^2-1)}}{J^{2\beta}},

    .. math:: \frac{\mathrm{d}\sigma'_{xx}}{\mathrm{d}J} = \frac{\mathcal{M}}{2}\,e^{Q}
              \left[1 + \frac{1}{J^2} + 2\beta\left(J - \frac{1}{J}\right)^2\right] > 0.

    The stress vanishes at :math:`J = 1` with slope :math:`\mathcal{M}` and increases
    for all J: the law stiffens without limit in tension and compression, and
    :math:`\beta = 0` gives :math:`\sigma'_{xx} = (\mathcal{M}/2)(J - 1/J)`.

    Parameters
    ----------
    beta : float
        The exponential stiffening coefficient :math:`\beta` [-], >= 0. The default,
        0.25, is an illustrative value (that of the FEBio user manual's example), not a
        fit to a material: fit it or give it.

    Raises
    ------
    ValueError
        For a ``beta`` that is not a finite number >= 0.

    References
    ----------
    Holmes & Mow (1990), "The nonlinear characteristics of soft gels and hydrated
    connective tissues in ultrafiltration", J. Biomech. 23(11), 1145-1156.
    """

    beta: float = 0.25

    name: ClassVar[str] = "holmes-mow"
    label: ClassVar[str] = "Holmes-Mow"

    def __post_init__(self):
        shape_parameter(self, "beta", "exponential stiffening coefficient")

    def _factor(self, J):
        """e^Q = exp(beta (J^2 - 1)) / J^(2 beta)."""
        return np.exp(self.beta * (J * J - 1.0 - 2.0 * np.log(J)))

    def stress(self, J, material):
        J = np.asarray(J, dtype=float)
        return 0.5 * material.M * (J - 1.0 / J) * self._factor(J)

    def lateral_stress(self, J, material):
        J = np.asarray(J, dtype=float)
        return 0.5 * material.Lambda * (J - 1.0 / J) * self._factor(J)

    def dstress(self, J, material):
        J = np.asarray(J, dtype=float)
        e = J - 1.0 / J
        return 0.5 * material.M * self._factor(J) * (1.0 + 1.0 / J**2 + 2.0 * self.beta * e * e)

    def principal_stresses(self, stretches, material):
        """The 3-D law (:func:`poromech.laws.principal.holmes_mow`)."""
        return principal.holmes_mow(self.beta, np.asarray(stretches, dtype=float), material)


def invert_stress(law: Elasticity, s, material):
    """Jacobian J at which ``law.stress(J, material) == s``, elementwise.

    Uses ``law.J_of_stress`` where the law gives it; otherwise a safeguarded
    Newton iteration in ln J, bracketed by bisection, on the range where the
    law's stress is increasing.

    Raises
    ------
    ValueError
        If ``s`` lies outside the range of stresses the law can carry.
    """
    if hasattr(law, "J_of_stress"):
        return law.J_of_stress(s, material)
    s_arr = np.atleast_1d(np.asarray(s, dtype=float))
    lo = np.zeros_like(s_arr)  # bracket in y = ln J
    hi = np.zeros_like(s_arr)
    ymax = math.log(JMAX_SEARCH)
    # Expand the bracket by doubling |y| until the stress crosses s.
    f0 = float(law.stress(1.0, material))
    above = s_arr > f0
    step = 0.25
    while step <= ymax:
        need_hi = above & (np.asarray(law.stress(np.exp(hi), material)) < s_arr)
        need_lo = ~above & (np.asarray(law.stress(np.exp(lo), material)) > s_arr)
        if not (need_hi.any() or need_lo.any()):
            break
        hi = np.where(need_hi, step, hi)
        lo = np.where(need_lo, -step, lo)
        step *= 2.0
    f_hi = np.asarray(law.stress(np.exp(hi), material))
    f_lo = np.asarray(law.stress(np.exp(lo), material))
    bad = ~((f_lo <= s_arr) & (s_arr <= f_hi))
    if bad.any():
        v = float(s_arr[bad][0])
        scan = np.geomspace(1.0, JMAX_SEARCH, 400)  # the largest stress, where a law peaks
        try:
            with np.errstate(all="ignore"):
                values = np.asarray(law.stress(scan, material), dtype=float) * np.ones_like(scan)
        except Exception:  # the law on the whole scan at once: the bracket's end instead
            values = np.full(scan.size, -np.inf)
            values[-1] = float(np.max(f_hi))
        top = int(np.argmax(np.where(np.isfinite(values), values, -np.inf)))
        peak_J, peak = float(scan[top]), float(values[top])
        if 0 < top < scan.size - 1:  # refined between the scan's neighbours
            from scipy.optimize import minimize_scalar

            found = minimize_scalar(
                lambda J: -float(np.asarray(law.stress(J, material))),
                bounds=(float(scan[top - 1]), float(scan[top + 1])),
                method="bounded",
                options={"xatol": 1e-10 * float(scan[top])},
            )
            if found.success and -found.fun >= peak:
                peak_J, peak = float(found.x), float(-found.fun)
        raise ValueError(
            f"effective stress {v:g} is outside the range the elasticity law "
            f"{type(law).__name__} can carry for J in [{1 / JMAX_SEARCH:g}, {JMAX_SEARCH:g}] "
            f"(stress({1 / JMAX_SEARCH:g}) = {float(law.stress(1 / JMAX_SEARCH, material)):g}, "
            f"largest stress {peak:.6g} at J = {peak_J:.6g})"
        )
    y = 0.5 * (lo + hi)
    for _ in range(INVERSE_MAX_ITER):
        J = np.exp(y)
        r = np.asarray(law.stress(J, material)) - s_arr
        lo = np.where(r < 0, y, lo)
        hi = np.where(r > 0, y, hi)
        slope = np.asarray(law.dstress(J, material)) * J
        with np.errstate(divide="ignore", invalid="ignore"):
            y_new = y - r / slope
        outside = ~np.isfinite(y_new) | (y_new <= lo) | (y_new >= hi)
        y_new = np.where(outside, 0.5 * (lo + hi), y_new)
        done = np.abs(y_new - y) <= INVERSE_RTOL * (1.0 + np.abs(y))
        y = y_new
        if done.all():
            break
    out = np.exp(y)
    return float(out[0]) if np.ndim(s) == 0 else out.reshape(np.shape(s))

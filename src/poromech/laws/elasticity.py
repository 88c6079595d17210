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
from typing import Protocol, runtime_checkable

import numpy as np
from scipy.special import lambertw

from poromech import _validate

#: Iteration cap and tolerance of the generic numerical inverse.
INVERSE_MAX_ITER = 200
INVERSE_RTOL = 1e-15
#: The generic inverse searches J in [1/JMAX_SEARCH, JMAX_SEARCH].
JMAX_SEARCH = 1e6


@runtime_checkable
class Elasticity(Protocol):
    """What an elasticity law must provide to be used anywhere in poromech.

    A user-defined law is any object (a frozen dataclass is best) with these
    methods. All take and return numpy arrays (or floats) elementwise:

    ``stress(J)``
        Axial effective stress :math:`\\sigma'_{xx}` [Pa] at Jacobian ``J`` [-].
        Must be increasing in ``J`` over the states the problem visits and
        vanish at ``J = 1`` (the relaxed state).
    ``lateral_stress(J)``
        Lateral effective stress :math:`\\sigma'_{yy}=\\sigma'_{zz}` [Pa].
    ``dstress(J)``
        :math:`\\mathrm{d}\\sigma'_{xx}/\\mathrm{d}J` [Pa].

    Optionally ``J_of_stress(s)``, the closed-form inverse of ``stress``; where a
    law does not give one, :func:`invert_stress` inverts it numerically. A law
    may also give ``max_stress`` [Pa], the largest tensile stress it can carry,
    for clearer error messages.
    """

    def stress(self, J): ...

    def lateral_stress(self, J): ...

    def dstress(self, J): ...


@dataclass(frozen=True)
class LinearElastic:
    r"""Linear elasticity in the Eulerian strain, uniaxial confined (paper Eq. 44, F1).

    .. math:: \sigma'_{xx} = \mathcal{M}\,\frac{\partial u_s}{\partial x}
              = \mathcal{M}\,\frac{\phi_f-\phi_{f,0}}{1-\phi_{f,0}}
              = \mathcal{M}\left(1-\frac{1}{J}\right),
              \qquad \sigma'_{yy} = \Lambda\left(1-\frac{1}{J}\right).

    Parameters
    ----------
    M : float
        Oedometric (p-wave) modulus :math:`\mathcal{M}=\mathcal{K}+\tfrac43\mathcal{G}` [Pa].
    Lambda : float
        Lame's first parameter :math:`\Lambda=\mathcal{K}-\tfrac23\mathcal{G}` [Pa].
    """

    M: float = 1.0
    Lambda: float = 1.0 / 3.0

    def __post_init__(self):
        _validate.positive("M", self.M)
        _validate.finite("Lambda", self.Lambda)

    @property
    def max_stress(self) -> float:
        """Tensile stress reached only as the porosity tends to one (J -> inf) [Pa]."""
        return self.M

    def stress(self, J):
        return self.M * (1.0 - 1.0 / np.asarray(J, dtype=float))

    def lateral_stress(self, J):
        return self.Lambda * (1.0 - 1.0 / np.asarray(J, dtype=float))

    def dstress(self, J):
        return self.M / np.asarray(J, dtype=float) ** 2

    def J_of_stress(self, s):
        """Inverse of :meth:`stress`: J = 1/(1 - s/M), for s < M."""
        s = np.asarray(s, dtype=float)
        if np.any(s >= self.M):
            bad = float(np.max(s))
            raise ValueError(
                f"effective stress {bad:g} is at or beyond the largest tensile stress of "
                f"linear elasticity, M = {self.M:g} (valid range: stress < M)"
            )
        out = 1.0 / (1.0 - s / self.M)
        return float(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class Hencky:
    r"""Hencky elasticity, uniaxial confined (paper Eqs. 20, 32, F2).

    .. math:: \sigma'_{xx} = \mathcal{M}\,\frac{\ln J}{J},
              \qquad \sigma'_{yy} = \Lambda\,\frac{\ln J}{J},

    with the inverse through the principal branch of the Lambert W function
    (Eqs. 38, 53), :math:`J = \exp[-\mathrm{W}_0(-\sigma'_{xx}/\mathcal{M})]`, valid
    in compression and in tension up to the largest tensile stress
    :math:`\mathcal{M}/e`, reached at :math:`J = e`.

    Parameters
    ----------
    M : float
        Oedometric modulus [Pa].
    Lambda : float
        Lame's first parameter [Pa].

    References
    ----------
    Anand (1979); MacMinn, Dufresne & Wettlaufer, Sec. III.B.2.
    """

    M: float = 1.0
    Lambda: float = 1.0 / 3.0

    def __post_init__(self):
        _validate.positive("M", self.M)
        _validate.finite("Lambda", self.Lambda)

    @property
    def max_stress(self) -> float:
        """Largest tensile stress Hencky elasticity carries, M/e, at J = e [Pa]."""
        return self.M / math.e

    def stress(self, J):
        J = np.asarray(J, dtype=float)
        return self.M * np.log(J) / J

    def lateral_stress(self, J):
        J = np.asarray(J, dtype=float)
        return self.Lambda * np.log(J) / J

    def dstress(self, J):
        J = np.asarray(J, dtype=float)
        return self.M * (1.0 - np.log(J)) / J**2

    def J_of_stress(self, s):
        """Inverse of :meth:`stress` via the Lambert W function (Eq. 38)."""
        s = np.asarray(s, dtype=float)
        if np.any(s > self.max_stress):
            bad = float(np.max(s))
            raise ValueError(
                f"effective stress {bad:g} exceeds the largest tensile stress of Hencky "
                f"elasticity, M/e = {self.max_stress:g} (valid range: stress <= M/e)"
            )
        z = np.minimum(-s / self.M, np.inf)
        z = np.maximum(z, -1.0 / math.e)  # round-off at the tensile limit
        # The float nearest -1/e lies just below the branch point, where lambertw gives nan;
        # W(-1/e) = -1 (J = e, the tensile limit).
        w = np.where(z <= -1.0 / math.e, -1.0, lambertw(z, 0).real)
        out = np.exp(-w)
        return float(out) if out.ndim == 0 else out


def invert_stress(law: Elasticity, s):
    """Jacobian J at which ``law.stress(J) == s``, elementwise.

    Uses ``law.J_of_stress`` where the law gives it; otherwise a safeguarded
    Newton iteration in ln J, bracketed by bisection, on the range where the
    law's stress is increasing.

    Raises
    ------
    ValueError
        If ``s`` lies outside the range of stresses the law can carry.
    """
    if hasattr(law, "J_of_stress"):
        return law.J_of_stress(s)
    s_arr = np.atleast_1d(np.asarray(s, dtype=float))
    lo = np.zeros_like(s_arr)  # bracket in y = ln J
    hi = np.zeros_like(s_arr)
    ymax = math.log(JMAX_SEARCH)
    # Expand the bracket by doubling |y| until the stress crosses s.
    f0 = float(law.stress(1.0))
    above = s_arr > f0
    step = 0.25
    while step <= ymax:
        need_hi = above & (np.asarray(law.stress(np.exp(hi))) < s_arr)
        need_lo = ~above & (np.asarray(law.stress(np.exp(lo))) > s_arr)
        if not (need_hi.any() or need_lo.any()):
            break
        hi = np.where(need_hi, step, hi)
        lo = np.where(need_lo, -step, lo)
        step *= 2.0
    f_hi = np.asarray(law.stress(np.exp(hi)))
    f_lo = np.asarray(law.stress(np.exp(lo)))
    bad = ~((f_lo <= s_arr) & (s_arr <= f_hi))
    if bad.any():
        v = float(s_arr[bad][0])
        raise ValueError(
            f"effective stress {v:g} is outside the range the elasticity law "
            f"{type(law).__name__} can carry for J in [{1 / JMAX_SEARCH:g}, {JMAX_SEARCH:g}] "
            f"(stress({1 / JMAX_SEARCH:g}) = {float(law.stress(1 / JMAX_SEARCH)):g}, "
            f"largest stress found = {float(np.max(f_hi)):g})"
        )
    y = 0.5 * (lo + hi)
    for _ in range(INVERSE_MAX_ITER):
        J = np.exp(y)
        r = np.asarray(law.stress(J)) - s_arr
        lo = np.where(r < 0, y, lo)
        hi = np.where(r > 0, y, hi)
        slope = np.asarray(law.dstress(J)) * J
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

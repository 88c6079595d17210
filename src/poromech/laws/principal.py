r"""The elasticity laws asked for principal effective stresses from principal stretches.

The methods of today solve the uniaxial slab, where the deformation gradient is
:math:`\mathrm{diag}(J, 1, 1)` (Eq. 28) and a law is the curve :math:`\sigma'_{xx}(J)`
with its lateral stress. A cylinder or a sphere stretches the skeleton along two or
three principal directions at once; a law then gives the principal Cauchy effective
stresses :math:`\sigma'_i(\lambda_1, \lambda_2, \lambda_3)`, of which the uniaxial curve is
the restriction :math:`\lambda = (J, 1, 1)`. :func:`principal_stresses` asks a law for them:

- a law with a method ``principal_stresses(stretches, material)`` gives them itself (the
  shipped :class:`~poromech.laws.LinearElastic`, :class:`~poromech.laws.Hencky`,
  :class:`~poromech.laws.NeoHookean` and :class:`~poromech.laws.HolmesMowElasticity`,
  below, with the material's Lame parameters :math:`\Lambda` and
  :math:`\mathcal{G} = (\mathcal{M}-\Lambda)/2`);
- any other law gives its uniaxial restriction only, and a ValueError for any other
  stretch says so.

Stretches are arrays of shape ``(3, ...)``; the stresses come back in the same shape, in
Pa, compression negative.
"""

from __future__ import annotations

import numpy as np

__all__ = ["principal_stresses", "uniaxial"]


def uniaxial(J) -> np.ndarray:
    """The principal stretches of the confined slab, (J, 1, 1) (Eq. 28)."""
    J = np.asarray(J, dtype=float)
    return np.stack([J, np.ones_like(J), np.ones_like(J)])


def principal_stresses(law, stretches, material) -> np.ndarray:
    """The principal Cauchy effective stresses [Pa] of ``law`` at the principal
    ``stretches`` (shape (3, ...)); see the module docstring.

    Raises
    ------
    ValueError
        For stretches of the wrong shape or not positive, or for a law that gives only
        its uniaxial curve asked at a stretch that is not (J, 1, 1).
    """
    lam = np.asarray(stretches, dtype=float)
    if lam.shape[:1] != (3,) or not np.all(lam > 0):
        raise ValueError(
            f"stretches must be three positive principal stretches (shape (3, ...)), got "
            f"shape {lam.shape}"
        )
    own = getattr(law, "principal_stresses", None)
    if own is not None:
        return np.asarray(own(lam, material), dtype=float)
    if not (np.all(lam[1] == 1.0) and np.all(lam[2] == 1.0)):
        raise ValueError(
            f"the elasticity law {type(law).__name__} gives its uniaxial curve only "
            "(stretches (J, 1, 1)); give it principal_stresses(stretches, material) for "
            "other deformations"
        )
    J = lam[0]
    lateral = law.lateral_stress(J, material)
    return np.stack([law.stress(J, material), lateral, lateral]).astype(float)


def _lame(material) -> tuple[float, float]:
    """Lame's first parameter Lambda and the shear modulus G = (M - Lambda)/2 [Pa]."""
    return material.Lambda, 0.5 * (material.M - material.Lambda)


def linear_elastic(stretches, material) -> np.ndarray:
    """sigma'_i = Lambda tr(e) + 2 G e_i with the Eulerian strains e_i = 1 - 1/lambda_i
    (Eq. 44 along each principal direction)."""
    lam_, G = _lame(material)
    e = 1.0 - 1.0 / stretches
    return lam_ * e.sum(axis=0) + 2.0 * G * e


def hencky(stretches, material) -> np.ndarray:
    """The quadratic energy in the logarithmic strains eps_i = ln lambda_i: Kirchhoff
    stresses Lambda tr(eps) + 2 G eps_i, over J for the Cauchy stresses (Eq. 32)."""
    lam_, G = _lame(material)
    eps = np.log(stretches)
    J = np.prod(stretches, axis=0)
    return (lam_ * eps.sum(axis=0) + 2.0 * G * eps) / J


def neo_hookean(stretches, material) -> np.ndarray:
    """sigma'_i = (G/J)(lambda_i^2 - 1) + Lambda ln J / J (Bonet & Wood 2008, Sec. 6.4.3)."""
    lam_, G = _lame(material)
    J = np.prod(stretches, axis=0)
    return G / J * (stretches**2 - 1.0) + lam_ * np.log(J) / J


def holmes_mow(beta: float, stretches, material) -> np.ndarray:
    """sigma' = e^Q/(2J) [(2G + Lambda (I1 - 1)) B - Lambda B^2 - M I] on the principal
    axes, B_i = lambda_i^2 (Holmes & Mow 1990)."""
    lam_, G = _lame(material)
    M = material.M
    B = stretches**2
    I1 = B.sum(axis=0)
    I2 = 0.5 * (I1**2 - (B**2).sum(axis=0))
    J = np.prod(stretches, axis=0)
    Q = beta / M * ((2.0 * G - lam_) * (I1 - 3.0) + lam_ * (I2 - 3.0)) - beta * np.log(J * J)
    return np.exp(Q) / (2.0 * J) * ((2.0 * G + lam_ * (I1 - 1.0)) * B - lam_ * B**2 - M)

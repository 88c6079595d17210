"""The edge porosities the loads do not give, solved for from a state (paper Appendix C).

Under an imposed flux the porosity at the wall carries the flux through the Kirchhoff
potential (:func:`wall_porosity`); under displacement control the porosity at the piston
moves the free edge at the imposed rate (:meth:`~poromech.finite_volume.System.boundary`,
with :func:`secant` warm-started from the last root and :func:`bracket` when it strays).
These are scalar roots of plain functions, testable alone.
"""

from __future__ import annotations

import math

import numpy as np

from poromech.finite_volume.scheme import FiniteVolume
from poromech.solving.stepping import LawNotFinite

__all__ = ["LawNotFinite", "bracket", "secant", "wall_is_open", "wall_porosity"]

#: Gauss-Legendre rule on [0, 1] for the Kirchhoff potential at the wall (nodes, weights).
_KIRCHHOFF_RULE = tuple(
    (0.5 * (x + 1.0), 0.5 * w) for x, w in [np.polynomial.legendre.leggauss(16)]
)[0]


def secant(f, x0: float, lo: float, hi: float, slope: float | None = None, steps: int = 12):
    """The root of f by secant steps from x0 (the last root: a warm start), kept in (lo, hi),
    and the last secant slope; (None, None) if they do not converge there.

    The first step is Newton's with ``slope`` (the last root's) when given; it is taken as
    the root when it moves x0 by less than 1e-13 of it, an error of 1e-13 times the slope's
    relative error. Otherwise the iteration stops when the error estimate of the secant
    method, e_(n+1) ~ |x_(n+1) - x_n| |x_n - x_(n-1)| / x, is below 1e-14 of the root (or
    the step itself is).
    """
    f0 = f(x0)
    if slope is not None and np.isfinite(slope) and slope != 0.0 and np.isfinite(f0):
        x1 = x0 - f0 / slope
        if abs(x1 - x0) <= 1e-11 * max(abs(x1), 1e-3):  # the slope's error hardly matters
            return float(x1), slope
        if not lo <= x1 <= hi:
            x1 = x0 * (1.0 + 1e-7) + 1e-12
    else:
        x1 = x0 * (1.0 + 1e-7) + 1e-12
    f1 = f(x1)
    for _ in range(steps):
        if not (np.isfinite(f0) and np.isfinite(f1)) or f1 == f0:
            return None, None
        slope = (f1 - f0) / (x1 - x0)
        x2 = x1 - f1 / slope
        if not lo <= x2 <= hi:
            return None, None
        scale = max(abs(x2), 1e-3)
        step = abs(x2 - x1)
        if step <= 1e-14 * scale or step * abs(x1 - x0) <= 1e-14 * scale * scale:
            return float(x2), slope
        x0, f0, x1, f1 = x1, f1, x2, f(x2)
    return None, None


def bracket(f, x0: float, lo: float, hi: float, steps: int = 80) -> tuple | None:
    """An interval of [lo, hi] next to x0 over which f changes sign, by steps from x0 that
    double, toward the root of a decreasing f; None if there is none. (The piston's excess
    flux decreases with its porosity near the root, but need not far from it, where the
    edge reconstruction meets the bounds: a bracket of the whole range may miss.)"""
    a, fa = x0, f(x0)
    if not np.isfinite(fa):
        return None
    up = fa > 0.0
    step = 1e-4 * max(x0, 1e-3)
    for _ in range(steps):
        b = min(a + step, hi) if up else max(a - step, lo)
        fb = f(b)
        if not np.isfinite(fb):
            return None
        if fa * fb <= 0.0:
            return (a, b) if a < b else (b, a)
        if b in (lo, hi):
            return None
        a, fa, step = b, fb, 2.0 * step
    return None


def _wall_bracket(fv: FiniteVolume, centre: float, phi_c: float, flux: float):
    """The excess function of :func:`wall_porosity` and its bracket with the values there."""
    m = fv.model
    phi_stable = float(m.phi_of_J(m.tension_limit_J)) if m.exact else 1.0
    nodes, weights = _KIRCHHOFF_RULE

    def excess(pb):  # G(phi_c) - G(pb) - q (L - x_c): increasing in phi_c - pb
        s = pb + (phi_c - pb) * nodes
        with np.errstate(all="ignore"):
            D = np.asarray(m.k(s) * m.dstress(s), dtype=float) / m.material.mu
        return (phi_c - pb) * float(D @ weights) - flux * centre

    a, b = (0.0, phi_c) if flux >= 0 else (phi_c, min(1.0, phi_stable))
    return excess, a, b, excess(a), excess(b)


def _check_laws(fv: FiniteVolume, a: float, b: float) -> None:
    """Raise :class:`LawNotFinite`, naming the laws, if k or d sigma'/d phi is not finite
    between the porosities a and b (where the wall's root is sought)."""
    m = fv.model
    s = a + (b - a) * _KIRCHHOFF_RULE[0]
    with np.errstate(all="ignore"):
        k = np.asarray(m.k(s), dtype=float)
        slope = np.asarray(m.dstress(s), dtype=float)
    bad = ~(np.isfinite(k) & np.isfinite(slope))
    if bad.any():
        i = int(np.argmax(bad))
        raise LawNotFinite(
            f"the laws of model {m.name!r} are not finite at porosity {s[i]:.6g}: k = "
            f"{k[i]:.6g} m^2 from the permeability law {m.permeability!r}, d sigma'/d phi = "
            f"{slope[i]:.6g} Pa from the elasticity law {m.elasticity!r} (the wall's porosity "
            "under the imposed flux is sought there; see poromech.laws.Permeability and "
            "Elasticity)"
        )


def wall_is_open(fv: FiniteVolume, centre: float, phi_c: float, flux: float) -> bool:
    """Whether :func:`wall_porosity` has a root: some wall porosity carries the flux.

    Raises
    ------
    LawNotFinite
        If the laws are not finite where the root is sought (a user law's fault, not a
        closed wall).
    """
    _, a, b, fa, fb = _wall_bracket(fv, centre, phi_c, flux)
    if np.isfinite(phi_c) and not (np.isfinite(fa) and np.isfinite(fb)):
        _check_laws(fv, a, b)
    return bool(np.isfinite(fa) and np.isfinite(fb) and fa * fb <= 0)


def wall_porosity(fv: FiniteVolume, centre: float, phi_c: float, flux: float) -> float:
    """Porosity at the wall under an imposed flux, through the Kirchhoff potential.

    With :math:`G(\\phi) = \\int D\\,\\mathrm{d}\\phi`, :math:`D = k\\,\\sigma'_\\phi/\\mu`,
    the Darcy flux is :math:`w = -\\partial_x G`; at the wall w = q, so that
    :math:`G(\\phi_L) = G(\\phi_c) - q\\,(L - x_c)` from the last cell's centre x_c
    (exact where G is linear, as at steady state). The equation is monotone in
    phi_L, so that its root is unique on the stable branch of the stress law and
    stays right where D vanishes at the wall (Kozeny-Carman as the pores close).

    Parameters
    ----------
    fv : FiniteVolume
    centre : float
        Distance L - x_c from the last cell's centre to the wall [m].
    phi_c, flux : float
        The last cell's porosity and the imposed flux q [m/s].

    Returns
    -------
    float
        The wall porosity; NaN if no value on the stable branch carries the flux
        (the pores at the wall have closed).

    Raises
    ------
    LawNotFinite
        If the laws are not finite where the root is sought.
    """
    if flux == 0.0 and 0.0 < phi_c < 1.0:  # an impermeable wall: G(phi_L) = G(phi_c)
        return float(phi_c)
    excess, a, b, fa, fb = _wall_bracket(fv, centre, phi_c, flux)
    if np.isfinite(phi_c) and not (np.isfinite(fa) and np.isfinite(fb)):
        _check_laws(fv, a, b)  # the laws' fault, named, rather than a closed wall
    if not (np.isfinite(fa) and np.isfinite(fb)) or fa * fb > 0:
        return math.nan
    if fa == 0.0:
        return float(a)
    from scipy.optimize import brentq  # here, not at import: scipy.optimize is slow to import

    return float(brentq(excess, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps))

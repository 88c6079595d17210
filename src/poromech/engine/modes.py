r"""The slowest mode of the approach to a steady state, by Chebyshev collocation.

Linearised about a steady state :math:`v^\star(X)` of
:math:`v_t = (\mathcal{D}(v)\,v_X)_X` (:mod:`~poromech.engine.formulation`), a
perturbation :math:`v - v^\star` obeys :math:`w_t = (\mathcal{D}^\star w)_{XX}`
with :math:`\mathcal{D}^\star(X) = \mathcal{D}(v^\star(X))`. With
:math:`z = \mathcal{D}^\star w`, the perturbation of the Kirchhoff potential,
its modes :math:`z\,e^{-\lambda t}` solve the regular Sturm-Liouville problem

.. math:: z'' + \frac{\lambda}{\mathcal{D}^\star(X)}\,z = 0, \qquad z(0) = 0,
          \qquad z(L) = 0 \ \text{(imposed pressure)} \quad\text{or}\quad
          z'(L) = 0 \ \text{(imposed flux)},

since a load fixes v at the free edge, and the wall holds either v or the
flux :math:`-\mathcal{D}v_X`. The late approach of every observable is
:math:`e^{-t/\tau}` with :math:`\tau = 1/\lambda_\mathrm{min}`. For the linear
model :math:`\mathcal{D}^\star = k_0\mathcal{M}/\mu` and
:math:`\tau = T_\mathrm{pe}/\pi^2` or :math:`4T_\mathrm{pe}/\pi^2`.

The steady profile comes from the same structure: at rest the Darcy flux is
uniform, so :math:`H(v^\star(X)) = (X/L)\,H(v^\star(L))` with
:math:`H(v) = \int_{v(0)}^{v}\mathcal{D}\,\mathrm{d}v`, solved for v at each node
by safeguarded Newton iteration from a table of H, with H by Gauss-Legendre
quadrature; its edge
values are those of the exact steady state (:func:`poromech.steady_state`).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import scipy.linalg

from poromech.engine.chebyshev import Chebyshev
from poromech.engine.formulation import Lagrangian

__all__ = ["MODE_NODES", "converged_rate", "slowest_rate", "steady_profile"]

#: Chebyshev intervals of the eigenproblem, the first of a sequence growing by half each
#: time until two rates agree to MODE_RTOL, up to MODE_MAX_NODES.
MODE_NODES = 32
MODE_RTOL = 1e-11
MODE_MAX_NODES = 400
#: Inverse iteration for the slowest rate: iteration cap and relative tolerance.
INVERSE_MAX_ITER = 100
INVERSE_RTOL = 1e-14
#: Composite Gauss-Legendre rule for H(v): panels and nodes per panel.
H_PANELS = 8
H_ORDER = 12
#: Newton iterations for the steady profile (bisection where a step leaves the bracket),
#: their relative tolerance, and the size of the table of H the first guesses come from.
PROFILE_MAX_ITER = 200
GUESS_TABLE = 65
PROFILE_RTOL = 1e-14


@lru_cache(maxsize=1)
def _rule() -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes and weights on [0, 1] (read-only)."""
    t, w = np.polynomial.legendre.leggauss(H_ORDER)
    nodes = ((np.arange(H_PANELS)[:, None] + 0.5 * (t + 1.0)) / H_PANELS).ravel()
    weights = np.tile(w / (2.0 * H_PANELS), H_PANELS)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def steady_profile(form: Lagrangian, v_left: float, v_right: float, X: np.ndarray) -> np.ndarray:
    """The steady v(X) between the edge values: H(v(X)) = (X/L) H(v_right).

    Parameters
    ----------
    form : Lagrangian
    v_left, v_right : float
        v at the free edge and at the wall of the steady state.
    X : ndarray
        Reference positions in [0, L].
    """
    X = np.asarray(X, dtype=float)
    if v_left == v_right:
        return np.full(X.shape, float(v_left))
    nodes, weights = _rule()

    def H(v):  # integral of D from v_left to v, elementwise
        span = v - v_left
        s = v_left + np.multiply.outer(span, nodes)
        return span * (form.diffusivity(s) @ weights)

    total = H(np.array([v_right]))[0]
    target = (X / form.length) * total
    rounding = 16.0 * np.finfo(float).eps * abs(total)
    lo = np.full(X.shape, min(v_left, v_right))  # H increases with v: bisect on its sign
    hi = np.full(X.shape, max(v_left, v_right))
    table = np.linspace(v_left, v_right, GUESS_TABLE)  # first guesses: H inverted on a table
    values = H(table)
    order = np.argsort(values)
    v = np.interp(target, values[order], table[order])
    for _ in range(PROFILE_MAX_ITER):
        f = H(v) - target
        lo = np.where(f < 0, v, lo)
        hi = np.where(f > 0, v, hi)
        new = v - f / form.diffusivity(v)
        outside = ~np.isfinite(new) | (new < lo) | (new > hi)
        new = np.where(outside, 0.5 * (lo + hi), new)
        small = np.abs(new - v) <= PROFILE_RTOL * np.maximum(np.abs(v), 1.0)
        done = np.all(small | (np.abs(f) <= rounding))  # where D is tiny, H fixes v to rounding
        v = new
        if done:
            return v
    raise RuntimeError("the steady profile's Newton iteration did not converge")


def slowest_rate(
    form: Lagrangian, v_left: float, v_right: float, neumann: bool, nodes: int
) -> float:
    """The smallest decay rate lambda_min [1/s] about the steady state with these edge values.

    Parameters
    ----------
    form : Lagrangian
    v_left, v_right : float
        v at the free edge and at the wall of the steady state.
    neumann : bool
        The wall holds the flux (z'(L) = 0) instead of v (z(L) = 0).
    nodes : int
        Chebyshev intervals.

    Raises
    ------
    ValueError
        If the diffusivity is not positive and finite along the steady state
        (a state at the model's limits, where the pores close).
    """
    cheb = Chebyshev(nodes, form.length)
    v = steady_profile(form, v_left, v_right, cheb.X)
    D = np.asarray(form.diffusivity(v), dtype=float)
    if not np.all(np.isfinite(D) & (D > 0)):
        raise ValueError(
            "the diffusivity of the steady state is not positive everywhere (min "
            f"{np.nanmin(D):.3g}): it lies at the model's limits, where no relaxation time exists"
        )
    D1, D2 = cheb.D1, cheb.D2
    inner = slice(1, -1)
    op = D2[inner, inner]
    if neumann:  # z_N from z'(L) = 0, in terms of the interior values (z_0 = 0)
        op = op - np.outer(D2[inner, -1], D1[-1, inner]) / D1[-1, -1]
    return _smallest_eigenvalue(-D[inner, None] * op, cheb.X[inner] / form.length)


def _smallest_eigenvalue(A: np.ndarray, s: np.ndarray) -> float:
    """The eigenvalue of smallest magnitude of A, by inverse iteration from sin(pi s).

    The Sturm-Liouville eigenvalues are real, positive and separated (the second
    is about four times the first), so that inverse iteration gains about a digit
    every two steps; dense eigenvalues are the fallback if it stalls.
    """
    inverse = np.linalg.inv(A)  # small and dense: products beat repeated triangular solves
    z = np.sin(np.pi * s)
    lam = np.nan
    for _ in range(INVERSE_MAX_ITER):
        y = inverse @ z
        new = float(z @ z / (z @ y))  # Rayleigh-like estimate of the eigenvalue of A
        z = y / np.linalg.norm(y)
        if abs(new - lam) <= INVERSE_RTOL * abs(new):
            return new
        lam = new
    values = scipy.linalg.eigvals(A)
    return float(np.min(values.real))


def converged_rate(form: Lagrangian, v_left: float, v_right: float, neumann: bool) -> float:
    """:func:`slowest_rate` on more nodes until two successive rates agree to MODE_RTOL.

    Raises
    ------
    RuntimeError
        If they still differ at MODE_MAX_NODES (a steady state so close to the
        model's limits that its diffusivity nearly vanishes at an edge).
    """
    n = MODE_NODES
    rate = slowest_rate(form, v_left, v_right, neumann, n)
    while n < MODE_MAX_NODES:
        n = n * 3 // 2
        finer = slowest_rate(form, v_left, v_right, neumann, n)
        if abs(finer - rate) <= MODE_RTOL * abs(finer):
            return finer
        rate = finer
    raise RuntimeError(
        f"the slowest rate did not converge on {MODE_MAX_NODES} Chebyshev nodes (last two: "
        f"{rate:.12g}); the steady state lies too near the model's limits"
    )

r"""Chebyshev collocation on [0, L]: nodes, differentiation matrices, quadrature weights.

The Gauss-Lobatto nodes :math:`X_j = \tfrac{L}{2}(1 - \cos(j\pi/N))`, j = 0..N,
cluster toward both edges like :math:`1/N^2`; the first-derivative matrix is
the classical one of the Lagrange interpolant through them (Trefethen,
*Spectral Methods in MATLAB*, ch. 6), with its diagonal from the negative sum
of each row, and the weights are Clenshaw-Curtis's, so that smooth functions
are differentiated and integrated with spectral accuracy.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["Chebyshev"]


class Chebyshev:
    """N + 1 Gauss-Lobatto nodes on [0, L] with their operators (read-only arrays).

    Attributes
    ----------
    X : ndarray
        The nodes, increasing from 0 to L.
    D1 : ndarray
        d/dX at the nodes, (N + 1, N + 1).
    D2 : ndarray
        d^2/dX^2 at the nodes.
    weights : ndarray
        Clenshaw-Curtis weights: sum(weights * f) = integral of f over [0, L].
    """

    def __init__(self, n: int, length: float):
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
            raise ValueError(
                f"the number of Chebyshev intervals must be an integer >= 2, got {n!r}"
            )
        X, D1, w = _unit(int(n))
        scale = float(length)
        self.n = int(n)
        self.length = scale
        self.X = _frozen(scale * X)
        self.D1 = _frozen(D1 / scale)
        self.D2 = _frozen(self.D1 @ self.D1)
        self.weights = _frozen(scale * w)


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


@lru_cache(maxsize=16)
def _unit(n: int):
    """Nodes, d/dX and Clenshaw-Curtis weights on [0, 1], increasing nodes."""
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)  # decreasing on [-1, 1]
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    dx = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    # Clenshaw-Curtis weights on [-1, 1] (Trefethen, clencurt)
    theta = np.pi * j / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    inner = theta[1:-1]
    if n % 2 == 0:
        w[0] = w[n] = 1.0 / (n**2 - 1)
        for k in range(1, n // 2):
            v -= 2.0 * np.cos(2 * k * inner) / (4 * k**2 - 1)
        v -= np.cos(n * inner) / (n**2 - 1)
    else:
        w[0] = w[n] = 1.0 / n**2
        for k in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * k * inner) / (4 * k**2 - 1)
    w[1:-1] = 2.0 * v / n
    # map [-1, 1] (decreasing) to [0, 1] (increasing): X = (1 - x)/2, d/dX = -2 d/dx
    X = (1.0 - x) / 2.0
    return X, -2.0 * D, w / 2.0


def coefficients(values: np.ndarray) -> np.ndarray:
    """Chebyshev coefficients of the interpolant through values at the N + 1 nodes of [0, L].

    ``values`` may have leading dimensions; the last one runs over the nodes. The
    coefficients are those of :func:`numpy.polynomial.chebyshev.chebval` in
    ``s = 1 - 2 X / L`` (the nodes increase in X, so they decrease in s).
    """
    values = np.asarray(values, dtype=float)
    return values @ _to_coefficients(values.shape[-1] - 1).T


def interpolate(values: np.ndarray, X, length: float) -> np.ndarray:
    """The interpolant through values at the nodes of [0, length], evaluated at X."""
    s = 1.0 - 2.0 * np.asarray(X, dtype=float) / length
    return np.polynomial.chebyshev.chebval(s, coefficients(values))


@lru_cache(maxsize=16)
def _to_coefficients(n: int) -> np.ndarray:
    j = np.arange(n + 1)
    T = np.cos(np.pi * np.outer(j, j) / n)
    half = np.where((j == 0) | (j == n), 0.5, 1.0)
    C = (2.0 / n) * T * half[None, :]
    C[0] *= 0.5
    C[n] *= 0.5
    C.setflags(write=False)
    return C


@lru_cache(maxsize=16)
def _to_wall(n: int) -> np.ndarray:
    """Q on [0, 1]: (Q f)_j = integral of the interpolant of f from X_j to 1."""
    C = _to_coefficients(n)
    # antiderivative in s = 1 - 2X, then integral_X^1 f dX' = (1/2) integral_{-1}^{s} f ds'
    A = np.polynomial.chebyshev.chebint(C, lbnd=-1.0)  # (n + 2, n + 1) in s
    s = np.cos(np.pi * np.arange(n + 1) / n)
    Q = 0.5 * np.polynomial.chebyshev.chebvander(s, n + 1) @ A
    Q.setflags(write=False)
    return Q


def to_wall(n: int, length: float) -> np.ndarray:
    """The matrix Q of the integrals from each node to the wall: (Q f)_j = int_{X_j}^L f dX."""
    return length * _to_wall(int(n))

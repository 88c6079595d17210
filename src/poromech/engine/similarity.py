r"""The early boundary layer of a step change of v at an edge: a similarity solution.

After a step of the edge value at t = 0+, and until the layers of the two edges
meet, each edge sees a half-space problem :math:`v_t = (\mathcal{D}(v) v_X)_X`,
:math:`v = v_e` at the edge, :math:`v \to 1` far from it. Its solution is a function
of :math:`s = \xi/\sqrt{t}` alone, with :math:`\xi` the distance from the edge:
:math:`v = F(s)` with

.. math:: (\mathcal{D}(F)\,F')' + \tfrac{s}{2}\,F' = 0, \qquad F(0) = v_e, \quad F(\infty) = 1,

and the layer's share of :math:`\delta = \int (1 - v)\,\mathrm{d}X` is
:math:`I\sqrt{t}` with :math:`I = \int_0^\infty (1 - F)\,\mathrm{d}s` (Boltzmann's
transformation; for the linear model F is an erfc and :math:`I = 2(1 - v_e)\sqrt{\mathcal{D}/\pi}`).
The ODE is solved once per edge value by Chebyshev collocation on a truncated
range of s and Newton's method; the engine starts the time integration from the
superposed layers at the latest time at which they still do not interact.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.special import erfc, erfcinv

from poromech.engine.chebyshev import Chebyshev, coefficients, to_wall

__all__ = ["EdgeLayer", "Rescaled"]

#: Chebyshev intervals on the truncated range of the similarity variable, tried in turn
#: until the last coefficients of F fall below a tolerance (relative to |v_e - 1|):
#: ``SIMILARITY_TOL`` by default, a run's own through :func:`layer_tol`.
SIMILARITY_NODES = (40, 56, 80, 112, 160, 224)
SIMILARITY_TOL = 1e-11
#: A run to ``rtol`` takes its layers to ``LAYER_SHARE * rtol`` (at least as tight as
#: SIMILARITY_TOL): a thousandth of what the run's start resolves (RESOLUTION * rtol, in
#: :mod:`~poromech.engine.start`), so that the layers' error does not show in the run.
LAYER_SHARE = 1e-3


def layer_tol(rtol: float | None) -> float:
    """The tolerance of the edge layers of a run to ``rtol`` (None: the tightest)."""
    return SIMILARITY_TOL if rtol is None else max(SIMILARITY_TOL, LAYER_SHARE * float(rtol))


#: The range of s, in units of sqrt(D) at the largest diffusivity between v_e and 1.
SIMILARITY_RANGE = 14.0
#: Newton's iteration on the similarity ODE: tolerance on the update, iteration cap.
NEWTON_TOL = 1e-12
NEWTON_MAX = 50


@dataclass(frozen=True)
class Rescaled:
    r"""The half-space problem of a step from a uniform :math:`v = a` instead of 1.

    For :math:`w = v/a`, :math:`w_t = (\tilde{\mathcal{D}}(w)\,w_X)_X` with
    :math:`\tilde{\mathcal{D}}(w) = \mathcal{D}(a w)` and far field w = 1, so the
    :class:`EdgeLayer` of this formulation at :math:`w_e = v_e/a` gives
    :math:`v = a\,F(s)`. Its potential is
    :math:`\tilde G(w) = \int_1^w \tilde{\mathcal{D}} = (G(a w) - G(a))/a`.
    """

    formulation: Any
    a: float

    def diffusivity(self, w):
        return self.formulation.diffusivity(self.a * np.asarray(w, dtype=float))

    def potential(self, w):
        f, a = self.formulation, self.a
        return (f.potential(a * np.asarray(w, dtype=float)) - f.potential(a)) / a


class EdgeLayer:
    """The similarity profile F(s), s = distance from the edge / sqrt(t), of one edge.

    Parameters
    ----------
    formulation : Lagrangian
        Gives the diffusivity D(v) and its derivative.
    v_edge : float
        The value of v at the edge after the step (1 gives no layer).
    tol : float
        The accuracy asked of F, relative to |v_e - 1| (:func:`layer_tol`).

    Attributes
    ----------
    integral : float
        I = integral of (1 - F) ds [m/s^(1/2)]: the layer adds I sqrt(t) to delta.
    width : float
        The truncated range of s [m/s^(1/2)]: F = 1 beyond it to round-off.
    """

    def __init__(self, formulation, v_edge: float, tol: float = SIMILARITY_TOL):
        self.v_edge = float(v_edge)
        self.tol = float(tol)
        self.trivial = True
        if self.v_edge == 1.0:
            self.width, self.integral = 0.0, 0.0
            return
        v_range = np.linspace(min(self.v_edge, 1.0), max(self.v_edge, 1.0), 33)
        scale = float(np.sqrt(np.max(formulation.diffusivity(v_range))))
        width = SIMILARITY_RANGE * scale
        # a first, coarse pass finds where F - 1 falls to 1e-6; beyond, F - 1 decays like an
        # erfc at the relaxed diffusivity, and the range is cut where that reaches 1e-15
        self._fit(formulation, SIMILARITY_NODES[0], width, scale)
        far = 2.0 * np.sqrt(float(formulation.diffusivity(1.0)))  # F - 1 ~ erfc(s / far) there
        width = min(width, self.reach(1e-6) + far * (erfcinv(1e-15) - erfcinv(1e-6)))
        for n in SIMILARITY_NODES:
            tail = self._fit(formulation, n, width, scale)
            if tail < self.tol * abs(self.v_edge - 1.0):
                break
        #: The size of the last Chebyshev coefficients: the accuracy of F.
        self.accuracy = float(tail)
        self.integral = -float(self._cheb.weights @ (self._F - 1.0))

    def _fit(self, formulation, n: int, width: float, scale: float) -> float:
        """Solve on n intervals of [0, width]; the size of the last coefficients."""
        cheb = Chebyshev(n, width)
        guess = None if self.trivial else 1.0 + self._previous(cheb.X)  # the last fit, if any
        self._cheb, self.width = cheb, width
        self._F = _solve(formulation, cheb, self.v_edge, scale, guess)
        self._coef = coefficients(self._F - 1.0)
        self.trivial = False
        self._finish()
        return float(np.max(np.abs(self._coef[-4:])))

    def _previous(self, s) -> np.ndarray:
        """F - 1 of the last fit at s (its Chebyshev series; 0 beyond its range)."""
        r = 1.0 - 2.0 * np.minimum(s, self.width) / self.width
        return np.where(s < self.width, np.polynomial.chebyshev.chebval(r, self._coef), 0.0)

    def _finish(self) -> None:
        """Values at the nodes of F - 1, F' and G = int_0^s (F - 1) for interpolation."""
        c = self._cheb
        self._values = np.stack(
            [self._F - 1.0, c.D1 @ self._F, -(to_wall(c.n, self.width) @ (self._F - 1.0))]
        )
        self._values[2] -= self._values[2, 0]  # G(0) = 0
        j = np.arange(c.n + 1)
        self._bary = np.where((j == 0) | (j == c.n), 0.5, 1.0) * (-1.0) ** j

    def _interpolate(self, s, rows: int | slice, sets: bool = False) -> np.ndarray:
        """Barycentric interpolation of the tabulated functions ``rows`` (an index: one, its
        values shaped as s; a slice: several, stacked first) at s (clipped). With ``sets``,
        each row of s along its last axis is a set of its own: the weights of all the points
        are formed at once, and each set's values are exactly those of a call with that set
        alone (one matrix-vector product per set and function)."""
        s = np.asarray(s, dtype=float)
        if s.size and np.all(s >= self.width):  # all clipped to the last node: its values
            return np.multiply.outer(self._values[rows][..., -1], np.ones(s.shape))
        x = np.minimum(s, self.width)
        x = x.reshape(-1, x.shape[-1]) if sets and x.ndim else x.reshape(1, -1)
        d = x[..., None] - self._cheb.X
        exact = d == 0.0
        d[exact] = 1.0
        k = self._bary / d
        values = np.atleast_2d(self._values[rows])
        out = np.empty((values.shape[0], *x.shape))
        for i, y in enumerate(values):
            for j, block in enumerate(k):
                np.dot(block, y, out=out[i, j])
        out /= k.sum(axis=2)
        point, node = np.divmod(np.flatnonzero(exact), exact.shape[-1])  # at a node: its value
        out = out.reshape(values.shape[0], -1)
        out[:, point] = values[:, node]
        return out.reshape(self._values[rows].shape[:-1] + s.shape)

    def excess(self, s) -> np.ndarray:
        """F(s) - 1 (0 beyond the truncated range)."""
        s = np.asarray(s, dtype=float)
        if self.trivial:
            return np.zeros_like(s)
        return np.where(s < self.width, self._interpolate(s, 0), 0.0)

    def slope(self, s) -> np.ndarray:
        """dF/ds [s^(1/2)/m]."""
        s = np.asarray(s, dtype=float)
        if self.trivial:
            return np.zeros_like(s)
        return np.where(s < self.width, self._interpolate(s, 1), 0.0)

    def cumulative(self, s, sets: bool = False) -> np.ndarray:
        """G(s) = integral_0^s (F - 1) ds' (-I beyond the truncated range); with ``sets``,
        each row of s as :meth:`profile` takes it."""
        s = np.asarray(s, dtype=float)
        if self.trivial:
            return np.zeros_like(s)
        return self._interpolate(s, 2, sets)

    def profile(self, s) -> np.ndarray:
        """(F(s) - 1, dF/ds, G(s)) stacked, (3, *s.shape): :meth:`excess`, :meth:`slope` and
        :meth:`cumulative` in one interpolation, each row of s (its last axis) as they give
        it alone, to the last bit."""
        s = np.asarray(s, dtype=float)
        if self.trivial:
            return np.zeros((3, *s.shape))
        out = self._interpolate(s, slice(0, 3), sets=True)
        out[:2] = np.where(s < self.width, out[:2], 0.0)
        return out

    def reach(self, tol: float) -> float:
        """An s beyond which |F - 1| < tol * |v_e - 1| [m/s^(1/2)].

        The first node of the layer's grid past the last node where |F - 1| is
        larger (conservative by at most one node spacing).
        """
        if self.trivial:
            return 0.0
        big = np.nonzero(np.abs(self._values[0]) >= tol * abs(self.v_edge - 1.0))[0]
        X = self._cheb.X
        return float(X[min(big[-1] + 1, X.size - 1)]) if big.size else 0.0


def _solve(formulation, cheb: Chebyshev, v_edge: float, scale: float, guess=None) -> np.ndarray:
    """F at the nodes of [0, width]: Newton on the collocated ODE, from a guess or an erfc."""
    s = cheb.X
    D1 = cheb.D1
    inner = slice(1, -1)
    d_edge = float(formulation.diffusivity(v_edge))
    spread = np.sqrt(max(d_edge, scale**2 * 1e-6))
    F = 1.0 + (v_edge - 1.0) * erfc(s / (2.0 * spread)) if guess is None else guess.copy()
    F[0], F[-1] = v_edge, 1.0

    D2 = cheb.D2

    def residual(F):  # (D(F) F')' = G(F)'' with G the Kirchhoff potential
        return (D2 @ formulation.potential(F) + 0.5 * s * (D1 @ F))[inner]

    r = residual(F)
    for _ in range(NEWTON_MAX):
        A = D2 * formulation.diffusivity(F)[None, :] + 0.5 * s[:, None] * D1
        step = np.linalg.solve(A[inner, inner], -r)
        # damped: halve until the residual falls and v stays where D is defined
        lam = 1.0
        while True:
            trial = F.copy()
            trial[inner] += lam * step
            with np.errstate(invalid="ignore", divide="ignore"):
                r_trial = residual(trial)
            if np.all(np.isfinite(r_trial)) and (
                np.linalg.norm(r_trial) < np.linalg.norm(r) or lam < 1e-3
            ):
                break
            lam *= 0.5
        if not np.all(np.isfinite(r_trial)):
            break
        F, r = trial, r_trial
        if np.max(np.abs(lam * step)) < NEWTON_TOL * abs(v_edge - 1.0):
            return F
        if lam < 1e-3:  # stalled at round-off: no damped step lowers the residual
            return F
    raise ValueError(
        f"the engine's start did not converge: the similarity solution of the edge layer "
        f"(v = {v_edge:g}) assumes a diffusivity smooth across the layer, and this model's "
        "jumps or turns too sharply there (such as a recompression law loaded past its "
        'preconsolidation stress, where its two lines meet); solve it with method="finite-volume"'
    )

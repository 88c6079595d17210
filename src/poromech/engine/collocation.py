r"""The Lagrangian problem collocated on Chebyshev nodes: residual, dense Jacobian, fields.

At the N + 1 Gauss-Lobatto nodes of [0, L] (:mod:`~poromech.engine.chebyshev`),
with :math:`D_1` the differentiation matrix, the Darcy flux at the nodes is the
derivative of the Kirchhoff potential :math:`G(v) = \int_1^v \mathcal{D}\,\mathrm{d}v`,
:math:`w = -D_1 G(v)`, and the interior nodes obey

.. math:: \dot v_j = -(D_1 w)_j = (D_1 D_1 G(v))_j, \qquad j = 1, \dots, N-1 .

In the continuum :math:`w = -\mathcal{D}(v)\,v_X = -G_X`; collocated, the
interpolant of G is differentiated instead of that of v. Where D nearly vanishes
at an edge (the pores closing under Kozeny-Carman, Hencky's stiffness at M/e) v
steepens without bound there while G stays smooth (G is linear in X at steady
state, and the steady states are then exact at the nodes): the flux through the
edge stays right, and few nodes resolve the layer.

The boundary values are eliminated: v_0 and (under an imposed pressure drop)
v_N are the known edge values; under an imposed flux v_N solves
:math:`(D_1 G(v))_N = -q`, an equation monotone in v_N (G increases), so that its
root on the stable branch is unique (none: the wall has closed); w_N = q is
imposed exactly, and the Jacobian carries dv_N/dv_j by implicit differentiation.
The unknowns are the interior values, the Jacobian is dense,

.. math:: \frac{\partial \dot v}{\partial v} = D_1 D_1\,\mathrm{diag}(\mathcal{D}(v))

restricted to the interior (plus the wall column under an imposed flux).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from poromech import fields
from poromech.engine.chebyshev import Chebyshev, to_wall
from poromech.engine.formulation import Edges, Lagrangian

__all__ = ["DEFAULT_NODES", "Collocation"]

#: Default number of Chebyshev intervals (N; N + 1 nodes, N - 1 unknowns).
DEFAULT_NODES = 32
#: Newton's iteration for the wall value under an imposed flux (safeguarded by bisection).
WALL_TOL = 1e-15
WALL_MAX = 60
#: A few units of rounding: the wall's potential equals its target to this, relative.
ROUND = 4.0 * np.finfo(float).eps


class Collocation:
    """The semi-discrete Lagrangian problem on N + 1 Chebyshev nodes.

    Parameters
    ----------
    formulation : Lagrangian
    nodes : int
        N, the number of Chebyshev intervals.
    flux_wall : bool
        Whether the wall condition is an imposed flux (else the wall value is known).
    """

    def __init__(self, formulation: Lagrangian, nodes: int, flux_wall: bool):
        self.f = formulation
        self.cheb = Chebyshev(nodes, formulation.length)
        self.n = self.cheb.n
        self.flux_wall = bool(flux_wall)
        self.Q = to_wall(self.n, formulation.length)
        self._wall_guess = 1.0

    @property
    def size(self) -> int:
        """The number of unknowns, N - 1 (the interior nodes)."""
        return self.n - 1

    # --- the state ------------------------------------------------------------------
    def full(self, u: np.ndarray, e: Edges) -> np.ndarray:
        """v at all the nodes from the interior values and the boundary data."""
        v = np.empty(self.n + 1)
        v[0] = e.v_left
        v[1:-1] = u
        v[-1] = self.wall_value(v, e.flux) if self.flux_wall else e.v_right
        return v

    def wall_value(self, v: np.ndarray, q: float) -> float:
        """The wall value v_N with (D_1 G(v))_N = -q, the rest of v given (NaN if none).

        G(v_N) = (-q - sum_{j<N} (D_1)_{Nj} G(v_j)) / (D_1)_{NN} has one root at most on
        the stable branch (G increases with v): Newton's method from the last wall value,
        kept inside the bracket [v(phi = 0), the tension limit] by bisection. No root: the
        imposed flux needs a wall porosity below zero (the wall has closed, above the
        largest steady flux) or past the tension limit.
        """
        d_row = self.cheb.D1[-1]
        f = self.f
        target = (-q - float(d_row[:-1] @ f.potential(v[:-1]))) / float(d_row[-1])
        lo, hi = self._bounds
        g_lo, g_hi = self._potential_bounds
        if not (np.isfinite(target) and g_lo < target < g_hi):
            return float("nan")
        x = min(max(self._wall_guess, lo), hi)
        if not lo < x < hi:
            x = 0.5 * (lo + hi)
        for _ in range(WALL_MAX):
            r = float(f.potential(x)) - target
            if abs(r) <= ROUND * abs(target):  # G(x) = target to rounding
                break
            if r > 0:
                hi = x
            else:
                lo = x
            d = float(f.diffusivity(x))
            step = r / d if d > 0 else np.inf
            new = x - step
            if not lo <= new <= hi:  # outside the bracket: bisect instead
                new = 0.5 * (lo + hi)
                step = x - new
            x = new
            if abs(step) < WALL_TOL * max(abs(x), 1.0) or hi - lo < WALL_TOL * max(abs(x), 1.0):
                break
        else:
            return float("nan")
        self._wall_guess = x
        return x

    @cached_property
    def _bounds(self) -> tuple[float, float]:
        return self.f.v_bounds()

    @cached_property
    def _potential_bounds(self) -> tuple[float, float]:
        """G at the ends of the stable branch (an infinite one where the law gives none)."""
        with np.errstate(all="ignore"):
            g_lo, g_hi = (float(g) for g in self.f.potential(np.array(self._bounds)))
        return (g_lo if np.isfinite(g_lo) else -np.inf, g_hi if np.isfinite(g_hi) else np.inf)

    # --- the system -----------------------------------------------------------------
    def fluxes(self, v: np.ndarray, e: Edges):
        """(dv/dX, w) at the nodes, w = -D_1 G(v); w_N = q exactly under an imposed flux."""
        g = self.cheb.D1 @ v
        w = -(self.cheb.D1 @ self.f.potential(v))
        if self.flux_wall:
            w[-1] = e.flux
        return g, w

    def rhs(self, u: np.ndarray, e: Edges) -> np.ndarray:
        """dv/dt at the interior nodes."""
        v = self.full(u, e)
        _, w = self.fluxes(v, e)
        return -(self.cheb.D1[1:-1] @ w)

    def rhs_stages(self, U: np.ndarray, edges: list[Edges]) -> np.ndarray:
        """dv/dt at the interior nodes for several states at once (rows of U), one Edges each."""
        V = np.empty((U.shape[0], self.n + 1))
        V[:, 1:-1] = U
        V[:, 0] = [e.v_left for e in edges]
        if self.flux_wall:
            V[:, -1] = [self.wall_value(v, e.flux) for v, e in zip(V, edges, strict=True)]
        else:
            V[:, -1] = [e.v_right for e in edges]
        W = -(self.f.potential(V) @ self.cheb.D1.T)
        if self.flux_wall:
            W[:, -1] = [e.flux for e in edges]
        return -(W @ self.cheb.D1[1:-1].T)

    def jacobian(self, u: np.ndarray, e: Edges) -> np.ndarray:
        """The dense Jacobian of :meth:`rhs` with respect to the interior values."""
        v = self.full(u, e)
        D1 = self.cheb.D1
        d = self.f.diffusivity(v)
        inner = D1 * d[None, :]  # -dw/dv
        if not self.flux_wall:
            return (D1[1:-1] @ inner)[:, 1:-1]
        inner[-1] = 0.0  # w_N = q does not depend on v
        A = D1[1:-1] @ inner
        dwall = -D1[-1, 1:-1] * d[1:-1] / (D1[-1, -1] * d[-1])  # from (D_1 G(v))_N = -q
        return A[:, 1:-1] + np.outer(A[:, -1], dwall)

    # --- observables ----------------------------------------------------------------
    def fields(self, v: np.ndarray, w: np.ndarray, load: float, u_s=None) -> dict:
        """Every field of the state v, with the Darcy flux w at the nodes.

        Returns the fields of :func:`poromech.fields.node_fields` on the nodes,
        empty ``x_faces``/``X_faces`` (no cells), and the scalars delta, flux,
        pressure_drop and load. The displacement u_s(X) = -int_X^L (v - 1) dX'
        (u_s(L) = 0, delta = u_s(0)) is integrated from v unless given.
        """
        f = self.f
        X = self.cheb.X
        if u_s is None:
            u_s = -(self.Q @ (v - 1.0))
        zeta = X + u_s if f.exact else X
        phi = f.phi_of_v(v)
        q = float(w[-1])  # at the wall v_s = 0: the total flux is the Darcy flux
        out = fields.node_fields(f.model, zeta, phi, u_s, w, q)
        out["x_faces"] = out["X_faces"] = np.empty(0)
        out.update(
            delta=float(u_s[0]),
            flux=q,
            pressure_drop=f.pressure_drop(load, float(v[-1])),
            load=float(load),
        )
        return out

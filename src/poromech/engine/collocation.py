r"""The Lagrangian problem collocated on Chebyshev nodes: residual, dense Jacobian, fields.

At the N + 1 Gauss-Lobatto nodes of [0, L] (:mod:`~poromech.engine.chebyshev`),
with :math:`D_1` the differentiation matrix, the Darcy flux at the nodes is
:math:`w = -\mathcal{D}(v)\,D_1 v` and the interior nodes obey

.. math:: \dot v_j = -(D_1 w)_j, \qquad j = 1, \dots, N-1 .

The boundary values are eliminated: v_0 and (under an imposed pressure drop)
v_N are the known edge values; under an imposed flux v_N solves the scalar
equation :math:`-\mathcal{D}(v_N)\,(D_1 v)_N = q` (Newton's method), w_N = q is
imposed exactly, and the Jacobian carries dv_N/dv_j by implicit
differentiation. The unknowns are the interior values, the Jacobian is dense,

.. math:: \frac{\partial \dot v}{\partial v} = D_1\left(\mathrm{diag}(\mathcal{D})\,D_1
          + \mathrm{diag}(\mathcal{D}'(v)\,D_1 v)\right)

restricted to the interior (plus the wall column under an imposed flux).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from poromech import fields
from poromech.engine.chebyshev import Chebyshev, to_wall
from poromech.engine.formulation import Edges, Lagrangian

__all__ = ["DEFAULT_NODES", "Collocation"]

#: Default number of Chebyshev intervals (N; N + 1 nodes, N - 1 unknowns).
DEFAULT_NODES = 32
#: Newton's iteration for the wall value under an imposed flux.
WALL_TOL = 1e-15
WALL_MAX = 30
#: Porosities scanned for a bracket of the wall value when Newton's method fails.
WALL_SCAN = 200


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
        """The wall value v_N with -D(v_N) (D_1 v)_N = q, the rest of v given (NaN if none).

        Newton's method from the last wall value, then from the neighbouring node;
        if both fail, a bracketing search over the values of v where the porosity
        lies in (0, 1), closest to the neighbour first. Only roots where raising v_N
        lowers the flux (the diffusive branch, d/dv_N [D(v_N)(D_1 v)_N] > 0) count.
        """
        d_row = self.cheb.D1[-1]
        a = float(d_row[:-1] @ v[:-1])
        b = float(d_row[-1])
        for x in (self._wall_guess, float(v[-2])):
            root = self._wall_newton(a, b, q, x)
            if np.isfinite(root):
                self._wall_guess = root
                return root
        root = self._wall_bracket(a, b, q, float(v[-2]))
        if np.isfinite(root):
            self._wall_guess = root
        return root

    def _wall_residual(self, x, a: float, b: float, q: float):
        return self.f.diffusivity(x) * (a + b * x) + q

    def _wall_newton(self, a: float, b: float, q: float, x: float) -> float:
        f = self.f
        if not np.isfinite(x):
            return float("nan")
        for _ in range(WALL_MAX):
            g = a + b * x
            d = float(f.diffusivity(x))
            slope = float(f.ddiffusivity(x)) * g + d * b
            step = (d * g + q) / slope
            x -= step
            if not np.isfinite(x):
                return float("nan")
            if abs(step) < WALL_TOL * max(abs(x), 1.0):
                return x if slope > 0 else float("nan")  # the diffusive branch only
        return float("nan")

    def _wall_bracket(self, a: float, b: float, q: float, near: float) -> float:
        phi = np.linspace(0.0, 1.0, WALL_SCAN + 2)[1:-1]
        x = np.sort(self.f.v_of_phi(phi))
        with np.errstate(all="ignore"):
            r = self._wall_residual(x, a, b, q)
        # the diffusive branch: the residual increases through the root
        change = np.nonzero(np.isfinite(r[:-1] * r[1:]) & (r[:-1] <= 0) & (r[1:] >= 0))[0]
        if change.size == 0:
            return float("nan")
        i = change[np.argmin(np.abs(x[change] - near))]
        return float(brentq(self._wall_residual, x[i], x[i + 1], args=(a, b, q), xtol=1e-15))

    # --- the system -----------------------------------------------------------------
    def fluxes(self, v: np.ndarray, e: Edges):
        """(dv/dX, w) at the nodes; w_N = q exactly under an imposed flux."""
        g = self.cheb.D1 @ v
        w = -self.f.diffusivity(v) * g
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
        W = -self.f.diffusivity(V) * (V @ self.cheb.D1.T)
        if self.flux_wall:
            W[:, -1] = [e.flux for e in edges]
        return -(W @ self.cheb.D1[1:-1].T)

    def jacobian(self, u: np.ndarray, e: Edges) -> np.ndarray:
        """The dense Jacobian of :meth:`rhs` with respect to the interior values."""
        v = self.full(u, e)
        D1 = self.cheb.D1
        g = D1 @ v
        d = self.f.diffusivity(v)
        inner = d[:, None] * D1
        inner[np.diag_indices_from(inner)] += self.f.ddiffusivity(v) * g
        if not self.flux_wall:
            return (D1[1:-1] @ inner)[:, 1:-1]
        inner[-1] = 0.0  # w_N = q does not depend on v
        A = D1[1:-1] @ inner
        slope = float(self.f.ddiffusivity(v[-1])) * g[-1] + d[-1] * D1[-1, -1]
        dwall = -D1[-1, 1:-1] / slope  # dv_N/dv_j from -D(v_N)(D_1 v)_N = q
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

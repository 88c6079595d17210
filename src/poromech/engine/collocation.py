r"""The Lagrangian problem collocated on Chebyshev nodes: residual, dense Jacobian, fields.

At the N + 1 Gauss-Lobatto nodes of [0, L] (:mod:`~poromech.engine.chebyshev`),
with :math:`D_1` the differentiation matrix, the Darcy flux at the nodes is the
derivative of the Kirchhoff potential :math:`G(v) = \int_1^v \mathcal{D}\,\mathrm{d}v`,
:math:`w = -D_1 g` with :math:`g_j = G(v_j)`, and the interior nodes obey

.. math:: \dot v_j = -(D_1 w)_j = (D_1 D_1 g)_j, \qquad j = 1, \dots, N-1 .

In the continuum :math:`w = -\mathcal{D}(v)\,v_X = -G_X`; collocated, the
interpolant of G is differentiated instead of that of v. Where D nearly vanishes
at an edge (the pores closing under Kozeny-Carman, Hencky's stiffness at M/e) v
steepens without bound there while G stays smooth (G is linear in X at steady
state, and the steady states are then exact at the nodes): the flux through the
edge stays right, and few nodes resolve the layer.

**The edges are eliminated in the potential.** Each edge holds either its value
(an applied effective stress: g = G(v), known) or its Darcy flux,
:math:`(D_1 g)_e = -w_e`, a condition *linear* in g. So the edges' potentials are
a fixed linear function of the interior ones and of the boundary data c(t),
:math:`g = E\,g_\mathrm{int} + F\,c`, and

.. math:: \dot v_\mathrm{int} = K\,G(v_\mathrm{int}) + K_c\,c(t), \qquad
          \frac{\partial \dot v_\mathrm{int}}{\partial v_\mathrm{int}} =
          K\,\mathrm{diag}(\mathcal{D}(v_\mathrm{int})),

with K = (D_1 D_1 E) and K_c = (D_1 D_1 F) on the interior rows, constant matrices:
no edge value is solved for to advance the state. The edge *value* under a flux,
v_e = G^{-1}(g_e), is needed only where the fields are read (monotone: G increases
on the stable branch, so the root is unique, and there is none when g_e lies past
G's range: the pores there have closed, or the tension limit is passed). The edge
conditions (:data:`EDGE_KINDS`):

* ``"values"``: a load at the free edge and a pressure drop at the wall (Eq. 37).
* ``"wall flux"``: a load at the free edge and the total flux q = w(L) at the wall
  (a fluid-driven flux; a sample drained through the piston only, q = 0).
* ``"fluxes"``: an imposed displacement over an impermeable wall: w(L) = q = 0 and
  the piston's Darcy flux w(0) = q - d delta/dt (delta' = w(L) - w(0), Eqs. 31c, 35).
* ``"tied"``: an imposed displacement drained through both faces: the two edges
  carry the same effective stress (no pressure drop), one unknown value, and
  w(L) - w(0) = d delta/dt.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from poromech import fields
from poromech.engine.chebyshev import Chebyshev, to_wall
from poromech.engine.formulation import (
    POTENTIAL_NODES,
    POTENTIAL_POINTS,
    POTENTIAL_WEIGHTS,
    Edges,
    Lagrangian,
    potential_rule,
)

__all__ = ["DEFAULT_NODES", "EDGE_KINDS", "Collocation", "edge_kind"]

#: Default number of Chebyshev intervals (N; N + 1 nodes, N - 1 unknowns).
DEFAULT_NODES = 32
#: The edge conditions the collocation eliminates (see the module docstring).
EDGE_KINDS = ("values", "wall flux", "fluxes", "tied")
#: Newton's iteration for an edge value from its potential (safeguarded by bisection).
EDGE_TOL = 1e-15
EDGE_MAX = 60
#: Panels of the potential's range (see ``Collocation._potential_bounds``).
PANELS = 12
#: A few units of rounding: an edge's potential equals its target to this, relative.
ROUND = 4.0 * np.finfo(float).eps


def edge_kind(e: Edges) -> str:
    """Which of :data:`EDGE_KINDS` the boundary data ``e`` impose."""
    if e.rate is None:
        return "values" if e.flux is None else "wall flux"
    return "tied" if e.flux is None else "fluxes"


class Collocation:
    """The semi-discrete Lagrangian problem on N + 1 Chebyshev nodes.

    Parameters
    ----------
    formulation : Lagrangian
    nodes : int
        N, the number of Chebyshev intervals.
    kind : str
        The edge conditions, one of :data:`EDGE_KINDS`.
    points : int, optional
        The points of the potential's Gauss-Legendre rule (16 by default; see
        :func:`~poromech.engine.formulation.potential_points`).
    """

    def __init__(
        self, formulation: Lagrangian, nodes: int, kind: str, points: int = POTENTIAL_POINTS
    ):
        if kind not in EDGE_KINDS:
            raise ValueError(f"unknown edge conditions {kind!r}; choose one of {EDGE_KINDS}")
        self.f = formulation
        self.points = int(points)
        self.rule = potential_rule(self.points)
        self.cheb = Chebyshev(nodes, formulation.length)
        self.n = self.cheb.n
        self.kind = kind
        self.Q = to_wall(self.n, formulation.length)
        E, F = _elimination(self.cheb.D1, kind)
        D2 = self.cheb.D2[1:-1]
        self.K, self.Kc = D2 @ E, D2 @ F  # dv/dt = K g_int + Kc c
        self.W, self.Wc = -(self.cheb.D1 @ E), -(self.cheb.D1 @ F)  # w = W g_int + Wc c
        self.P, self.R = E[[0, -1]], F[[0, -1]]  # the edges' potentials
        self._data_memo: tuple = (None, None)
        self._open_memo: tuple = (None, None)
        if kind != "values":  # an edge under a flux is open while its potential is in range
            self._potential_bounds  # noqa: B018  (now, not inside a step's checks)

    def potential(self, v):
        """G(v) by this collocation's rule (:meth:`Lagrangian.potential` with ``points``)."""
        return self.f.potential(v, self.points)

    @property
    def size(self) -> int:
        """The number of unknowns, N - 1 (the interior nodes)."""
        return self.n - 1

    # --- the boundary data -------------------------------------------------------------
    def data(self, e: Edges) -> np.ndarray:
        """The boundary data c of the elimination: G of an imposed edge value, minus an
        imposed Darcy flux, or the rate d delta/dt (``"tied"``)."""
        memo = self._data_memo  # (read once: solves on threads may share this collocation)
        if memo[0] == e:
            return memo[1]
        if self.kind == "values":
            c = self.potential(np.array([e.v_left, e.v_right]))
        elif self.kind == "wall flux":
            c = np.array([float(self.potential(e.v_left)), -e.flux])
        elif self.kind == "fluxes":
            c = np.array([-(e.flux - e.rate), -e.flux])
        else:
            c = np.array([e.rate, 0.0])
        self._data_memo = (e, c)
        return c

    # --- the state ------------------------------------------------------------------
    def edge_potentials(self, u: np.ndarray, e: Edges) -> np.ndarray:
        """(g_0, g_N), the potentials at the two edges."""
        return self.P @ self.potential(u) + self.R @ self.data(e)

    def states(self, U: np.ndarray, edges: list[Edges]) -> tuple[np.ndarray, np.ndarray]:
        """v and the Darcy flux w at all the nodes for several states (rows of U), one Edges
        each: the edge values imposed, or the roots of G(v) = g there (NaN where none), all
        found at once; imposed edge fluxes exactly."""
        U = np.atleast_2d(U)
        G = self.potential(U)
        C = np.array([self.data(e) for e in edges])
        V = np.empty((U.shape[0], self.n + 1))
        V[:, 1:-1] = U
        W = G @ self.W.T + C @ self.Wc.T
        if self.kind in ("values", "wall flux"):
            V[:, 0] = [e.v_left for e in edges]
        if self.kind == "values":
            V[:, -1] = [e.v_right for e in edges]
            return V, W
        g = G @ self.P.T + C @ self.R.T
        if self.kind == "wall flux":
            V[:, -1] = self.inverse_potential(g[:, 1])
        else:
            V[:, [0, -1]] = self.inverse_potential(g)
        if self.kind in ("wall flux", "fluxes"):
            W[:, -1] = [e.flux for e in edges]
        if self.kind == "fluxes":
            W[:, 0] = [e.flux - e.rate for e in edges]
        return V, W

    def full(self, u: np.ndarray, e: Edges) -> np.ndarray:
        """v at all the nodes from the interior values and the boundary data."""
        return self.states(u, [e])[0][0]

    def edges_open(self, u: np.ndarray, e: Edges) -> tuple[bool, bool]:
        """Whether each edge has a value on the stable branch (always, where it is imposed):
        an edge under a flux closes when its potential leaves the range of G."""
        if self.kind == "values":
            return True, True
        key = (np.asarray(u, dtype=float).tobytes(), e)
        memo = self._open_memo  # (read once, as the data's)
        if memo[0] == key:  # the wall's and the piston's checks of one step
            return memo[1]
        g_lo, g_hi = self._potential_bounds
        g = self.edge_potentials(u, e)
        inside = (g_lo < g) & (g < g_hi)
        found = (self.kind == "wall flux" or bool(inside[0]), bool(inside[1]))
        self._open_memo = (key, found)
        return found

    def inverse_potential(self, target: np.ndarray) -> np.ndarray:
        """v with G(v) = target, elementwise on the stable branch (NaN where none).

        G increases with v: Newton's method from v = 1, kept inside the bracket
        [v(phi = 0), the tension limit] by bisection.
        """
        target = np.asarray(target, dtype=float)
        f = self.f
        lo0, hi0 = self._bounds
        g_lo, g_hi = self._potential_bounds
        ok = np.isfinite(target) & (g_lo < target) & (target < g_hi)
        lo = np.full(target.shape, lo0)
        hi = np.full(target.shape, hi0)
        x = np.clip(np.ones(target.shape), lo0, hi0)
        x = np.where((lo < x) & (x < hi), x, 0.5 * (lo + hi))
        t = np.where(ok, target, 0.0)
        done = ~ok
        for _ in range(EDGE_MAX):
            r = self.potential(x) - t
            done |= np.abs(r) <= ROUND * np.abs(t)
            if done.all():
                break
            hi = np.where(r > 0, x, hi)
            lo = np.where(r > 0, lo, x)
            d = f.diffusivity(x)
            with np.errstate(divide="ignore", invalid="ignore"):
                new = np.where(d > 0, x - r / d, np.nan)
            outside = ~((lo <= new) & (new <= hi))
            new = np.where(outside, 0.5 * (lo + hi), new)
            small = np.abs(new - x) < EDGE_TOL * np.maximum(np.abs(new), 1.0)
            x = np.where(done, x, new)
            done |= small | (hi - lo < EDGE_TOL * np.maximum(np.abs(x), 1.0))
            if done.all():
                break
        else:
            x = np.where(done, x, np.nan)
        return np.where(ok, x, np.nan)

    @cached_property
    def _bounds(self) -> tuple[float, float]:
        return self.f.v_bounds()

    @cached_property
    def _potential_bounds(self) -> tuple[float, float]:
        """G at the ends of the stable branch (an infinite one where the law gives none).

        The range can be wide (J up to 1e6 without a tension limit), where the potential's
        single rule does not hold: Gauss-Legendre on panels growing geometrically from
        v = 1, where D is largest. The range is widened to the single rule's values at the
        ends, so that every potential the rule gives on the stable branch lies inside.
        """
        lo, hi = self._bounds
        f = self.f
        ends = []
        for end in (lo, hi):
            cuts = 1.0 + (end - 1.0) * np.array([0.0, *np.geomspace(1e-9, 1.0, PANELS)])
            a, b = cuts[:-1, None], cuts[1:, None]
            v = a + (b - a) * POTENTIAL_NODES  # (panels, nodes)
            with np.errstate(all="ignore"):
                try:
                    g = float(np.sum((b - a)[:, 0] * (f.diffusivity(v) @ POTENTIAL_WEIGHTS)))
                    single = float(self.potential(end))
                except Exception:  # noqa: BLE001  a law that cannot go there: no end
                    g = single = np.nan
            ends.append((g, single))
        (g_lo, s_lo), (g_hi, s_hi) = ends
        g_lo = np.nanmin([g_lo, s_lo]) if np.isfinite([g_lo, s_lo]).any() else np.nan
        g_hi = np.nanmax([g_hi, s_hi]) if np.isfinite([g_hi, s_hi]).any() else np.nan
        return (g_lo if np.isfinite(g_lo) else -np.inf, g_hi if np.isfinite(g_hi) else np.inf)

    # --- the system -----------------------------------------------------------------
    def fluxes(self, u: np.ndarray, e: Edges) -> np.ndarray:
        """The Darcy flux w at the nodes, w = -D_1 g; imposed edge fluxes exactly."""
        return self.states(u, [e])[1][0]

    def rhs(self, u: np.ndarray, e: Edges) -> np.ndarray:
        """dv/dt at the interior nodes."""
        return self.K @ self.potential(u) + self.Kc @ self.data(e)

    def rhs_stages(self, U: np.ndarray, edges: list[Edges]) -> np.ndarray:
        """dv/dt at the interior nodes for several states at once (rows of U), one Edges each."""
        C = np.array([self.data(e) for e in edges])
        return self.potential(U) @ self.K.T + C @ self.Kc.T

    def jacobian(self, u: np.ndarray, e: Edges) -> np.ndarray:
        """The dense Jacobian of :meth:`rhs` with respect to the interior values."""
        return self.K * self.f.diffusivity(u)[None, :]

    # --- observables ----------------------------------------------------------------
    def fields(self, V: np.ndarray, W: np.ndarray, loads=None, U_s=None, force=None) -> dict:
        """Every field of the states V (rows), with their Darcy fluxes W at the nodes.

        Returns the fields of :func:`poromech.fields.node_fields` on the nodes, one row
        per state, empty ``x_faces``/``X_faces`` (no cells), and the series delta, flux,
        pressure_drop and load. ``loads`` are the applied loads, one per state; None under
        displacement control, where the load is the reaction, the effective stress at the
        free edge. The displacement u_s(X) = -int_X^L (v - 1) dX' (u_s(L) = 0,
        delta = u_s(0)) is integrated from v unless given. With a body force ``force``
        (linear kinematics: :meth:`Lagrangian.body_force_of`), W are the potential's fluxes
        -G_X, the Darcy flux is W - b, and the pore pressure is the excess over the
        hydrostatic.
        """
        f = self.f
        V, W = np.atleast_2d(V), np.atleast_2d(W)
        U_s = -((V - 1.0) @ self.Q.T) if U_s is None else np.atleast_2d(U_s)
        zeta = self.cheb.X + U_s if f.exact else np.broadcast_to(self.cheb.X, V.shape)
        phi = f.phi_of_v(V)
        below, weight = 0.0, 0.0
        if force is not None:
            m = f.model
            W = W - float(force.drift(m, m.phi0))
            below = force.per_length(m) * (f.length - self.cheb.X)
            weight = float(force.weight(m))
        q = W[:, -1]  # at the wall v_s = 0: the total flux is the Darcy flux
        out = fields.node_fields(f.model, zeta, phi, U_s, W, q, below)
        load = out["sigma_xx"][:, 0] if loads is None else np.asarray(loads, dtype=float)
        empty = np.empty((V.shape[0], 0))
        out.update(
            x_faces=empty,
            X_faces=empty,
            delta=U_s[:, 0].copy(),
            flux=q.copy(),
            pressure_drop=load - out["sigma_xx"][:, -1] - weight,
            load=np.array(load, dtype=float),
        )
        return out


def _elimination(D1: np.ndarray, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """E, F with g = E g_int + F c at all the nodes for the edge conditions ``kind``."""
    n = D1.shape[0] - 1
    m = n - 1
    inner = slice(1, -1)
    E = np.zeros((n + 1, m))
    E[inner] = np.eye(m)
    F = np.zeros((n + 1, 2))
    if kind == "values":  # g_0 = c_0, g_N = c_1
        F[0, 0] = F[-1, 1] = 1.0
    elif kind == "wall flux":  # g_0 = c_0; (D1 g)_N = c_1
        F[0, 0] = 1.0
        E[-1] = -D1[-1, inner] / D1[-1, -1]
        F[-1] = [-D1[-1, 0] / D1[-1, -1], 1.0 / D1[-1, -1]]
    elif kind == "fluxes":  # (D1 g)_0 = c_0, (D1 g)_N = c_1
        A = D1[np.ix_([0, -1], [0, -1])]
        A_inv = np.linalg.inv(A)
        E[[0, -1]] = -A_inv @ D1[[0, -1], inner]
        F[[0, -1]] = A_inv
    else:  # g_0 = g_N; (D1 g)_0 - (D1 g)_N = c_0
        s = D1[0, 0] + D1[0, -1] - D1[-1, 0] - D1[-1, -1]
        E[0] = E[-1] = -(D1[0, inner] - D1[-1, inner]) / s
        F[0, 0] = F[-1, 0] = 1.0 / s
    return E, F

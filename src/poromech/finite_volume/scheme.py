r"""Finite-volume semi-discretisation on the moving grid (paper Appendix C).

The unknowns are the fluid volume per unit area in each cell,
:math:`c_i = \phi_{f,i}\,\Delta x_i` with :math:`\Delta x_i = (L-\delta)\,h_i`,
and the position of the free edge :math:`\delta`. Integrating Eq. 31a over a
moving cell (Eq. C7, multiplied through by :math:`\Delta x_i`) gives

.. math:: \dot c_i = F_{i-1/2} - F_{i+1/2}, \qquad
          F = \phi_f\,(q - \dot x_f) + (1-\phi_f)\,w,

with the Darcy flux :math:`w = \phi_f(v_f - v_s) = -(k/\mu)\,\partial_x\sigma'_{xx}`
(Eqs. 10, 31d), the face velocity :math:`\dot x_f = (1-\xi_f)\dot\delta` (Eq. C1)
and the edge velocity (Eqs. 31c, 35, C8)

.. math:: \dot\delta = v_s(\delta) = q - w(\delta) = w(L) - w(\delta).

At both edges the flux through the face is the Darcy flux. With these
unknowns the solid volume :math:`(L-\delta) - \sum_i c_i` (Eq. 41) is a
linear invariant of the semi-discrete system, which implicit linear multistep
integrators conserve to round-off.

Face values are centred (linear interpolation of the neighbouring cells) and
gradients are centred differences between cell centres; at the edges the
gradient comes from the quadratic through the boundary value and the first two
cell averages. The scheme is second order on the smoothly graded grid. Under
linear kinematics (Eq. 43a) the domain is fixed, ``L - delta`` is replaced by
``L``, the advective terms vanish and the flux is :math:`(1-\phi_{f,0})\,w`;
``delta`` then follows :math:`u_s(0,t)` (Eq. 46).

Everything here is a function of plain arrays and the model's laws.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from poromech.finite_volume.grid import Geometry, Grid
from poromech.models import Model

if TYPE_CHECKING:
    import scipy.sparse as sp


def _edge_quadratic(h1: float, h2: float):
    """Rows (a1, a2), (b1, b2): the quadratic phi = pb + alpha z + beta z^2 whose averages over
    [0, h1] and [h1, h1 + h2] are c1, c2 has alpha = a1 (c1 - pb) + a2 (c2 - pb) and
    beta = b1 (c1 - pb) + b2 (c2 - pb); (a1, a2) is the edge stencil of the grid."""
    m11, m12 = h1 / 2.0, h1**2 / 3.0
    m21, m22 = (2.0 * h1 + h2) / 2.0, ((h1 + h2) ** 3 - h1**3) / (3.0 * h2)
    det = m11 * m22 - m12 * m21
    return (m22 / det, -m12 / det), (-m21 / det, m11 / det)


@lru_cache(maxsize=64)
def _edge_nodes(h1: tuple[float, ...], h2: tuple[float, ...]):
    """For edges whose first two cells have widths h1, h2 (one entry per edge): the rows
    a1, a2, b1, b2 of :func:`_edge_quadratic` as (edges, 1) arrays; the quadrature nodes z
    over both cells and z^2, (edges, 2 n); and the weights that give the edge stencil
    a1 mean_1 + a2 mean_2 of a function's values at the nodes, (edges, 2 n). Cached: the
    piston's porosity is solved for on one grid, many times."""
    h1, h2 = np.array(h1)[:, None], np.array(h2)[:, None]
    (a1, a2), (b1, b2) = _edge_quadratic(h1, h2)
    z = np.concatenate([h1 * _CELL_NODES, h1 + h2 * _CELL_NODES], axis=1)
    mean = np.concatenate([a1 * _CELL_WEIGHTS, a2 * _CELL_WEIGHTS], axis=1)
    out = (a1, a2, b1, b2, z, z * z, mean)
    for a in out:
        a.setflags(write=False)
    return out


#: Below this fraction of its relaxed value, the diffusivity at an edge is near a limit of the
#: laws, and the edge flux comes from the Kirchhoff potential (FiniteVolume.edge_gradient);
#: above twice this fraction, from the stencil of the porosity; blended smoothly in between, so
#: that the edge flux is a continuous function of the edge porosity (displacement control
#: solves for it).
KIRCHHOFF_RATIO = 0.1


def _blend(ratio: float) -> float:
    """The weight of the porosity stencil at an edge whose diffusivity is ``ratio`` times the
    relaxed one: 0 below KIRCHHOFF_RATIO, 1 above twice it, a C1 smoothstep in between."""
    s = min(max(ratio / KIRCHHOFF_RATIO - 1.0, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


#: The largest porosity the edge reconstruction takes (just below 1).
_PHI_TOP = 1.0 - 1e-12
#: Gauss-Legendre nodes and weights on [0, 1] for averages over an edge cell.
_CELL_NODES, _CELL_WEIGHTS = (
    0.5 * (np.polynomial.legendre.leggauss(4)[0] + 1.0),
    0.5 * np.polynomial.legendre.leggauss(4)[1],
)
#: Gauss-Legendre nodes and weights on [0, 1] for the Kirchhoff potential across an edge cell.
_GL_NODES, _GL_WEIGHTS = (
    0.5 * (np.polynomial.legendre.leggauss(8)[0] + 1.0),
    0.5 * np.polynomial.legendre.leggauss(8)[1],
)


class Boundary(NamedTuple):
    """Boundary data at one instant.

    phi_left : porosity at the free edge (from the applied effective stress).
    phi_right : porosity at the wall under an imposed pressure drop, else None.
    flux : imposed total flux q at the wall, else None.
    """

    phi_left: float
    phi_right: float | None
    flux: float | None
    d_left: float | None = None  # k sigma'_phi / mu at the edges, if precomputed
    d_right: float | None = None
    #: The Darcy flux at the free edge, when it is imposed instead of phi_left (displacement
    #: control with an impermeable wall: w = q - d delta/dt there, Eq. 31c), else None.
    w_left: float | None = None


class Fluxes(NamedTuple):
    """Everything the residual computes, for diagnostics and the Jacobian."""

    phi: np.ndarray  # cell porosities
    ell: float  # deformed length L - delta
    phi_face: np.ndarray  # interior face porosities
    w_face: np.ndarray  # interior Darcy fluxes
    w_left: float  # Darcy flux at the free edge
    w_right: float  # Darcy flux at the wall (= q)
    q: float  # total flux
    ddelta: float  # edge velocity
    F: np.ndarray  # fluxes through all N + 1 faces, relative to the faces
    edges: tuple  # dG/dz at the edges and its derivatives (FiniteVolume.edge_gradient)


@dataclass(frozen=True, eq=False)
class FiniteVolume:
    """The semi-discrete system dy/dt = f(y) with y = (c_1, ..., c_N, delta)."""

    model: Model
    grid: Grid
    #: A force on the solid along +x (:mod:`poromech.problems.body_force`), or None.
    body_force: object = None

    def drift(self, phi):
        """The body force's drift b(phi) of the Darcy flux, w = -(k/mu) d sigma'/dx - b
        (0 without one)."""
        if self.body_force is None:
            return np.zeros_like(np.asarray(phi, dtype=float))
        return self.body_force.drift(self.model, phi)

    @property
    def size(self) -> int:
        return self.grid.cells + 1

    def length(self, delta: float) -> float:
        """Length of the grid's domain: L - delta, or L under linear kinematics."""
        L = self.model.material.L
        return L - delta if self.model.exact else L

    def pack(self, t: float, phi: np.ndarray, delta: float) -> np.ndarray:
        """State vector at time t from cell porosities and the edge position."""
        h = np.diff(self.grid.faces(t))
        return np.concatenate([phi * self.length(delta) * h, [delta]])

    def porosity(self, t: float, y: np.ndarray) -> np.ndarray:
        """Cell porosities from the state vector at time t."""
        n = self.grid.cells
        return y[:n] / (self.length(y[n]) * np.diff(self.grid.faces(t)))

    def boundary(self, phi_left: float, phi_right: float | None, flux: float | None) -> Boundary:
        """Boundary data with the edge coefficients precomputed."""
        d_right = None if phi_right is None else self.edge_coefficient(phi_right)
        return Boundary(phi_left, phi_right, flux, self.edge_coefficient(phi_left), d_right)

    def edge_coefficient(self, phi: float) -> float:
        """D(phi) = k(phi) sigma'_phi(phi) / mu [m^2/s]: w = -D dphi/dx at an edge."""
        m = self.model
        return float(m.k(phi) * m.dstress(phi)) / m.material.mu

    def potential(self, base, phi):
        """G(phi) - G(base) with G the Kirchhoff potential, G' = D = k sigma'_phi / mu [m^2/s].

        Elementwise, by Gauss-Legendre quadrature: w = -dG/dx stays right where D
        vanishes at an edge (the pores closing under Kozeny-Carman, Hencky at M/e).
        """
        m = self.model
        base = np.asarray(base, dtype=float)
        span = np.asarray(phi, dtype=float) - base
        s = base[..., None] + span[..., None] * _GL_NODES
        D = m.k(s) * m.dstress(s) / m.material.mu
        return span * (D @ _GL_WEIGHTS)

    @cached_property
    def _relaxed_diffusivity(self) -> float:
        return self.edge_coefficient(self.model.phi0)

    def _edges(self, bc: Boundary, phi: np.ndarray, g: Geometry):
        """dG/dz at the edges (free edge first, then the wall under an imposed pressure) and
        its derivatives with respect to the first two cells' porosities there.

        The second-order stencil of the porosity times D(phi_b) at the edge; where D at
        the edge has fallen below KIRCHHOFF_RATIO of its relaxed value (near a limit of
        the laws, where it may vanish), the stencil of the Kirchhoff potential instead
        (:meth:`edge_gradient`), which stays right as D vanishes; blended in between
        (:func:`_blend`).
        """
        h = g.widths
        rows = [(bc.phi_left, bc.d_left, phi[0], phi[1], h[0], h[1], g.left)]
        if bc.flux is None:
            rows.append((bc.phi_right, bc.d_right, phi[-1], phi[-2], h[-1], h[-2], g.right))
        out = [self.edge_row(*row) for row in rows]
        return tuple(np.array(v) for v in zip(*out, strict=True))

    def edge_row(self, pb, d, c1, c2, h1, h2, stencil, derivatives=True):
        """dG/dz at one edge, of boundary porosity ``pb`` (diffusivity ``d`` there, or None),
        first two cell porosities c1, c2 of widths h1, h2 and edge stencil (a1, a2), and its
        derivatives with respect to c1 and c2 (see :meth:`_edges`); scalars throughout (the
        piston's porosity is solved for with it, at every residual). Without
        ``derivatives``, dG/dz alone (a float)."""
        a1, a2 = stencil
        d = self.edge_coefficient(pb) if d is None else d
        weight = _blend(d / self._relaxed_diffusivity)
        if not derivatives:
            grad = d * (a1 * (c1 - pb) + a2 * (c2 - pb))
            if weight == 1.0:
                return grad
            kirchhoff = self.edge_gradient([pb], [c1], [c2], [h1], [h2], derivatives=False)
            return weight * grad + (1.0 - weight) * float(kirchhoff[0][0])
        classic = (d * (a1 * (c1 - pb) + a2 * (c2 - pb)), d * a1, d * a2)
        if weight == 1.0:
            return classic
        grad, e1, e2 = self.edge_gradient([pb], [c1], [c2], [h1], [h2])
        return (
            weight * classic[0] + (1.0 - weight) * float(grad[0]),
            weight * classic[1] + (1.0 - weight) * float(e1[0]),
            weight * classic[2] + (1.0 - weight) * float(e2[0]),
        )

    def edge_gradient(self, pb, c1, c2, h1, h2, derivatives=True):
        """dG/dz at the edges, z the distance from each in the mapped coordinate, and its
        derivatives with respect to the first two cell averages c1, c2 there.

        The porosity near an edge is the quadratic through the boundary value pb and
        the averages c1, c2 over the first two cells (widths h1, h2), kept in [0, 1);
        G - G(pb) is averaged over each cell on it by Gauss-Legendre quadrature, and
        the second-order edge stencil is applied to these averages. The flux
        w = -dG/dx is thus second order, and stays right where D = dG/dphi vanishes at
        the edge (Kozeny-Carman as the pores close, Hencky at M/e). All arguments are
        arrays with one entry per edge, computed together.

        Returns
        -------
        (ndarray, ndarray, ndarray)
            dG/dz, d(dG/dz)/dc1, d(dG/dz)/dc2, one per edge (the last two None without
            ``derivatives``).
        """
        m = self.model
        pb, c1, c2 = (np.asarray(v, dtype=float)[:, None] for v in (pb, c1, c2))
        a1, a2, b1, b2, z, z2, mean = _edge_nodes(tuple(map(float, h1)), tuple(map(float, h2)))
        d1, d2 = c1 - pb, c2 - pb
        raw = pb + (a1 * d1 + a2 * d2) * z + (b1 * d1 + b2 * d2) * z2
        phi = np.clip(raw, 0.0, _PHI_TOP)  # a quadratic past a closing pore stays physical
        G = self.potential(pb, phi)  # G(phi(z)) - G(pb) at the nodes
        grad = np.einsum("ij,ij->i", G, mean)  # the edge stencil of the two cells' means
        if not derivatives:
            return grad, None, None
        D = np.where(phi == raw, m.k(phi) * m.dstress(phi) / m.material.mu, 0.0)
        e1 = np.einsum("ij,ij->i", D * (a1 * z + b1 * z2), mean)  # d grad / d c1
        e2 = np.einsum("ij,ij->i", D * (a2 * z + b2 * z2), mean)  # d grad / d c2
        return grad, e1, e2

    def fluxes(self, t: float, y: np.ndarray, bc: Boundary, g: Geometry | None = None) -> Fluxes:
        """Face fluxes of the state y at time t under boundary data bc."""
        m = self.model
        g = self.grid.geometry(t) if g is None else g
        mu = m.material.mu
        n = self.grid.cells
        ell = self.length(y[n])
        phi = y[:n] / (ell * g.widths)
        lam = g.weights
        phif = lam * phi[:-1] + (1.0 - lam) * phi[1:]
        sig = m.stress(phi)
        wf = -(m.k(phif) / mu) * np.diff(sig) / (ell * g.spacing) - self.drift(phif)
        # edge fluxes: w = -dG/dx from the cell averages of the Kirchhoff potential G
        if bc.w_left is None:
            edges = self._edges(bc, phi, g)
            w0 = -edges[0][0] / ell - float(self.drift(bc.phi_left))
        else:  # imposed: the edge porosity does not enter
            if bc.flux is None:
                raise ValueError("an imposed free-edge flux needs an imposed wall flux")
            edges, w0 = None, bc.w_left
        if bc.flux is None:
            wn = q = edges[0][1] / ell - float(self.drift(bc.phi_right))
        else:
            wn = q = bc.flux
        ddelta = wn - w0
        F = np.empty(n + 1)
        if m.exact:
            omega = 1.0 - g.faces[1:-1]
            F[1:-1] = phif * (q - ddelta * omega - ell * g.rates) + (1.0 - phif) * wf
            F[0], F[-1] = w0, wn
        else:
            s = 1.0 - m.phi0
            F[1:-1] = s * wf - phif * ell * g.rates
            F[0], F[-1] = s * w0, s * wn
        return Fluxes(phi, ell, phif, wf, w0, wn, q, ddelta, F, edges)

    def rhs(self, t: float, y: np.ndarray, bc: Boundary) -> np.ndarray:
        """dy/dt at time t."""
        fx = self.fluxes(t, y, bc)
        out = np.empty_like(y)
        out[:-1] = fx.F[:-1] - fx.F[1:]
        out[-1] = fx.ddelta
        return out

    def jacobian(self, t: float, y: np.ndarray, bc: Boundary) -> sp.csc_matrix:
        """Analytic Jacobian df/dy: tridiagonal, plus the four edge columns
        (through q and d delta/dt) and the delta row and column."""
        m = self.model
        g = self.grid.geometry(t)
        mu = m.material.mu
        n = self.grid.cells
        fx = self.fluxes(t, y, bc, g)
        phi, ell, phif, wf = fx.phi, fx.ell, fx.phi_face, fx.w_face
        exact = m.exact
        lam = g.weights
        d = ell * g.spacing
        sig = m.stress(phi)
        dsig = m.dstress(phi)
        kf, dkf = m.k(phif), m.dk(phif)
        dsig_diff = np.diff(sig)
        # d w_f / d phi_left-cell and / d phi_right-cell (interior faces)
        dw_l = -(dkf * lam * dsig_diff - kf * dsig[:-1]) / (mu * d)
        dw_r = -(dkf * (1.0 - lam) * dsig_diff + kf * dsig[1:]) / (mu * d)
        if self.body_force is not None:  # the drift at the faces
            db = self.body_force.ddrift(m, phif)
            dw_l, dw_r = dw_l - lam * db, dw_r - (1.0 - lam) * db
        # edge fluxes: sensitivities to the first/last two cells
        imposed = bc.w_left is not None  # the free edge's flux: then a constant
        if imposed:
            dw0 = np.zeros(2)
        else:
            _, dc1, dc2 = fx.edges
            dw0 = np.array([-dc1[0] / ell, -dc2[0] / ell])  # wrt phi[0], phi[1]
        if bc.flux is None:
            dwn = np.array([dc2[1] / ell, dc1[1] / ell])  # wrt phi[n-2], phi[n-1]
        else:
            dwn = np.zeros(2)
        # the four edge columns: d(ddelta) and d(q) over phi[0], phi[1], phi[n-2], phi[n-1]
        ecols = np.array([0, 1, n - 2, n - 1])
        d_dd = np.concatenate([-dw0, dwn])
        d_q = np.concatenate([np.zeros(2), dwn])
        if exact:
            omega = 1.0 - g.faces[1:-1]
            adv = fx.q - fx.ddelta * omega - ell * g.rates - wf
            A = lam * adv + (1.0 - phif) * dw_l
            B = (1.0 - lam) * adv + (1.0 - phif) * dw_r
            s = 1.0
        else:
            s = 1.0 - m.phi0
            A = s * dw_l - lam * ell * g.rates
            B = s * dw_r - (1.0 - lam) * ell * g.rates
        # local (tridiagonal) part of dF/dphi; row i of J_phi is dF_i - dF_{i+1}
        rows = [np.arange(1, n), np.arange(n - 1), np.arange(1, n), np.arange(n - 1)]
        cols = [np.arange(n - 1), np.arange(n - 1), np.arange(1, n), np.arange(1, n)]
        vals = [A, -A, B, -B]
        rows += [np.zeros(2, int), np.full(2, n - 1)]
        cols += [np.array([0, 1]), np.array([n - 2, n - 1])]
        vals += [s * dw0, -s * dwn]
        if exact:
            # global part through q and ddelta at the interior faces
            gq = np.zeros(n)
            gd = np.zeros(n)
            gq[1:] += phif
            gq[:-1] -= phif
            gd[1:] += phif * omega
            gd[:-1] -= phif * omega
            coupling = np.outer(gq, d_q) - np.outer(gd, d_dd)
            rows.append(np.repeat(np.arange(n), 4))
            cols.append(np.tile(ecols, n))
            vals.append(coupling.ravel())
        rows_a, cols_a, vals_a = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
        scale = 1.0 / (ell * g.widths)  # d phi_j / d c_j
        dd_row = np.zeros(n)
        np.add.at(dd_row, ecols, d_dd)
        if exact:
            dphi_ddelta = phi / ell
            # (w = -dG/dz / ell - b: the gradient's part scales with 1/ell, the drift not)
            b_left = 0.0 if imposed else float(self.drift(bc.phi_left))
            b_right = float(self.drift(bc.phi_right)) if bc.flux is None else 0.0
            dwn_x = (fx.w_right + b_right) / ell if bc.flux is None else 0.0
            dw0_x = 0.0 if imposed else (fx.w_left + b_left) / ell
            d_dd_x = dwn_x - dw0_x
            d_q_x = dwn_x
            dF_x = np.empty(n + 1)
            wf_x = (wf + self.drift(phif)) / ell
            dF_x[1:-1] = phif * (d_q_x - omega * d_dd_x + g.rates) + (1.0 - phif) * wf_x
            dF_x[0], dF_x[-1] = dw0_x, dwn_x
            jphi_v = np.bincount(rows_a, weights=vals_a * dphi_ddelta[cols_a], minlength=n)
            j_cd = jphi_v + (dF_x[:-1] - dF_x[1:])
            j_dd = float(dd_row @ dphi_ddelta) + d_dd_x
        else:
            j_cd = np.zeros(n)
            j_dd = 0.0
        # assemble [[J_phi diag(scale), j_cd], [dd_row * scale, j_dd]] in one go
        all_rows = np.concatenate([rows_a, np.arange(n), np.full(5, n)])
        all_cols = np.concatenate([cols_a, np.full(n, n), ecols, [n]])
        all_vals = np.concatenate([vals_a * scale[cols_a], j_cd, d_dd * scale[ecols], [j_dd]])
        import scipy.sparse as sp  # here, not at import: the engine does without it

        return sp.csc_matrix((all_vals, (all_rows, all_cols)), shape=(n + 1, n + 1))

"""The semi-discrete system of a model and a problem: ``semi_discretize(...) -> System``.

This is the method's public face (paper Appendix C): the residual
dy/dt = f(t, y) of the finite-volume scheme on the moving grid, its analytic
sparse Jacobian, the initial state, the tolerance scales of the unknowns, and
the fields of a state. A driver (:func:`poromech.solve`), the relaxation time
scales (:mod:`poromech.analysis`) and the benchmarks use it alone; none of
them assemble the scheme themselves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.optimize import brentq

from poromech import fields
from poromech.finite_volume.grid import DEFAULT_CELLS, DEFAULT_GRADING, DEFAULT_RELAX, Grid
from poromech.finite_volume.scheme import Boundary, FiniteVolume
from poromech.models import Model
from poromech.problems import Consolidation, FluidDriven

#: Gauss-Legendre rule on [0, 1] for the Kirchhoff potential at the wall (nodes, weights).
_KIRCHHOFF_RULE = tuple(
    (0.5 * (x + 1.0), 0.5 * w) for x, w in [np.polynomial.legendre.leggauss(16)]
)[0]
#: How closely an initial state must hold the material's solid volume, relative to L.
SOLID_RTOL = 1e-9

__all__ = ["BoundaryData", "LoadLimitError", "State", "System", "default_grid", "semi_discretize"]


class LoadLimitError(ValueError):
    """A load, at time ``t``, lies past what the model can carry.

    Attributes
    ----------
    t : float
        The time at which the load was evaluated [s].
    """

    def __init__(self, message: str, t: float):
        super().__init__(message)
        self.t = t


@dataclass(frozen=True)
class State:
    """A state to start a run from: cell porosities on a grid and the edge position.

    ``Solution.final_state`` gives one; ``solve(..., initial=state)`` starts
    from it, remapping conservatively onto the new grid if the grids differ.

    Attributes
    ----------
    phi : ndarray
        Cell porosities [-].
    delta : float
        Position of the free edge [m].
    faces : ndarray
        The cell faces in the grid's mapped coordinate, from 0 to 1.
    t : float
        The time of the state [s].
    """

    phi: np.ndarray
    delta: float
    faces: np.ndarray
    t: float = 0.0


class BoundaryData:
    """Boundary data of a problem over time, with the load limits checked.

    Calling it at time t gives the :class:`~poromech.finite_volume.scheme.Boundary`
    of the scheme, or raises :class:`LoadLimitError` if a load at t lies past
    the model's limits.
    """

    def __init__(self, model: Model, problem: Consolidation | FluidDriven):
        self.model = model
        self.problem = problem
        self._fv = FiniteVolume(model, Grid(3))
        self._cache = self._compute(0.0) if problem.is_constant else None

    def _compute(self, t: float) -> Boundary:
        loads = self.problem.at(t)
        m = self.model
        phi_right = None
        try:  # only the inversion of the stress says whether a load is past the limits
            phi_left = m.phi_of_stress(loads.load, "load")
            if loads.flux is None:
                phi_right = m.phi_of_stress(
                    loads.load - loads.pressure_drop,
                    "load - pressure_drop (the stress at the wall)",
                )
        except ValueError as exc:
            raise LoadLimitError(str(exc), t) from None
        bc = self._fv.boundary(phi_left, phi_right, loads.flux)
        for edge, d, phi in (("free edge", bc.d_left, phi_left), ("wall", bc.d_right, phi_right)):
            if d is not None and not np.isfinite(d):
                raise ValueError(
                    f"the laws of model {m.name!r} give a diffusivity k (d sigma'/d phi) / mu "
                    f"= {d} at the {edge}, porosity {phi:.6g}: {m.elasticity!r} and "
                    f"{m.permeability!r} must be finite there"
                )
            if d is not None and not d > 0:
                raise LoadLimitError(
                    f"the loads put the {edge} at porosity {phi:.6g}, where the diffusivity "
                    f"k (d sigma'/d phi) / mu = {d:.3g} of model {m.name!r} vanishes (a limit "
                    "of the laws: the stiffness or the permeability is zero there), so the "
                    "edge cannot drive the flow; keep the loads strictly inside the limits",
                    t,
                )
        return bc

    def __call__(self, t: float) -> Boundary:
        return self._cache if self._cache is not None else self._compute(t)


def default_grid(model: Model, cells: int = DEFAULT_CELLS) -> Grid:
    """The default grid: ``cells`` cells, clustered toward the edges, relaxing over 0.01 T_pe."""
    return Grid(cells, DEFAULT_GRADING, DEFAULT_RELAX * model.material.T_pe)


@dataclass(frozen=True, eq=False)
class System:
    """The semi-discrete system dy/dt = f(t, y), y = (c_1, ..., c_N, delta) (App. C).

    Attributes
    ----------
    model, problem, grid
        What was discretised, and on which grid.
    scheme : FiniteVolume
        The fluxes, residual and Jacobian as functions of plain arrays.
    boundaries : BoundaryData
        The boundary data over time.
    y0 : ndarray
        The initial state.
    scale : ndarray
        The size of each unknown for an absolute tolerance given in units of
        porosity: the cell widths times L for the fluid volumes c_i, and L for delta.
    """

    model: Model
    problem: Consolidation | FluidDriven
    grid: Grid
    scheme: FiniteVolume
    boundaries: BoundaryData
    y0: np.ndarray
    scale: np.ndarray

    @property
    def size(self) -> int:
        """Number of unknowns, N + 1."""
        return self.scheme.size

    def fun(self, t: float, y: np.ndarray) -> np.ndarray:
        """The residual dy/dt at time t (Eqs. C7-C8)."""
        return self.scheme.rhs(t, y, self.boundaries(t))

    def jac(self, t: float, y: np.ndarray) -> sp.csc_matrix:
        """The analytic Jacobian df/dy at time t (sparse: tridiagonal plus edge columns)."""
        return self.scheme.jacobian(t, y, self.boundaries(t))

    def pack(self, t: float, phi: np.ndarray, delta: float) -> np.ndarray:
        """The state vector at time t from cell porosities and the edge position."""
        return self.scheme.pack(t, phi, delta)

    def porosity(self, t: float, y: np.ndarray) -> np.ndarray:
        """Cell porosities of the state y at time t."""
        return self.scheme.porosity(t, y)

    def wall_open(self, t: float, y: np.ndarray) -> bool:
        """Whether a wall porosity carries the imposed flux (always, under an imposed pressure)."""
        bc = self.boundaries(t)
        if bc.flux is None:
            return True
        g = self.grid.geometry(t)
        n = self.grid.cells
        ell = self.scheme.length(y[n])
        phi_c = float(y[n - 1] / (ell * g.widths[-1]))
        return wall_is_open(self.scheme, ell * (1.0 - g.centers[-1]), phi_c, bc.flux)

    def fields(self, t: float, y: np.ndarray) -> dict:
        """Every field of the state y at time t; see :func:`reconstruct`."""
        return reconstruct(self.scheme, t, y, self.boundaries(t), self.problem.at(t).load)


def semi_discretize(
    model: Model,
    problem: Consolidation | FluidDriven,
    grid: Grid | None = None,
    *,
    initial: State | None = None,
) -> System:
    """Discretise a model and a problem in space (paper Appendix C).

    Parameters
    ----------
    model : Model
        Any model; under linear kinematics the domain is the fixed [0, L] in X.
    problem : Consolidation or FluidDriven
        Loads may be constants or functions of time.
    grid : Grid, optional
        Default: :func:`default_grid`.
    initial : State, optional
        Start from this state instead of the relaxed one (phi = phi0, delta = 0).

    Returns
    -------
    System

    Raises
    ------
    ValueError
        For loads past the model's limits at t = 0 (a :class:`LoadLimitError`), or
        an initial state that is not a porosity per cell in (0, 1).
    """
    grid = default_grid(model) if grid is None else grid
    scheme = FiniteVolume(model, grid)
    boundaries = BoundaryData(model, problem)
    boundaries(0.0)  # loads past the limits at the start: an error before any work
    y0 = _initial_state(scheme, initial)
    L = model.material.L
    scale = L * np.append(np.diff(grid.faces(0.0)), 1.0)
    y0.setflags(write=False)
    scale.setflags(write=False)
    return System(model, problem, grid, scheme, boundaries, y0, scale)


def _initial_state(fv: FiniteVolume, initial: State | None) -> np.ndarray:
    model, grid = fv.model, fv.grid
    if initial is None:
        return fv.pack(0.0, np.full(grid.cells, model.phi0), 0.0)
    phi = np.asarray(initial.phi, dtype=float)
    faces = np.asarray(initial.faces, dtype=float)
    if phi.shape != (faces.size - 1,):
        raise ValueError("initial.phi must hold one porosity per cell of initial.faces")
    if not (np.all(phi > 0) and np.all(phi < 1)):
        raise ValueError("initial.phi must lie in (0, 1)")
    new_faces = grid.faces(0.0)
    if faces.size == new_faces.size and np.allclose(faces, new_faces, rtol=0, atol=1e-14):
        y = fv.pack(0.0, phi, float(initial.delta))
    else:  # conservative remap: interpolate the cumulative fluid volume at the new faces
        cumulative = np.concatenate([[0.0], np.cumsum(phi * np.diff(faces))])
        new = np.diff(np.interp(new_faces, faces, cumulative)) / np.diff(new_faces)
        y = fv.pack(0.0, new, float(initial.delta))
    if model.exact:  # the state must hold this material's solid: (L - delta) - sum c = (1 - phi0) L
        L = model.material.L
        solid, expected = (L - y[-1]) - float(np.sum(y[:-1])), (1.0 - model.phi0) * L
        if not abs(solid - expected) <= SOLID_RTOL * L:
            raise ValueError(
                f"initial holds a solid volume {solid:.6g} m, not this material's "
                f"(1 - phi0) L = {expected:.6g} m: it comes from another material (another "
                f"L or phi0?); start from a state of this model (delta = {initial.delta:.6g} m)"
            )
    return y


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


def wall_is_open(fv: FiniteVolume, centre: float, phi_c: float, flux: float) -> bool:
    """Whether :func:`wall_porosity` has a root: some wall porosity carries the flux."""
    _, _, _, fa, fb = _wall_bracket(fv, centre, phi_c, flux)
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
    """
    excess, a, b, fa, fb = _wall_bracket(fv, centre, phi_c, flux)
    if not (np.isfinite(fa) and np.isfinite(fb)) or fa * fb > 0:
        return math.nan
    if fa == 0.0:
        return float(a)
    return float(brentq(excess, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps))


def reconstruct(fv: FiniteVolume, t: float, y: np.ndarray, bc: Boundary, load: float) -> dict:
    """Fields on the N + 2 nodes (free edge, cell centres, wall) of the state y at time t.

    Returns the fields of :func:`poromech.fields.node_fields`, the cell faces
    ``x_faces`` and ``X_faces`` [m], and the scalars ``delta``, ``flux``,
    ``pressure_drop`` and ``load``.
    """
    m = fv.model
    g = fv.grid.geometry(t)
    phi0, L = m.phi0, m.material.L
    fx = fv.fluxes(t, y, bc, g)
    n = fv.grid.cells
    delta = float(y[n])
    ell = fx.ell
    if bc.flux is None:
        phi_wall = bc.phi_right
    else:
        phi_wall = wall_porosity(fv, ell * (1.0 - g.centers[-1]), float(fx.phi[-1]), bc.flux)
    phi = np.concatenate([[bc.phi_left], fx.phi, [phi_wall]])
    z0 = delta if m.exact else 0.0  # the grid lives on x (exact) or on X (linear)
    zeta = np.concatenate([[z0], z0 + ell * g.centers, [L]])
    strain = (fx.phi - phi0) / (1.0 - phi0) * ell * g.widths  # integral of du/dzeta per cell
    u_faces = -np.concatenate([np.cumsum(strain[::-1])[::-1], [0.0]])
    u = np.concatenate([[u_faces[0]], u_faces[1:] - 0.5 * strain, [0.0]])
    w_faces = np.concatenate([[fx.w_left], fx.w_face, [fx.w_right]])
    darcy = np.concatenate([[fx.w_left], 0.5 * (w_faces[:-1] + w_faces[1:]), [fx.w_right]])
    if bc.flux is not None:
        pressure_drop = load - float(m.stress(phi_wall))
    else:
        pressure_drop = load - float(m.stress(bc.phi_right))
    out = fields.node_fields(m, zeta, phi, u, darcy, float(fx.q))
    out["x_faces"], out["X_faces"] = fields.coordinates(m, z0 + ell * g.faces, u_faces)
    out.update(delta=delta, flux=float(fx.q), pressure_drop=float(pressure_drop), load=float(load))
    return out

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
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from poromech import fields
from poromech.finite_volume.edges import bracket, secant, wall_is_open, wall_porosity
from poromech.finite_volume.grid import (
    DEFAULT_CELLS,
    DEFAULT_GRADING,
    DEFAULT_RELAX,
    DEFAULT_RELAX_DRIVEN,
    Grid,
)
from poromech.finite_volume.scheme import Boundary, FiniteVolume
from poromech.models import Model
from poromech.problems import Consolidation, FluidDriven, histories
from poromech.solving.checks import (
    CLOSING_RATIO,
    check_continuous,
    pressure_drop_limit,
    vanishing_diffusivity,
)
from poromech.solving.state import State, check_solid
from poromech.solving.stepping import LoadLimitError

if TYPE_CHECKING:
    import scipy.sparse as sp

#: The porosity range searched for the piston's under displacement control is
#: [_PISTON_FLOOR, 1 - _PISTON_FLOOR] (and the stable branch).
_PISTON_FLOOR = 1e-12

__all__ = ["BoundaryData", "LoadLimitError", "State", "System", "default_grid", "semi_discretize"]


class BoundaryData:
    """Boundary data of a problem over time, with the load limits checked.

    Calling it at time t gives the :class:`~poromech.finite_volume.scheme.Boundary`
    of the scheme, or raises :class:`LoadLimitError` if a load at t lies past
    the model's limits.
    """

    def __init__(self, model: Model, problem: Consolidation | FluidDriven):
        self.model = model
        self.problem = problem
        self.displacement = problem.control == "displacement"
        #: The flux imposed at the wall under displacement control (0: impermeable), or None
        #: where the wall drains.
        self.flux = problem.at(0.0).flux if self.displacement else None
        self._fv = FiniteVolume(model, Grid(3))
        constant = problem.is_constant and not self.displacement
        self._cache = self._compute(0.0) if constant else None

    def at_piston(self, phi_b: float) -> Boundary:
        """Under displacement control: the boundary data with the porosity ``phi_b`` at the
        piston, and at the wall too when it is drained (the same effective stress there)."""
        d = self._fv.edge_coefficient(phi_b)
        if self.flux is None:
            return Boundary(phi_b, phi_b, None, d, d)
        return Boundary(phi_b, None, self.flux, d, None)

    def _displacement(self, t: float) -> None:
        delta = self.problem.at(t).displacement
        hi = float(fields.uniform_displacement(self.model, 0.0))
        if not delta < hi:
            raise LoadLimitError(
                f"the displacement {delta:.6g} m reaches {hi:.6g} m, where the pores of model "
                f"{self.model.name!r} would close everywhere (valid range: displacement < "
                f"{hi:.6g} m)",
                t,
            )

    def _compute(self, t: float) -> Boundary:
        loads = self.problem.at(t)
        m = self.model
        phi_right = None
        try:  # only the inversion of the stress says whether a load is past the limits
            phi_left = m.phi_of_stress(loads.load, "load")
            if loads.flux is None:
                closed = pressure_drop_limit(m, loads.load, loads.pressure_drop)
                if closed is not None:
                    raise ValueError(closed)
                weight = _weight(m, self.problem)
                phi_right = m.phi_of_stress(
                    loads.load - loads.pressure_drop - weight,
                    "load - pressure_drop (the stress at the wall)"
                    if weight == 0.0
                    else "load - pressure_drop - the layer's weight (the stress at the wall)",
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
            why = None if d is None else vanishing_diffusivity(m, edge, phi, d)
            if why is not None:
                raise LoadLimitError(why, t)
        return bc

    def __call__(self, t: float) -> Boundary | None:
        """The boundary data at t; under displacement control (where they depend on the
        state, :meth:`System.boundary`) only the displacement at t is checked, giving None."""
        if self.displacement:
            return self._displacement(t)
        return self._cache if self._cache is not None else self._compute(t)


def default_grid(
    model: Model,
    problem=None,
    cells: int = DEFAULT_CELLS,
    grading: float = DEFAULT_GRADING,
    relax: float | None = None,
) -> Grid:
    """The grid of a run: ``cells`` cells clustered toward the edges that drain.

    A sample drained through the piston alone (``drainage="piston"``, or a fluid-driven
    problem with no flux) clusters its cells toward the piston only: its impermeable wall
    opens no layer. The
    clustering relaxes over ``relax`` drainage times: T_pe, or 4 T_pe through the
    piston alone (twice the drainage length). Default: DEFAULT_RELAX under load
    control, DEFAULT_RELAX_DRIVEN when the piston is driven (displacement control, or a
    protocol that starts under it).
    """
    if relax is None:
        driven = getattr(problem, "control", "load") == "displacement"
        relax = DEFAULT_RELAX_DRIVEN if driven else DEFAULT_RELAX
    if not (relax > 0):
        raise ValueError(f"relax must be > 0 (or inf), got {relax!r}")
    T = model.material.T_pe
    sealed = getattr(problem, "drainage", "both") == "piston" or (
        isinstance(problem, FluidDriven)
        and isinstance(problem.flux, int | float)
        and problem.flux == 0.0
    )
    if sealed and getattr(problem, "body_force", None) is None:  # (a weight opens one there)
        return Grid(cells, grading, 4.0 * relax * T, sides="piston")
    return Grid(cells, grading, relax * T)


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
    _memo: dict = field(default_factory=dict, repr=False)

    @property
    def size(self) -> int:
        """Number of unknowns, N + 1."""
        return self.scheme.size

    def with_problem(self, problem: Consolidation | FluidDriven) -> System:
        """The same discretisation under another problem (a protocol's next segment)."""
        return replace(
            self, problem=problem, boundaries=BoundaryData(self.model, problem), _memo={}
        )

    def restrict(self, t0: float, t1: float) -> System:
        """The system on [t0, t1], between two consecutive breakpoints of the problem's
        histories: each history replaced by its smooth piece there, so that rates and
        corners are those of this interval (a driver restarts at every breakpoint)."""
        return self.with_problem(self.problem.piece(t0, t1, scale=self.model.material.T_pe))

    def imposed(self, t: float, y: np.ndarray) -> np.ndarray:
        """The state y with, under displacement control, the edge at the imposed delta(t):
        the displacement is honoured exactly (the integrated copy in y is not used)."""
        if not self.boundaries.displacement:
            return y
        y = np.array(y, dtype=float)
        if self._memo.get("t") != t:  # the integrator asks at one time many times
            self._memo.update(t=t, delta=self.problem.at(t).displacement)
        y[-1] = self._memo["delta"]
        return y

    def boundary(self, t: float, y: np.ndarray) -> Boundary:
        """The boundary data of the state y at time t.

        Under load control they are the problem's at t. Under displacement control
        the porosity at the piston is the one whose edge fluxes move the free edge
        at the imposed rate, w(L) - w(delta) = d delta/dt (Eq. 31c): the load is
        the reaction. NaN porosities if none does (a trial state of the integrator,
        or a piston the imposed rate has sealed).
        """
        if not self.boundaries.displacement:
            return self.boundaries(t)
        y = self.imposed(t, y)
        key = (t, y.tobytes())
        if self._memo.get("key") != key:
            self._memo.update(key=key, bc=self._piston(t, y))
        return self._memo["bc"]

    def _piston(self, t: float, y: np.ndarray) -> Boundary:
        n = self.grid.cells
        g = self.grid.geometry(t)
        fv = self.scheme
        ell = fv.length(y[n])
        at = self.boundaries.at_piston
        lo, hi = _PISTON_FLOOR, self._phi_stable
        h, flux = g.widths, self.boundaries.flux
        # only the cells next to the edges enter: their porosities c_i / (ell h_i)
        c = [float(y[i]) / (ell * float(h[i])) for i in (0, 1, n - 1, n - 2)]
        left = (c[0], c[1], float(h[0]), float(h[1]), g.left)
        right = (c[2], c[3], float(h[-1]), float(h[-2]), g.right)
        target = ell * histories.rate(self.problem.displacement, t)
        edge = fv.edge_row

        def excess(pb):  # decreasing in pb: a more compressed piston drains faster
            d = fv.edge_coefficient(pb)
            if flux is None:  # the wall drains too, at the piston's porosity
                return edge(pb, d, *left, False) + edge(pb, d, *right, False) - target
            return edge(pb, d, *left, False) + ell * flux - target

        with np.errstate(all="ignore"):
            if not np.isfinite(y).all():
                return at(math.nan)
            start = self._predicted(y)
            pb, slope = secant(excess, start, lo, hi, self._memo.get("slope"))
            self._memo["slope"] = slope
            if pb is None:  # the secant strayed: bracket the root outward from the start
                found = bracket(excess, start, lo, hi)
                if found is None:
                    return at(math.nan)
                from scipy.optimize import brentq  # here: scipy.optimize is slow to import

                pb = brentq(excess, *found, xtol=1e-15, rtol=4 * np.finfo(float).eps)
        self._memo.update(last=pb, y=y)
        return at(pb)

    def _predicted(self, y: np.ndarray) -> float:
        """A warm start for the piston's porosity in state y: the last root, moved along the
        last Jacobian's d phi_b / dy (:meth:`jac`) by the change of the state since."""
        memo = self._memo
        last = memo.get("last", self.model.phi0)
        dpb, y_last = memo.get("dpb"), memo.get("y")
        if dpb is None or y_last is None:
            return last
        guess = last + float(dpb @ (y - y_last))
        return guess if _PISTON_FLOOR < guess < self._phi_stable else last

    @cached_property
    def _phi_stable(self) -> float:
        m = self.model
        top = float(m.phi_of_J(m.tension_limit_J)) if m.exact else 1.0
        return min(top, 1.0 - _PISTON_FLOOR)

    def driving(self, t: float, y: np.ndarray) -> Boundary:
        """The boundary data the residual needs: :meth:`boundary`'s, except under displacement
        control with an impermeable wall, where the free edge's Darcy flux is imposed
        instead, w = q - d delta/dt (Eq. 31c), and the piston's porosity (the reaction) is
        not needed to advance the state: it is solved for only where it is read."""
        flux = self.boundaries.flux
        if self.boundaries.displacement and flux is not None:
            rate = histories.rate(self.problem.displacement, t)
            return Boundary(math.nan, None, flux, w_left=flux - rate)
        return self.boundary(t, y)

    def fun(self, t: float, y: np.ndarray) -> np.ndarray:
        """The residual dy/dt at time t (Eqs. C7-C8)."""
        y = self.imposed(t, y)
        out = self.scheme.rhs(t, y, self.driving(t, y))
        if self.boundaries.displacement:  # the edge moves at the imposed rate, exactly
            out[-1] = histories.rate(self.problem.displacement, t)
        return out

    def jac(self, t: float, y: np.ndarray) -> sp.csc_matrix:
        """The analytic Jacobian df/dy at time t (sparse: tridiagonal plus edge columns).

        Under displacement control (with a drained wall: :meth:`driving`) the piston
        porosity phi_b(y) depends on the state; its part is the rank-one term
        (df/dphi_b)(dphi_b/dy), with dphi_b/dy from the constraint on the delta row, and
        df/dphi_b by central differences.
        """
        y = self.imposed(t, y)
        bc = self.driving(t, y)
        J = self.scheme.jacobian(t, y, bc)
        if not self.boundaries.displacement:
            return J
        import scipy.sparse as sp  # loaded by the scheme's Jacobian already

        keep = np.ones(y.size)
        keep[-1] = 0.0  # the delta row and column: the imposed delta(t) depends on t alone
        if bc.w_left is not None or not np.isfinite(bc.phi_left):
            return (sp.diags(keep) @ J @ sp.diags(keep)).tocsc()
        pb, at = bc.phi_left, self.boundaries.at_piston
        h = 1e-7 * max(pb, 1e-3)
        u = (self.scheme.rhs(t, y, at(pb + h)) - self.scheme.rhs(t, y, at(pb - h))) / (2 * h)
        if not (np.all(np.isfinite(u)) and u[-1] != 0.0):
            return (sp.diags(keep) @ J @ sp.diags(keep)).tocsc()
        dpb = -J[[-1], :].toarray().ravel() / u[-1]  # d phi_b / dy, from d/dy (d delta/dt) = 0
        dpb[-1] = 0.0  # delta is imposed
        self._memo["dpb"] = dpb  # the warm start of the next roots (_predicted)
        cols = np.flatnonzero(dpb)
        size = y.size
        rank_one = sp.csc_matrix(
            (
                np.outer(u, dpb[cols]).ravel(),
                (np.repeat(np.arange(size), cols.size), np.tile(cols, size)),
            ),
            shape=J.shape,
        )
        return (sp.diags(keep) @ (J + rank_one) @ sp.diags(keep)).tocsc()

    def pack(self, t: float, phi: np.ndarray, delta: float) -> np.ndarray:
        """The state vector at time t from cell porosities and the edge position."""
        return self.scheme.pack(t, phi, delta)

    def porosity(self, t: float, y: np.ndarray) -> np.ndarray:
        """Cell porosities of the state y at time t."""
        return self.scheme.porosity(t, self.imposed(t, y))

    def wall_open(self, t: float, y: np.ndarray) -> bool:
        """Whether a wall porosity carries the imposed flux (always, under an imposed pressure)."""
        if self.boundaries.displacement:  # the wall's flux is the problem's, not the state's
            flux = self.boundaries.flux
        else:
            flux = self.boundaries(t).flux
        if flux is None or (flux == 0.0 and self.scheme.body_force is None):
            return True  # no flux: the wall's porosity is its cell's
        y = self.imposed(t, y)
        bc = self.boundary(t, y)
        g = self.grid.geometry(t)
        n = self.grid.cells
        ell = self.scheme.length(y[n])
        phi_c = float(y[n - 1] / (ell * g.widths[-1]))
        carried = bc.flux + float(self.scheme.drift(phi_c))  # (a body force's drift too)
        return wall_is_open(self.scheme, ell * (1.0 - g.centers[-1]), phi_c, carried)

    def piston_open(self, t: float, y: np.ndarray) -> bool:
        """Under displacement control, whether a piston porosity drives the imposed rate."""
        return not self.boundaries.displacement or bool(np.isfinite(self.boundary(t, y).phi_left))

    def explain(self, t: float, y: np.ndarray) -> tuple[str, str] | None:
        """The likely cause of a failed integration at the state y at time t, and its kind:
        an edge whose diffusivity has nearly vanished (pores closing); None if none is seen."""
        try:
            with np.errstate(all="ignore"):
                bc = self.boundary(t, y)
                phi_wall = self.fields(t, y)["phi"][-1] if bc.flux is not None else bc.phi_right
        except (ValueError, ArithmeticError):
            return None
        relaxed = self.scheme.edge_coefficient(self.model.phi0)
        for edge, phi in (("piston (free edge)", bc.phi_left), ("wall", phi_wall)):
            if not np.isfinite(phi):
                return f"no porosity at the {edge} carries the imposed loading", "porosity"
            ratio = self.scheme.edge_coefficient(float(phi)) / relaxed
            if ratio < CLOSING_RATIO:
                return (
                    f"the pores at the {edge} are closing: its porosity has fallen to "
                    f"{phi:.3g} (phi0 = {self.model.phi0:g}), where the diffusivity is "
                    f"{ratio:.2g} of the relaxed one; the loading asks for more flow than the "
                    "pores there can pass (a ramp too fast, a flux past the largest steady flux)",
                    "porosity",
                )
        return None

    def fields(self, t: float, y: np.ndarray) -> dict:
        """Every field of the state y at time t; see :func:`reconstruct`."""
        y = self.imposed(t, y)
        bc = self.boundary(t, y)
        if self.boundaries.displacement:
            load = float(self.model.stress(bc.phi_left))
        else:
            load = self.problem.at(t).load
        return fields.gauged(self.problem, reconstruct(self.scheme, t, y, bc, load))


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
    grid = default_grid(model, problem) if grid is None else grid
    if problem.body_force is not None and problem.control == "displacement":
        raise ValueError(
            "a body force under displacement control is not available yet; impose the load"
        )
    scheme = FiniteVolume(model, grid, problem.body_force)
    boundaries = BoundaryData(model, problem)
    boundaries(0.0)  # loads past the limits at the start: an error before any work
    y0 = _initial_state(scheme, initial)
    if boundaries.displacement:
        check_continuous(model, problem, float(y0[-1]), 0.0)  # (the run starts at t = 0)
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
        check_solid(model, (L - y[-1]) - float(np.sum(y[:-1])), float(initial.delta))
    return y


def _weight(model: Model, problem) -> float:
    """The body force on the whole layer per unit area, W [Pa] (0 without one)."""
    force = getattr(problem, "body_force", None)
    return 0.0 if force is None else float(force.weight(model))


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
        phi_c = float(fx.phi[-1])  # (the drift taken at the last cell, over half a cell)
        carried = bc.flux + float(fv.drift(phi_c))
        phi_wall = wall_porosity(fv, ell * (1.0 - g.centers[-1]), phi_c, carried)
    phi = np.concatenate([[bc.phi_left], fx.phi, [phi_wall]])
    z0 = delta if m.exact else 0.0  # the grid lives on x (exact) or on X (linear)
    zeta = np.concatenate([[z0], z0 + ell * g.centers, [L]])
    strain = (fx.phi - phi0) / (1.0 - phi0) * ell * g.widths  # integral of du/dzeta per cell
    u_faces = -np.concatenate([np.cumsum(strain[::-1])[::-1], [0.0]])
    u = np.concatenate([[u_faces[0]], u_faces[1:] - 0.5 * strain, [0.0]])
    w_faces = np.concatenate([[fx.w_left], fx.w_face, [fx.w_right]])
    darcy = np.concatenate([[fx.w_left], 0.5 * (w_faces[:-1] + w_faces[1:]), [fx.w_right]])
    force = fv.body_force
    weight = 0.0 if force is None else float(force.weight(m))
    pressure_drop = load - float(m.stress(phi_wall)) - weight
    X = fields.coordinates(m, zeta, u)[1]
    below = 0.0 if force is None else force.per_length(m) * (L - X)  # the weight to the wall
    out = fields.node_fields(m, zeta, phi, u, darcy, float(fx.q), below)
    out["x_faces"], out["X_faces"] = fields.coordinates(m, z0 + ell * g.faces, u_faces)
    out.update(delta=delta, flux=float(fx.q), pressure_drop=float(pressure_drop), load=float(load))
    return out

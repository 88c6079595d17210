"""Time integration of the moving-boundary problem: ``solve(...) -> Solution``.

The finite-volume semi-discretisation (:mod:`poromech.discretization`) is a
stiff system of ODEs. It is integrated by the method of lines with scipy's
variable-order, variable-step BDF method and the analytic sparse Jacobian
(tridiagonal plus a few edge columns and the edge row), so that the cost of a
step grows linearly with the number of cells. Step sizes are chosen by error
control alone: the jump of the boundary values at t = 0+ is taken in steps
that start tiny and grow with the sqrt(t) boundary layers, with no tuning by
the caller.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import BDF
from scipy.optimize import brentq

from poromech import _validate, units
from poromech.discretization import Boundary, FiniteVolume
from poromech.grid import DEFAULT_CELLS, DEFAULT_GRADING, DEFAULT_RELAX, Grid
from poromech.models import Model
from poromech.problems import Consolidation, FluidDriven
from poromech.results import Solution

#: Default relative and absolute (porosity units) tolerances of the time integration.
DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-8


class SolverError(RuntimeError):
    """The time integration could not go on.

    Attributes
    ----------
    t : float
        Time at which it stopped.
    cause : str
        Why.
    partial : Solution
        The part of the solution computed before the failure.
    """

    def __init__(self, cause: str, t: float, partial: Solution | None):
        super().__init__(f"solve failed at t = {t:.6g}: {cause}")
        self.cause = cause
        self.t = t
        self.partial = partial


@dataclass(frozen=True)
class State:
    """A state to start a run from: cell porosities on a grid and the edge position.

    ``Solution.final_state`` gives one; ``solve(..., initial=state)`` starts
    from it, remapping conservatively onto the new grid if the grids differ.
    """

    phi: np.ndarray
    delta: float
    faces: np.ndarray
    t: float = 0.0


class BoundaryData:
    """Boundary data of a problem over time, with the load limits checked."""

    def __init__(self, model: Model, problem: Consolidation | FluidDriven):
        self.model = model
        self.problem = problem
        self._fv = FiniteVolume(model, Grid(3))
        self._cache = self._compute(0.0) if problem.is_constant else None

    def _compute(self, t: float) -> Boundary:
        loads = self.problem.at(t)
        m = self.model
        phi_left = m.phi_of_stress(loads.load, "load")
        if loads.flux is None:
            phi_right = m.phi_of_stress(
                loads.load - loads.pressure_drop, "load - pressure_drop (the stress at the wall)"
            )
            return self._fv.boundary(phi_left, phi_right, None)
        return self._fv.boundary(phi_left, None, loads.flux)

    def __call__(self, t: float) -> Boundary:
        return self._cache if self._cache is not None else self._compute(t)


def boundary_data(model: Model, problem: Consolidation | FluidDriven) -> BoundaryData:
    """Boundary data of a problem as a function of time, limits checked."""
    return BoundaryData(model, problem)


def solve(
    model: Model,
    problem: Consolidation | FluidDriven,
    t_end: float,
    t_eval: Sequence[float] | np.ndarray | None = None,
    *,
    cells: int = DEFAULT_CELLS,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    grading: float = DEFAULT_GRADING,
    relax: float = DEFAULT_RELAX,
    initial: State | None = None,
    progress: bool = False,
) -> Solution:
    """Solve the time-dependent problem on the moving grid (paper Sec. IV.B, V.B, App. C).

    Parameters
    ----------
    model : Model
        Any model; under linear kinematics the linear model (Eq. 43a) is solved
        numerically on the fixed domain.
    problem : Consolidation or FluidDriven
        Loads may be constants (step loads at t = 0+) or functions of t.
    t_end : float or Quantity
        Final time [s] (t/T_pe with the default material), > 0; a pint
        Quantity or a string with units ("10 min") is converted.
    t_eval : array_like, optional
        Output times in [0, t_end], increasing. Default: every step taken.
    cells : int
        Number of finite-volume cells.
    rtol, atol : float
        Relative and absolute tolerance of the time integration; ``atol`` is
        in units of porosity (and of L for delta).
    grading : float
        Strength of the initial clustering of cells toward both edges (see
        :class:`~poromech.grid.Grid`); 0 gives equal cells.
    relax : float
        Time over which the clustering relaxes toward equal cells, in units of
        T_pe; ``inf`` keeps it.
    initial : State, optional
        Start from this state instead of the relaxed one (phi = phi0, delta = 0).
    progress : bool
        Show a progress bar on the terminal.

    Returns
    -------
    Solution

    Raises
    ------
    ValueError
        For bad arguments, or loads past the model's limits at t = 0.
    SolverError
        If the porosity would leave (0, 1), a time-dependent load passes the
        model's limits, or the integration fails; ``.partial`` holds what was
        computed until then.
    """
    t_end = _validate.positive("t_end", units.to_si("t_end", t_end))
    if t_eval is not None:
        t_eval = units.to_si("t_eval", t_eval)
    rtol = _validate.positive("rtol", rtol)
    atol = _validate.positive("atol", atol)
    if t_eval is not None:
        t_eval = np.atleast_1d(np.asarray(_validate.finite("t_eval", t_eval), dtype=float))
        if t_eval.ndim != 1 or np.any(np.diff(t_eval) <= 0):
            raise ValueError("t_eval must be a 1-D array of strictly increasing times")
        if t_eval[0] < 0 or t_eval[-1] > t_end:
            raise ValueError(
                f"t_eval must lie within [0, t_end] = [0, {t_end:g}], "
                f"got [{t_eval[0]:g}, {t_eval[-1]:g}]"
            )
    if not (relax > 0):
        raise ValueError(f"relax must be > 0 (or inf), got {relax!r}")
    grid = Grid(cells, grading, relax * model.material.T_pe)
    fv = FiniteVolume(model, grid)
    boundaries = BoundaryData(model, problem)
    boundaries(0.0)  # loads past the limits at the start: ValueError before any work
    y0 = _initial_state(fv, initial)
    L = model.material.L
    atol_vec = atol * L * np.append(np.diff(grid.faces(0.0)), 1.0)

    record = _Recorder(fv, boundaries, model, problem)
    if t_eval is None or t_eval[0] == 0.0:
        record.add(0.0, y0)

    # Newton trial states may be unphysical (a porosity below zero after a jump of the
    # loads); their NaNs make the integrator shrink the step, so they must not raise.
    def fun(t, y):
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            return fv.rhs(t, y, boundaries(t))

    def jac(t, y):
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            return fv.jacobian(t, y, boundaries(t))

    bar = _progress_bar(t_end) if progress else None
    integrator = BDF(fun, 0.0, y0, t_end, rtol=rtol, atol=atol_vec, jac=jac)
    try:
        while integrator.status == "running":
            try:
                message = integrator.step()
            except (RuntimeError, ArithmeticError, np.linalg.LinAlgError) as exc:
                raise _Failure(f"time integration failed: {exc}", integrator.t) from None
            if integrator.status == "failed":
                raise _Failure(f"time integration failed: {message}", integrator.t)
            t_old, t_new = integrator.t_old, integrator.t
            phi = fv.porosity(t_new, integrator.y)
            if not (np.all(phi > 0.0) and np.all(phi < 1.0)):
                lo, hi = float(phi.min()), float(phi.max())
                raise _Failure(
                    f"the porosity left (0, 1) (min {lo:.4g}, max {hi:.4g}): the loading "
                    "exceeds what the material can carry",
                    t_new,
                )
            if t_eval is None:
                record.add(t_new, integrator.y)
            else:
                inside = t_eval[(t_eval > t_old) & (t_eval <= t_new)]
                if inside.size:
                    dense = integrator.dense_output()
                    for t in inside:
                        record.add(float(t), dense(t) if t < t_new else integrator.y)
            if bar is not None:
                bar.update(t_new - bar.n)
    except _Failure as exc:
        partial = record.solution(integrator, "failed: " + exc.cause, success=False)
        raise SolverError(exc.cause, exc.t, partial) from None
    except ValueError as exc:  # a time-dependent load passed the model's limits
        t = float(integrator.t)
        partial = record.solution(integrator, f"failed: {exc}", success=False)
        raise SolverError(str(exc), t, partial) from None
    finally:
        if bar is not None:
            bar.close()
    return record.solution(integrator, "the integration reached t_end", success=True)


class _Failure(Exception):
    def __init__(self, cause: str, t: float):
        self.cause, self.t = cause, t


def _progress_bar(t_end: float):
    from tqdm.auto import tqdm

    return tqdm(total=t_end, unit="T", bar_format="{l_bar}{bar}| t = {n:.3g} / {total:.3g}")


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
        return fv.pack(0.0, phi, float(initial.delta))
    # conservative remap: interpolate the cumulative fluid volume at the new faces
    cumulative = np.concatenate([[0.0], np.cumsum(phi * np.diff(faces))])
    new = np.diff(np.interp(new_faces, faces, cumulative)) / np.diff(new_faces)
    return fv.pack(0.0, new, float(initial.delta))


class _Recorder:
    """Collects output times and turns states into fields."""

    def __init__(self, fv: FiniteVolume, boundaries: BoundaryData, model: Model, problem):
        self.fv, self.boundaries, self.model, self.problem = fv, boundaries, model, problem
        self.times: list[float] = []
        self.rows: list[dict[str, np.ndarray | float]] = []
        self.last_y: np.ndarray | None = None

    def add(self, t: float, y: np.ndarray) -> None:
        self.times.append(t)
        self.rows.append(profile(self.fv, t, y, self.boundaries(t), self.problem.at(t).load))
        self.last_y = y

    def solution(self, integrator, message: str, success: bool) -> Solution:
        keys = Solution.profile_names + Solution.series_names + ("x_faces",)
        data = {k: np.array([row[k] for row in self.rows]) for k in keys}
        n = self.fv.grid.cells
        if not self.rows:
            data = {k: np.empty((0, n + 2)) for k in Solution.profile_names}
            data.update({k: np.empty(0) for k in Solution.series_names})
            data["x_faces"] = np.empty((0, n + 1))
        return Solution(
            model=self.model,
            problem=self.problem,
            t=np.array(self.times),
            **data,
            success=success,
            message=message,
            nfev=int(integrator.nfev),
            njev=int(integrator.njev),
            nlu=int(integrator.nlu),
        )


def wall_porosity(
    right: tuple[float, float], fv, phi: np.ndarray, ell: float, flux: float
) -> float:
    """Porosity at the wall under an imposed flux, from the wall-face stencil.

    Solves -D(phi_b) dphi/dx|_L = q with the same second-order one-sided
    gradient the scheme uses, D = k sigma'_phi / mu.
    """
    b1, b2 = right

    def residual(pb):
        grad = -(b1 * (phi[-1] - pb) + b2 * (phi[-2] - pb)) / ell
        return -fv._edge_coefficient(pb) * grad - flux

    lo, hi = 1e-12, 1.0 - 1e-12
    guess = float(phi[-1])
    # bracket near the last cell, widening geometrically toward (0, 1)
    for width in (1e-3, 1e-2, 1e-1, 1.0):
        a, b = max(lo, guess - width), min(hi, guess + width)
        with np.errstate(all="ignore"):
            ra, rb = residual(a), residual(b)
        if np.isfinite(ra) and np.isfinite(rb) and ra * rb <= 0:
            return float(brentq(residual, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps))
    return math.nan


def profile(fv: FiniteVolume, t: float, y: np.ndarray, bc: Boundary, load: float) -> dict:
    """Fields on the N + 2 nodes (free edge, cell centres, wall) of state y at time t."""
    m = fv.model
    g = fv.grid.geometry(t)
    phi0, L = m.phi0, m.material.L
    fx = fv.fluxes(t, y, bc, g)
    n = fv.grid.cells
    delta = float(y[n])
    ell = fx.ell
    phi_wall = bc.phi_right if bc.flux is None else wall_porosity(g.right, fv, fx.phi, ell, bc.flux)
    phi = np.concatenate([[bc.phi_left], fx.phi, [phi_wall]])
    x0 = delta if m.exact else 0.0
    x = np.concatenate([[x0], x0 + ell * g.centers, [L]])
    strain = (fx.phi - phi0) / (1.0 - phi0) * ell * g.widths  # integral of du/dx per cell
    u_faces = -np.concatenate([np.cumsum(strain[::-1])[::-1], [0.0]])
    u = np.concatenate([[u_faces[0]], u_faces[1:] - 0.5 * strain, [0.0]])
    sigma = m.stress(phi)
    w_faces = np.concatenate([[fx.w_left], fx.w_face, [fx.w_right]])
    w = np.concatenate([[fx.w_left], 0.5 * (w_faces[:-1] + w_faces[1:]), [fx.w_right]])
    q = fx.q
    sigma_wall = float(sigma[-1])
    pressure_drop = load - sigma_wall if bc.flux is not None else load - m.stress(bc.phi_right)
    return {
        "x": x,
        "X": x - u,
        "phi": phi,
        "J": m.J_of_phi(phi),
        "u_s": u,
        "sigma_xx": sigma,
        "sigma_yy": m.lateral_stress(phi),
        "p": sigma - sigma_wall,
        "v_s": q - w,
        "v_f": q + (1.0 - phi) * w / phi,
        "x_faces": x0 + ell * g.faces,
        "delta": delta,
        "flux": float(q),
        "pressure_drop": float(pressure_drop),
        "load": float(load),
    }

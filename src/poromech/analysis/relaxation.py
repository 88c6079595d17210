r"""Relaxation time scales (paper Figs. 5, 6, 10, 11).

The deflection approaches its steady value exponentially at late times,
:math:`|\delta(t)-\delta^\star| \propto e^{-t/\tau}`. :func:`relaxation_time`
computes :math:`\tau` three ways:

``"spectral"`` (the default)
    The slowest mode of the problem linearised about its exact steady state,
    written in the material coordinate as a Sturm-Liouville problem and solved
    by Chebyshev collocation (:mod:`poromech.engine.modes`) on more nodes
    until two successive rates agree to 1e-11: about a millisecond.
``"eigenvalue"``
    The slowest eigenvalue of the finite-volume system linearised about its
    steady state (found by Newton's method from the exact steady state), on
    the invariant manifold of constant solid volume, on two grids and
    extrapolated to zero cell size (the scheme is second order).
``"fit"``
    A least-squares fit of :math:`\ln|\delta(t)-\delta^\star_h|` against t over
    the late part of a solved run, with :math:`\delta^\star_h` the steady
    state of the same discretisation.

For the linear model these give :math:`\tau = T_{pe}/\pi^2` with the
pressure imposed at the wall and :math:`4T_{pe}/\pi^2` with the flux imposed
there (the slowest mode is then :math:`\sin(\pi x/2L)`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.linalg

from poromech.engine import Lagrangian
from poromech.engine.modes import converged_rate
from poromech.finite_volume import Grid, System, semi_discretize
from poromech.models import Model
from poromech.problems import RADIAL_PROBLEMS, Consolidation, FluidDriven
from poromech.problems.cavity import CavityInjection
from poromech.solver import solve

#: Grids (cells) on which the eigenvalue is computed and extrapolated.
EIGEN_CELLS = (200, 400)
#: Newton tolerance and iteration cap for the discrete steady state.
NEWTON_TOL = 1e-13
NEWTON_MAX_ITER = 50
#: Window of relative deviations |delta - delta*|/|delta*| used by the fit.
FIT_WINDOW = (1e-7, 1e-3)
#: Cells and tolerance of the run that the fit uses.
FIT_CELLS = 200
FIT_RTOL = 1e-10


def discrete_steady_state(system: System) -> np.ndarray:
    """Steady state of the semi-discrete system on a fixed grid (Newton's method).

    The edge equation is replaced by the solid-volume invariant (Eq. 41), which
    fixes the one free constant of the steady equations.
    """
    from scipy.sparse.linalg import spsolve  # here, not at import: it loads scipy.sparse

    from poromech.steady import steady_state

    model, grid, problem = system.model, system.grid, system.problem
    centers = grid.geometry(0.0).centers
    try:
        s = steady_state(model, problem, points=centers)
        phi, delta = np.asarray(s.fields.phi, dtype=float), float(s.delta)
    except ValueError:
        phi, delta = np.full(grid.cells, model.phi0), 0.0
    y = system.pack(0.0, phi, delta)
    L = model.material.L
    solid = (1.0 - model.phi0) * L
    n = grid.cells
    for _ in range(NEWTON_MAX_ITER):
        f = system.fun(0.0, y)
        J = system.jac(0.0, y).tolil()
        if model.exact:
            f[n] = (L - y[n]) - np.sum(y[:n]) - solid
            J[n, :] = np.append(-np.ones(n), -1.0)
        else:  # delta is u_s(0) = -sum(phi - phi0) dX/(1 - phi0) (Eq. 46)
            h = grid.geometry(0.0).widths
            f[n] = y[n] + np.sum(y[:n] - model.phi0 * L * h) / (1.0 - model.phi0)
            J[n, :] = np.append(np.full(n, 1.0 / (1.0 - model.phi0)), 1.0)
        dy = spsolve(J.tocsc(), -f)
        y = y + dy
        if np.max(np.abs(dy)) < NEWTON_TOL * L:
            return y
    raise RuntimeError("Newton's method for the discrete steady state did not converge")


def _slowest_rate(model: Model, problem, cells: int) -> float:
    system = semi_discretize(model, problem, Grid(cells, grading=0.0))
    y = discrete_steady_state(system)
    J = system.jac(0.0, y).toarray()
    n = cells
    if model.exact:  # restrict to constant solid volume: d delta = -sum(d c)
        reduced = J[:n, :n] - np.outer(J[:n, n], np.ones(n))
    else:  # delta does not feed back under linear kinematics
        reduced = J[:n, :n]
    lam = scipy.linalg.eigvals(reduced)
    return float(-np.max(lam.real))


#: The ways :func:`relaxation_time` computes tau.
METHODS = ("spectral", "eigenvalue", "fit")
Method = Literal["spectral", "eigenvalue", "fit"]


def relaxation_time(
    model: Model,
    problem: Consolidation | FluidDriven,
    method: Method = "spectral",
) -> float:
    """Relaxation time tau of the late exponential approach of delta(t) to delta*.

    Parameters
    ----------
    model, problem
        The problem must have constant scalar loads. A radial body
        (:class:`~poromech.SphereConsolidation`, :class:`~poromech.UnconfinedCompression`,
        :class:`~poromech.FreeSwelling`, a :class:`~poromech.CavityInjection` at a flux)
        gives the slowest eigenvalue of its collocation at its final state
        (:func:`poromech.engine.radial.slowest_rate`).
    method : {"spectral", "eigenvalue", "fit"}
        See the module docstring: the spectral Sturm-Liouville mode (default),
        the finite volumes' slowest eigenvalue, or a fit to a solved run.

    Returns
    -------
    float
        tau [s] (tau/T_pe with the default material).

    Raises
    ------
    ValueError
        For an unknown method, loads that are functions of time or arrays, or
        loads past the model's limits (as :func:`poromech.steady_state`).
    RuntimeError
        With the spectral method, where its slowest mode does not converge on the
        largest number of nodes (a steady state very near a limit); the message names
        the methods that do.
    """
    if isinstance(problem, RADIAL_PROBLEMS):
        return _radial(model, problem, method)
    if method not in METHODS:
        valid = ", ".join(repr(m) for m in METHODS)
        raise ValueError(f"unknown method {method!r}; valid methods are: {valid}")
    if not problem.is_constant:
        raise ValueError("relaxation_time needs constant loads, got a function of time")
    if method == "spectral":
        return _spectral(model, problem)
    if method == "eigenvalue":
        n1, n2 = EIGEN_CELLS
        r1, r2 = _slowest_rate(model, problem, n1), _slowest_rate(model, problem, n2)
        ratio = (n2 / n1) ** 2
        return 1.0 / (r2 + (r2 - r1) / (ratio - 1.0))
    return _fit(model, problem)


def _spectral(model: Model, problem) -> float:
    from poromech.steady import steady_state

    state = steady_state(model, problem, points=2)
    if state.shape != ():
        raise ValueError(
            f"relaxation_time needs scalar loads, got loads of shape {state.shape}; "
            "sweep them with poromech.sweep('relaxation', ...)"
        )
    form = Lagrangian(model)
    v = form.v_of_phi(state.fields.phi)
    try:
        rate = converged_rate(form, float(v[0]), float(v[-1]), neumann=problem.imposed == "flux")
    except RuntimeError as exc:  # the mode near a limit: say what does converge there
        raise RuntimeError(
            f"relaxation_time (method='spectral'): {exc}. The finite volumes' slowest "
            "eigenvalue, method='eigenvalue', converges there (at first order in the cells, "
            "extrapolated); method='fit' fits a solved run"
        ) from None
    return 1.0 / rate


def _fit(model: Model, problem) -> float:
    system = semi_discretize(model, problem, Grid(FIT_CELLS, grading=0.0))
    target = float(discrete_steady_state(system)[-1])
    T = model.material.T_pe
    t_all, d_all = [], []
    state, t0 = None, 0.0
    lo, hi = FIT_WINDOW
    for _ in range(40):  # run in chunks of T_pe until the deviation is below the window
        run = solve(
            model,
            problem,
            T,
            t_eval=np.linspace(0.0, T, 201)[1:],
            cells=FIT_CELLS,
            grading=0.0,
            rtol=FIT_RTOL,
            atol=FIT_RTOL * 1e-2,
            initial=state,
        )
        t_all.append(t0 + run.t)
        d_all.append(run.delta)
        state, t0 = run.final_state, t0 + T
        if abs(run.delta[-1] - target) < lo * abs(target):
            break
    t = np.concatenate(t_all)
    dev = np.abs(np.concatenate(d_all) - target) / abs(target)
    use = (dev > lo) & (dev < hi)
    if use.sum() < 5:
        raise RuntimeError("too few points in the late exponential decay to fit a time scale")
    slope = np.polyfit(t[use], np.log(dev[use]), 1)[0]
    return -1.0 / slope


def _radial(model, problem, method) -> float:
    """A radial body's tau: 1 over the slowest eigenvalue of its collocated rates at the
    final state (:func:`poromech.engine.radial.slowest_rate`), its ``"eigenvalue"``."""
    if method not in ("spectral", "eigenvalue"):
        raise ValueError(
            f"method {method!r}: a radial body's relaxation time is its collocation's slowest "
            "eigenvalue ('eigenvalue', or the default)"
        )
    if isinstance(problem, CavityInjection) and problem.imposed != "flux":
        raise ValueError("a CavityInjection's relaxation time takes its flux (as pm.solve)")
    from poromech.engine.radial import slowest_rate

    return 1.0 / slowest_rate(model, problem)

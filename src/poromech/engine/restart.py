"""Restarts of the engine: a :class:`~poromech.State` to and from the Chebyshev nodes.

A State is cell-based (the finite volumes' own): porosities averaged over cells whose faces
are given in the computational coordinate, normalised to [0, 1] (x for exact kinematics,
X for the linear model). Both methods start from one (``solve(..., initial=state)``) and
both give one (``Solution.final_state``):

* **Engine -> State.** The cells are the intervals between the Chebyshev nodes. Their
  average porosity is exact: an interval that holds the material of [X_i, X_i+1] and
  spans [x_i, x_i+1] has mean solid fraction (1 - phi0)(X_i+1 - X_i)/(x_i+1 - x_i)
  (Eq. 27 integrated); for the linear model the porosity's Clenshaw-Curtis integral.
* **State -> engine.** The cell averages of v (J, Eq. 27, or the linearised J: both
  follow the cell average of phi exactly) give the cumulative C(X) = int_0^X v dX'
  (x - delta, for exact kinematics) at the faces. On the Chebyshev nodes of a state the
  engine wrote, v = dC/dX spectrally (its integral is then exactly L - delta), and on
  other nodes its polynomial interpolant; on any other faces, from the monotone cubic
  (PCHIP) interpolant of C, which keeps v > 0.
"""

from __future__ import annotations

import numpy as np

from poromech.engine.chebyshev import Chebyshev, coefficients, interpolate, to_wall
from poromech.engine.formulation import Lagrangian
from poromech.solving.state import SOLID_RTOL, State, check_solid

__all__ = ["initial_profile", "is_engine_solution", "solid_volume", "state_of"]

#: A state's faces are taken as Chebyshev nodes when they match them to this (relative to L).
NODES_MATCH = 1e-12


def state_of(solution, row: int = -1):
    """The :class:`~poromech.State` of an engine solution at output ``row``."""
    f = Lagrangian(solution.model)
    X, x = solution.X[row], solution.x[row]
    zeta = x if f.exact else X
    faces = (zeta - zeta[0]) / (zeta[-1] - zeta[0])
    phi0 = solution.model.phi0
    if f.exact:
        phi = 1.0 - (1.0 - phi0) * np.diff(X) / np.diff(x)
    else:  # the porosity's integral over each interval, from its interpolant
        cumulative = _cumulative(X.size - 1, f.length, solution.phi[row])
        phi = np.diff(cumulative) / np.diff(X)
    return State(phi=phi, delta=float(solution.delta[row]), faces=faces, t=float(solution.t[row]))


def solid_volume(solution):
    """The solid volume per unit area of an engine solution at each output time: the
    Clenshaw-Curtis integral of (1 - phi) J over X on its nodes (Eq. 41)."""
    w = Chebyshev(solution.x.shape[-1] - 1, solution.model.material.L).weights
    return np.sum(w * (1.0 - solution.phi) * solution.J, axis=-1)


def initial_profile(f: Lagrangian, state, nodes: int | None, choices, tol: float):
    """The number of intervals and v at their nodes for a run that starts from ``state``.

    ``nodes`` None: the state's own nodes if it came from the engine, else the fewest of
    ``choices`` that resolve its profile (last coefficients below ``tol`` of its range).

    Raises
    ------
    ValueError
        If the state does not hold this material's solid volume (another L or phi0), or
        its porosities are not one per cell in (0, 1).
    """
    phi = np.asarray(state.phi, dtype=float)
    faces = np.asarray(state.faces, dtype=float)
    if phi.ndim != 1 or phi.shape != (faces.size - 1,):
        raise ValueError("initial.phi must hold one porosity per cell of initial.faces")
    if not (np.all(phi > 0) and np.all(phi < 1)):
        raise ValueError("initial.phi must lie in (0, 1)")
    if not (np.all(np.isfinite(faces)) and faces[0] == 0.0 and faces[-1] == 1.0) or np.any(
        np.diff(faces) <= 0
    ):
        raise ValueError(
            "initial.faces must increase strictly from 0 to 1 (the cell faces, normalised), "
            f"got [{faces[0]:g}, ..., {faces[-1]:g}]"
        )
    L, delta = f.length, float(state.delta)
    v_cells = f.v_of_phi(phi)
    if f.exact:  # the cells span x in [delta, L]; each holds the material of dx / v
        dx = np.diff(faces) * (L - delta)
        X = np.concatenate([[0.0], np.cumsum(dx / v_cells)])
        check_solid(f.model, X[-1] * (1.0 - f.model.phi0), delta)
        X = X * (L / X[-1])  # (the round-off of the sum)
    else:
        X = faces * L
    C = np.concatenate([[0.0], np.cumsum(v_cells * np.diff(X))])
    if not f.exact and not abs(C[-1] - (L - delta)) <= SOLID_RTOL * L:
        raise ValueError(
            f"initial.delta = {delta:.6g} m does not match its porosities, which give "
            f"{L - C[-1]:.6g} m (the integral of 1 - v over the sample); start from a state "
            "of this model"
        )
    n = _own_nodes(X, L)
    if n is not None:  # the engine's own: its polynomial, on these nodes or others
        v = Chebyshev(n, L).D1 @ C
        if nodes in (None, n):
            return n, v
        return nodes, interpolate(v, Chebyshev(nodes, L).X, L)
    from scipy.interpolate import PchipInterpolator

    slope = PchipInterpolator(X, C).derivative()
    if nodes is None:
        nodes = choices[-1]
        spread = max(float(np.ptp(v_cells)), 1e-8 * float(np.max(np.abs(v_cells))))
        for n in choices:
            v = slope(Chebyshev(n, L).X)
            if np.max(np.abs(coefficients(v)[-3:])) <= tol * spread:
                nodes = n
                break
    return nodes, slope(Chebyshev(nodes, L).X)


def is_engine_solution(solution) -> bool:
    """Whether a solution without cells is the engine's: its X are Chebyshev nodes."""
    if solution.cells or not solution.t.size:
        return False
    L = solution.model.material.L
    return _own_nodes(np.asarray(solution.X[-1], dtype=float), L) is not None


def _own_nodes(X: np.ndarray, L: float) -> int | None:
    """The number of intervals if the faces X are the Chebyshev nodes on [0, L]."""
    n = X.size - 1
    if n < 2 or n > 512:
        return None
    return n if np.allclose(X, Chebyshev(n, L).X, rtol=0, atol=NODES_MATCH * L) else None


def _cumulative(n: int, L: float, values: np.ndarray) -> np.ndarray:
    """int_0^X of the interpolant of ``values`` at each of the n + 1 nodes on [0, L]."""
    tail = to_wall(n, L) @ values  # int_X^L
    return tail[0] - tail

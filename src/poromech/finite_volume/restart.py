"""A finite-volume solution's state to start from, and its solid volume (what the method
adds to its solutions: :func:`poromech.results.register`)."""

from __future__ import annotations

import numpy as np

from poromech.fields import grid_coordinate
from poromech.solving.state import State

__all__ = ["is_grid_solution", "solid_volume", "state_of"]


def state_of(solution, row: int = -1) -> State:
    """The cells of a finite-volume solution at output ``row``, as a :class:`State`."""
    faces = grid_coordinate(solution.model, solution.x_faces[row], solution.X_faces[row])
    return State(
        phi=solution.phi[row, 1:-1].copy(),
        delta=float(solution.delta[row]),
        faces=(faces - faces[0]) / (faces[-1] - faces[0]),
        t=float(solution.t[row]),
    )


def solid_volume(solution) -> np.ndarray:
    """The sum of (1 - phi_i) dx_i over the cells at each output time (Eq. 41)."""
    dx = np.diff(solution.x_faces, axis=-1)
    return np.sum((1.0 - solution.phi[:, 1:-1]) * dx, axis=-1)


def is_grid_solution(solution) -> bool:
    """Whether a solution that names no method has cells (the finite volumes')."""
    return solution.cells > 0

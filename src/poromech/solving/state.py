"""The state a run starts from, shared by the methods: cell porosities on a grid and the
edge position (``Solution.final_state`` gives one, ``solve(..., initial=state)`` takes it).

Either method reads a state of either: the finite volumes remap it conservatively onto
their grid, the engine interpolates its exact cell averages onto its nodes
(:mod:`poromech.engine.restart`). Its solid volume must be the material's
(:func:`check_solid`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["REST_CELLS_FOR_CELLS", "SOLID_RTOL", "State", "check_solid", "state_at_rest"]

#: How closely an initial state must hold the material's solid volume, relative to L.
SOLID_RTOL = 1e-9
#: The cells of a state at rest for the finite volumes, which read each cell's porosity as
#: constant: the piecewise-constant profile's own imbalance then stays below their error.
REST_CELLS_FOR_CELLS = 4096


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


def check_solid(model, solid: float, delta: float) -> None:
    """An initial state must hold this material's solid, (1 - phi0) L, to ``SOLID_RTOL`` L:
    a ValueError otherwise (a state of another L or phi0)."""
    L = model.material.L
    expected = (1.0 - model.phi0) * L
    if not abs(solid - expected) <= SOLID_RTOL * L:
        raise ValueError(
            f"initial holds a solid volume {solid:.6g} m, not this material's "
            f"(1 - phi0) L = {expected:.6g} m: it comes from another material (another "
            f"L or phi0?); start from a state of this model (delta = {delta:.6g} m)"
        )


def state_at_rest(model, body_force, load: float = 0.0, cells: int | None = None) -> State:
    """The :class:`State` of a layer at rest under ``body_force`` and the effective stress
    ``load`` at its free edge (:func:`poromech.problems.rest.at_rest`): where a
    :class:`~poromech.Surcharge` on a settled layer starts. ``cells``: the Chebyshev cells
    of the material coordinate (default :data:`~poromech.problems.rest.REST_CELLS`, which
    the engine reads spectrally)."""
    from poromech.problems.rest import REST_CELLS, at_rest

    rest = at_rest(model, body_force, load, REST_CELLS if cells is None else cells)
    zeta = rest.x if model.exact else rest.X
    faces = (zeta - zeta[0]) / (zeta[-1] - zeta[0])
    faces[0], faces[-1] = 0.0, 1.0
    return State(phi=rest.phi, delta=rest.delta, faces=faces)

"""What the engine makes once per process for the same model, loads and nodes.

A solve builds its formulation (:class:`~poromech.engine.formulation.Lagrangian`), the
boundary data at t = 0 of constant loads, and the collocated problem
(:class:`~poromech.engine.collocation.Collocation`: the Chebyshev nodes and operators,
the elimination of the edges, the potential's range). They depend only on the model,
the problem, the number of nodes and the edge conditions, so a run of solves of one
problem (a tolerance's check run, a sweep, a fit) makes them once: each is kept in a
small least-recently-used cache keyed by those inputs, which must be hashable (frozen
dataclasses, numbers, strings; a user law that is not is simply not cached) and equal
only when they give the same objects. Nothing cached is changed after it is made (the
collocation's memos of its last boundary data and edge check are keyed by their inputs).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from poromech.engine.collocation import Collocation
from poromech.engine.formulation import POTENTIAL_POINTS, Edges, Lagrangian

__all__ = ["collocation", "formulation", "initial_edges"]

#: How many of each the caches keep (a Collocation of 128 intervals holds about 0.5 MB).
CACHED = 16


def formulation(model, compiled: bool = False) -> Lagrangian:
    """The model's :class:`Lagrangian` (with its compiled laws' arguments found once)."""
    try:
        return _formulation(model, bool(compiled))
    except TypeError:  # a model that cannot be hashed: made afresh
        return Lagrangian(model, bool(compiled))


def initial_edges(f: Lagrangian, problem) -> Edges:
    """``f.edges(problem, 0.0)``, checked once per (formulation, problem) for constant loads.

    The key holds the problem's repr besides the problem, so that loads equal as numbers
    but not as written (-0.0 and 0.0, 1 and 1.0) do not share their boundary data. Loads
    past the limits raise their ValueError every time (nothing is cached then).
    """
    if problem.is_constant:
        try:
            return _initial_edges(f, problem, repr(problem))
        except TypeError:
            pass
    return f.edges(problem, 0.0)


def collocation(
    f: Lagrangian, nodes: int, kind: str, points: int = POTENTIAL_POINTS
) -> Collocation:
    """``Collocation(f, nodes, kind, points)``, made once per formulation, nodes, edge
    conditions and rule of the potential.

    Whether the laws run compiled is part of the key (the formulation's ``compiled``): the
    range of the potential (under an edge flux) is computed through them, and the compiled
    laws agree with numpy's only to rounding.
    """
    if isinstance(nodes, bool) or not isinstance(nodes, int | np.integer):
        return Collocation(f, nodes, kind, points)  # (which says what nodes must be)
    try:
        return _collocation(f, int(nodes), kind, int(points))
    except TypeError:
        return Collocation(f, nodes, kind, points)


@lru_cache(maxsize=CACHED)
def _formulation(model, compiled: bool) -> Lagrangian:
    return Lagrangian(model, compiled)


@lru_cache(maxsize=4 * CACHED)
def _initial_edges(f: Lagrangian, problem, shown: str) -> Edges:
    return f.edges(problem, 0.0)


@lru_cache(maxsize=CACHED)
def _collocation(f: Lagrangian, nodes: int, kind: str, points: int) -> Collocation:
    return Collocation(f, nodes, kind, points)

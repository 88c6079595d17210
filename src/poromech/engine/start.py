"""The start of the engine's integration: the early layers, and the nodes that resolve them.

The sqrt(t) boundary layers of a step load are handled by construction: until the
layers of the two edges interact, each Dirichlet edge's layer is the similarity
solution of its half-space problem (:mod:`~poromech.engine.similarity`), and a wall
under an imposed flux has its layer in similarity variables
(:mod:`~poromech.engine.flux_layer`). :class:`Start` superposes them up to the start
time t_s and chooses the fewest Chebyshev intervals that resolve the profile there.

A protocol's later steps start fresh layers from a state that is no longer uniform,
so no similarity start is exact there; the integrator's step control follows them
from the jump. What the nodes must then resolve is the layer by the time the accuracy
counts again, ``TOL_FROM`` T_pe after the step (:mod:`poromech.solving.accuracy`): that layer
is the similarity solution of the jump from the edge's value before the step, which
:func:`step_nodes` tests the nodes on.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from functools import lru_cache

import numpy as np
from scipy.special import erfcinv

from poromech.engine.chebyshev import Chebyshev, coefficients
from poromech.engine.collocation import DEFAULT_NODES
from poromech.engine.flux_layer import FluxLayer
from poromech.engine.formulation import Edges, Lagrangian
from poromech.engine.similarity import SIMILARITY_TOL, EdgeLayer, Rescaled, layer_tol
from poromech.problems.protocols import Protocol, Step
from poromech.solving.accuracy import TOL_FROM
from poromech.solving.stepping import Failure

__all__ = [
    "INTERACTION_TOL",
    "NODE_CHOICES",
    "clear_layers",
    "RESOLUTION",
    "Start",
    "layer",
    "step_nodes",
    "wall_layers",
]

#: The layers of the two edges are taken not to interact while the product of
#: their relative excesses stays below this, and each one's excess at the other
#: edge below ``INTERACTION_TOL ** 0.75``.
INTERACTION_TOL = 1e-12
#: The numbers of Chebyshev intervals the engine chooses from (see ``Start.nodes``).
NODE_CHOICES = (16, 20, 24, 32, 40, 48, 64, 80, 96, 128)
#: The last Chebyshev coefficients of a profile the nodes resolve are below this times
#: rtol times its jump.
RESOLUTION = 5.0


class Start:
    """The start of the integration: the early layers and the time t_s they hold to.

    Each Dirichlet edge with a step has a similarity layer (:class:`EdgeLayer`), an
    imposed flux its wall layer (:class:`FluxLayer`); t_s is the latest time at
    which they still do not interact (``INTERACTION_TOL``).
    """

    def __init__(
        self,
        f: Lagrangian,
        problem,
        e0: Edges,
        t_end: float,
        relaxed: bool = True,
        rtol: float | None = None,
    ):
        tol = layer_tol(rtol)  # (the layers of a run to rtol; the tightest without one)
        self.L = f.length
        self.left = self.right = self.flux = None
        self.t_s = 0.0
        if not relaxed or not problem.is_constant or e0.v_left is None:  # no step at t = 0+
            return  # (a constant displacement is its steady state's), or a given start
        left = layer(f, e0.v_left, tol)
        right = None if e0.flux is not None else layer(f, e0.v_right, tol)
        self.left = None if left.trivial else left
        self.right = None if right is None or right.trivial else right
        if e0.flux is not None and e0.flux != 0.0:
            self.flux = FluxLayer(f, e0.flux)
        if self.left is None and self.right is None and self.flux is None:
            return
        pair, far = INTERACTION_TOL**0.5, INTERACTION_TOL**0.75
        reach_l = (left.reach(pair), left.reach(far)) if self.left else (0.0, 0.0)
        if self.right is not None:
            reach_r = right.reach(pair), right.reach(far)
        elif self.flux is not None:  # the flux layer, as the linear one at D(1)
            spread = 2.0 * np.sqrt(float(f.diffusivity(1.0)))
            reach_r = spread * erfcinv(pair), spread * erfcinv(far)
        else:
            reach_r = (0.0, 0.0)
        paired = reach_l[0] + reach_r[0] if self.left and (self.right or self.flux) else 0.0
        s_max = max(paired, reach_l[1], reach_r[1])
        self.t_s = min(t_end, (self.L / s_max) ** 2)

    def wall_layers(self, times, rtol: float, atol: float, record) -> list:
        """The flux layer's H at the times (None for each if there is none)."""
        if self.flux is None:
            return [None] * len(times)
        walls = self.flux.march(np.array(times), rtol, atol)
        record.nfev += self.flux.nfev
        record.njev += self.flux.njev
        record.nlu += self.flux.nlu
        return walls

    def excess(self, t: float, X: np.ndarray, wall=None):
        """The layers' (v - 1, dv/dX, int_X^L (v - 1) dX') at the positions X at time t > 0."""
        dv, g, tail = self.profiles([t], X, [wall])
        return dv[0], g[0], tail[0]

    def profiles(self, times, X: np.ndarray, walls=None):
        """:meth:`excess` at several times > 0 (and the flux layer's H at each, or None):
        arrays (times, positions), each edge layer interpolated once for all of them."""
        dv, g, tail = _edge_profiles(self.left, self.right, self.L, times, X)
        if walls is not None and any(w is not None for w in walls):
            w_dv, w_g, w_tail = self.flux.excess(walls, times, X, self.L)
            dv, g, tail = dv + w_dv, g + w_g, tail + w_tail
        return dv, g, tail

    def nodes(self, rtol: float) -> int:
        """The fewest Chebyshev intervals that resolve the layers at t_s to ``rtol``.

        The last coefficients of the interpolant of the starting profile must fall
        below ``RESOLUTION * rtol`` times the jump of v; the layers only widen after t_s.
        (Found once per layers, t_s and rtol: the edge layers are cached, so every solve
        of one model and load to one rtol shares the choice.)
        """
        if self.left is None and self.right is None:
            return DEFAULT_NODES
        # (a flux layer at t_s is smooth on the scale of the nodes: the edge layers decide)
        return _start_nodes(self.left, self.right, self.L, self.t_s, float(rtol))


def _edge_profiles(left, right, L: float, times, X: np.ndarray):
    """The edge layers' (v - 1, dv/dX, int_X^L (v - 1) dX') at the positions X at the times,
    arrays (times, positions) (see :meth:`Start.profiles`)."""
    r = np.sqrt(np.asarray(times, dtype=float))[:, None]
    nt = r.shape[0]
    dv, g, tail = (np.zeros((nt, X.size)) for _ in range(3))
    both = None  # one layer at both edges (no pressure drop): interpolated once for both
    if left is not None and left is right:
        both = left.profile(np.concatenate([X / r, (L - X) / r]))
    if left is not None:
        F, dF, G = left.profile(X / r) if both is None else both[:, :nt]
        dv += F
        g += dF / r
        tail += r * (left.cumulative(L / r, sets=True) - G)
    if right is not None:
        F, dF, G = right.profile((L - X) / r) if both is None else both[:, nt:]
        dv += F
        g -= dF / r
        tail += r * G
    return dv, g, tail


@lru_cache(maxsize=16)  # (keyed by the layers themselves: cached ones, see layer)
def _start_nodes(left, right, L: float, t_s: float, rtol: float) -> int:
    """:meth:`Start.nodes` for these edge layers (either may be None)."""
    jump = max(abs(y.v_edge - 1.0) for y in (left, right) if y is not None)
    return _fewest(lambda X: _edge_profiles(left, right, L, [t_s], X)[0][0], L, rtol * jump)


def _fewest(profile, L: float, scale: float) -> int:
    """The fewest of ``NODE_CHOICES`` whose interpolant of ``profile(X)`` (the excess of v at
    the nodes X) has its last coefficients below ``RESOLUTION * scale`` (rtol times the
    jump of v); the most if none."""
    for n in NODE_CHOICES:
        if np.max(np.abs(coefficients(profile(Chebyshev(n, L).X))[-3:])) <= RESOLUTION * scale:
            return n
    return NODE_CHOICES[-1]


def layer(f, v_edge: float, tol: float = SIMILARITY_TOL) -> EdgeLayer:
    """The similarity layer of an edge value to ``tol``, computed once per model, value and
    tolerance (the tolerance is part of the key, so that a run's layers, and its numbers,
    do not depend on what ran before it)."""
    try:
        key = (f, float(v_edge), float(tol))
        hash(key)
    except TypeError:  # a user law that cannot be hashed: no cache
        return EdgeLayer(f, v_edge, tol)
    with _LOCK:  # (solves on threads share the cache)
        found = _LAYERS.get(key)
        if found is not None:
            _LAYERS.move_to_end(key)
            return found
    made = EdgeLayer(f, v_edge, tol)
    with _LOCK:
        _LAYERS[key] = made
        _LAYERS.move_to_end(key)
        while len(_LAYERS) > CACHED_LAYERS:
            _LAYERS.popitem(last=False)
    return made


#: How many edge layers :func:`layer` keeps (the least recently used go first).
CACHED_LAYERS = 64
_LAYERS: OrderedDict = OrderedDict()
_LOCK = threading.Lock()


def clear_layers() -> None:
    """Forget the cached edge layers (the next run at each load fits its layer anew)."""
    with _LOCK:
        _LAYERS.clear()


def wall_layers(start, times, rtol, atol, record, problem):
    """The early wall layers, or a Failure that says why they cannot be followed: a wall whose
    pores close under an imposed flux above the largest steady flux (Eq. E1)."""
    try:
        return start.wall_layers(times, rtol, atol, record)
    except (RuntimeError, ArithmeticError, ValueError) as exc:  # NaNs in scipy's Radau, too
        from poromech.steady import max_values

        cause = f"the wall's early layer could not be followed ({exc})"
        try:
            q_max = float(max_values(record.model, problem.at(0.0).load).flux)
        except ValueError:
            q_max = math.nan
        q = problem.at(0.0).flux
        if q is not None and q > q_max:
            cause = (
                f"the imposed flux {q:.6g} m/s exceeds the largest steady flux q_max = "
                f"{q_max:.6g} m/s (Eq. E1): the pores at the wall close early; "
                'method="finite-volume" locates the closing'
            )
        raise Failure(cause, 0.0, "porosity") from None


def step_nodes(f: Lagrangian, protocol: Protocol, rtol: float) -> int:
    """The fewest Chebyshev intervals that resolve the layers of the protocol's later load
    steps to ``rtol`` by ``TOL_FROM`` T_pe after each (0 if it has none).

    A step from ``a`` to ``b`` (the values of v at the edge before and after it) opens, at
    each drained face, the similarity layer of that jump (:class:`Rescaled`): its last
    Chebyshev coefficients must fall below ``RESOLUTION * rtol * |b - a|``. A segment that
    follows a change of control starts from the reaction, unknown before the run: its step
    is not counted, and the load is known again only at the next step's (nor is the first
    segment counted, whose layers :class:`Start` resolves).
    """
    age = TOL_FROM * f.model.material.T_pe
    faces = 2 if protocol.drainage == "both" else 1
    needed, load = 0, 0.0  # from rest, under load control
    for i, (seg, control) in enumerate(zip(protocol.segments, protocol.controls, strict=True)):
        if control != "load":
            load = None  # the reaction, until a load step sets it again
            continue
        if load is None:
            load = seg.value if isinstance(seg, Step) else None
            continue
        if isinstance(seg, Step) and i > 0 and seg.value != load:
            try:
                a, b = float(f.v_of_stress(load, "load")), float(f.v_of_stress(seg.value, "load"))
            except ValueError:  # past the limits: the run reports it at the step
                a = b = 1.0
            if a != b:
                needed = max(needed, _resolving(f, a, b, faces, age, rtol))
        load = seg.end(load)
    return needed


def _resolving(f: Lagrangian, a: float, b: float, faces: int, age: float, rtol: float) -> int:
    """The fewest intervals that resolve the layers of a jump from a to b at this age."""
    jump = layer(Rescaled(f, a), b / a)  # (cached unless the laws cannot be hashed)
    L, r = f.length, math.sqrt(age)

    def excess(X):
        return a * (jump.excess(X / r) + (jump.excess((L - X) / r) if faces == 2 else 0.0))

    return _fewest(excess, L, rtol * abs(b - a))

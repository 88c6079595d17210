"""The engine's time integration: ``solve(..., method="engine")``.

The Lagrangian problem (:mod:`~poromech.engine.formulation`) is collocated on
Chebyshev nodes (:mod:`~poromech.engine.collocation`) and integrated with
Radau IIA (order 5, :mod:`~poromech.engine.radau`) and the dense analytic Jacobian.

The sqrt(t) boundary layers of a step load are handled by construction
(:mod:`~poromech.engine.start`): until the layers of the two edges interact, each
edge's layer is a similarity solution; outputs before the start time t_s come
from the superposed layers, and the collocation starts from them at t_s. The
number of nodes is the fewest that resolve that starting profile to ``rtol``, and
a protocol's later load steps' layers by the time the accuracy counts again.
Time-dependent loads start from the relaxed state at t = 0 (a load that jumps at
0+ is left to the integrator's step control), and the integrator is restarted at
the corners of :class:`~poromech.problems.Ramp` and :class:`~poromech.problems.Table`
histories.

Up to ``MAX_LANDINGS`` output times are hit exactly (the integrator is restarted
at each one, keeping its last step size); failures are located on the dense
output by the shared driver (:mod:`poromech.solving.driver`), as for the finite volumes.
"""

from __future__ import annotations

import numpy as np

from poromech import fields
from poromech.engine import fast_radau, memo
from poromech.engine.collocation import DEFAULT_NODES, Collocation, edge_kind
from poromech.engine.formulation import POTENTIAL_POINTS, Edges, Lagrangian, potential_points
from poromech.engine.radau import RadauIIA
from poromech.engine.restart import initial_profile
from poromech.engine.sensitivity import SERIES, Augmented, Variants
from poromech.engine.start import (
    INTERACTION_TOL,
    NODE_CHOICES,
    RESOLUTION,
    Start,
    step_nodes,
    wall_layers,
)
from poromech.models import Model
from poromech.problems import Consolidation, FluidDriven
from poromech.problems.protocols import Protocol
from poromech.solving.checks import CLOSING_RATIO, first_failure
from poromech.solving.driver import drive, steps
from poromech.solving.options import ENGINE
from poromech.solving.record import FIELD_NAMES, make_solution
from poromech.solving.stepping import Failure, LoadLimitError, ModelRaised, SolverError, guarded

__all__ = ["DEFAULT_NODES", "INTERACTION_TOL", "NODE_CHOICES", "solve_lagrangian"]

#: The time integrators, the argument ``integrator`` of :func:`solve_lagrangian`: "numpy"
#: (:class:`~poromech.engine.radau.RadauIIA`, its stages in one call; compiled as
#: :mod:`~poromech.engine.fast_radau` where ``compiled`` and the run allow) or "scipy"
#: (:class:`scipy.integrate.Radau`, the cross-check of the tests and benchmarks); the same
#: method and step control.
INTEGRATORS = ("numpy", "scipy")
#: Up to this many output times, the integrator is restarted at each to land on it.
MAX_LANDINGS = 32
#: The recorder makes the fields of this many output states at once (see ``_Recorder.flush``).
FLUSH_EVERY = 64


def solve_lagrangian(
    model: Model,
    problem: Consolidation | FluidDriven,
    t_end: float,
    t_eval: np.ndarray | None,
    *,
    nodes: int | None = None,
    rtol: float,
    atol: float,
    progress: bool | str = False,
    variants: Variants | None = None,
    initial=None,
    compiled: bool = False,
    integrator: str = "numpy",
    layers: float | None = None,
):
    """Integrate the Lagrangian problem; arguments as :func:`poromech.solve` (checked there).

    ``atol`` applies to v (J, or the linearised J), ``rtol`` as usual; ``nodes``
    (N) is chosen from the starting profile and ``rtol`` when not given. A run from an
    ``initial`` :class:`~poromech.State` starts from its profile on the nodes
    (:mod:`~poromech.engine.restart`), without similarity layers.

    Returns the :class:`~poromech.Solution`; with ``variants`` (the model's neighbours in
    some parameters, :mod:`~poromech.engine.sensitivity`), also the derivatives of its
    series at the output times: (solution, {name: array (parameters, times)}), and a
    failed run's SolverError carries them as ``exc.slopes``. A ``progress`` string labels
    the bar. ``integrator`` is one of :data:`INTEGRATORS`. ``layers`` is the rtol the
    start's similarity layers are made to (:func:`~poromech.engine.similarity.layer_tol`;
    None: the tightest, as the runs to a tolerance take them).
    """
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, not {integrator!r}")
    f = memo.formulation(model, compiled)
    plan = problem.plan() if isinstance(problem, Protocol) else None
    spans = _spans(problem, t_end)
    delta0 = 0.0 if initial is None else float(initial.delta)
    first = problem if plan is None else plan.problem(*spans[0], 0.0, delta0)
    if plan is not None and variants is not None:
        raise ValueError("the sensitivities of a protocol's run are not available")
    if initial is not None and variants is not None:
        raise ValueError("the sensitivities of a run from an initial state are not available")
    e0 = memo.initial_edges(f, first)  # loads past the limits at the start: a ValueError
    loads = _Loads(f, first, e0)
    start = Start(f, first, e0, spans[0][1], relaxed=initial is None, rtol=layers)
    # the nodes resolve the start (or the state), and a protocol's later steps' layers
    steps = 0 if nodes is not None or plan is None else step_nodes(f, problem, rtol)
    if initial is not None:
        nodes, v0 = initial_profile(f, initial, nodes, NODE_CHOICES, RESOLUTION * rtol)
        if steps > nodes:
            nodes, v0 = initial_profile(f, initial, steps, NODE_CHOICES, RESOLUTION * rtol)
    elif nodes is None:
        nodes = max(start.nodes(rtol), steps)
    simple = variants is None and initial is None and plan is None
    col = memo.collocation(
        f, nodes, edge_kind(e0), _points(f, first, e0, rtol) if simple else POTENTIAL_POINTS
    )
    cols = {col.kind: col}  # one per kind of edge conditions a protocol's segments use
    aug = None if variants is None else Augmented(variants, model, problem, col, loads)
    record = _Recorder(col, loads, model, problem, aug)
    record.checked = first

    def march(bar):
        nonlocal col, loads
        u, t = (np.ones(col.size), 0.0) if initial is None else (v0[1:-1].copy(), 0.0)
        if (t_eval is None or t_eval[0] == 0.0) and initial is None:
            record.add_initial()
        elif t_eval is None or t_eval[0] == 0.0:  # the state (its delta), the new edges
            record.add_start(u, v0)
        if start.t_s > 0.0:  # the early phase: the layers, exact until they interact
            early = [] if t_eval is None else list(t_eval[(t_eval > 0) & (t_eval < start.t_s)])
            walls = wall_layers(start, [*early, start.t_s], rtol, atol, record, problem)
            dv, g, tail = start.profiles([*early, start.t_s], col.cheb.X, walls)
            u = 1.0 + dv[-1, 1:-1]
            if aug is not None:  # and the neighbours' layers, for the sensitivities
                u = aug.start(
                    u,
                    start.t_s,
                    early,
                    lambda f, e: Start(f, problem, e, t_end),
                    lambda s, times: wall_layers(s, times, rtol, atol, record, problem),
                )
            if early:
                record.add_early(early, dv[:-1], g[:-1], tail[:-1])
            t = start.t_s
            if t_eval is None or (t_eval == t).any():
                record.add(t, u)
        if aug is not None and u.size == col.size:
            u = aug.rest(u)
        span_problem = first
        for s0, s1 in spans:
            if s0 > 0.0 and plan is not None:  # a protocol's next segment, from the state
                span_problem = plan.problem(s0, s1, *record.load_and_delta(u, s0))
                loads = _Loads(f, span_problem)
                try:
                    kind = edge_kind(f.edges(span_problem, s0))
                except ValueError as exc:
                    raise Failure(f"{exc} (at the start of a segment)", s0, "load") from None
                if kind not in cols:
                    cols[kind] = memo.collocation(f, col.n, kind, col.points)
                col = record.col = cols[kind]
                record.checked = span_problem
            for t_a, t_b in _phases(span_problem, max(t, s0), s1):
                record.loads = loads.restrict(t_a, t_b)  # the rates of this smooth piece
                system = _System(col, record.loads)
                if aug is not None:
                    system = aug.system(system, t_a, t_b)
                outs = None if t_eval is None else t_eval[(t_eval > t_a) & (t_eval <= t_b)]
                for t_out, u_out in _march(
                    system, u, t_a, t_b, outs, record, rtol, atol, integrator, bar
                ):
                    record.add(t_out, u_out)
                u = record.last_u
                record.flush()  # the loads of the next phase are another piece's

    try:
        solution = drive(march, record, t_end, progress)
    except SolverError as error:
        if aug is not None:
            error.slopes = record.slopes()
        raise
    return solution if aug is None else (solution, record.slopes())


def _points(f, problem, e0: Edges, rtol: float) -> int:
    """The points of the potential's rule (:func:`potential_points`): the cheaper rule is
    tried where the run's range of v is known before it, between 1 and the imposed edge
    values of constant loads (the maximum principle); elsewhere the default."""
    if not problem.is_constant or edge_kind(e0) != "values":
        return POTENTIAL_POINTS
    values = (1.0, e0.v_left, e0.v_right)
    return potential_points(f, min(values), max(values), rtol)


def _march(system, u, t_a, t_b, outs, record, rtol, atol, kind, bar=None):
    """Integrate from t_a to t_b, yielding (t, u) at the outputs (every step if None).

    Up to ``MAX_LANDINGS`` outputs, the integrator is restarted at each (keeping its
    step size), so that outputs are steps' ends; more come from the dense output
    (Radau's collocation polynomial, of lower order than the step: measured in
    benchmarks/README.md, the landings reach a given error with less work).
    """
    if outs is not None and outs.size > MAX_LANDINGS:
        yield from _march_dense(system, u, t_a, t_b, outs, record, rtol, atol, kind, bar)
        return
    targets = [t_b] if outs is None else [*outs[(outs > t_a) & (outs < t_b)], t_b]
    integrator = None
    h = None
    try:
        done = 0
        # the compiled integrator lands on them all at once (where it applies)
        if outs is not None and bar is None and kind == "numpy" and fast_radau.usable(system):
            integrator = _integrator(kind, system, t_a, u, targets[0], rtol, atol, h, True)
            if hasattr(integrator, "land"):
                for target, state in integrator.land(targets):
                    done += 1
                    t_a, u = target, state
                    record.last_u = state
                    if target in outs:
                        yield target, state
        for target in targets[done:]:
            if integrator is not None and hasattr(integrator, "retarget"):
                integrator.retarget(target)
            else:  # scipy's: a new integrator from here, with the last step size
                if integrator is not None:
                    record.count(integrator)
                    h = integrator.step_size
                integrator = _integrator(
                    kind, system, t_a, u, target, rtol, atol, h, outs is not None
                )
            for _ in steps(integrator, system, _Sink(), None, t_b, bar):
                if outs is None and integrator.t < target:
                    yield integrator.t, integrator.y
            t_a, u = integrator.t, integrator.y
            record.last_u = u
            if outs is None or target in outs:
                yield float(target), u
    finally:
        if integrator is not None:
            record.count(integrator)


def _march_dense(system, u, t_a, t_b, outs, record, rtol, atol, kind, bar):
    integrator = _integrator(kind, system, t_a, u, t_b, rtol, atol, None)
    try:
        for _ in steps(integrator, system, _Sink(), None, t_b, bar):
            t_old, t_new = integrator.t_old, integrator.t
            inside = outs[(outs > t_old) & (outs <= t_new)]
            if inside.size:
                dense = integrator.dense_output()
                for t in inside:
                    yield float(t), (dense(t) if t < t_new else integrator.y)
    finally:
        record.count(integrator)
    record.last_u = integrator.y


def _integrator(kind, system, t, u, t_bound, rtol, atol, h, whole=False):
    """The integrator of this ``kind`` (:data:`INTEGRATORS`) from (t, u), its first step h if
    known; a law that raises as it starts (its first residual and Jacobian) is the model's
    failure there.
    With ``whole`` (the steps between t and t_bound are not outputs), the compiled one
    (:mod:`~poromech.engine.fast_radau`) where it applies: the same steps, one call."""
    if whole and kind == "numpy" and fast_radau.usable(system):
        first = None if h is None else min(h, t_bound - t)
        e = system.boundaries(t)
        return fast_radau.CompiledRadau(
            system.col, e, t, u, t_bound, rtol=rtol, atol=atol, first_step=first
        )
    try:
        return _started(kind, system, t, u, t_bound, rtol, atol, h)
    except ModelRaised as exc:
        inner = exc.exc
        cause = f"evaluating the model raised {type(inner).__name__}: {inner}"
        raise Failure(cause, exc.t, "model") from inner


def _started(kind, system, t, u, t_bound, rtol, atol, h):
    first = None if h is None else min(h, t_bound - t)
    fun, jac = guarded(system.fun), guarded(system.jac)
    if kind == "scipy":
        from scipy.integrate import Radau  # only here: scipy.integrate is slow to import

        return Radau(fun, t, u, t_bound, rtol=rtol, atol=atol, jac=jac, first_step=first)
    tagged = guarded(lambda t, args: system.stages(*args))

    def stages(ts, Y):  # a failure is tagged with the first stage's time
        return tagged(float(ts[0]), (ts, Y))

    return RadauIIA(
        fun,
        t,
        u,
        t_bound,
        jac=jac,
        stages=stages,
        rtol=rtol,
        atol=atol,
        first_step=first,
        controlled=getattr(system, "m", None),  # sensitivities follow the state's steps
    )


class _Sink:
    """The recorder interface of :func:`poromech.solving.stepping.step`, with nothing to record."""

    def step(self, integrator, t_eval) -> None:
        pass

    def until(self, t_eval, t_old, t_fail, dense) -> None:
        pass


def _spans(problem, t_end: float) -> list[tuple[float, float]]:
    """The spans of a protocol's segments up to t_end (one span for any other problem)."""
    if not isinstance(problem, Protocol):
        return [(0.0, t_end)]
    cuts = sorted({c for c in problem.breakpoints if 0.0 < c < t_end})
    return list(zip([0.0, *cuts], [*cuts, t_end], strict=True))


def _phases(problem, t_start: float, t_end: float):
    """Consecutive intervals between the corners of the load histories."""
    cuts = sorted({c for c in problem.breakpoints if t_start < c < t_end})
    bounds = [t_start, *cuts, t_end]
    return [(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True) if a < b]


class _Loads:
    """The boundary data over time, with loads past the limits as LoadLimitError."""

    def __init__(self, f: Lagrangian, problem, e0: Edges | None = None):
        self.f, self.problem = f, problem  # (e0: the data at t = 0, if known)
        self._cache = None
        if problem.is_constant:
            self._cache = f.edges(problem, 0.0) if e0 is None else e0
        self.span: tuple[float, float] | None = None  # the piece's, if restricted

    def restrict(self, t_a: float, t_b: float) -> _Loads:
        """The loads of the histories' smooth piece on [t_a, t_b] (a rate at a corner is the
        piece's, not the next one's)."""
        if self.problem.is_constant:
            return self
        scale = self.f.model.material.T_pe
        piece = _Loads(self.f, self.problem.piece(t_a, t_b, scale))
        piece.span = (t_a, t_b)
        return piece

    def __call__(self, t: float) -> Edges:
        if self._cache is not None:
            return self._cache
        try:
            return self.f.edges(self.problem, t)
        except ValueError as exc:
            raise LoadLimitError(str(exc), t) from None

    def load(self, t: float) -> float | None:
        """The applied load at t (None under displacement control: the load is the reaction)."""
        return self.problem.at(t).load


class _System:
    """What :func:`poromech.solving.stepping.step` needs: residual, Jacobian, porosity, loads."""

    def __init__(self, col: Collocation, boundaries):
        self.col, self.boundaries = col, boundaries

    def fun(self, t, u):
        return self.col.rhs(u, self.boundaries(t))

    def stages(self, ts, U):
        return self.col.rhs_stages(U, [self.boundaries(t) for t in ts])

    def jac(self, t, u):
        # no wall value (an imposed flux the wall cannot carry): let the step fail
        return np.nan_to_num(self.col.jacobian(u, self.boundaries(t)), nan=0.0)

    def porosity(self, t, u):
        """The porosity at the interior nodes and the edges whose values are imposed (an edge
        under a flux is checked by :meth:`wall_open` and :meth:`piston_open`)."""
        e = self.boundaries(t)
        left = [] if e.v_left is None else [e.v_left]
        v = np.concatenate([left, u, [] if e.v_right is None else [e.v_right]])
        with np.errstate(invalid="ignore"):
            phi = self.col.f.phi_of_v(v)
        return phi if np.isfinite(phi).all() else np.nan_to_num(phi, nan=-1.0)

    def wall_open(self, t, u) -> bool:
        """Whether a wall value on the stable branch carries the imposed flux (always, under
        an imposed pressure drop): the check of :func:`poromech.solving.stepping.step` after
        a step."""
        return self.col.edges_open(u, self.boundaries(t))[1]

    def piston_open(self, t, u) -> bool:
        """Whether a piston value on the stable branch drains the fluid at the rate an imposed
        displacement needs (always, under load control)."""
        return self.col.edges_open(u, self.boundaries(t))[0]

    def explain(self, t, u) -> tuple[str, str] | None:
        """The likely cause of a failed integration at (t, u), and its kind: an edge whose
        diffusivity or porosity has nearly vanished (pores closing); None if none is seen."""
        f = self.col.f
        try:
            with np.errstate(all="ignore"):
                v = self.col.full(u, self.boundaries(t))
        except (ValueError, ArithmeticError):
            return None
        relaxed = float(f.diffusivity(1.0))
        for edge, value in (("free edge", v[0]), ("wall", v[-1])):
            if not np.isfinite(value):
                return f"no porosity at the {edge} carries the imposed loading", "porosity"
            ratio = float(f.diffusivity(value)) / relaxed
            phi = float(f.phi_of_v(value))
            if ratio < CLOSING_RATIO or phi < CLOSING_RATIO * f.model.phi0:
                return (
                    f"the pores at the {edge} are closing: its porosity has fallen to "
                    f"{phi:.3g} (phi0 = {f.model.phi0:g}), where the diffusivity is "
                    f"{ratio:.2g} of the relaxed one; the loading asks for more flow than the "
                    "pores there can pass (a flux past the largest steady flux, Eq. E1)",
                    "porosity",
                )
        return None


def _raised(exc: Exception, t: float) -> Failure:
    """A law's exception while the outputs are made: the model's failure at t."""
    return Failure(f"evaluating the model raised {type(exc).__name__}: {exc}", t, "model")


class _Recorder:
    """Collects the output times, the fields there, and the work of every integrator."""

    def __init__(self, col: Collocation, loads: _Loads, model, problem, aug=None):
        self.col, self.loads = col, loads
        self.model, self.problem = model, problem
        self.aug = aug
        self.force = col.f.body_force_of(problem)  # (a body force's drift and weight)
        self.checked = problem  # the problem the states are checked against (a segment's)
        self._slopes: list[np.ndarray] = []  # with sensitivities: (series, p, times) each
        self.times: list[float] = []
        self.batches: list[dict] = []  # the fields of the recorded states, a row per time
        self.nfev = self.njev = self.nlu = 0
        self.last_u = None
        #: (t, the state or None, its loads, None or its fields' (v, w, u_s) rows if known)
        self._pending: list[tuple[float, np.ndarray | None, _Loads, tuple | None]] = []

    @property
    def reached(self) -> float:
        """The time the run has reached: its last recorded output's."""
        return self.times[-1] if self.times else 0.0

    def count(self, integrator) -> None:
        """Add the work of an integrator that has finished (or failed)."""
        self.nfev += integrator.nfev
        self.njev += integrator.njev
        self.nlu += integrator.nlu

    def _rows(self, times, V, W, U_s=None, loads=None) -> None:
        """Record the states V (rows) at the times, checked together: the states before the
        first that fails are kept, and that one is a Failure at its time."""
        loads = self.loads if loads is None else loads
        applied = [loads.load(t) for t in times]
        applied = None if applied[0] is None else applied
        try:
            with np.errstate(all="ignore"):
                batch = self.col.fields(V, W, applied, U_s, self.force)
                batch = fields.gauged(self.problem, batch)
        except Exception as exc:  # a law that raises where the fields are made
            raise _raised(exc, times[0]) from exc
        failed = first_failure(self.model, self.checked, batch, times)
        keep = len(times) if failed is None else failed[0]
        if keep:
            self.times.extend(float(t) for t in times[:keep])
            self.batches.append({k: v[:keep] for k, v in batch.items()})
        if failed is not None:
            exc = failed[1]
            raise Failure(exc.cause, float(times[keep]), exc.kind)

    def _row(self, t, v, w, u_s=None) -> None:
        self._rows([t], v[None], w[None], None if u_s is None else u_s[None])

    def add(self, t: float, u: np.ndarray) -> None:
        """Record the state u at t; its fields are made (and checked) at :meth:`flush`."""
        self._pending.append((float(t), np.array(u), self.loads, None))
        if len(self._pending) >= FLUSH_EVERY:
            self.flush()

    def flush(self) -> None:
        """The fields of the states added since the last flush, made together (the edge
        values under a flux are roots, found at once), checked in order: a failing check
        is a Failure at its time, the states before it kept."""
        pending, self._pending = self._pending, []
        if not pending:
            return
        while pending:  # one batch per piece of the loads
            loads = pending[0][2]
            n = next((i for i, p in enumerate(pending) if p[2] is not loads), len(pending))
            batch, pending = pending[:n], pending[n:]
            times = [p[0] for p in batch]
            given = [p[3] for p in batch if p[3] is not None]  # the early layers' (first)
            states = [(t, u) for t, u, _, rows in batch if rows is None]
            if not states:
                self._rows(times, *(np.array(a) for a in zip(*given, strict=True)), loads)
                continue
            at = [t for t, _ in states]
            Y = np.array([u for _, u in states])
            try:
                with np.errstate(all="ignore"):
                    if self.aug is not None:
                        self._slopes.append(self.aug.slopes(at, Y, loads, loads.span))
                    V, W = self.col.states(Y[:, : self.col.size], [loads(t) for t in at])
            except Exception as exc:  # a law that raises where the edge values are found
                raise _raised(exc, at[0]) from exc
            if not given:
                self._rows(times, V, W, loads=loads)
                continue
            U_s = -((V - 1.0) @ self.col.Q.T)  # (as the fields make it from V alone)
            early = [np.array(a) for a in zip(*given, strict=True)]
            V, W, U_s = (np.concatenate([e, x]) for e, x in zip(early, (V, W, U_s), strict=True))
            self._rows(times, V, W, U_s, loads)

    def load_and_delta(self, u: np.ndarray, t: float) -> tuple[float, float]:
        """The load (applied, or the reaction) and delta of the state u at t."""
        V, W = self.col.states(u[None], [self.loads(t)])
        applied = self.loads.load(t)
        row = self.col.fields(V, W, None if applied is None else [applied], force=self.force)
        return float(row["load"][0]), float(row["delta"][0])

    def slopes(self) -> dict[str, np.ndarray]:
        """The derivatives of the series at the recorded times: name -> (parameters, times)."""
        n = len(self.times)
        if self._slopes:
            joined = np.concatenate(self._slopes, axis=2)[:, :, :n]
        else:
            joined = np.empty((len(SERIES), self.aug.p, 0))
        return {k: joined[i] for i, k in enumerate(SERIES)}

    def add_initial(self) -> None:
        """t = 0: the relaxed state, the edge values applied (the step acts at 0+), no flow yet."""
        self.flush()
        e = self.loads(0.0)
        v = np.ones(self.col.n + 1)
        if e.v_left is not None:
            v[0] = e.v_left
        if e.v_right is not None:
            v[-1] = e.v_right
        w = np.zeros_like(v)
        if e.flux is not None:
            w[-1] = e.flux
        if e.rate is not None and e.flux is not None:
            w[0] = e.flux - e.rate
        elif e.rate is not None:  # tied edges: w(L) - w(0) = the rate, shared by symmetry
            w[0], w[-1] = -0.5 * e.rate, 0.5 * e.rate
        if self.aug is not None:
            self._slopes.append(self.aug.initial_slopes())
        self._row(0.0, v, w, np.zeros_like(v))

    def add_start(self, u: np.ndarray, v0: np.ndarray) -> None:
        """t = 0 of a run from a given state: its interior, the edges as the loads have them
        at 0+ (as the finite volumes show them), and its own displacement and delta."""
        self.flush()
        V, W = self.col.states(u[None], [self.loads(0.0)])
        self._rows([0.0], V, W, -((v0 - 1.0) @ self.col.Q.T)[None])

    def add_early(self, times, dv: np.ndarray, g: np.ndarray, tail: np.ndarray) -> None:
        """0 < t < t_s: the exact layers (which the nodes need not resolve yet), from their
        v - 1, dv/dX and int_X^L (v - 1) dX' at the times (rows, :meth:`Start.profiles`)."""
        self.flush()
        v = 1.0 + dv
        w = -self.col.f.diffusivity(v) * g
        fluxes = [self.loads(t).flux for t in times]
        if fluxes[0] is not None:
            w[:, -1] = fluxes
        if self.aug is not None:
            self._slopes.extend(self.aug.early_slopes(t) for t in times)
        # made and checked with the next states (the failure of an early one is still the
        # first: a failure after it flushes them, and the earlier one is reported)
        for i, t in enumerate(times):
            self._pending.append((float(t), None, self.loads, (v[i], w[i], -tail[i])))

    def solution(self, message: str, success: bool):
        data = None
        if self.batches:
            data = {k: np.concatenate([b[k] for b in self.batches]) for k in FIELD_NAMES}
        return make_solution(
            self.model,
            self.problem,
            self.times,
            data,
            nodes=self.col.n + 1,
            faces=0,
            success=success,
            message=message,
            nfev=self.nfev,
            njev=self.njev,
            nlu=self.nlu,
            method=ENGINE,
        )

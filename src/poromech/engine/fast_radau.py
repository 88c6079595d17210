"""The compiled Radau IIA (:mod:`~poromech.engine.compiled`) behind the numpy one's interface.

:class:`CompiledRadau` has the interface of :class:`~poromech.engine.radau.RadauIIA`
(``step()``, ``status``, ``t``, ``y``, ``t_old``, ``step_size``, ``dense_output()``,
``retarget``, ``nfev``/``njev``/``nlu``), but one ``step()`` takes every step to
``t_bound`` in compiled code, stopping early only after a step whose end fails the
driver's checks (the porosity, the wall's potential) or when the integration fails.
The driver (:func:`poromech.solving.stepping.step`) then checks the state reached as after any
step, and locates a failure on the last step's polynomial, as for the numpy integrator:
the same steps, the same results to rounding, the same errors at the same times.

It is used (:func:`usable`) where that is so: the engine's own system (no
sensitivities), the shipped laws with kernels (:mod:`~poromech.engine.kernels`), boundary
data constant over the interval (a consolidation, a fluid-driven problem under a
constant pressure drop or flux; a protocol's constant segment), edge conditions
``"values"`` or ``"wall flux"``, and outputs landed on (the driver's steps between
them are not its outputs), in a run with compiled kernels (``solve(..., compiled=True)``,
the default where numba is installed): the kernels' formulation carries them
(:class:`~poromech.engine.formulation.Lagrangian` ``compiled``).
"""

from __future__ import annotations

import numpy as np

from poromech.engine.radau import RadauIIA, _Constant, _Dense

__all__ = ["FAILED", "FINISHED", "FLOATS", "INTS", "KINDS", "STOPPED", "CompiledRadau", "usable"]

#: The status codes of the compiled advance: t_bound reached; a step's end failed a check;
#: the step size fell below its floor.
FINISHED, STOPPED, FAILED = 0, 1, 2
#: The slots of the float state: the time, the step size, the last step's size and error
#: norm (NaN for none), the times of the last step's polynomial (its start, its end), the
#: end of the interval, rtol, atol, Newton's tolerance.
FLOATS = ("t", "h_abs", "h_abs_old", "error_norm_old", "sol_t_old", "sol_t", "t_bound")
FLOATS += ("rtol", "atol", "newton_tol")
#: The slots of the integer state: the counters, whether the Jacobian is the current
#: state's, whether the LU factors are valid, whether a polynomial exists, the steps taken.
INTS = ("nfev", "njev", "nlu", "current_jac", "lu_valid", "has_sol", "steps")
#: The edge conditions it handles: an imposed load at the free edge, and at the wall an
#: imposed pressure drop or flux.
KINDS = ("values", "wall flux")

#: One compiled call of :meth:`CompiledRadau.land` returns at the end of the first interval
#: by which it has taken this many steps (an interval is not cut): between calls the
#: interpreter sees an interrupt (Ctrl-C).
LAND_STEPS = 200

_F = {name: i for i, name in enumerate(FLOATS)}
_I = {name: i for i, name in enumerate(INTS)}


def usable(system) -> bool:
    """Whether :class:`CompiledRadau` integrates ``system`` (a driver's ``_System``) as the
    numpy integrator would: see the module docstring."""
    col = getattr(system, "col", None)
    loads = getattr(system, "boundaries", None)
    problem = getattr(loads, "problem", None)
    return (
        getattr(system, "m", None) is None  # sensitivities ride along: not here
        and col is not None
        and col.kind in KINDS
        and problem is not None
        and problem.is_constant
        and col.f.kernel is not None  # (a formulation with compiled kernels)
    )


class CompiledRadau:
    """Radau IIA of order 5 on dv/dt = K G(v) + Kc c with c constant, compiled.

    Parameters
    ----------
    col : Collocation
        The collocated problem (its K, Kc, the edges' rows for the wall's check).
    edges : Edges
        The boundary data (constant).
    t0, y0, t_bound, rtol, atol, first_step
        As for :class:`~poromech.engine.radau.RadauIIA`.

    Attributes
    ----------
    checked : bool
        Whether every step of the last call passed the driver's checks (the porosity in
        (0, 1), the wall open), which :func:`poromech.solving.stepping.step` then does not repeat.
    """

    TOO_SMALL_STEP = RadauIIA.TOO_SMALL_STEP

    def __init__(self, col, edges, t0, y0, t_bound, *, rtol, atol, first_step=None):
        y0 = np.asarray(y0)
        if np.iscomplexobj(y0) or y0.ndim != 1 or not np.isfinite(y0).all():
            raise ValueError("y0 must be a real, finite, one-dimensional array")
        from poromech.engine import compiled  # (loaded with the kernels: Lagrangian.kernel)

        self._advance, start, self._land = compiled.functions()
        self._pending = None  # a code of land() for the next step() to report
        n = self.n = y0.size
        self.t_old, self.t, self.t_bound = None, float(t0), float(t_bound)
        self.status = "running"
        self.checked = False
        self._y = np.array(y0, dtype=float)
        self.y = self._y.copy()
        self._f = np.empty(n)
        self._J = np.empty((n, n))
        # (LAPACK's factors: Fortran-ordered, with its pivots)
        self._LUr = np.empty((n, n), order="F")
        self._LUc = np.empty((n, n), dtype=complex, order="F")
        self._pivr, self._pivc = np.empty(n, compiled.PIVOT), np.empty(n, compiled.PIVOT)
        self._Q, self._y_sol = np.zeros((n, 3)), np.zeros(n)
        self._ws = (
            *(np.zeros((3, n)) for _ in range(4)),  # Z, W, F, dW
            np.zeros(n),  # G
            np.zeros(n),  # the real right side
            np.zeros(n, dtype=complex),  # the complex right side
            np.zeros((3, n)),  # the predicted stages
            np.zeros((3, n)),  # the new state, the error, E Z / h
            np.zeros(n),  # the error's scale
        )
        self._K, self._Kc = np.ascontiguousarray(col.K), np.ascontiguousarray(col.Kc)
        self._c = np.ascontiguousarray(col.data(edges), dtype=float)
        self._rule = col.rule
        self._law = col.f.kernel.arguments()
        self._checks = (_edge_values(edges), _wall(col, self._c))
        start(
            self._y,
            self._f,
            self._J,
            self._K,
            self._Kc,
            self._c,
            self._rule,
            self._law,
            self._ws[4],
        )
        if first_step is None:  # RadauIIA's estimate
            scale = atol + rtol * np.abs(self._y)
            d0, d1 = _norm(self._y, scale), _norm(self._f, scale)
            first_step = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        self._fs = np.full(len(FLOATS), np.nan)
        self._fs[_F["t"]] = self.t
        self._fs[_F["h_abs"]] = min(float(first_step), abs(t_bound - t0))
        self._fs[_F["rtol"]], self._fs[_F["atol"]] = rtol, atol
        self._fs[_F["newton_tol"]] = max(10 * np.finfo(float).eps / rtol, min(0.03, rtol**0.5))
        self._ints = np.zeros(len(INTS), dtype=np.int64)
        self._ints[_I["nfev"]] = self._ints[_I["njev"]] = 1
        self._ints[_I["current_jac"]] = 1

    nfev = property(lambda self: int(self._ints[_I["nfev"]]))
    njev = property(lambda self: int(self._ints[_I["njev"]]))
    nlu = property(lambda self: int(self._ints[_I["nlu"]]))
    steps = property(lambda self: int(self._ints[_I["steps"]]), doc="The steps taken.")

    @property
    def step_size(self):
        """The length of the last step (None before the first)."""
        return None if self.t_old is None else abs(self.t - self.t_old)

    def retarget(self, t_bound: float) -> None:
        """Go on to a later ``t_bound``, keeping the step size, the Jacobian and its LUs."""
        self.t_bound = float(t_bound)
        self.status = "running"

    def step(self):
        """Steps to ``t_bound``, or to the first step whose end fails the checks: None, or why
        the integration failed (``status`` then "failed")."""
        if self.status != "running":
            raise RuntimeError("Attempt to step on a failed or finished solver.")
        if self.n == 0 or self.t == self.t_bound:  # nothing to integrate
            self.t_old, self.t, self.status = self.t, self.t_bound, "finished"
            return None
        fs = self._fs
        fs[_F["t_bound"]] = self.t_bound
        if self._pending is not None:  # the interval land() stopped in, already stepped
            code, self._pending = self._pending, None
        else:
            with np.errstate(all="ignore"):
                code = self._advance(*self._arguments())
        return self._after(code)

    def _arguments(self) -> tuple:
        return (
            self._y, self._f, self._J, self._LUr, self._pivr, self._LUc, self._pivc, self._Q,
            self._y_sol, self._fs, self._ints, self._ws, self._K, self._Kc, self._c,
            self._rule, self._law, self._checks,
        )  # fmt: skip

    def land(self, targets):
        """Steps to each of ``targets`` (increasing, after ``t``), yielding (target, state) at
        each, as ``retarget`` and ``step`` to each in turn would, in compiled calls of up to
        :data:`LAND_STEPS` steps (between them an interrupt is seen). Where an interval does
        not finish, the state is left as ``step`` leaves it there, and the next ``retarget``
        (to that target) and ``step`` report it: the driver's checks then locate the failure
        as after any step."""
        targets = np.ascontiguousarray(targets, dtype=float)
        i = 0
        while i < targets.size and self.n and self.status == "running":
            rest = targets[i:]
            out = np.empty((rest.size, self.n))
            with np.errstate(all="ignore"):
                code, k = self._land(*self._arguments(), rest, out, LAND_STEPS)
            for j in range(k):
                yield float(rest[j]), out[j]
            i += k
            if code != FINISHED:
                self._pending = code  # (t and y stay as they were: that step() sets them)
                return
        if i and i == targets.size:  # the state as step() leaves it at the last target
            self.t_bound = float(targets[-1])
            self._after(FINISHED)

    def _after(self, code: int):
        fs = self._fs
        if self._ints[_I["has_sol"]]:
            self.t_old = float(fs[_F["sol_t_old"]])
        self.t, self.y = float(fs[_F["t"]]), self._y.copy()
        self.checked = code == FINISHED  # every step's end passed the checks
        if code == FAILED:
            self.status = "failed"
            return self.TOO_SMALL_STEP
        if self.t - self.t_bound >= 0:
            self.status = "finished"
        return None

    def dense_output(self):
        """The last step's collocation polynomial: y(t) for a time or an array of times."""
        if self.t_old is None:
            raise RuntimeError("Dense output is available after a successful step was made.")
        if self.t == self.t_old:
            return _Constant(self.t_old, self.t, self.y)
        fs = self._fs
        t_old, t = float(fs[_F["sol_t_old"]]), float(fs[_F["sol_t"]])
        return _Dense(t_old, t, self._y_sol.copy(), self._Q.copy())


def _norm(x, scale) -> np.floating:
    r = (x / scale).ravel()
    return np.sqrt(r @ r / r.size)


def _edge_values(edges) -> np.ndarray:
    """The imposed edge values, checked with the interior ones (as ``_System.porosity``)."""
    return np.array([v for v in (edges.v_left, edges.v_right) if v is not None], dtype=float)


def _wall(col, c) -> np.ndarray:
    """The wall's check for :func:`compiled._passes`: (on, P_N, R_N, c, g_lo, g_hi); off where
    the wall's value is imposed."""
    if col.kind == "values":
        return np.zeros(col.size + 7)
    g_lo, g_hi = col._potential_bounds
    return np.array([1.0, *col.P[1], *col.R[1], *c, g_lo, g_hi], dtype=float)

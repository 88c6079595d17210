"""Accuracy on request: ``solve(..., method="engine", tol=1e-6)`` (issue 10, Deliver 3).

A tolerance ``tol`` asks for the series of the solution (delta(t), the flux q, the
pressure drop and the load) to be within ``tol``, relative, from t = 1e-3 T_pe on. The
engine meets it by choosing its own settings, and checks what it delivered:

1. the run reported is made at ``rtol = tol``, ``atol = tol / 100`` and the Chebyshev
   intervals chosen for that tolerance (the fewest that resolve the starting layers);
2. a check run repeats it ten times tighter (``rtol / 10``) on at least 1.25 times as
   many intervals, at the same output times;
3. the error estimate of each series is twice their difference. If the check run is at
   least twice as accurate as the reported one (the engine's error falls about tenfold
   with the tolerance), the reported run's error e satisfies e <= |difference| + e/2, so
   the estimate bounds it;
4. if the estimate exceeds ``tol``, the rtol that meets it with a margin of two is
   predicted (the error falls about in proportion to rtol); the check run becomes the run
   reported if it is that tight, else a new run is made there, on the check run's
   intervals; a tighter run checks it, up to ``MAX_ROUNDS`` times in all. After that the
   solution keeps its estimate and an :class:`AccuracyWarning` says the tolerance was not
   met.

What "relative" means for each series (:class:`ErrorEstimate`): delta's error at each
time over |delta| there, the others' over their largest magnitude; each scale is floored at
``FLOOR`` of that largest magnitude (for delta, whose history may cross zero) and at
``NATURAL_FLOOR`` of the series' natural scale (L, k0 M/(mu L), M: a series that vanishes,
such as the pressure drop of a sample drained through both faces, is measured against it,
not against its round-off). The tolerance counts the output times from ``TOL_FROM`` T_pe
on, and not within ``TOL_FROM`` T_pe after a breakpoint of the loading (a protocol's next
segment, a corner of a history): there the fresh layers are as young as at the start.
The estimate itself covers every output time.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np

from poromech import _validate
from poromech.results.estimate import (  # noqa: F401  (the estimate's rule, named here too)
    FLOOR,
    NATURAL_FLOOR,
    SERIES,
    ErrorEstimate,
)
from poromech.solving.options import DEFAULT_TOL, MAX_TOL, MIN_TOL
from poromech.solving.stepping import SolverError

__all__ = ["DEFAULT_TOL", "AccuracyWarning", "ErrorEstimate", "solve_to_tolerance"]

# The default tol and its range are the option rules' (:mod:`poromech.solving.options`):
# the tightest round's rtol stays within the integrator's.
#: The tolerance holds from this time on, in units of T_pe.
TOL_FROM = 1e-3
#: The check run's rtol is the reported run's divided by this; its intervals at least
#: ``CHECK_NODES`` times as many.
CHECK_RATIO = 10.0
CHECK_NODES = 1.25
#: The estimate is this times the difference of the two runs (a bound if the check run is
#: at least twice as accurate).
SAFETY = 2.0
#: At most this many runs are reported in turn before the tolerance is given up.
MAX_ROUNDS = 3
#: No run is made tighter than this (its check run is ten times tighter still).
MIN_RUN_RTOL = 1e-12


class AccuracyWarning(UserWarning):
    """The tolerance asked of :func:`poromech.solve` was not met (see ``Solution.error``)."""


def check_tol(tol) -> float:
    """``tol`` as a float in [MIN_TOL, MAX_TOL], or a ValueError naming it."""
    tol = _validate.positive("tol", tol)
    if not MIN_TOL <= tol <= MAX_TOL:
        raise ValueError(
            f"tol must lie in [{MIN_TOL:g}, {MAX_TOL:g}] (a relative accuracy), got {tol!r}"
        )
    return tol


def counted_times(t: np.ndarray, t_from: float, breakpoints) -> np.ndarray:
    """Which output times the tolerance applies to: from t_from on (or the last time, for a
    run that ends before it), and not within t_from after a breakpoint."""
    t = np.asarray(t, dtype=float)
    counted = t >= (min(t_from, t[-1]) if t.size else t_from)
    for b in breakpoints:
        counted &= ~((t > b) & (t < b + t_from))
    if t.size and not counted.any():  # all within fresh layers: judged at the last time
        counted[-1] = True
    return counted


def solve_to_tolerance(run, choices, t_eval, tol: float, t_pe: float, breakpoints=()):
    """The solution of ``run`` to ``tol``, with its :class:`ErrorEstimate`.

    ``run(t_eval, rtol, atol, nodes, role)`` solves (nodes None: the engine's choice) and
    returns a Solution; ``role`` says which run it is ("run", "check" or "tightened", for a
    progress bar's label); ``choices`` are the node counts the engine picks from;
    ``breakpoints`` are the loading's (where fresh layers start).
    """
    t_from = TOL_FROM * t_pe
    rtol = tol
    reported = run(t_eval, rtol, rtol / 100, None, "run")
    times = reported.t if t_eval is None else t_eval
    for rounds in range(1, MAX_ROUNDS + 1):
        nodes = _nodes(reported)
        tighter = rtol / CHECK_RATIO
        wanted = math.ceil(CHECK_NODES * nodes)
        check_nodes = next((n for n in choices if n >= wanted), max(wanted, choices[-1]))
        try:
            check = run(times, tighter, tighter / 100, check_nodes, "check")
        except SolverError as exc:  # the run made stands; its estimate is lost
            warnings.warn(
                f"tol = {tol:g}: the check run (rtol = {tighter:g}, {check_nodes} intervals) "
                f"failed at t = {exc.t:.6g} ({exc.cause}); the solution has no error estimate",
                AccuracyWarning,
                stacklevel=3,
            )
            return reported
        absolute = {k: SAFETY * np.abs(getattr(reported, k) - getattr(check, k)) for k in SERIES}
        error = ErrorEstimate.of(
            reported,
            absolute,
            counted_times(reported.t, t_from, breakpoints),
            tol=tol,
            t_from=t_from,
            rtol=rtol,
            nodes=nodes,
            check_rtol=tighter,
            check_nodes=check_nodes,
            rounds=rounds,
        )
        if error.met or rounds == MAX_ROUNDS:
            break
        needed = rtol * tol / (SAFETY * error.largest)  # (the error about in proportion)
        if needed >= tighter or tighter <= MIN_RUN_RTOL:
            reported, rtol = check, tighter
        else:  # the check run is not tight enough either: a run where the estimate points
            rtol = max(needed, MIN_RUN_RTOL)
            reported = run(times, rtol, rtol / 100, check_nodes, "tightened")
    if not error.met:
        warnings.warn(
            f"tol = {tol:g} not met after {rounds} round{'s' if rounds > 1 else ''}: the "
            f"estimated error is "
            f"{error.largest:.2g} (rtol = {error.rtol:g}, {error.nodes} intervals); "
            "see Solution.error",
            AccuracyWarning,
            stacklevel=3,
        )
    return dataclasses.replace(reported, error=error)


def _nodes(solution) -> int:
    """The number of Chebyshev intervals of an engine solution (its nodes minus one)."""
    return solution.x.shape[-1] - 1

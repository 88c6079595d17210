"""The step loop shared by the methods: one step at a time, failures classified and located.

A method hands the driver an integrator (a scipy ``OdeSolver``, or one with its interface:
:class:`~poromech.engine.radau.RadauIIA`) and a system with ``porosity(t, y)`` and
``boundaries(t)``; :func:`step` takes one step, records its outputs, and turns whatever
stops the integration into a :class:`Failure` of one of the kinds of :class:`SolverError`:
the porosity leaving (0, 1) or a load passing its limits (both located inside the step by
bisection on the dense output), an exception from the model's laws (chained), or a failed
integration.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

if TYPE_CHECKING:
    from poromech.results import Solution

__all__ = [
    "FAILURE_TIME_RTOL",
    "Failure",
    "FailureKind",
    "LawNotFinite",
    "LoadLimitError",
    "SolverError",
    "first_failing_time",
    "guarded",
    "progress_bar",
    "step",
]

#: Relative precision to which the time of a failure inside a step is located.
FAILURE_TIME_RTOL = 1e-10

FailureKind = Literal["porosity", "load", "model", "integration"]


class SolverError(RuntimeError):
    """The time integration could not go on.

    Attributes
    ----------
    t : float
        Time at which it stopped [s]: where the porosity left (0, 1) or a load
        passed the model's limits, located inside the step; else the time the
        integrator had reached.
    cause : str
        Why, in words.
    kind : {"porosity", "load", "model", "integration"}
        What happened: the porosity left (0, 1); a time-dependent load passed
        the model's limits; evaluating the model (a law) raised an exception,
        chained as ``__cause__``; the integrator failed (step size too small,
        singular Newton matrix).
    partial : Solution
        The part of the solution computed before the failure.
    """

    def __init__(self, cause: str, t: float, partial: Solution | None, kind: FailureKind):
        super().__init__(f"solve failed at t = {t:.6g}: {cause}")
        self.cause = cause
        self.t = t
        self.kind = kind
        self.partial = partial


class LoadLimitError(ValueError):
    """A load, at time ``t``, lies past what the model can carry.

    Attributes
    ----------
    t : float
        The time at which the load was evaluated [s].
    """

    def __init__(self, message: str, t: float):
        super().__init__(message)
        self.t = t


class LawNotFinite(ValueError):
    """The laws of a model give a non-finite diffusivity where an edge's root is sought."""


class Failure(Exception):
    """What stopped the integration: a cause in words, the time, the kind."""

    def __init__(self, cause: str, t: float, kind: FailureKind):
        self.cause, self.t, self.kind = cause, t, kind


class ModelRaised(Exception):
    """An exception raised while evaluating the model, carried out of scipy's step."""

    def __init__(self, exc: Exception, t: float):
        self.exc, self.t = exc, t


def guarded(f):
    """f(t, y) for the integrator: NaN-tolerant, with the model's exceptions tagged.

    Newton trial states may be unphysical (a porosity below zero after a jump of
    the loads); their NaNs make the integrator shrink the step, so they must not
    raise. A load past its limits, or an exception from a law, is carried out of
    the integrator's step to be classified there.
    """

    def guarded(t, y):
        try:
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                return f(t, y)
        except LoadLimitError:
            raise
        except Exception as exc:  # re-raised below, classified, with its cause
            raise ModelRaised(exc, t) from exc

    return guarded


def step(integrator, system, record, t_eval) -> None:
    """One step of the integrator, its outputs recorded; failures as :class:`_Failure`."""
    t_old = integrator.t
    try:
        # the integrator's own arithmetic on a trial state's NaNs (guarded above) is how it
        # rejects the step: not an error, whatever the caller's numpy error state; what
        # it accepts is checked below
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            message = integrator.step()
    except LoadLimitError as exc:
        t = first_failing_time(lambda t: _load_fails(system, t), t_old, exc.t)
        raise Failure(str(exc), t, "load") from None
    except ModelRaised as exc:
        inner = exc.exc
        cause = f"evaluating the model raised {type(inner).__name__}: {inner}"
        raise Failure(cause, exc.t, "model") from inner
    except (RuntimeError, ArithmeticError, np.linalg.LinAlgError) as exc:
        raise _integration_failure(system, integrator, str(exc)) from None
    if integrator.status == "failed":
        raise _integration_failure(system, integrator, message)
    t_new = integrator.t
    if getattr(integrator, "checked", False):  # it ran these checks on every step's end
        record.step(integrator, t_eval)
        return
    phi = system.porosity(t_new, integrator.y)
    if not (np.all(phi > 0.0) and np.all(phi < 1.0)):
        lo, hi = float(phi.min()), float(phi.max())
        dense = integrator.dense_output()
        t = first_failing_time(
            lambda t: not _physical(system.porosity(t, dense(t))), integrator.t_old, t_new
        )
        record.until(t_eval, integrator.t_old, t, dense)
        raise Failure(
            f"the porosity left (0, 1) (min {lo:.4g}, max {hi:.4g} at the end of the step): "
            "the loading exceeds what the material can carry",
            t,
            "porosity",
        )
    for check, cause in _EDGE_CHECKS:
        is_open = getattr(system, check, None)
        try:
            closed = is_open is not None and not is_open(t_new, integrator.y)
        except LawNotFinite as exc:  # the laws, not the edge: named as the model's failure
            raise Failure(str(exc), t_new, "model") from None
        if closed:
            raise _closed_edge(is_open, cause, integrator, record, t_eval)
    record.step(integrator, t_eval)


#: The edge checks a system may offer (method name, cause when it fails), after each step.
_EDGE_CHECKS = (
    (
        "wall_open",
        "the pores at the wall closed: no porosity on the stable branch of the stress law "
        "carries the imposed flux there (a flux above the largest steady flux, Eq. E1)",
    ),
    (
        "piston_open",
        "the pores at the piston closed: no porosity on the stable branch of the stress "
        "law drains the fluid as fast as the imposed displacement rate needs (a ramp too "
        "fast for the permeability, or a displacement past what the sample can hold)",
    ),
)


def _closed_edge(is_open, cause: str, integrator, record, t_eval) -> Failure:
    """The failure of an edge found closed at the end of a step, located inside it."""
    dense = integrator.dense_output()
    t = first_failing_time(lambda t: not is_open(t, dense(t)), integrator.t_old, integrator.t)
    record.until(t_eval, integrator.t_old, t, dense)
    return Failure(cause, t, "porosity")


def _integration_failure(system, integrator, message: str) -> Failure:
    """A failed integration, with its likely cause when the system can tell one
    (``system.explain(t, y)``: an edge whose pores are closing, say)."""
    explain = getattr(system, "explain", None)
    found = None if explain is None else explain(integrator.t, integrator.y)
    if found is not None:
        cause, kind = found
        return Failure(f"{cause} (the integrator stopped: {message})", integrator.t, kind)
    return Failure(f"time integration failed: {message}", integrator.t, "integration")


def _physical(phi: np.ndarray) -> bool:
    return bool(np.all(phi > 0.0) and np.all(phi < 1.0))


def _load_fails(system, t: float) -> bool:
    try:
        system.boundaries(t)
    except LoadLimitError:
        return True
    return False


def first_failing_time(fails, t_ok: float, t_bad: float) -> float:
    """The first time in (t_ok, t_bad] at which ``fails(t)``, by bisection."""
    if not fails(t_bad):  # a failure that came and went inside the step
        return float(t_bad)
    while t_bad - t_ok > FAILURE_TIME_RTOL * max(abs(t_bad), 1e-300):
        mid = 0.5 * (t_ok + t_bad)
        if fails(mid):
            t_bad = mid
        else:
            t_ok = mid
    return float(t_bad)


def progress_bar(t_end: float, label: str | None = None):
    """A bar over the run's time, with a ``label`` in front (what the run is) if given."""
    from tqdm.auto import tqdm

    return tqdm(
        total=t_end, desc=label, unit="T", bar_format="{l_bar}{bar}| t = {n:.3g} / {total:.3g}"
    )

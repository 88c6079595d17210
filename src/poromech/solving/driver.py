"""The driver every method runs on: the run, its step loop, stalls, progress and failures.

A method (:mod:`poromech.solving.contract`) makes its discretised system and its recorder
(a :class:`Recorder`: the fields of its states, made and checked its own way), and hands
:func:`drive` its ``march``: the loop over the spans of the loading, which makes an
integrator per span and advances it with :func:`steps`. The driver owns everything else,
the same for every method:

- each step through :func:`poromech.solving.stepping.step` (outputs recorded, the porosity
  and the edges checked, failures classified and located inside the step);
- stall detection (:class:`Stall`): steps that no longer advance the run stop it, named;
- the progress bar over the run's time;
- the end of the run: a :class:`~poromech.SolverError` that says why and when and holds what
  was computed (``.partial``), Ctrl-C as KeyboardInterrupt with ``.partial`` and a note of
  the time reached, or the Solution of a run that reached ``t_end``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Protocol

from poromech.solving.stepping import Failure, SolverError, progress_bar, step

__all__ = ["STALL_FRACTION", "STALL_STEPS", "Recorder", "Stall", "drive", "steps"]

#: A run has stalled when STALL_STEPS steps advance it by less than STALL_FRACTION of t_end.
STALL_STEPS = 2000
STALL_FRACTION = 1e-9


class Recorder(Protocol):
    """What a method records: the fields at the output times (its own way of making them).

    ``step(integrator, t_eval)`` and ``until(t_eval, t_old, t_fail, dense)`` record the
    outputs of a step (:func:`poromech.solving.stepping.step`); :meth:`flush` makes and
    checks any states still pending (a failing check is a Failure at its time);
    :meth:`solution` is the Solution of what was recorded; :attr:`reached` the time the run
    has reached.
    """

    reached: float

    def step(self, integrator, t_eval) -> None: ...

    def until(self, t_eval, t_old: float, t_fail: float, dense) -> None: ...

    def flush(self) -> None: ...

    def solution(self, message: str, success: bool): ...


class Stall:
    """Stops an integration that crawls (steps ever smaller, far from any limit the
    integrator checks), with the system's likely cause when it can tell one
    (``system.explain(t, y)``)."""

    def __init__(self, t0: float, t_end: float):
        self.count, self.since, self.t_end = 0, t0, t_end

    def check(self, integrator, system) -> None:
        self.count += 1
        if self.count < STALL_STEPS:
            return
        t = integrator.t
        if t - self.since < STALL_FRACTION * self.t_end:
            explain = getattr(system, "explain", None)
            found = None if explain is None else explain(t, integrator.y)
            why = f"; {found[0]}" if found is not None else ""
            raise Failure(
                f"the integration stalled: {STALL_STEPS} steps advanced it by only "
                f"{t - self.since:.3g} s (last step {integrator.step_size:.3g} s){why}",
                t,
                "integration" if found is None else found[1],
            )
        self.count, self.since = 0, t


def steps(integrator, system, record, t_eval, t_end: float, bar=None) -> Iterator[None]:
    """Advance ``integrator`` to its bound one step at a time, yielding after each: the
    step's outputs recorded by ``record`` (a :class:`Recorder`, or one that records nothing),
    the run stopped if it stalls, the bar moved."""
    stall = Stall(integrator.t, t_end)
    while integrator.status == "running":
        step(integrator, system, record, t_eval)
        stall.check(integrator, system)
        if bar is not None:
            bar.update(integrator.t - bar.n)
        yield


def drive(march: Callable, record: Recorder, t_end: float, progress: bool | str = False):
    """Run ``march(bar)`` (the method's loop over its spans; ``bar`` the progress bar, or
    None) and return the Solution of what ``record`` recorded.

    A :class:`~poromech.solving.stepping.Failure` becomes a SolverError at its time with
    the partial solution (a state still pending that fails its checks first is the
    failure reported: it came earlier); Ctrl-C keeps what was computed in ``.partial``.
    A ``progress`` string labels the bar.
    """
    label = progress if isinstance(progress, str) else None
    bar = progress_bar(t_end, label) if progress else None
    try:
        march(bar)
        record.flush()
    except Failure as exc:
        failure = exc
        try:
            record.flush()
        except Failure as earlier:
            failure = earlier
        except Exception:  # noqa: BLE001  (the states not yet made are dropped)
            pass
        partial = record.solution("failed: " + failure.cause, success=False)
        raise SolverError(failure.cause, failure.t, partial, failure.kind) from failure.__cause__
    except KeyboardInterrupt as exc:  # Ctrl-C: what was computed goes with the interrupt
        try:
            record.flush()
        except Exception:  # noqa: BLE001  (the states not yet made are dropped)
            pass
        exc.partial = record.solution("interrupted", success=False)
        exc.add_note(f"solve interrupted at t = {record.reached:.6g}")
        raise
    finally:
        if bar is not None:
            bar.close()
    return record.solution("the integration reached t_end", success=True)

"""The contract every method of :func:`poromech.solve` implements.

A method turns a model and a problem into a discretised system and integrates it between
the output times, recording the fields of its states its own way (a
:class:`~poromech.solving.driver.Recorder`); the one driver (:func:`poromech.solving.driver.drive`
and :func:`~poromech.solving.driver.steps`) owns the step loop, stall detection, progress,
failures and interrupts for every method. A method then says what its solutions carry that
the results cannot know alone. :mod:`poromech.solver`
keeps the one table of methods by name (:data:`poromech.solver.METHODS`) and dispatches to
it; adding a method is adding an entry.

Methods
-------
``run(model, problem, t_end, t_eval, options, initial, progress) -> Solution``
    Integrate from rest (or from the State ``initial``) to ``t_end``, recording the fields
    at ``t_eval`` (None: every step). ``options`` is the
    :class:`~poromech.solving.options.SolveOptions` resolved by
    :func:`~poromech.solving.options.resolve` (the method's own settings, its defaults not
    yet filled in); ``t_end`` and ``t_eval`` are checked and in SI. On a failure a
    :class:`~poromech.SolverError` says why, when (located inside the step where it
    happened) and holds what was computed until then, as ``.partial``; Ctrl-C raises
    KeyboardInterrupt with ``.partial`` too. The Solution's ``method`` is the method's name.
``state(solution, row=-1) -> State``
    The state of one of its solutions at an output row, to start another run from
    (``Solution.final_state``).
``solid_volume(solution) -> ndarray``
    The solid volume per unit area at each output time by the method's quadrature (Eq. 41).
``owns(solution) -> bool``
    Whether a solution that names no method (a file written before solutions named theirs)
    is this method's.

Attributes
----------
``name``
    Its name in :data:`poromech.solving.options.METHODS`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

__all__ = ["Method"]


@runtime_checkable
class Method(Protocol):
    """A method of :func:`poromech.solve` (see the module docstring)."""

    name: str

    def run(self, model, problem, t_end, t_eval, options, initial, progress): ...

    def state(self, solution, row: int = -1): ...

    def solid_volume(self, solution): ...

    def owns(self, solution) -> bool: ...

"""A run as the figures see it: its arrays, its scales, its style, its output times.

:func:`_run` reads a :class:`~poromech.results.Solution`, computed by
:func:`poromech.solve` or read back from a file by :func:`poromech.read_netcdf`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from poromech.plot.labels import QUANTITIES, resolve_units, value_label
from poromech.plot.style import model_style
from poromech.problems import Consolidation
from poromech.results import Solution

#: The output times of the paper's profile figures, over T_pe (Figs. 4 and 9).
PAPER_TIMES = (0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0)


@dataclass(frozen=True)
class _Run:
    """A Solution seen by the figures: arrays, scales, style.

    Attributes
    ----------
    t : ndarray
        Output times [s].
    get : callable
        ``get(name)``: a field or series of the run as a float array, SI.
    scales : dict
        ``"L"``, ``"M"``, ``"flux"`` (k0 M/(mu L)) and ``"T_pe"``, SI.
    style : dict
        :func:`~poromech.plot.model_style` of the model.
    name : str
        The model's name.
    consolidation : bool
        A consolidation run (else fluid-driven).
    imposed : str
        What holds at the wall: ``"pressure_drop"`` or ``"flux"`` ("" when the
        problem is unknown: a file whose loads were functions of time).
    loads : dict
        The problem's ``load``, ``pressure_drop`` and ``flux`` (SI, a number,
        a callable or None).
    solution : Solution
        The Solution read.
    units : {"paper", "SI"}
        How the figures show it (:func:`~poromech.plot.labels.resolve_units`):
        over the scales, or in SI.
    """

    t: np.ndarray
    get: Callable[[str], np.ndarray]
    scales: dict
    style: dict
    name: str
    consolidation: bool
    imposed: str
    loads: dict
    solution: Solution
    units: str = "paper"

    def values(self, key: str) -> np.ndarray:
        """A field or series of the run, SI."""
        return self.get(key)

    def scale(self, name: str | None) -> float:
        """What a quantity is divided by to be shown (see :mod:`poromech.plot.labels`): its
        scale in the paper's groups, 1 in SI or for None."""
        return 1.0 if name is None or self.units == "SI" else self.scales[name]

    def shown(self, key: str) -> np.ndarray:
        """A field or series of the run as the figures show it (over its scale, or SI)."""
        return self.values(key) / self.scale(QUANTITIES[key].scale)

    @property
    def tau(self) -> np.ndarray:
        """Output times over T_pe."""
        return self.t / self.scales["T_pe"]

    @property
    def time(self) -> np.ndarray:
        """Output times as the figures show them: t/T_pe, or t [s]."""
        return self.t / self.scale("T_pe")

    def steady(self, quantity: str) -> float:
        """The run's steady value of a series [SI]: exact, or the last value if the problem
        is unknown or its loads vary in time."""
        problem = self.solution.problem
        if problem is None or not problem.is_constant:
            return float(self.values(quantity)[-1])
        from poromech.steady import steady_state

        state = steady_state(self.solution.model, self.solution.problem, points=2)
        return float(getattr(state, quantity))

    def describe(self) -> str:
        """The model and its loading, in the figures' units (for titles)."""

        def group(name, value):
            if isinstance(value, int | float | np.floating):
                shown = float(value) / self.scale(QUANTITIES[name].scale)
                return value_label(name, shown, self.units)
            return f"${QUANTITIES[name].symbol_in(self.units)} = f(t)$"

        load = self.loads.get("load")
        parts = []
        from poromech.problems.protocols import Protocol

        problem = self.solution.problem if self.solution is not None else None
        if problem is None:  # read from a file whose loads were functions of time
            return f"{self.name}: loads varying in time"
        if isinstance(problem, Protocol):
            n = len(problem.segments)
            return f"{self.name}: a protocol of {n} segments ({problem.drainage} drained)"
        if getattr(problem, "control", "load") == "displacement":
            return f"{self.name}: imposed displacement ({problem.drainage} drained)"
        if self.consolidation:
            parts.append(f"consolidation, {group('load', load)}")
        else:
            if self.imposed == "flux":
                parts.append(f"fluid-driven, {group('applied_flux', self.loads.get('flux'))}")
            else:
                drop = self.loads.get("pressure_drop")
                parts.append(f"fluid-driven, {group('applied_pressure_drop', drop)}")
            if load is not None and not (isinstance(load, int | float) and load == 0):
                parts.append(group("load", load))
        return f"{self.name}: " + ", ".join(parts)


def _run(data, name: str = "solution", units: str = "auto", palette: str = "paper") -> _Run:
    """Read a Solution, shown in ``units`` and drawn in ``palette``; TypeError for anything
    else."""
    if not isinstance(data, Solution):
        raise TypeError(
            f"{name} must be a Solution (of poromech.solve, or read back by "
            f"poromech.read_netcdf), got {type(data).__name__}"
        )
    run = _run_of_solution(data, resolve_units(units, data.model.material), palette)
    if run.t.size == 0:
        raise ValueError(f"{name} holds no output times")
    return run


def _run_of_solution(sol: Solution, units: str, palette: str) -> _Run:
    mat = sol.model.material
    keys = ("load", "pressure_drop", "flux")
    problem = sol.problem
    return _Run(
        t=np.asarray(sol.t, dtype=float),
        get=lambda key: np.asarray(getattr(sol, key), dtype=float),
        scales={"L": mat.L, "M": mat.M, "flux": mat.flux_scale, "T_pe": mat.T_pe},
        style=model_style(sol.model, palette),
        name=sol.model.name,
        consolidation=isinstance(problem, Consolidation),
        imposed="" if problem is None else problem.imposed,
        loads={key: getattr(problem, key, None) for key in keys},
        solution=sol,
        units=units,
    )


def _runs(solutions, name: str, units: str = "auto", palette: str = "paper") -> list[_Run]:
    """One or several runs, each read by :func:`_run`; ValueError for none.

    With ``units="auto"`` every run is shown in the same units: the paper's groups
    if each has the default material, SI otherwise.
    """
    if not isinstance(solutions, Sequence):
        solutions = [solutions]  # one run (or something that _Run rejects)
    if units == "auto" and solutions:
        systems = {
            resolve_units("auto", s.model.material) for s in solutions if isinstance(s, Solution)
        }
        units = "paper" if systems == {"paper"} else "SI"
    runs = [_run(s, f"{name}[{i}]", units, palette) for i, s in enumerate(solutions)]
    if not runs:
        raise ValueError(f"{name} must hold at least one solution, got an empty sequence")
    return runs


def default_times(solution) -> np.ndarray:
    """The output times :func:`~poromech.plot.profiles` draws by default [s].

    The paper's times t/T_pe = 0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1 that lie
    within the run, each replaced by the nearest output time, and the final
    output time when it is more than twice the last of them.

    Parameters
    ----------
    solution : Solution

    Returns
    -------
    ndarray
        Increasing output times of the solution [s].
    """
    run = _run(solution)
    return run.t[_default_indices(run)]


def _default_indices(run: _Run) -> np.ndarray:
    tau = run.tau
    wanted = [w for w in PAPER_TIMES if tau[0] <= w <= tau[-1] * (1 + 1e-9)]
    chosen = sorted({int(np.argmin(np.abs(tau - w))) for w in wanted})
    last = len(tau) - 1
    if not chosen or tau[last] > 2.0 * tau[chosen[-1]]:
        chosen.append(last)
    return np.array(sorted(set(chosen)), dtype=int)


def _indices(run: _Run, times) -> np.ndarray:
    """The output times to draw: :func:`default_times` for None, else the nearest to ``times``."""
    return _default_indices(run) if times is None else _nearest(run.t, times)


def _nearest(t: np.ndarray, times) -> np.ndarray:
    """Indices of the output times nearest to ``times``, increasing and unique."""
    times = np.atleast_1d(np.asarray(times, dtype=float))
    if times.ndim != 1 or times.size == 0 or not np.all(np.isfinite(times)):
        raise ValueError(f"times must be a non-empty 1-D array of finite times, got {times!r}")
    lo, hi = float(t[0]), float(t[-1])
    tol = 1e-9 * max(abs(hi), 1e-300)
    outside = times[(times < lo - tol) | (times > hi + tol)]
    if outside.size:
        raise ValueError(
            f"times must lie within the run's output times [{lo:g}, {hi:g}], "
            f"got {', '.join(f'{v:g}' for v in outside)}"
        )
    return np.unique([int(np.argmin(np.abs(t - v))) for v in times])

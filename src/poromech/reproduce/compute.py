"""The data of the paper's figures: steady states, sweeps and time integrations."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from poromech.linear import linear_solution
from poromech.models import MODELS, Model, model
from poromech.problems import Consolidation, FluidDriven
from poromech.reproduce.settings import (
    FIG4_TIMES,
    FIG9_TIMES,
    FULL,
    PHI0,
    PROFILE_LEVELS,
    RUN_LEVEL,
    T_END,
    THREE,
    Settings,
)
from poromech.solver import solve
from poromech.steady import steady_state


@dataclass
class Reproduction:
    """Everything the figures and the report are made from.

    Attributes
    ----------
    settings : Settings
    profiles : dict
        ``{"consolidation" | "fluid-driven": [SteadyState per model of THREE]}``
        at the levels of Figs. 2 and 7.
    steady_sweeps : dict
        ``{"consolidation" | "fluid-driven": xarray.Dataset}`` of
        :func:`poromech.sweep.sweep` (``delta``, ``flux`` by model and load).
    tau_sweeps : dict
        The same for the relaxation times (``tau``).
    runs : dict
        ``{"consolidation" | "fluid-driven": [Solution per model of THREE]}``.
    timings : dict
        Wall times of the parts [s].
    """

    settings: Settings
    profiles: dict = field(default_factory=dict)
    steady_sweeps: dict = field(default_factory=dict)
    tau_sweeps: dict = field(default_factory=dict)
    runs: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    @property
    def models(self) -> list[Model]:
        return [model(name, phi0=PHI0) for name in MODELS]

    def tau(self, kind: str, name: str, level: float) -> float:
        """tau/T_pe of a model at a load level (|sigma'*|/M or Delta p*/M) of the sweep."""
        ds = self.tau_sweeps[kind]
        values = np.abs(ds[coord(kind)].values)
        i = int(np.argmin(np.abs(values - level)))
        if abs(values[i] - level) > 1e-9:
            raise KeyError(f"{kind} sweep has no load {level}")
        return float(ds["tau"].sel(model=name).values[i])

    def levels(self, kind: str) -> list[float]:
        """The levels of Figs. 2/7 that the time-scale sweep holds."""
        have = set(np.round(np.abs(self.tau_sweeps[kind][coord(kind)].values), 9))
        return [v for v in PROFILE_LEVELS if round(v, 9) in have]


def coord(kind: str) -> str:
    """The load coordinate of a sweep: ``"load"`` (consolidation) or ``"pressure_drop"``."""
    return "load" if kind == "consolidation" else "pressure_drop"


def problem_of(kind: str, level: float):
    """The problem at a load level: sigma'*/M = -level, or Delta p*/M = level."""
    if kind == "consolidation":
        return Consolidation(load=-level)
    return FluidDriven(pressure_drop=level)


def compute(
    settings: Settings = FULL,
    *,
    workers: int | None = None,
    progress: bool = True,
    echo: Callable[[str], None] | None = None,
) -> Reproduction:
    """Compute what Figs. 2-11 show.

    Parameters
    ----------
    settings : Settings
        :data:`FULL` or :data:`FAST`, or your own.
    workers : int, optional
        Worker processes of the sweeps (default: the usable cores).
    progress : bool
        Show the sweeps' progress bars (stderr).
    echo : callable, optional
        Called with a line of text as each part starts.

    Returns
    -------
    Reproduction
    """
    from poromech.sweep import sweep

    say = echo or (lambda _line: None)
    rep = Reproduction(settings)
    names = list(MODELS)

    t0 = time.perf_counter()
    for kind in ("consolidation", "fluid-driven"):
        levels = np.array(PROFILE_LEVELS)
        problem = problem_of(kind, levels)
        rep.profiles[kind] = [
            steady_state(model(n, phi0=PHI0), problem, points=settings.points) for n in THREE
        ]
    rep.timings["steady profiles (Figs. 2, 7)"] = time.perf_counter() - t0

    sweeps = (
        ("steady", "consolidation", "Fig. 3", {"load": list(settings.consolidation_loads)}),
        ("steady", "fluid-driven", "Fig. 8", {"pressure_drop": list(settings.pressure_drops)}),
        ("relaxation", "consolidation", "Fig. 6", {"load": [-v for v in settings.tau_loads]}),
        ("relaxation", "fluid-driven", "Fig. 11", {"pressure_drop": list(settings.tau_loads)}),
    )
    for task, kind, fig, loads in sweeps:
        n = len(next(iter(loads.values())))
        say(f"{fig}: {task} sweep, {kind}, {len(names)} models x {n} loads")
        t0 = time.perf_counter()
        ds = sweep(
            task,
            model=names,
            problem=kind,
            phi0=PHI0,
            workers=workers,
            progress=progress,
            **loads,
        )
        target = rep.steady_sweeps if task == "steady" else rep.tau_sweeps
        target[kind] = ds
        rep.timings[f"{fig} sweep ({len(names)} x {n} points)"] = time.perf_counter() - t0

    say("Figs. 4, 5, 9, 10: time integrations of three models under both loadings")
    t0 = time.perf_counter()
    for kind in ("consolidation", "fluid-driven"):
        problem = problem_of(kind, RUN_LEVEL)
        t_end = T_END[kind]
        t_eval = np.unique(
            np.concatenate(
                [
                    [0.0],
                    np.geomspace(1e-4, t_end, settings.log_times),
                    np.linspace(0.0, t_end, settings.linear_times),
                    FIG4_TIMES if kind == "consolidation" else FIG9_TIMES,
                ]
            )
        )
        rep.runs[kind] = [
            solve(model(n, phi0=PHI0), problem, t_end, t_eval, cells=settings.cells) for n in THREE
        ]
    rep.timings["time integrations (Figs. 4, 5, 9, 10)"] = time.perf_counter() - t0
    return rep


def steady_at(kind: str, name: str, level: float):
    """The exact steady state of one of the paper's models at a load level of the figures."""
    return steady_state(model(name, phi0=PHI0), problem_of(kind, level), points=2)


def linear_series(run):
    """The linear model's analytic series (Eqs. 55, 67) at a linear run's output times t > 0.

    The one place the reproduction calls :func:`poromech.linear_solution`.
    """
    return linear_solution(run.model, run.problem, run.t[1:], [0.0, run.model.material.L])

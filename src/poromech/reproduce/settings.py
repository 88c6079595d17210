"""What the reproduction computes: the paper's material, loads and times, and the resolution."""

from __future__ import annotations

from dataclasses import dataclass

#: The paper's relaxed porosity (all figures).
PHI0 = 0.5
#: The three models of the paper's profile and history figures.
THREE = ("linear", "nonlinear-k0", "nonlinear-kKC")
#: Load levels of Figs. 2 and 7 (sigma'*/M and Delta p*/M).
PROFILE_LEVELS = (0.1, 0.2, 0.3, 0.4, 0.5)
#: The load of Figs. 4, 5 (sigma'*/M = -0.5) and 9, 10 (Delta p*/M = 0.5).
RUN_LEVEL = 0.5
#: Output times of the profiles, t/T_pe (Fig. 4 and Fig. 9 captions).
FIG4_TIMES = (0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 1.0)
FIG9_TIMES = (0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3)
#: Length of the runs, t/T_pe: long enough for the late exponential of Figs. 5 and 10.
T_END = {"consolidation": 2.0, "fluid-driven": 1.0}


@dataclass(frozen=True)
class Settings:
    """Resolution of a reproduction.

    Attributes
    ----------
    consolidation_loads, pressure_drops : tuple of float
        The sweeps of Figs. 3 (sigma'*/M) and 8 (Delta p*/M).
    tau_loads : tuple of float
        The loads of the time-scale sweeps of Figs. 6 (|sigma'*|/M) and 11 (Delta p*/M).
    cells : int
        Cells of the time integrations.
    log_times, linear_times : int
        Output times of each run: log-spaced from 1e-4 T_pe, and equally spaced.
    points : int
        Points of each steady profile.
    fit_window : (float, float)
        Relative deviations |delta - delta*|/delta* over which the runs' late
        exponential is fitted.
    dpi : int
        Resolution of the PNG files.
    fast : bool
        The coarse version (for tests).
    """

    consolidation_loads: tuple[float, ...]
    pressure_drops: tuple[float, ...]
    tau_loads: tuple[float, ...]
    cells: int = 400
    log_times: int = 150
    linear_times: int = 201
    points: int = 201
    fit_window: tuple[float, float] = (1e-4, 1e-2)
    dpi: int = 130
    fast: bool = False


def _levels(start: float, stop: float, step: float, skip_zero: bool = False) -> tuple[float, ...]:
    n = int(round((stop - start) / step)) + 1
    values = [round(start + k * step, 10) for k in range(n)]
    return tuple(v for v in values if not (skip_zero and v == 0.0))


#: The full reproduction: 60, 45 and 40 loads per model.
FULL = Settings(
    consolidation_loads=_levels(-0.9, 0.3, 0.02, skip_zero=True),
    pressure_drops=_levels(0.02, 0.9, 0.02),
    tau_loads=_levels(0.02, 0.8, 0.02),
)
#: The coarse version: few loads, small grids.
FAST = Settings(
    consolidation_loads=_levels(-0.9, 0.3, 0.1, skip_zero=True),
    pressure_drops=_levels(0.1, 0.9, 0.1),
    tau_loads=(0.1, 0.3, 0.5),
    cells=60,
    log_times=50,
    linear_times=41,
    points=41,
    fit_window=(1e-3, 3e-2),
    dpi=70,
    fast=True,
)

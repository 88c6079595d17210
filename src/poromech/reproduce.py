r"""Reproduce the paper: Figs. 1-11, the headline numbers and a report.

:func:`reproduce` computes everything the paper's figures show for its
material (phi0 = 0.5, the paper's dimensionless groups), draws the figures
through :mod:`poromech.plot` (PNG and PDF, named after what they show), and
writes ``report.md``, ``report.html`` (standalone, figures embedded) and
``numbers.json`` (every number of the report's tables, machine-readable).

What is computed
----------------
* Figs. 2 and 7: exact steady states (:func:`~poromech.steady.steady_state`)
  at the paper's load levels.
* Figs. 3 and 8: steady sweeps, and Figs. 6 and 11: relaxation-time sweeps
  (:func:`~poromech.analysis.relaxation_time`, eigenvalue method), all five
  models, through :func:`poromech.sweep.sweep` on the local cores.
* Figs. 4, 5, 9 and 10: time integrations (:func:`~poromech.solver.solve`) of
  the linear, nonlinear-k0 and nonlinear-kKC models after a step load.

Each table row compares one of the paper's statements with the computation:
the paper's value, the interval that its stated precision allows (a number
given to three decimals allows half a unit of the third decimal, "about 4
times" allows 3.5 to 4.5, "less than half" allows anything below 0.5), ours,
and whether ours lies in that interval.

This module does not import matplotlib at import time; the figures are drawn
by :mod:`poromech.plot`, which imports it when called.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import platform
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from poromech.linear import linear_solution
from poromech.material import Material
from poromech.models import MODELS, Model, model
from poromech.problems import Consolidation, FluidDriven
from poromech.solver import solve
from poromech.steady import steady_state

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
#: Relative tolerance of the linear model's tau against the paper's exact 1/pi^2.
TAU_LINEAR_RTOL = 1e-3
#: "Of size delta*/L": the ratio (relative error)/(delta*/L) within a factor sqrt(10).
SAME_ORDER = math.sqrt(10.0)

#: The figures: number, file stem, title.
FIGURES = (
    (1, "fig01_schematic", "The problem: a confined sample against a permeable wall"),
    (2, "fig02_consolidation_steady_profiles", "Consolidation: steady profiles"),
    (3, "fig03_consolidation_steady_deflection", "Consolidation: steady deflection"),
    (4, "fig04_consolidation_dynamics", "Consolidation: dynamics"),
    (5, "fig05_consolidation_relaxation", "Consolidation: relaxation of the deflection"),
    (6, "fig06_consolidation_timescale", "Consolidation: relaxation time scale"),
    (7, "fig07_fluid_driven_steady_profiles", "Fluid-driven deformation: steady profiles"),
    (8, "fig08_fluid_driven_steady_deflection_flux", "Fluid-driven: steady deflection and flux"),
    (9, "fig09_fluid_driven_dynamics", "Fluid-driven deformation: dynamics"),
    (10, "fig10_fluid_driven_relaxation", "Fluid-driven: relaxation toward steady state"),
    (11, "fig11_fluid_driven_timescale", "Fluid-driven: relaxation time scale"),
)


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


def _grid(start: float, stop: float, step: float, skip_zero: bool = False) -> tuple[float, ...]:
    n = int(round((stop - start) / step)) + 1
    values = [round(start + k * step, 10) for k in range(n)]
    return tuple(v for v in values if not (skip_zero and v == 0.0))


#: The full reproduction: 60, 45 and 40 loads per model.
FULL = Settings(
    consolidation_loads=_grid(-0.9, 0.3, 0.02, skip_zero=True),
    pressure_drops=_grid(0.02, 0.9, 0.02),
    tau_loads=_grid(0.02, 0.8, 0.02),
)
#: The coarse version: few loads, small grids.
FAST = Settings(
    consolidation_loads=_grid(-0.9, 0.3, 0.1, skip_zero=True),
    pressure_drops=_grid(0.1, 0.9, 0.1),
    tau_loads=(0.1, 0.3, 0.5),
    cells=60,
    log_times=50,
    linear_times=41,
    points=41,
    fit_window=(1e-3, 3e-2),
    dpi=70,
    fast=True,
)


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
        coord = "load" if kind == "consolidation" else "pressure_drop"
        values = np.abs(ds[coord].values)
        i = int(np.argmin(np.abs(values - level)))
        if abs(values[i] - level) > 1e-9:
            raise KeyError(f"{kind} sweep has no load {level}")
        return float(ds["tau"].sel(model=name).values[i])

    def levels(self, kind: str) -> list[float]:
        """The levels of Figs. 2/7 that the time-scale sweep holds."""
        have = set(np.round(np.abs(self.tau_sweeps[kind][_coord(kind)].values), 9))
        return [v for v in PROFILE_LEVELS if round(v, 9) in have]


def _coord(kind: str) -> str:
    return "load" if kind == "consolidation" else "pressure_drop"


def _problem(kind: str, level: float):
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
        problem = _problem(kind, levels)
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
        problem = _problem(kind, RUN_LEVEL)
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


# --- numbers -----------------------------------------------------------------------------------


def _row(
    group: str,
    figure: int,
    quantity: str,
    paper: str,
    ours: float,
    lo: float | None,
    hi: float | None,
    precision: str,
    paper_value: float | None = None,
    ours_text: str | None = None,
    note: str = "",
) -> dict:
    ok = bool(np.isfinite(ours)) and (lo is None or ours >= lo) and (hi is None or ours <= hi)
    return {
        "group": group,
        "figure": figure,
        "quantity": quantity,
        "paper": paper,
        "paper_value": paper_value,
        "lo": lo,
        "hi": hi,
        "precision": precision,
        "ours": float(ours),
        "ours_text": ours_text if ours_text is not None else f"{ours:.4g}",
        "agrees": ok,
        "note": note,
    }


def _half_unit(text: str) -> float:
    """Half a unit of the last decimal a number is written with."""
    decimals = len(text.split(".", 1)[1]) if "." in text else 0
    return 0.5 * 10.0**-decimals


def _steady(kind: str, name: str, level: float):
    return steady_state(model(name, phi0=PHI0), _problem(kind, level), points=2)


def diffusivity(m: Model, phi) -> np.ndarray:
    r"""Poroelastic diffusivity D(phi) = (1 - phi) k(phi) dsigma'/dphi / mu [m^2/s] (Eq. 31a).

    Eq. 31a with Darcy's law and dp/dx = dsigma'/dx is a nonlinear diffusion
    equation for the porosity with this diffusivity; for the linear model
    D = k0 M / mu, so that T_pe = L^2/D.
    """
    phi = np.asarray(phi, dtype=float)
    return (1.0 - phi) * m.k(phi) * m.dstress(phi) / m.material.mu


def consolidation_tau_closed_form(m: Model, level: float) -> float:
    r"""tau/T_pe of consolidation from the uniform steady state: (L - delta*)^2 / (pi^2 D(phi*)).

    Linearised about its uniform steady state phi*, Eq. 31a is linear
    diffusion with diffusivity D(phi*) on the deformed length L - delta*, with
    the porosity fixed at both ends; its slowest mode decays at pi^2 D/(L - delta*)^2.
    For the linear model (fixed domain, D = k0 M/mu) this is T_pe/pi^2.
    """
    s = _steady("consolidation", m.name, level)
    mat = m.material
    length = mat.L if not m.exact else mat.L - float(s.delta)
    phi = float(np.ravel(s.fields.phi)[0])
    D = mat.k0 * mat.M / mat.mu if not m.exact else float(diffusivity(m, phi))
    return length**2 / (math.pi**2 * D) / mat.T_pe


def _fit_tau(run, d_star: float, window: tuple[float, float]) -> float:
    """tau/T_pe from a least-squares fit of ln|delta - delta*| over the window."""
    dev = np.abs(np.asarray(run.delta) - d_star) / abs(d_star)
    lo, hi = window
    use = (dev > lo) & (dev < hi)
    if use.sum() < 4:
        return float("nan")
    slope = np.polyfit(np.asarray(run.t)[use], np.log(dev[use]), 1)[0]
    return float(-1.0 / slope) / run.model.material.T_pe


def numbers(rep: Reproduction) -> dict:
    """The report's tables: every comparison with the paper, and the data behind the trends.

    Returns
    -------
    dict
        ``rows`` (a list of dicts: group, figure, quantity, paper, paper_value,
        lo, hi, precision, ours, ours_text, agrees, note), ``trends`` (the
        Fig. 11 contradiction), ``sweeps`` (the time scales by model and load),
        ``settings`` and ``timings``.
    """
    rows = []
    # delta* at Delta p*/M = 0.5 (Fig. 10 caption, c.f. Fig. 8)
    for name, text in zip(THREE, ("0.25", "0.181", "0.127"), strict=True):
        value = float(text)
        half = _half_unit(text)
        ours = float(_steady("fluid-driven", name, RUN_LEVEL).delta)
        rows.append(
            _row(
                "headline",
                10,
                f"delta*/L at Delta p*/M = 0.5, {name}",
                text,
                ours,
                value - half,
                value + half,
                f"{len(text.split('.')[1])} decimals: +/- {half:g}",
                value,
                f"{ours:.4f}",
            )
        )
    # relaxation-rate ratios to the linear model (Figs. 5 and 10 captions)
    ratio_claims = (
        ("consolidation", "nonlinear-k0", 5, "about 4 times faster", 3.5, 4.5, "nearest integer"),
        ("consolidation", "nonlinear-kKC", 5, "less than half the rate", 0.0, 0.5, "bound"),
        ("fluid-driven", "nonlinear-k0", 10, "more than twice the rate", 2.0, None, "bound"),
        ("fluid-driven", "nonlinear-kKC", 10, "about 80% of the rate", 0.75, 0.85, "nearest 10%"),
    )
    for kind, name, fig, text, lo, hi, precision in ratio_claims:
        ratio = rep.tau(kind, "linear", RUN_LEVEL) / rep.tau(kind, name, RUN_LEVEL)
        load = "sigma'*/M = -0.5" if kind == "consolidation" else "Delta p*/M = 0.5"
        rows.append(
            _row(
                "headline",
                fig,
                f"relaxation rate / linear's, {kind}, {load}, {name}",
                text,
                ratio,
                lo,
                hi,
                precision,
                ours_text=f"{ratio:.3f}",
            )
        )
    # the linear model's relative error in delta*
    d_lin = float(_steady("fluid-driven", "linear", RUN_LEVEL).delta)
    for name, text in (("nonlinear-k0", "0.181"), ("nonlinear-kKC", "0.127")):
        paper = float(text)
        half = _half_unit(text)
        d = float(_steady("fluid-driven", name, RUN_LEVEL).delta)
        err = (d_lin - d) / d
        rows.append(
            _row(
                "headline",
                8,
                f"relative error of the linear delta*, Delta p*/M = 0.5, vs {name}",
                f"0.25/{text} - 1 = {0.25 / paper - 1:.3f}",
                err,
                0.25 / (paper + half) - 1.0,
                0.25 / (paper - half) - 1.0,
                f"from the paper's delta* (+/- {half:g})",
                0.25 / paper - 1.0,
                f"{err:.3f}",
            )
        )
    d_nl = float(_steady("consolidation", "nonlinear-k0", RUN_LEVEL).delta)
    for name in ("linear", "intermediate-k0"):
        d = float(_steady("consolidation", name, RUN_LEVEL).delta)
        err = (d - d_nl) / d_nl
        scaled = err / d_nl
        rows.append(
            _row(
                "headline",
                3,
                f"relative error of the {name} delta* vs nonlinear, sigma'*/M = -0.5, "
                "over delta*/L",
                "of size delta*/L (ratio ~ 1)",
                scaled,
                1.0 / SAME_ORDER,
                SAME_ORDER,
                "same order: within a factor sqrt(10)",
                1.0,
                f"{scaled:.2f} (error {err:.3f}, delta*/L {d_nl:.3f})",
            )
        )
    # tau at each figure's load levels (Figs. 6 and 11; levels of Figs. 2, 4, 5, 7, 9, 10)
    pi2 = 1.0 / math.pi**2
    for kind, fig in (("consolidation", 6), ("fluid-driven", 11)):
        symbol = "|sigma'*|/M" if kind == "consolidation" else "Delta p*/M"
        for level in rep.levels(kind):
            t_lin = rep.tau(kind, "linear", level)
            for name in MODELS:
                tau = rep.tau(kind, name, level)
                where = f"tau/T_pe, {kind}, {symbol} = {level:g}, {name}"
                if name == "linear":
                    rows.append(
                        _row(
                            "timescales",
                            fig,
                            where,
                            "1/pi^2 = 0.10132",
                            tau,
                            pi2 * (1 - TAU_LINEAR_RTOL),
                            pi2 * (1 + TAU_LINEAR_RTOL),
                            f"exact; numerical tolerance {TAU_LINEAR_RTOL:g} relative",
                            pi2,
                            f"{tau:.5f}",
                        )
                    )
                elif name.endswith("k0"):
                    rows.append(
                        _row(
                            "timescales",
                            fig,
                            where,
                            "< tau_linear (relaxes faster)",
                            tau,
                            0.0,
                            t_lin,
                            "bound",
                            ours_text=f"{tau:.5f} ({tau / t_lin:.3f} tau_linear)",
                        )
                    )
                else:
                    rows.append(
                        _row(
                            "timescales",
                            fig,
                            where,
                            "> tau_linear (relaxes more slowly)",
                            tau,
                            t_lin,
                            None,
                            "bound",
                            ours_text=f"{tau:.5f} ({tau / t_lin:.3f} tau_linear)",
                        )
                    )
    rows.extend(_claims(rep))
    rows.extend(_checks(rep))
    trends = _fig11_trends(rep)
    return {
        "paper": 'MacMinn, Dufresne & Wettlaufer, "Large deformations of a soft porous material"',
        "phi0": PHI0,
        "settings": asdict(rep.settings),
        "rows": rows,
        "trends": trends,
        "sweeps": {
            kind: {
                "loads": [float(abs(v)) for v in rep.tau_sweeps[kind][_coord(kind)].values],
                "tau": {
                    n: [float(v) for v in rep.tau_sweeps[kind]["tau"].sel(model=n).values]
                    for n in MODELS
                },
            }
            for kind in rep.tau_sweeps
        },
        "timings": dict(rep.timings),
    }


def _fraction(mask) -> float:
    mask = np.asarray(mask, dtype=bool)
    return float(mask.mean()) if mask.size else float("nan")


def _claims(rep: Reproduction) -> list[dict]:
    """The figures' qualitative statements, each checked over the computed loads."""
    rows = []
    c_k0, c_kc = rep.profiles["consolidation"][1], rep.profiles["consolidation"][2]
    diff = max(
        float(np.max(np.abs(getattr(c_k0.fields, f) - getattr(c_kc.fields, f))))
        for f in ("phi", "u_s", "sigma_xx", "p")
    )
    rows.append(
        _row(
            "claims",
            2,
            "largest difference between the nonlinear-k0 and nonlinear-kKC steady profiles",
            "identical (flow plays no role)",
            diff,
            0.0,
            1e-12,
            "round-off",
            0.0,
            f"{diff:.1e}",
        )
    )
    ds = rep.steady_sweeps["consolidation"]
    load = ds["load"].values
    d = {n: ds["delta"].sel(model=n).values for n in MODELS}
    comp = load < 0
    stiffer = (d["nonlinear-k0"] < d["intermediate-k0"]) & (d["intermediate-k0"] < d["linear"])
    rows.append(
        _row(
            "claims",
            3,
            "fraction of compressive loads with delta*_nonlinear < delta*_intermediate < "
            "delta*_linear",
            "always (nonlinear stiffest)",
            _fraction(stiffer[comp]),
            1.0,
            1.0,
            "all loads",
            1.0,
        )
    )
    tens = (load > 0) & np.isfinite(d["nonlinear-k0"])
    rows.append(
        _row(
            "claims",
            3,
            "fraction of tensile loads with |delta*_nonlinear| > |delta*_linear|",
            "nonlinear deforms more in tension",
            _fraction(np.abs(d["nonlinear-k0"][tens]) > np.abs(d["linear"][tens])),
            1.0,
            1.0,
            "all loads",
            1.0,
        )
    )
    fd = {n: s for n, s in zip(THREE, rep.profiles["fluid-driven"], strict=True)}
    order = (fd["nonlinear-kKC"].delta < fd["nonlinear-k0"].delta) & (
        fd["nonlinear-k0"].delta < fd["linear"].delta
    )
    rows.append(
        _row(
            "claims",
            7,
            "fraction of the levels 0.1-0.5 with delta*_kKC < delta*_k0 < delta*_linear",
            "in all cases",
            _fraction(order),
            1.0,
            1.0,
            "all levels",
            1.0,
        )
    )
    ds = rep.steady_sweeps["fluid-driven"]
    q = {n: ds["flux"].sel(model=n).values for n in MODELS}
    for name, higher in (
        ("nonlinear-k0", True),
        ("intermediate-k0", True),
        ("nonlinear-kKC", False),
        ("intermediate-kKC", False),
    ):
        ok = q[name] > q["linear"] if higher else q[name] < q["linear"]
        rows.append(
            _row(
                "claims",
                8,
                f"fraction of pressure drops with q*_{name} {'>' if higher else '<'} q*_linear",
                "higher flux than linear" if higher else "much lower flux than linear",
                _fraction(ok[np.isfinite(q[name])]),
                1.0,
                1.0,
                "all loads",
                1.0,
            )
        )
    sw = rep.tau_sweeps["consolidation"]
    for name, sign in (
        ("nonlinear-k0", -1),
        ("intermediate-k0", -1),
        ("nonlinear-kKC", 1),
        ("intermediate-kKC", 1),
    ):
        tau = sw["tau"].sel(model=name).values
        steps = np.diff(tau)
        rows.append(
            _row(
                "claims",
                6,
                f"fraction of steps in |sigma'*| where tau_{name} "
                f"{'decreases' if sign < 0 else 'increases'}",
                "decreases with |sigma'*|" if sign < 0 else "increases strongly with |sigma'*|",
                _fraction(sign * steps > 0),
                1.0,
                1.0,
                "all steps",
                1.0,
            )
        )
    return rows


def _checks(rep: Reproduction) -> list[dict]:
    """Consistency checks of the computation (not statements of the paper)."""
    rows = []
    tol = 0.15 if rep.settings.fast else 0.05
    for kind, fig in (("consolidation", 5), ("fluid-driven", 10)):
        for run in rep.runs[kind]:
            d_star = float(steady_state(run.model, run.problem, points=2).delta)
            fitted = _fit_tau(run, d_star, rep.settings.fit_window)
            tau = rep.tau(kind, run.model.name, RUN_LEVEL)
            rows.append(
                _row(
                    "checks",
                    fig,
                    f"tau fitted to the run's late delta(t) / eigenvalue tau, {kind}, "
                    f"{run.model.name}",
                    "relaxes exponentially",
                    fitted / tau,
                    1.0 - tol,
                    1.0 + tol,
                    f"fit over |delta - delta*|/delta* in {rep.settings.fit_window}",
                    1.0,
                    f"{fitted / tau:.4f}",
                )
            )
        lin = rep.runs[kind][0]
        series = linear_solution(lin.problem, PHI0, lin.t[1:], np.array([0.0, 1.0]))
        err = float(np.max(np.abs(np.asarray(series.delta) - np.asarray(lin.delta[1:]))))
        rows.append(
            _row(
                "checks",
                fig,
                f"largest |delta_run - delta_series| of the linear model, {kind}",
                "analytic series (Eqs. 55, 67)",
                err,
                0.0,
                1e-3,
                "plotting precision 1e-3 L",
                0.0,
                f"{err:.1e}",
            )
        )
    for name in MODELS:
        m = model(name, phi0=PHI0)
        closed = consolidation_tau_closed_form(m, RUN_LEVEL)
        tau = rep.tau("consolidation", name, RUN_LEVEL)
        rows.append(
            _row(
                "checks",
                6,
                f"eigenvalue tau / (L - delta*)^2/(pi^2 D(phi*)), sigma'*/M = -0.5, {name}",
                "uniform steady state: linear diffusion",
                tau / closed,
                1.0 - 1e-3,
                1.0 + 1e-3,
                "1e-3 relative",
                1.0,
                f"{tau / closed:.5f}",
            )
        )
    return rows


def _fig11_trends(rep: Reproduction) -> dict:
    """What tau does with Delta p in each model, against Fig. 11's two statements."""
    sw = rep.tau_sweeps["fluid-driven"]
    dp = sw["pressure_drop"].values
    out = {}
    for name in MODELS:
        tau = sw["tau"].sel(model=name).values
        ok = np.isfinite(tau)
        steps = np.diff(tau[ok])
        up, down = _fraction(steps > 0), _fraction(steps < 0)
        if name == "linear":
            trend = "constant"
        elif up == 1.0:
            trend = "increases"
        elif down == 1.0:
            trend = "decreases"
        else:
            trend = "not monotonic"
        first = second = None
        if name.endswith("k0"):
            first, second = "decreases", "increases"
        elif name.endswith("kKC"):
            first, second = "increases", "decreases"
        m = model(name, phi0=PHI0)
        wall = []
        for level in (float(dp[ok][0]), float(dp[ok][-1])):
            s = _steady("fluid-driven", name, level)
            phi_wall = float(np.ravel(s.fields.phi)[-1])
            D = float(diffusivity(m, phi_wall)) if m.exact else 1.0
            wall.append(
                {
                    "pressure_drop": level,
                    "phi_wall": phi_wall,
                    "D_wall": D / (m.material.k0 * m.material.M / m.material.mu),
                    "length": 1.0 - float(s.delta) if m.exact else 1.0,
                }
            )
        peak = int(np.argmax(tau[ok])) if trend == "not monotonic" else None
        out[name] = {
            "trend": trend,
            "peak_pressure_drop": None if peak is None else float(dp[ok][peak]),
            "peak_tau": None if peak is None else float(tau[ok][peak]),
            "tau_first": float(tau[ok][0]),
            "tau_last": float(tau[ok][-1]),
            "pressure_drop_first": float(dp[ok][0]),
            "pressure_drop_last": float(dp[ok][-1]),
            "first_sentence": first,
            "second_sentence": second,
            "wall": wall,
        }
    return out


# --- figures -----------------------------------------------------------------------------------


def _figure_data(rep: Reproduction, number: int) -> dict:
    """What one figure is drawn from (sent to the process that draws it)."""
    if number == 1:
        return {}
    if number in (2, 7):
        return {"states": rep.profiles["consolidation" if number == 2 else "fluid-driven"]}
    if number in (3, 8):
        ds = rep.steady_sweeps["consolidation" if number == 3 else "fluid-driven"]
        coord = "load" if number == 3 else "pressure_drop"
        return {
            "x": ds[coord].values,
            **{var: {n: ds[var].sel(model=n).values for n in MODELS} for var in ("delta", "flux")},
        }
    if number in (4, 9):
        kind = "consolidation" if number == 4 else "fluid-driven"
        return {"runs": rep.runs[kind], "times": FIG4_TIMES if number == 4 else FIG9_TIMES}
    if number in (5, 10):
        kind = "consolidation" if number == 5 else "fluid-driven"
        taus = [rep.tau(kind, n, RUN_LEVEL) for n in THREE]
        return {"runs": rep.runs[kind], "taus": taus}
    kind = "consolidation" if number == 6 else "fluid-driven"
    ds = rep.tau_sweeps[kind]
    return {
        "kind": kind,
        "x": np.abs(ds[_coord(kind)].values),
        "tau": {n: ds["tau"].sel(model=n).values for n in MODELS},
    }


def figure(number: int, data: dict):
    """Draw Fig. ``number`` from :func:`_figure_data`; returns the matplotlib Figure."""
    from poromech import plot

    models = [model(n, phi0=PHI0) for n in MODELS]
    if number == 1:
        return plot.schematic()
    if number in (2, 7):
        return plot.steady_profiles(data["states"])
    if number == 3:  # the paper's three curves; the kKC variants have the same steady states
        keep = [m for m in models if m.name in ("linear", "nonlinear-k0", "intermediate-k0")]
        return plot.sweep_curves(
            keep,
            data["x"],
            [data["delta"][m.name] for m in keep],
            xlabel=r"$\sigma'^\star/\mathcal{M}$",
            ylabel=r"$\delta^\star/L$",
            ratio_label=r"$\delta^\star/\delta^\star_\mathrm{linear}$",
        )
    if number in (4, 9):
        return plot.profiles(data["runs"], times=data["times"])
    if number in (5, 10):
        left = "linear" if number == 5 else "relative"
        return plot.relaxation_history(
            data["runs"], panels=(left, "relative-log"), taus=data["taus"]
        )
    if number in (6, 11):
        return plot.sweep_curves(
            models,
            data["x"],
            [data["tau"][m.name] for m in models],
            xlabel=plot.LOAD_LABELS[data["kind"]],
            ylabel=r"$\tau/T_\mathrm{pe}$",
            ratio_label=r"$\tau/\tau_\mathrm{linear}$",
        )
    if number == 8:
        return plot.sweep_curves(
            models,
            data["x"],
            [[data[var][m.name] for m in models] for var in ("delta", "flux")],
            xlabel=r"$\Delta p^\star/\mathcal{M}$",
            ylabel=[r"$\delta^\star/L$", r"$q^\star\mu L/(k_0\mathcal{M})$"],
            ratio_label=[
                r"$\delta^\star/\delta^\star_\mathrm{linear}$",
                r"$q^\star/q^\star_\mathrm{linear}$",
            ],
        )
    raise ValueError(f"number must be one of the paper's figures 1-11, got {number!r}")


def _render(number: int, data: dict, stem: str, dpi: int) -> list[str]:
    from poromech import plot

    return [str(p) for p in plot.save(figure(number, data), stem, dpi=dpi)]


#: Figures in decreasing cost of drawing (the profile grids first), for the process pool.
_DRAW_ORDER = (2, 4, 7, 9, 1, 8, 3, 5, 10, 6, 11)


def draw_figures(
    rep: Reproduction,
    out: Path,
    echo: Callable[[str], None] | None = None,
    workers: int | None = None,
) -> dict:
    """Draw Figs. 1-11 into ``out`` as PNG and PDF, on ``workers`` processes.

    Returns
    -------
    dict
        {figure number: [PNG path, PDF path]}.
    """
    import concurrent.futures
    import multiprocessing

    say = echo or (lambda _line: None)
    stems = {n: str(out / s) for n, s, _ in FIGURES}
    dpi = rep.settings.dpi
    workers = workers or len(os.sched_getaffinity(0))
    t0 = time.perf_counter()
    files = {}
    if workers <= 1:
        for n in _DRAW_ORDER:
            files[n] = _render(n, _figure_data(rep, n), stems[n], dpi)
    else:
        method = (
            "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
        )
        context = multiprocessing.get_context(method)
        with concurrent.futures.ProcessPoolExecutor(workers, mp_context=context) as pool:
            futures = {
                n: pool.submit(_render, n, _figure_data(rep, n), stems[n], dpi) for n in _DRAW_ORDER
            }
            files = {n: futures[n].result() for n in _DRAW_ORDER}
    files = dict(sorted(files.items()))
    rep.timings["figures (PNG and PDF)"] = time.perf_counter() - t0
    say(f"wrote {sum(len(v) for v in files.values())} figure files to {out}")
    return files


# --- the report --------------------------------------------------------------------------------


def _captions(rep: Reproduction, nums: dict) -> dict[int, str]:
    """A short caption per figure: what it shows and what the computation found."""
    rows = nums["rows"]

    def ours(quantity_start: str) -> str:
        for r in rows:
            if r["quantity"].startswith(quantity_start):
                return r["ours_text"]
        return "?"

    d = {n: float(_steady("fluid-driven", n, RUN_LEVEL).delta) for n in THREE}
    c = {n: float(_steady("consolidation", n, RUN_LEVEL).delta) for n in THREE}
    tl = {k: {n: rep.tau(k, n, RUN_LEVEL) for n in THREE} for k in rep.tau_sweeps}
    return {
        1: "The sample (grey, grains as dots) is laterally confined, attached to a rigid "
        "permeable wall at x = L (thick dashed black) and free at x = delta(t) (dashed "
        "orange). (a) Relaxed; (b) consolidation under an applied effective stress "
        "sigma'* < 0 (grey arrows), the fluid escaping at both edges (wiggly blue arrows); "
        "(c) fluid-driven deformation under a pressure drop Delta p* > 0, a net flow from "
        "left to right (straight blue arrows).",
        2: "Steady porosity, displacement, effective stress and pressure against the "
        "Lagrangian X in consolidation at sigma'*/M = -0.1 to -0.5 (light to dark), for the "
        "linear (blue), nonlinear-k0 (red) and nonlinear-kKC (green) models. The porosity, "
        "stress and pressure are uniform and the displacement linear; the two nonlinear "
        f"columns are identical (largest difference {ours('largest difference between')}).",
        3: "Steady deflection delta*/L against sigma'*/M (left) and its ratio to the linear "
        "model's (right, logarithmic): linear (blue), nonlinear (solid red), intermediate "
        "(dashed red); the kKC variants have the same steady states. In compression the "
        "nonlinear model is the stiffest; at sigma'*/M = -0.5, delta*/L = "
        f"{c['linear']:.3f} (linear), {c['nonlinear-k0']:.3f} (nonlinear).",
        4: "Consolidation at sigma'*/M = -0.5: porosity, displacement, effective stress and "
        "pressure against X at t/T_pe = 0, 0.001, 0.003, 0.01, 0.03, 0.1, 1 (light to "
        "dark); the linear model in its Lagrangian interpretation.",
        5: "delta(t)/L (left; dotted: delta*) and |delta* - delta|/delta* on a logarithmic "
        "axis (right; dotted black: exp(-t/tau) with tau from the eigenvalue method). "
        f"tau/T_pe = {tl['consolidation']['linear']:.4f} (linear), "
        f"{tl['consolidation']['nonlinear-k0']:.4f} (nonlinear-k0), "
        f"{tl['consolidation']['nonlinear-kKC']:.4f} (nonlinear-kKC).",
        6: "Relaxation time tau/T_pe against |sigma'*/M| (left) and tau/tau_linear (right, "
        "logarithmic) for all five models (intermediate dashed). The linear model's is "
        "1/pi^2 at every load; the constant-permeability models relax faster, the "
        "Kozeny-Carman models more slowly, increasingly so with the load. Because the "
        "steady state is uniform, tau = (L - delta*)^2/(pi^2 D(phi*)) exactly, with "
        "D = (1 - phi) k dsigma'/dphi / mu the poroelastic diffusivity (checked below).",
        7: "Steady profiles in fluid-driven deformation at Delta p*/M = 0.1 to 0.5 (light "
        "to dark): relaxed at the free edge, most compressed at the wall. The nonlinear "
        "models deform less than the linear one, nonlinear-kKC the least.",
        8: "Steady deflection delta*/L (top) and flux q* (bottom) against Delta p*/M (left), "
        "and their ratios to the linear model's (right, logarithmic), all five models. "
        f"At Delta p*/M = 0.5, delta*/L = {d['linear']:.3f}, {d['nonlinear-k0']:.3f}, "
        f"{d['nonlinear-kKC']:.3f} (linear, nonlinear-k0, nonlinear-kKC).",
        9: "Fluid-driven deformation at Delta p*/M = 0.5: profiles against X at t/T_pe = 0, "
        "0.001, 0.003, 0.01, 0.03, 0.1, 0.3 (light to dark).",
        10: "Relative difference (delta* - delta)/delta* on a linear (left) and a "
        "logarithmic axis (right; dotted black: exp(-t/tau)). "
        f"tau/T_pe = {tl['fluid-driven']['linear']:.4f} (linear), "
        f"{tl['fluid-driven']['nonlinear-k0']:.4f} (nonlinear-k0), "
        f"{tl['fluid-driven']['nonlinear-kKC']:.4f} (nonlinear-kKC).",
        11: "Relaxation time tau/T_pe against Delta p*/M (left) and tau/tau_linear (right, "
        "logarithmic), all five models. See the section on Fig. 11 below for what the "
        "time scale does with the pressure drop.",
    }


def _contradiction_text(nums: dict) -> list[str]:
    t = nums["trends"]
    paras = [
        'The caption of Fig. 11 opens with "The deformation approaches steady state more '
        "quickly for larger Delta p* when the permeability is constant, and more slowly for "
        'larger Delta p* when the permeability is deformation dependent", and later says '
        '"The time scale ... increases with Delta p* for the two k0 models and decreases '
        'with Delta p* for the two kKC models". A larger time scale means a slower '
        "approach, so the two sentences say opposite things for both kinds of permeability."
    ]
    lines = []
    for name in MODELS:
        if name == "linear":
            continue
        r = t[name]
        verdict = (
            "the first sentence"
            if r["trend"] == r["first_sentence"]
            else "the second sentence"
            if r["trend"] == r["second_sentence"]
            else "neither sentence"
        )
        if r["trend"] == "not monotonic" and r["peak_pressure_drop"] is not None:
            lines.append(
                f"{name}: tau/T_pe increases from {r['tau_first']:.4f} at Delta p*/M = "
                f"{r['pressure_drop_first']:g} to {r['peak_tau']:.4f} at "
                f"{r['peak_pressure_drop']:g}, then falls slightly to {r['tau_last']:.4f} at "
                f"{r['pressure_drop_last']:g} (as the porosity at the wall approaches zero), "
                "so over most of the range as the first sentence says"
            )
            continue
        lines.append(
            f"{name}: tau/T_pe {r['trend']} from {r['tau_first']:.4f} at Delta p*/M = "
            f"{r['pressure_drop_first']:g} to {r['tau_last']:.4f} at "
            f"{r['pressure_drop_last']:g}, as {verdict} says"
        )
    paras.append("The computation: " + "; ".join(lines) + ".")
    k0, kc = t["nonlinear-k0"]["wall"], t["nonlinear-kKC"]["wall"]
    paras.append(
        "Why: the porosity obeys a nonlinear diffusion equation (Eq. 31a) with diffusivity "
        "D(phi) = (1 - phi) k(phi) dsigma'/dphi / mu, on a sample of deformed length "
        "L - delta*. A larger pressure drop compresses the sample more, most at the wall. "
        "With constant permeability the compressed material is stiffer and the sample "
        f"shorter: D at the wall rises from {k0[0]['D_wall']:.2f} to {k0[1]['D_wall']:.2f} "
        f"k0 M/mu (nonlinear-k0, Delta p*/M = {k0[0]['pressure_drop']:g} to "
        f"{k0[1]['pressure_drop']:g}) and the length falls from {k0[0]['length']:.3f} L to "
        f"{k0[1]['length']:.3f} L, so the relaxation speeds up. With Kozeny-Carman "
        "permeability the permeability of the compressed material falls faster than its "
        f"stiffness rises: D at the wall falls from {kc[0]['D_wall']:.2f} to "
        f"{kc[1]['D_wall']:.2f} k0 M/mu (nonlinear-kKC), and the relaxation slows down. "
        "The trends are those of consolidation (Fig. 6), weaker because only the material "
        "near the wall is strongly compressed, as the paper's text says. The caption's "
        "first sentence and the text are right; its second sentence has both trends "
        "reversed."
    )
    return paras


def _table(rows: list[dict]) -> tuple[list[str], list[list[str]]]:
    head = ["Fig.", "quantity", "paper", "accepted", "ours", "agrees"]
    body = []
    for r in rows:
        lo = "-inf" if r["lo"] is None else f"{r['lo']:.6g}"
        hi = "inf" if r["hi"] is None else f"{r['hi']:.6g}"
        body.append(
            [
                str(r["figure"]),
                r["quantity"],
                r["paper"],
                f"[{lo}, {hi}] ({r['precision']})",
                r["ours_text"],
                "yes" if r["agrees"] else "NO",
            ]
        )
    return head, body


_GROUPS = (
    ("headline", "Headline numbers"),
    ("timescales", "Relaxation times at the figures' load levels"),
    ("claims", "The figures' statements, checked over the computed loads"),
    ("checks", "Consistency checks of the computation"),
)


def _sections(rep: Reproduction, nums: dict, files: dict) -> list[tuple]:
    """The report as (kind, content) blocks, rendered to Markdown and to HTML."""
    captions = _captions(rep, nums)
    rows = nums["rows"]
    n_ok = sum(r["agrees"] for r in rows)
    blocks: list[tuple] = [
        (
            "h1",
            "Reproduction of MacMinn, Dufresne & Wettlaufer, "
            '"Large deformations of a soft porous material"',
        ),
        (
            "p",
            f"Every figure of the paper, recomputed by poromech {_version()} for phi0 = {PHI0} "
            "in the paper's dimensionless groups (lengths over L, stresses over M, times over "
            "T_pe). Profiles are drawn against the Lagrangian coordinate X; the linear model "
            "in blue, nonlinear-k0 red, nonlinear-kKC green, intermediate models dashed. "
            f"{n_ok} of the {len(rows)} comparisons below agree with the paper within its "
            "stated precision."
            + (" This is the coarse (--fast) version." if rep.settings.fast else ""),
        ),
    ]
    for group, title in _GROUPS[:1]:
        blocks.append(("h2", title))
        blocks.append(("table", _table([r for r in rows if r["group"] == group])))
    for number, _stem, title in FIGURES:
        blocks.append(("h2", f"Fig. {number}: {title}"))
        blocks.append(("p", captions[number]))
        png = [p for p in files.get(number, []) if p.endswith(".png")]
        if png:
            blocks.append(("img", (png[0], f"Fig. {number}")))
        if number == 11:
            blocks.append(("h3", "Where the paper contradicts itself"))
            for para in _contradiction_text(nums):
                blocks.append(("p", para))
    for group, title in _GROUPS[1:]:
        blocks.append(("h2", title))
        blocks.append(("table", _table([r for r in rows if r["group"] == group])))
    s = rep.settings
    blocks.append(("h2", "How this was computed"))
    blocks.append(
        (
            "p",
            f"Steady states exact (closed forms, App. F). Sweeps through poromech.sweep on "
            f"the local cores: Fig. 3 {len(s.consolidation_loads)}, Fig. 8 "
            f"{len(s.pressure_drops)}, Figs. 6 and 11 {len(s.tau_loads)} loads per model, "
            "five models each. Relaxation times by the eigenvalue method (slowest eigenvalue "
            "of the finite-volume system linearised about its steady state, extrapolated "
            f"in the grid). Time integrations on {s.cells} moving cells (BDF, rtol 1e-6). "
            f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}.",
        )
    )
    blocks.append(
        ("table", (["part", "wall time [s]"], [[k, f"{v:.1f}"] for k, v in rep.timings.items()]))
    )
    return blocks


def _version() -> str:
    from poromech import __version__

    return __version__


def _markdown(blocks, out: Path) -> str:
    lines = []
    for kind, content in blocks:
        if kind == "h1":
            lines += [f"# {content}", ""]
        elif kind == "h2":
            lines += [f"## {content}", ""]
        elif kind == "h3":
            lines += [f"### {content}", ""]
        elif kind == "p":
            lines += [content, ""]
        elif kind == "img":
            path, alt = content
            lines += [f"![{alt}]({Path(path).relative_to(out).as_posix()})", ""]
        elif kind == "table":
            head, body = content
            lines.append("| " + " | ".join(head) + " |")
            lines.append("|" + "|".join("---" for _ in head) + "|")
            for row in body:
                lines.append("| " + " | ".join(c.replace("|", "\\|") for c in row) + " |")
            lines.append("")
    return "\n".join(lines)


_CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; line-height: 1.45;
       color: #222; padding: 0 1em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 1em 0; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
td.no { color: #b00; font-weight: bold; }
img { max-width: 100%; }
"""


def _html(blocks) -> str:
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>poromech: reproduction of the paper</title>",
        f"<style>{_CSS}</style></head><body>",
    ]
    for kind, content in blocks:
        if kind in ("h1", "h2", "h3"):
            parts.append(f"<{kind}>{html.escape(content)}</{kind}>")
        elif kind == "p":
            parts.append(f"<p>{html.escape(content)}</p>")
        elif kind == "img":
            path, alt = content
            data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
            parts.append(f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">')
        elif kind == "table":
            head, body = content
            parts.append("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head))
            for row in body:
                cells = "".join(
                    f'<td class="no">{html.escape(c)}</td>'
                    if c == "NO"
                    else f"<td>{html.escape(c)}</td>"
                    for c in row
                )
                parts.append(f"<tr>{cells}</tr>")
            parts.append("</table>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(rep: Reproduction, out: Path, files: dict) -> dict:
    """Write report.md, report.html and numbers.json into ``out``; returns their paths."""
    t0 = time.perf_counter()
    nums = numbers(rep)
    rep.timings["numbers and report"] = time.perf_counter() - t0
    nums["timings"] = dict(rep.timings)
    nums["figures"] = {str(k): v for k, v in files.items()}
    blocks = _sections(rep, nums, files)
    paths = {
        "markdown": out / "report.md",
        "html": out / "report.html",
        "numbers": out / "numbers.json",
    }
    paths["markdown"].write_text(_markdown(blocks, out), encoding="utf-8")
    paths["html"].write_text(_html(blocks), encoding="utf-8")
    paths["numbers"].write_text(json.dumps(nums, indent=1, allow_nan=True), encoding="utf-8")
    return paths


def reproduce(
    out,
    *,
    fast: bool = False,
    workers: int | None = None,
    progress: bool = True,
    echo: Callable[[str], None] | None = None,
) -> dict:
    """Regenerate the paper's figures, its headline numbers and the report.

    Parameters
    ----------
    out : str or pathlib.Path
        Output directory (created if missing).
    fast : bool
        The coarse version (:data:`FAST`): a few loads, small grids, seconds.
    workers : int, optional
        Worker processes of the sweeps (default: the usable cores).
    progress : bool
        Show the sweeps' progress bars.
    echo : callable, optional
        Called with a line of text for each part.

    Returns
    -------
    dict
        Paths: ``"markdown"``, ``"html"``, ``"numbers"`` and ``"figures"``
        ({figure number: [PNG, PDF]}), and ``"seconds"``, the total wall time.

    Raises
    ------
    OSError
        If ``out`` cannot be created or written.
    """
    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rep = compute(FAST if fast else FULL, workers=workers, progress=progress, echo=echo)
    files = draw_figures(rep, out, echo, workers)
    rep.timings["total"] = time.perf_counter() - start
    paths = write_report(rep, out, files)
    seconds = time.perf_counter() - start
    return {**paths, "figures": files, "seconds": seconds}


def animate(
    out,
    *,
    name: str = "nonlinear-kKC",
    load: float = -0.5,
    pressure_drop: float = 0.5,
    fast: bool = False,
    frames: int | None = None,
    mp4: bool | None = None,
) -> list[Path]:
    """Animations of a consolidation run and of a fluid-driven run.

    Parameters
    ----------
    out : str or pathlib.Path
        Output directory (created if missing).
    name : str
        The model (one of the paper's five).
    load : float
        sigma'*/M of the consolidation run (negative: compression).
    pressure_drop : float
        Delta p*/M of the fluid-driven run.
    fast : bool
        Few cells and frames, low resolution (for tests).
    frames : int, optional
        Frames per animation (default 60, 12 with ``fast``).
    mp4 : bool, optional
        Also write MP4 files; default: when ffmpeg is available.

    Returns
    -------
    list of pathlib.Path
        The files written: consolidation.gif, fluid_driven.gif (and .mp4).

    Raises
    ------
    ValueError
        For an unknown model or loads past its limits.
    """
    from poromech import plot

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    m = model(name, material=Material(phi0=PHI0))
    frames = frames or (12 if fast else 60)
    cells = 30 if fast else 200
    if mp4 is None:
        mp4 = plot.mp4_available()
    written = []
    for stem, problem, t_end in (
        ("consolidation", Consolidation(load=load), T_END["consolidation"]),
        ("fluid_driven", FluidDriven(pressure_drop=pressure_drop), T_END["fluid-driven"]),
    ):
        t_eval = np.concatenate([[0.0], np.geomspace(1e-4 * t_end, t_end, 4 * frames)])
        run = solve(m, problem, t_end, t_eval, cells=cells)
        suffixes = (".gif", ".mp4") if mp4 else (".gif",)
        for suffix in suffixes:
            written.append(
                plot.animate(run, out / f"{stem}{suffix}", frames=frames, dpi=60 if fast else 90)
            )
    return written

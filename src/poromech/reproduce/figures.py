"""The paper's figures, one declarative spec each: the data, the drawing, the caption.

:data:`FIGURES` lists Figs. 1-11 as :class:`FigureSpec` objects. A spec's
``data`` takes the :class:`~poromech.reproduce.compute.Reproduction` and
returns what the figure is drawn from (sent to the process that draws it);
its ``draw`` takes that and returns the matplotlib Figure, through
:mod:`poromech.plot`; its ``caption`` takes the
:class:`~poromech.reproduce.captions.Facts` of the reproduction.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from poromech.models import MODELS, model
from poromech.reproduce import captions
from poromech.reproduce.compute import Reproduction, coord
from poromech.reproduce.settings import FIG4_TIMES, FIG9_TIMES, PHI0, RUN_LEVEL, THREE


@dataclass(frozen=True)
class FigureSpec:
    """One of the paper's figures.

    Attributes
    ----------
    number : int
        The figure's number in the paper.
    stem : str
        File name without the suffix, named after what it shows.
    title : str
        Title of its section in the report.
    data : callable
        ``data(rep) -> dict``: what the figure is drawn from.
    draw : callable
        ``draw(data) -> matplotlib.figure.Figure`` (a module-level function, or a
        partial of one, so that it can be sent to a worker process).
    caption : callable
        ``caption(facts) -> str``: what the figure shows and what was found.
    remarks : callable, optional
        ``remarks(facts) -> [(kind, text), ...]``: report blocks after the figure.
    cost : int
        Relative cost of drawing (the costliest are started first).
    """

    number: int
    stem: str
    title: str
    data: Callable[[Reproduction], dict]
    draw: Callable[[dict], object]
    caption: Callable[[captions.Facts], str]
    remarks: Callable[[captions.Facts], list[tuple[str, str]]] | None = None
    cost: int = 1


def _models() -> list:
    return [model(n, phi0=PHI0) for n in MODELS]


# --- the data of each figure -------------------------------------------------------------------


def _no_data(rep: Reproduction) -> dict:
    return {}


def _steady_profiles_data(kind: str, rep: Reproduction) -> dict:
    return {"states": rep.profiles[kind]}


def _steady_sweep_data(kind: str, rep: Reproduction) -> dict:
    ds = rep.steady_sweeps[kind]
    return {
        "x": ds[coord(kind)].values,
        **{var: {n: ds[var].sel(model=n).values for n in MODELS} for var in ("delta", "flux")},
    }


def _runs_data(kind: str, rep: Reproduction) -> dict:
    return {"runs": rep.runs[kind], "times": FIG4_TIMES if kind == "consolidation" else FIG9_TIMES}


def _relaxation_data(kind: str, rep: Reproduction) -> dict:
    return {"runs": rep.runs[kind], "taus": [rep.tau(kind, n, RUN_LEVEL) for n in THREE]}


def _timescale_data(kind: str, rep: Reproduction) -> dict:
    ds = rep.tau_sweeps[kind]
    return {
        "kind": kind,
        "x": np.abs(ds[coord(kind)].values),
        "tau": {n: ds["tau"].sel(model=n).values for n in MODELS},
    }


# --- the drawing of each figure ----------------------------------------------------------------


def _schematic(data: dict):
    from poromech import plot

    return plot.schematic()


def _steady_profiles(data: dict):
    from poromech import plot

    return plot.steady_profiles(data["states"])


def _steady_deflection(data: dict):
    """Fig. 3: the paper's three curves; the kKC variants have the same steady states."""
    from poromech import plot

    keep = [m for m in _models() if m.name in ("linear", "nonlinear-k0", "intermediate-k0")]
    return plot.sweep_curves(
        keep,
        data["x"],
        [data["delta"][m.name] for m in keep],
        xlabel=r"$\sigma'^\star/\mathcal{M}$",
        ylabel=r"$\delta^\star/L$",
        ratio_label=r"$\delta^\star/\delta^\star_\mathrm{linear}$",
    )


def _steady_deflection_flux(data: dict):
    """Fig. 8: delta* (top row) and q* (bottom row) of all five models."""
    from poromech import plot

    models = _models()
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


def _dynamics(data: dict):
    from poromech import plot

    return plot.profiles(data["runs"], times=data["times"])


def _relaxation(left: str, data: dict):
    from poromech import plot

    return plot.relaxation_history(data["runs"], panels=(left, "relative-log"), taus=data["taus"])


def _timescale(data: dict):
    from poromech import plot

    models = _models()
    return plot.sweep_curves(
        models,
        data["x"],
        [data["tau"][m.name] for m in models],
        xlabel=plot.LOAD_LABELS[data["kind"]],
        ylabel=r"$\tau/T_\mathrm{pe}$",
        ratio_label=r"$\tau/\tau_\mathrm{linear}$",
    )


C, F = "consolidation", "fluid-driven"  # the two kinds of loading, as the sweeps name them

#: Figs. 1-11 of the paper.
FIGURES = (
    FigureSpec(
        1,
        "fig01_schematic",
        "The problem: a confined sample against a permeable wall",
        _no_data,
        _schematic,
        captions.caption_1,
        cost=2,
    ),
    FigureSpec(
        2,
        "fig02_consolidation_steady_profiles",
        "Consolidation: steady profiles",
        partial(_steady_profiles_data, C),
        _steady_profiles,
        captions.caption_2,
        cost=3,
    ),
    FigureSpec(
        3,
        "fig03_consolidation_steady_deflection",
        "Consolidation: steady deflection",
        partial(_steady_sweep_data, C),
        _steady_deflection,
        captions.caption_3,
    ),
    FigureSpec(
        4,
        "fig04_consolidation_dynamics",
        "Consolidation: dynamics",
        partial(_runs_data, C),
        _dynamics,
        captions.caption_4,
        cost=3,
    ),
    FigureSpec(
        5,
        "fig05_consolidation_relaxation",
        "Consolidation: relaxation of the deflection",
        partial(_relaxation_data, C),
        partial(_relaxation, "linear"),
        captions.caption_5,
    ),
    FigureSpec(
        6,
        "fig06_consolidation_timescale",
        "Consolidation: relaxation time scale",
        partial(_timescale_data, C),
        _timescale,
        captions.caption_6,
    ),
    FigureSpec(
        7,
        "fig07_fluid_driven_steady_profiles",
        "Fluid-driven deformation: steady profiles",
        partial(_steady_profiles_data, F),
        _steady_profiles,
        captions.caption_7,
        cost=3,
    ),
    FigureSpec(
        8,
        "fig08_fluid_driven_steady_deflection_flux",
        "Fluid-driven: steady deflection and flux",
        partial(_steady_sweep_data, F),
        _steady_deflection_flux,
        captions.caption_8,
        cost=2,
    ),
    FigureSpec(
        9,
        "fig09_fluid_driven_dynamics",
        "Fluid-driven deformation: dynamics",
        partial(_runs_data, F),
        _dynamics,
        captions.caption_9,
        cost=3,
    ),
    FigureSpec(
        10,
        "fig10_fluid_driven_relaxation",
        "Fluid-driven: relaxation toward steady state",
        partial(_relaxation_data, F),
        partial(_relaxation, "relative"),
        captions.caption_10,
    ),
    FigureSpec(
        11,
        "fig11_fluid_driven_timescale",
        "Fluid-driven: relaxation time scale",
        partial(_timescale_data, F),
        _timescale,
        captions.caption_11,
        remarks=captions.contradiction,
    ),
)


def _render(draw: Callable[[dict], object], data: dict, stem: str, dpi: int) -> list[str]:
    from poromech import plot

    return [str(p) for p in plot.save(draw(data), stem, dpi=dpi)]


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

    say = echo or (lambda _line: None)
    dpi = rep.settings.dpi
    workers = workers or len(os.sched_getaffinity(0))
    order = sorted(FIGURES, key=lambda spec: -spec.cost)  # the costliest first
    t0 = time.perf_counter()
    files = {}
    if workers <= 1:
        for spec in order:
            files[spec.number] = _render(spec.draw, spec.data(rep), str(out / spec.stem), dpi)
    else:
        # the sweeps' workers' context (one BLAS thread each, the fork server started so
        # whichever starts it first) and their watchdog: killed with the run, not after
        from poromech.sweep.executors import watch_parent, worker_context

        context = worker_context()

        with concurrent.futures.ProcessPoolExecutor(
            workers, mp_context=context, initializer=watch_parent, initargs=(os.getpid(),)
        ) as pool:
            futures = {
                spec.number: pool.submit(
                    _render, spec.draw, spec.data(rep), str(out / spec.stem), dpi
                )
                for spec in order
            }
            files = {n: future.result() for n, future in futures.items()}
    files = dict(sorted(files.items()))
    rep.timings["figures (PNG and PDF)"] = time.perf_counter() - t0
    say(f"wrote {sum(len(v) for v in files.values())} figure files to {out}")
    return files

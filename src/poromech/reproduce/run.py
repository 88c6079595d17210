"""The two entry points: the whole reproduction, and the animations."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from poromech.material import Material
from poromech.models import model
from poromech.problems import Consolidation, FluidDriven
from poromech.reproduce.compute import compute
from poromech.reproduce.figures import draw_figures
from poromech.reproduce.report import write_report
from poromech.reproduce.settings import FAST, FULL, PHI0, T_END
from poromech.solver import solve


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

"""Figures and panels: the pyplot import (Agg where headless), new axes, save and close.

Every function of :mod:`poromech.plot` that makes a figure gets its pyplot
and its axes here, so matplotlib is imported in one place and only when a
figure is drawn.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

import numpy as np

from poromech._files import replacing

#: A panel whose values span less than this (relative) is drawn with a fixed range.
FLAT_RTOL = 1e-9


def _pyplot():
    """Import pyplot, choosing Agg first when no display is available."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
        headless = sys.platform.startswith("linux") and not (
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        )
        if headless:
            matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def close(fig) -> None:
    """Release a figure made by this module (pyplot keeps figures until closed)."""
    _pyplot().close(fig)


def save(fig, stem, formats: Sequence[str] = ("png", "pdf"), dpi: int = 130) -> list:
    """Save a figure as ``stem.png``, ``stem.pdf`` (etc.) and close it; returns the paths.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    stem : str or pathlib.Path
        Path without the suffix.
    formats : sequence of str
        File formats, each a suffix matplotlib knows.
    dpi : int
        Resolution of the raster formats.

    Returns
    -------
    list of pathlib.Path
    """
    from pathlib import Path

    paths = []
    try:
        for fmt in formats:
            path = Path(f"{stem}.{fmt}")
            with replacing(path) as temp:
                fig.savefig(temp, dpi=dpi)
            paths.append(path)
            # the layout is done: keep it for the other formats instead of solving it again
            fig.set_layout_engine("none")
    finally:
        close(fig)
    return paths


def _axes(axes, count: int, what: str, ncol: int = 4):
    """A new figure with ``count`` panels in rows of ``ncol``, or the given axes checked."""
    if axes is None:
        plt = _pyplot()
        ncol = min(count, ncol)
        nrow = -(-count // ncol)
        fig, grid = plt.subplots(
            nrow, ncol, figsize=(3.2 * ncol, 2.8 * nrow), squeeze=False, layout="constrained"
        )
        axes = list(grid.ravel())
        for ax in axes[count:]:
            ax.set_visible(False)
        return fig, axes
    axes = list(np.ravel(axes))
    if len(axes) < count:
        raise ValueError(f"axes must hold one Axes per {what} ({count}), got {len(axes)}")
    return axes[0].figure, axes


def _grid(
    nrow: int,
    ncol: int,
    axes,
    what: str,
    *,
    width: float = 3.0,
    height: float = 2.1,
    sharey: str | bool = "row",
):
    """A rows x columns grid of new axes sharing x (rows share y), or the given one checked.

    Given axes are a ``nrow x ncol`` array, or a flat one for a single row or column.
    """
    if axes is None:
        plt = _pyplot()
        fig, grid = plt.subplots(
            nrow,
            ncol,
            figsize=(width * ncol + 1.2, height * nrow),
            squeeze=False,
            sharex=True,
            sharey=sharey,
            layout="constrained",
        )
        return fig, grid
    grid = np.asarray(axes, dtype=object)
    if grid.ndim == 1 and grid.size == nrow * ncol and 1 in (nrow, ncol):
        grid = grid.reshape(nrow, ncol)
    if grid.shape != (nrow, ncol):
        raise ValueError(f"axes must be a {nrow} x {ncol} grid of Axes ({what}), got {grid.shape}")
    return grid[0, 0].figure, grid


def _widen_flat_limits(ax) -> None:
    """Give a panel of uniform profiles a readable y-range instead of a round-off one."""
    data = [np.asarray(line.get_ydata(), dtype=float) for line in ax.get_lines()]
    data = [d[np.isfinite(d)] for d in data]
    data = [d for d in data if d.size]
    if not data:
        return
    lo = min(float(np.min(d)) for d in data)
    hi = max(float(np.max(d)) for d in data)
    if hi - lo <= FLAT_RTOL * max(1.0, abs(lo), abs(hi)):
        mid = 0.5 * (lo + hi)
        half = 0.05 * max(abs(mid), 1.0)
        ax.set_ylim(mid - half, mid + half)

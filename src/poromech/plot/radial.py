"""Figures of a radial body in time (:class:`~poromech.results.radial.RadialSolution`): its
fields against the current radius at chosen times, and its outer radius, inner edge's
pressure and (a cylinder's) axial stretch or platens' force against time.

Stresses are the paper's (negative in compression), in Pa; radii in the run's metres.
"""

from __future__ import annotations

import numpy as np

from poromech.plot.figures import _pyplot
from poromech.results.radial import RADIAL_FIELDS

__all__ = ["radial_history", "radial_profiles"]

#: The fields :func:`radial_profiles` draws by default.
PROFILE_FIELDS = ("p", "sigma_r", "sigma_theta", "phi")


def _label(name: str) -> str:
    _, unit, long = RADIAL_FIELDS[name]
    return f"{long} [{unit}]" if unit != "1" else long


def _times(solution, times) -> np.ndarray:
    """The rows nearest ``times`` (default: five spread in log time after t = 0)."""
    t = np.asarray(solution.t, dtype=float)
    if t.size == 0:
        raise ValueError("the solution has no output times to draw")
    if times is None:
        later = np.flatnonzero(t > 0)
        if not later.size:  # (only t = 0)
            return np.array([0])
        return later[np.unique(np.round(np.geomspace(1, later.size, 5)).astype(int) - 1)]
    return np.array([int(np.argmin(np.abs(t - float(ti)))) for ti in np.atleast_1d(times)])


def radial_profiles(solution, fields=PROFILE_FIELDS, times=None, fig=None):
    """The fields against the current radius r, one panel each, a line per time.

    Parameters
    ----------
    solution : RadialSolution
    fields : sequence of str
        Names of :data:`~poromech.results.radial.RADIAL_FIELDS` with a radius (``p``,
        ``sigma_r``, ``phi``, ``lambda_r``, ...).
    times : sequence of float, optional
        The times [s] drawn (the outputs nearest them); default five in log time.
    fig : matplotlib Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fields = tuple(fields)
    for name in fields:
        if name not in RADIAL_FIELDS or RADIAL_FIELDS[name][0] != ("t", "R"):
            profiles = [k for k, v in RADIAL_FIELDS.items() if v[0] == ("t", "R")]
            raise ValueError(f"field {name!r} is not a profile; choose from {', '.join(profiles)}")
    rows = _times(solution, times)
    plt = _pyplot()
    if fig is None:
        fig = plt.figure(figsize=(3.2 * len(fields), 3.2), layout="constrained")
    axes = fig.subplots(1, len(fields), squeeze=False)[0]
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.9, rows.size))
    for ax, name in zip(axes, fields, strict=True):
        values = np.asarray(getattr(solution, name))
        for colour, i in zip(colours, rows, strict=True):
            ax.plot(solution.r[i], values[i], color=colour, label=f"t = {solution.t[i]:.3g} s")
        ax.set_xlabel("current radius r [m]")
        ax.set_ylabel(_label(name))
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="small")
    fig.suptitle(f"{solution.geometry.name}: profiles")
    return fig


def radial_history(solution, fig=None):
    """The outer radius, the inner edge's pressure (a solid body's centre, a cavity's
    wall) and, for a cylinder, the axial stretch and the axial force, against time.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.asarray(solution.t, dtype=float)
    series = [("outer radius [m]", solution.radius),
              ("pressure at the " + ("centre" if solution.geometry.inner == 0 else "cavity")
               + " [Pa]", solution.centre_pressure)]  # fmt: skip
    if solution.geometry.metric == 1:
        series += [("axial stretch", solution.lambda_z), ("axial force [N]", solution.force)]
    plt = _pyplot()
    if fig is None:
        fig = plt.figure(figsize=(3.2 * len(series), 3.0), layout="constrained")
    axes = fig.subplots(1, len(series), squeeze=False)[0]
    log = bool(np.any(t > 0)) and t[t > 0].max() / t[t > 0].min() > 100
    for ax, (label, values) in zip(axes, series, strict=True):
        keep = t > 0 if log else np.ones(t.size, dtype=bool)
        ax.plot(t[keep], np.asarray(values)[keep], "-o", ms=2.5)
        if log:
            ax.set_xscale("log")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"{solution.geometry.name}: in time")
    return fig

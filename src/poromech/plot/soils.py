"""Figures of a soil layer's consolidation, in geotechnical conventions: settlement against
log time (Casagrande's plot) and isochrones against depth, depth downward.

Depth is measured from the layer's top at each time, z = x - delta(t) [m]; times are
in the run's own units (years where a run spans more than a year, else seconds); stresses
in kPa, compression positive, the excess pore pressure u_e = p (the pressure over the
hydrostatic one under a body force).
"""

from __future__ import annotations

import numpy as np

from poromech.plot.figures import _pyplot

__all__ = ["isochrones", "settlement_curve"]

YEAR = 365 * 86400.0
#: The fields :func:`isochrones` draws: label and the factor from the run's SI values.
FIELDS = {
    "p": ("excess pore pressure $u_e$ [kPa]", 1e-3),
    "void_ratio": ("void ratio $e$", None),
    "stress": (r"effective stress $\sigma'$ [kPa] (compression positive)", -1e-3),
}
#: The stress's label where the run's initial stress is not known (not a Surcharge).
CHANGE_LABEL = r"change of effective stress $-\Delta\sigma'_{xx}$ [kPa]"


def _clock(t: np.ndarray) -> tuple[float, str]:
    return (YEAR, "years") if np.nanmax(t) > YEAR else (1.0, "s")


def settlement_curve(solution, ax=None):
    """The settlement against log time, settlement downward (Casagrande's plot).

    Parameters
    ----------
    solution : Solution
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    t, s = np.asarray(solution.t, dtype=float), np.asarray(solution.settlement, dtype=float)
    keep = t > 0
    scale, unit = _clock(t)
    if ax is None:
        fig, ax = _pyplot().subplots(figsize=(5.0, 3.4), layout="constrained")
    else:
        fig = ax.figure
    ax.semilogx(t[keep] / scale, 1e3 * s[keep] if s.max() < 1 else s[keep], "-o", ms=3)
    ax.set_xlabel(f"time [{unit}]")
    ax.set_ylabel("settlement [mm]" if s.max() < 1 else "settlement [m]")
    ax.invert_yaxis()
    ax.grid(True, which="both", alpha=0.3)
    return fig


def isochrones(solution, field: str = "p", times=None, ax=None):
    """Profiles of ``field`` against depth below the layer's top at output times, depth
    downward.

    Parameters
    ----------
    solution : Solution
    field : {"p", "void_ratio", "stress"}
        The excess pore pressure, the void ratio phi/(1 - phi), or the effective stress
        (a :class:`~poromech.Surcharge`'s initial stress plus the change; the change alone
        for another problem, the laws being measured from the initial state).
    times : sequence of float, optional
        Output times to draw [s] (the nearest outputs); default: up to six, spread in log
        time.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    if field not in FIELDS:
        raise ValueError(f"field must be one of {', '.join(FIELDS)}, got {field!r}")
    t = np.asarray(solution.t, dtype=float)
    if not np.any(t > 0):
        raise ValueError("isochrones need outputs after the loading (times > 0)")
    if times is None:
        positive = np.flatnonzero(t > 0)
        rows = positive[np.unique(np.linspace(0, positive.size - 1, 6).round().astype(int))]
    else:
        rows = [int(np.argmin(np.abs(t - float(s)))) for s in times]
    label, factor = FIELDS[field]
    # the laws of a soil are increments from its initial stress: a Surcharge's is known
    start = getattr(solution.problem, "initial", None) if field == "stress" else 0.0
    if start is None:
        label, start = CHANGE_LABEL, 0.0
    scale, unit = _clock(t)
    if ax is None:
        fig, ax = _pyplot().subplots(figsize=(4.2, 4.8), layout="constrained")
    else:
        fig = ax.figure
    for i in rows:
        depth = solution.x[i] - solution.x[i][0]
        if field == "void_ratio":
            values = solution.phi[i] / (1.0 - solution.phi[i])
        else:
            values = factor * getattr(solution, "p" if field == "p" else "sigma_xx")[i]
            values = values + (1e-3 * start if field == "stress" else 0.0)
        ax.plot(values, depth, label=f"t = {t[i] / scale:.3g} {unit}")
    ax.set_xlabel(label)
    ax.set_ylabel("depth below the top [m]")
    ax.invert_yaxis()
    ax.legend(fontsize="small")
    return fig

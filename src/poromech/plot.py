"""Figures of poromech results (the only module that imports matplotlib).

matplotlib is imported lazily, inside the functions, so ``import poromech``
stays free of it. Where there is no display (and no backend has been chosen
through ``MPLBACKEND`` or ``matplotlib.use``), the non-interactive Agg backend
is selected, so figures can always be saved.

Styles follow the paper: the linear model in blue, the nonlinear-k0 model in
red and the nonlinear-kKC model in green; the intermediate models are dashed,
in the colour of their permeability law (Figs. 3, 6, 8 and 11). Quantities are shown
in the paper's dimensionless groups: lengths over L, stresses and pressures
over M (with the default material these are the values themselves).

The time-dependent figures (:func:`deflection_history`, :func:`profiles`,
:func:`solution_overview`) take either a :class:`~poromech.results.Solution`
or the xarray Dataset of one (``Solution.to_xarray()`` or
:func:`poromech.read_netcdf`), so a run written to NetCDF can be drawn later
without the model objects; times are shown over T_pe and fluxes over k0 M/(mu L).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping, Sequence

import numpy as np

from poromech.laws import ELASTICITY, PERMEABILITY

#: Colours of the paper's figures, keyed by permeability law / kinematics.
LINEAR_COLOR = "tab:blue"
CONSTANT_K_COLOR = "tab:red"
KOZENY_CARMAN_COLOR = "tab:green"
OTHER_COLOR = "tab:gray"

#: The quantities :func:`steady_profiles` can plot: field name -> (axis label, scale).
_FIELDS = {
    "phi": (r"porosity $\phi_f$", None),
    "J": (r"Jacobian $J$", None),
    "u_s": (r"displacement $u_s/L$", "L"),
    "sigma_xx": (r"effective stress $\sigma'_{xx}/\mathcal{M}$", "M"),
    "sigma_yy": (r"lateral effective stress $\sigma'_{yy}/\mathcal{M}$", "M"),
    "p": (r"pressure $p/\mathcal{M}$", "M"),
    "x": (r"position $x/L$", "L"),
}

DEFAULT_FIELDS = ("phi", "u_s", "sigma_xx", "p")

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


def model_style(model) -> dict:
    """Line style of a model as in the paper's figures.

    Parameters
    ----------
    model : Model
        Any model; the paper's five get the paper's styles. Others are styled
        by their parts: linear kinematics blue, constant permeability red,
        Kozeny-Carman green; dashed for linear elasticity with exact
        kinematics (the intermediate models).

    Returns
    -------
    dict
        Keyword arguments for ``Axes.plot`` (``color``, ``linestyle``, ``label``).
    """
    elasticity, permeability, _ = model.parts
    return _style(model.exact, elasticity, permeability, model.name)


_LAW_OF_CLASS = {cls.__name__: name for name, cls in (*ELASTICITY.items(), *PERMEABILITY.items())}


def _style(exact: bool, elasticity: str | None, permeability: str | None, label: str) -> dict:
    """The paper's line style from the kinematics and the registry names of the laws."""
    if not exact:
        color = LINEAR_COLOR
    elif permeability == "constant":
        color = CONSTANT_K_COLOR
    elif permeability == "kozeny-carman":
        color = KOZENY_CARMAN_COLOR
    else:
        color = OTHER_COLOR
    dashed = exact and elasticity == "linear"
    return {"color": color, "linestyle": "--" if dashed else "-", "label": label}


def steady_profiles(
    states: Sequence,
    fields: Sequence[str] = DEFAULT_FIELDS,
    *,
    axes=None,
    title: str | None = None,
    legend: bool = True,
):
    """Plot steady-state profiles against the Lagrangian coordinate X (paper Figs. 2, 7).

    Parameters
    ----------
    states : sequence of SteadyState
        Results of :func:`poromech.steady_state`. A state computed for an
        array of loads contributes one curve per load.
    fields : sequence of str
        Which profiles to draw, one panel each, from ``"phi"``, ``"J"``,
        ``"u_s"``, ``"sigma_xx"``, ``"sigma_yy"``, ``"p"``, ``"x"``.
        Default: porosity, displacement, effective stress and pressure.
    axes : sequence of matplotlib Axes, optional
        Draw into these (one per field) instead of a new figure.
    title : str, optional
        Figure title.
    legend : bool
        Label the curves with the model names.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For an unknown field name, no states, or a wrong number of axes.
    """
    states = list(states)
    if not states:
        raise ValueError("states must hold at least one SteadyState, got an empty sequence")
    fields = list(fields)
    unknown = [f for f in fields if f not in _FIELDS]
    if unknown or not fields:
        raise ValueError(f"fields must be a non-empty list of {', '.join(_FIELDS)}, got {fields!r}")
    if axes is None:
        plt = _pyplot()
        ncol = min(len(fields), 4)
        nrow = -(-len(fields) // ncol)
        fig, grid = plt.subplots(
            nrow, ncol, figsize=(3.2 * ncol, 2.8 * nrow), squeeze=False, layout="constrained"
        )
        axes = list(grid.ravel())
        for ax in axes[len(fields) :]:
            ax.set_visible(False)
    else:
        axes = list(np.ravel(axes))
        if len(axes) < len(fields):
            raise ValueError(f"axes must hold one Axes per field ({len(fields)}), got {len(axes)}")
        fig = axes[0].figure

    for ax, name in zip(axes, fields, strict=False):
        ylabel, scale_name = _FIELDS[name]
        for state in states:
            material = state.model.material
            L = material.L
            scale = 1.0 if scale_name is None else getattr(material, scale_name)
            X = np.reshape(state.fields.X, (-1, np.shape(state.fields.X)[-1])) / L
            Y = np.reshape(getattr(state.fields, name), X.shape) / scale
            style = model_style(state.model)
            for i, (xr, yr) in enumerate(zip(X, Y, strict=True)):
                ax.plot(xr, yr, **(style if i == 0 else {**style, "label": None}))
        _widen_flat_limits(ax)
        ax.set_xlabel(r"Lagrangian coordinate $X/L$")
        ax.set_ylabel(ylabel)
        ax.set_xlim(0.0, 1.0)
    if legend:
        axes[0].legend(fontsize="small", frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def _widen_flat_limits(ax) -> None:
    """Give a panel of uniform profiles a readable y-range instead of a round-off one."""
    data = [np.asarray(line.get_ydata(), dtype=float) for line in ax.get_lines()]
    if not data:
        return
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


def steady_profiles_grid(rows: Mapping[str, Sequence], fields: Sequence[str] = DEFAULT_FIELDS):
    """Several groups of steady states, one row of :func:`steady_profiles` panels each.

    Parameters
    ----------
    rows : mapping of str to sequence of SteadyState
        Row title -> the states drawn in that row (for example one row per problem).
    fields : sequence of str
        The profiles, one column each (see :func:`steady_profiles`).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If ``rows`` is empty, or as :func:`steady_profiles`.
    """
    if not rows:
        raise ValueError("rows must hold at least one group of states, got an empty mapping")
    plt = _pyplot()
    fields = list(fields)
    fig, axes = plt.subplots(
        len(rows),
        len(fields),
        figsize=(3.2 * len(fields), 2.8 * len(rows)),
        squeeze=False,
        layout="constrained",
    )
    for i, (title, states) in enumerate(rows.items()):
        steady_profiles(states, fields, axes=axes[i], legend=i == 0)
        axes[i][0].set_title(title, loc="left", fontsize="medium")
    return fig


# --- time-dependent results ----------------------------------------------------------------------

#: The profiles :func:`profiles` can plot: field name -> (axis label, scale).
SOLUTION_FIELDS = {
    **_FIELDS,
    "v_s": (r"solid velocity $v_s\,\mu L/(k_0\mathcal{M})$", "flux"),
    "v_f": (r"fluid velocity $v_f\,\mu L/(k_0\mathcal{M})$", "flux"),
}

#: The time series :func:`deflection_history` can plot: name -> (axis label, scale).
SERIES = {
    "delta": (r"deflection $\delta/L$", "L"),
    "flux": (r"flux $q\,\mu L/(k_0\mathcal{M})$", "flux"),
    "pressure_drop": (r"pressure drop $\Delta p/\mathcal{M}$", "M"),
    "load": (r"applied stress $\sigma'^\star/\mathcal{M}$", "M"),
}

#: The output times of the paper's profile figures, over T_pe (Figs. 4 and 9).
PAPER_TIMES = (0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0)

_TIME_LABEL = r"time $t/T_\mathrm{pe}$"


class _Run:
    """A Solution or its Dataset seen through one interface: arrays, scales, style."""

    def __init__(self, data, name: str = "solution"):
        if hasattr(data, "data_vars") and hasattr(data, "attrs"):
            self._from_dataset(data, name)
        elif hasattr(data, "model") and hasattr(data, "profile_names"):
            self._from_solution(data)
        else:
            raise TypeError(
                f"{name} must be a Solution or the xarray Dataset of one "
                f"(Solution.to_xarray() or read_netcdf()), got {type(data).__name__}"
            )
        if self.t.size == 0:
            raise ValueError(f"{name} holds no output times")

    def _from_solution(self, sol) -> None:
        model, mat = sol.model, sol.model.material
        self.t = np.asarray(sol.t, dtype=float)
        self._get = lambda key: np.asarray(getattr(sol, key), dtype=float)
        self.scales = {"L": mat.L, "M": mat.M, "flux": mat.flux_scale, "T_pe": mat.T_pe}
        self.style = model_style(model)
        self.exact = bool(model.exact)
        self.name = model.name
        problem = sol.problem
        self.problem = type(problem).__name__
        self.imposed = problem.imposed
        self.loads = {key: getattr(problem, key, None) for key in ("load", "pressure_drop", "flux")}

    def _from_dataset(self, ds, name: str) -> None:
        required = ("t", "X", *SERIES)
        needed = ("model", "kinematics", "material_L", "material_M", "material_k0", "material_mu")
        missing = [v for v in required if v not in ds.variables]
        lacking = [a for a in needed if a not in ds.attrs]
        if missing or lacking:
            what = []
            if missing:
                what.append("the variables " + ", ".join(missing))
            if lacking:
                what.append("the attributes " + ", ".join(lacking))
            raise ValueError(
                f"{name} is not the Dataset of a poromech Solution: it lacks {' and '.join(what)}"
            )
        attrs = ds.attrs
        L, M = float(attrs["material_L"]), float(attrs["material_M"])
        k0, mu = float(attrs["material_k0"]), float(attrs["material_mu"])
        self.t = np.asarray(ds["t"].values, dtype=float)
        self._get = lambda key: np.asarray(ds[key].values, dtype=float)
        self.scales = {"L": L, "M": M, "flux": k0 * M / (mu * L), "T_pe": mu * L**2 / (k0 * M)}
        law = _LAW_OF_CLASS.get(str(attrs.get("elasticity", "")).split("(", 1)[0])
        perm = _LAW_OF_CLASS.get(str(attrs.get("permeability", "")).split("(", 1)[0])
        self.name = str(attrs["model"])
        self.exact = str(attrs["kinematics"]) != "linear"
        self.style = _style(self.exact, law, perm, self.name)
        self.problem = str(attrs.get("problem", ""))
        self.imposed = str(attrs.get("imposed", ""))
        self.loads = {key: attrs.get(key) for key in ("load", "pressure_drop", "flux")}

    def values(self, key: str) -> np.ndarray:
        return self._get(key)

    def scale(self, name: str | None) -> float:
        return 1.0 if name is None else self.scales[name]

    @property
    def tau(self) -> np.ndarray:
        """Output times over T_pe."""
        return self.t / self.scales["T_pe"]

    def describe(self) -> str:
        """The model and its loading, in the paper's groups (for titles)."""

        def group(value, scale):
            if isinstance(value, int | float | np.floating):
                return f"{float(value) / scale:.3g}"
            return "f(t)"

        M, q = self.scales["M"], self.scales["flux"]
        load = self.loads.get("load")
        parts = []
        if self.problem == "Consolidation":
            parts.append(rf"consolidation, $\sigma'^\star/\mathcal{{M}} = {group(load, M)}$")
        else:
            if self.imposed == "flux":
                value = group(self.loads.get("flux"), q)
                parts.append(rf"fluid-driven, $q^\star\mu L/(k_0\mathcal{{M}}) = {value}$")
            else:
                value = group(self.loads.get("pressure_drop"), M)
                parts.append(rf"fluid-driven, $\Delta p^\star/\mathcal{{M}} = {value}$")
            if load is not None and not (isinstance(load, int | float) and load == 0):
                parts.append(rf"$\sigma'^\star/\mathcal{{M}} = {group(load, M)}$")
        return f"{self.name}: " + ", ".join(parts)


def _runs(solutions, name: str) -> list[_Run]:
    if not isinstance(solutions, Sequence) or hasattr(solutions, "data_vars"):
        solutions = [solutions]  # one run (or something that _Run rejects)
    runs = [_Run(s, f"{name}[{i}]") for i, s in enumerate(solutions)]
    if not runs:
        raise ValueError(f"{name} must hold at least one solution, got an empty sequence")
    return runs


def deflection_history(
    solutions,
    quantity: str = "delta",
    *,
    time_scales: Sequence[str] = ("linear", "log"),
    axes=None,
    title: str | None = None,
    legend: bool = True,
):
    r"""Plot delta(t) (or another time series) of one or more runs (paper Figs. 5, 10).

    One panel per time axis: by default a linear one and a logarithmic one
    (the latter leaves out t = 0). Each run is drawn in its model's colour
    (:func:`model_style`).

    Parameters
    ----------
    solutions : Solution, xarray.Dataset, or a sequence of them
        Results of :func:`poromech.solve`, or their Datasets
        (``Solution.to_xarray()``, :func:`poromech.read_netcdf`).
    quantity : {"delta", "flux", "pressure_drop", "load"}
        The series: deflection :math:`\delta(t)/L` of the free edge, total flux
        :math:`q(t)` over :math:`k_0\mathcal{M}/(\mu L)` (Eq. 40), pressure drop
        or applied effective stress over :math:`\mathcal{M}`.
    time_scales : sequence of {"linear", "log"}
        The time axes, one panel each.
    axes : sequence of matplotlib Axes, optional
        Draw into these (one per time axis) instead of a new figure.
    title : str, optional
        Figure title.
    legend : bool
        Label the curves with the model names.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For an unknown quantity or time scale, no solutions, a solution without
        output times, or a wrong number of axes.
    TypeError
        If a solution is neither a Solution nor a Dataset of one.
    """
    if quantity not in SERIES:
        raise ValueError(f"quantity must be one of {', '.join(SERIES)}, got {quantity!r}")
    time_scales = list(time_scales)
    if not time_scales or any(s not in ("linear", "log") for s in time_scales):
        raise ValueError(
            f"time_scales must be a non-empty list of 'linear' and 'log', got {time_scales!r}"
        )
    runs = _runs(solutions, "solutions")
    fig, axes = _axes(axes, len(time_scales), "time scale", ncol=len(time_scales))
    ylabel, scale_name = SERIES[quantity]
    for ax, scale in zip(axes, time_scales, strict=False):
        for run in runs:
            tau = run.tau
            y = run.values(quantity) / run.scale(scale_name)
            keep = tau > 0 if scale == "log" else np.ones(tau.shape, dtype=bool)
            ax.plot(tau[keep], y[keep], **run.style)
        ax.set_xscale(scale)
        ax.set_xlabel(_TIME_LABEL)
        ax.set_ylabel(ylabel)
        _widen_flat_limits(ax)
    if legend:
        axes[0].legend(fontsize="small", frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def _axes(axes, count: int, what: str, ncol: int = 4):
    """A new figure with ``count`` panels, or the given axes checked."""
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


def default_times(solution) -> np.ndarray:
    """The output times :func:`profiles` draws by default [s].

    The paper's times t/T_pe = 0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1 that lie
    within the run, each replaced by the nearest output time, and the final
    output time when it is more than twice the last of them.

    Parameters
    ----------
    solution : Solution or xarray.Dataset

    Returns
    -------
    ndarray
        Increasing output times of the solution [s].
    """
    run = _Run(solution)
    return run.t[_default_indices(run)]


def _default_indices(run: _Run) -> np.ndarray:
    tau = run.tau
    wanted = [w for w in PAPER_TIMES if tau[0] <= w <= tau[-1] * (1 + 1e-9)]
    chosen = sorted({int(np.argmin(np.abs(tau - w))) for w in wanted})
    last = len(tau) - 1
    if not chosen or tau[last] > 2.0 * tau[chosen[-1]]:
        chosen.append(last)
    return np.array(sorted(set(chosen)), dtype=int)


def _shades(color, n: int) -> list:
    """n colours from light to dark around ``color`` (the paper's time sequence)."""
    from matplotlib.colors import LinearSegmentedColormap, to_rgb

    base = np.array(to_rgb(color))
    light = 1.0 - 0.22 * (1.0 - base)
    dark = 0.45 * base
    cmap = LinearSegmentedColormap.from_list("shades", [light, base, dark])
    return [cmap(v) for v in (np.linspace(0.0, 1.0, n) if n > 1 else [1.0])]


def profiles(
    solution,
    times: Sequence[float] | np.ndarray | None = None,
    fields: Sequence[str] = DEFAULT_FIELDS,
    *,
    axes=None,
    title: str | None = None,
    legend: bool = True,
):
    r"""Plot profiles of a run against the Lagrangian X at a few times (paper Figs. 4, 9).

    Curves go from light (early) to dark (late) in the model's colour; the
    intermediate models are dashed. For the linear model X is the paper's
    Lagrangian interpretation of x.

    Parameters
    ----------
    solution : Solution or xarray.Dataset
        A result of :func:`poromech.solve`, or its Dataset
        (``Solution.to_xarray()``, :func:`poromech.read_netcdf`).
    times : array_like, optional
        Times to draw [s], within the run; each is drawn at the nearest output
        time. Default: :func:`default_times` (the paper's t/T_pe = 0, 0.001,
        0.003, ..., 1 within the run).
    fields : sequence of str
        One panel each, from ``"phi"``, ``"J"``, ``"u_s"``, ``"sigma_xx"``,
        ``"sigma_yy"``, ``"p"``, ``"x"``, ``"v_s"``, ``"v_f"``. Default:
        porosity, displacement, effective stress and pressure.
    axes : sequence of matplotlib Axes, optional
        Draw into these (one per field) instead of a new figure.
    title : str, optional
        Figure title.
    legend : bool
        Label the curves with their times t/T_pe.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For an unknown field, times outside the run, a solution without
        output times, or a wrong number of axes.
    TypeError
        If ``solution`` is neither a Solution nor a Dataset of one.
    """
    run = _Run(solution)
    fields = list(fields)
    unknown = [f for f in fields if f not in SOLUTION_FIELDS]
    if unknown or not fields:
        raise ValueError(
            f"fields must be a non-empty list of {', '.join(SOLUTION_FIELDS)}, got {fields!r}"
        )
    if times is None:
        indices = _default_indices(run)
    else:
        indices = _nearest(run.t, times)
    fig, axes = _axes(axes, len(fields), "field")
    L = run.scales["L"]
    X = run.values("X")[indices] / L
    colors = _shades(run.style["color"], len(indices))
    tau = run.tau[indices]
    for ax, name in zip(axes, fields, strict=False):
        ylabel, scale_name = SOLUTION_FIELDS[name]
        Y = run.values(name)[indices] / run.scale(scale_name)
        for xr, yr, color, when in zip(X, Y, colors, tau, strict=True):
            ax.plot(
                xr,
                yr,
                color=color,
                linestyle=run.style["linestyle"],
                label=rf"$t/T_\mathrm{{pe}} = {when:.3g}$",
            )
        _widen_flat_limits(ax)
        ax.set_xlabel(r"Lagrangian coordinate $X/L$")
        ax.set_ylabel(ylabel)
        ax.set_xlim(0.0, 1.0)
    if legend:  # beside the last panel, clear of the curves
        axes[len(fields) - 1].legend(
            fontsize="x-small", frameon=False, loc="upper left", bbox_to_anchor=(1.0, 1.0)
        )
    if title:
        fig.suptitle(title)
    return fig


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


def solution_overview(
    solution,
    times: Sequence[float] | np.ndarray | None = None,
    fields: Sequence[str] = DEFAULT_FIELDS,
    *,
    title: str | None = None,
):
    r"""One figure of a run: delta(t) on linear and log time axes, and its profiles.

    The top row is :func:`deflection_history`, the bottom row :func:`profiles`.

    Parameters
    ----------
    solution : Solution or xarray.Dataset
        A result of :func:`poromech.solve`, or its Dataset.
    times : array_like, optional
        Times of the profiles [s] (see :func:`profiles`).
    fields : sequence of str
        The profiles, one panel each (see :func:`profiles`).
    title : str, optional
        Figure title; default: the model and its loading.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError, TypeError
        As :func:`profiles`.
    """
    run = _Run(solution)
    fields = list(fields)
    plt = _pyplot()
    ncol = max(len(fields), 2)
    fig = plt.figure(figsize=(3.2 * ncol, 5.8), layout="constrained")
    top, bottom = fig.subfigures(2, 1)
    history_axes = top.subplots(1, 2)
    deflection_history(solution, axes=history_axes, legend=False)
    for ax, scale in zip(history_axes, ("linear", "log"), strict=True):
        ax.set_title(f"{scale} time axis", loc="left", fontsize="medium")
    profiles(solution, times, fields, axes=bottom.subplots(1, len(fields), squeeze=False)[0])
    fig.suptitle(title if title is not None else run.describe())
    return fig


def close(fig) -> None:
    """Release a figure made by this module (pyplot keeps figures until closed)."""
    _pyplot().close(fig)


# --- the paper's figures -------------------------------------------------------------------------
#
# Each function below draws one kind of figure of the paper from poromech results
# (SteadyState, Solution or its Dataset, relaxation times) and returns the Figure;
# poromech.reproduce puts them together into Figs. 1-11.

#: Colour of the free edge x = delta in the schematic and the animations (paper Fig. 1).
EDGE_COLOR = "tab:orange"
#: Colour of the fluid arrows in the schematic (paper Fig. 1).
FLUID_COLOR = "tab:blue"
#: Colour map of the porosity in the animations.
POROSITY_CMAP = "viridis"

_LOAD_LABEL = {
    "consolidation": r"$|\sigma'^\star/\mathcal{M}|$",
    "fluid-driven": r"$\Delta p^\star/\mathcal{M}$",
}


def schematic():
    r"""The paper's Fig. 1: the confined sample, the permeable wall and the two loadings.

    (a) The relaxed sample of length L against the rigid permeable wall at
    x = L (thick dashed black), its free edge at x = delta(t) (dashed orange);
    (b) consolidation under an applied effective stress sigma'* < 0 (grey
    arrows) with the fluid squeezed out (wiggly blue arrows); (c) fluid-driven
    deformation under a pressure drop Delta p* > 0, a net flow from left to
    right (straight blue arrows).

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    from matplotlib.patches import FancyArrowPatch, Rectangle

    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.0), layout="constrained")
    titles = (
        "(a) relaxed, length $L$",
        r"(b) consolidation, $\sigma'^\star < 0$",
        r"(c) fluid-driven, $\Delta p^\star > 0$",
    )
    lefts = (0.0, 0.3, 0.2)  # position of the free edge delta in each panel
    for ax, title, delta, panel in zip(axes, titles, lefts, "abc", strict=True):
        ax.set_xlim(-0.55, 1.25)
        ax.set_ylim(-0.35, 1.25)
        ax.set_aspect("equal")
        ax.axis("off")
        ax.set_title(title, fontsize="medium")
        # lateral confinement: the rigid, impermeable side walls
        for y in (0.0, 1.0):
            ax.plot([-0.5, 1.05], [y, y], color="0.25", lw=2.5, solid_capstyle="butt")
        # the porous sample, between the free edge and the wall
        shade = "0.80" if panel == "a" else "0.62"
        ax.add_patch(Rectangle((delta, 0.0), 1.0 - delta, 1.0, color=shade, zorder=1))
        rng = np.random.default_rng(1)
        n = 60 if panel == "a" else 90
        gx = delta + (1.0 - delta) * rng.random(n)
        gy = rng.random(n)
        ax.scatter(gx, gy, s=9, color="0.35", zorder=2, linewidths=0)
        # the rigid permeable wall at x = L
        ax.plot([1.0, 1.0], [-0.05, 1.05], color="black", lw=3.5, ls="--", zorder=3)
        ax.text(1.0, -0.2, "$x = L$", ha="center", fontsize="small")
        # the free edge at x = delta(t), starting at delta(0) = 0
        ax.plot([delta, delta], [-0.05, 1.05], color=EDGE_COLOR, lw=1.8, ls="--", zorder=3)
        ax.text(
            delta,
            -0.2,
            r"$x = \delta(t)$" if delta else "$x = 0$",
            ha="center",
            fontsize="small",
            color=EDGE_COLOR,
        )
        if panel == "b":  # applied effective stress and fluid escaping at both ends
            for y in (0.2, 0.5, 0.8):
                ax.add_patch(
                    FancyArrowPatch(
                        (delta - 0.45, y),
                        (delta - 0.03, y),
                        arrowstyle="-|>",
                        mutation_scale=12,
                        color="0.3",
                        lw=1.8,
                        zorder=4,
                    )
                )
            for x0, direction in ((delta + 0.02, -1), (1.02, 1)):
                t = np.linspace(0.0, 0.2, 40)
                for y in (0.33, 0.67):
                    ax.plot(
                        x0 + direction * t,
                        y + 0.03 * np.sin(2 * np.pi * t / 0.07),
                        color=FLUID_COLOR,
                        lw=1.3,
                        zorder=5,
                    )
                    ax.add_patch(
                        FancyArrowPatch(
                            (x0 + direction * 0.18, y),
                            (x0 + direction * 0.23, y),
                            arrowstyle="-|>",
                            mutation_scale=10,
                            color=FLUID_COLOR,
                            zorder=5,
                        )
                    )
            ax.text(delta - 0.25, 1.08, r"$\sigma'^\star$", ha="center", fontsize="small")
        if panel == "c":  # a net flow from left to right
            for y in (0.2, 0.5, 0.8):
                ax.add_patch(
                    FancyArrowPatch(
                        (-0.45, y),
                        (1.22, y),
                        arrowstyle="-|>",
                        mutation_scale=12,
                        color=FLUID_COLOR,
                        lw=1.4,
                        zorder=4,
                    )
                )
            ax.text(-0.35, 1.08, r"$p = \Delta p^\star$", fontsize="small")
            ax.text(1.03, 1.08, "$p = 0$", fontsize="small")
        if panel == "a":
            ax.annotate(
                "", xy=(1.0, 1.12), xytext=(0.0, 1.12), arrowprops={"arrowstyle": "<->", "lw": 1.0}
            )
            ax.text(0.5, 1.15, "$L$", ha="center", fontsize="small")
    return fig


def _load_values(state) -> np.ndarray:
    """The loads of a state, one per curve, in the paper's groups (consolidation: sigma'*/M)."""
    mat = state.model.material
    if type(state.problem).__name__ == "Consolidation":
        return np.atleast_1d(np.asarray(state.load, dtype=float)) / mat.M
    return np.atleast_1d(np.asarray(state.pressure_drop, dtype=float)) / mat.M


def _load_label(state, value: float) -> str:
    if type(state.problem).__name__ == "Consolidation":
        return rf"$\sigma'^\star/\mathcal{{M}} = {value:.3g}$"
    return rf"$\Delta p^\star/\mathcal{{M}} = {value:.3g}$"


def _grid(nrow: int, ncol: int, axes, what: str, width: float = 3.0, height: float = 2.1):
    """A rows x columns grid of new axes (rows share y), or the given one checked."""
    if axes is None:
        plt = _pyplot()
        fig, grid = plt.subplots(
            nrow,
            ncol,
            figsize=(width * ncol + 1.2, height * nrow),
            squeeze=False,
            sharex=True,
            sharey="row",
            layout="constrained",
        )
        return fig, grid
    grid = np.asarray(axes, dtype=object)
    if grid.shape != (nrow, ncol):
        raise ValueError(f"axes must be a {nrow} x {ncol} grid of Axes ({what}), got {grid.shape}")
    return grid[0, 0].figure, grid


def load_profiles(
    states: Sequence,
    fields: Sequence[str] = DEFAULT_FIELDS,
    *,
    axes=None,
    legend: bool = True,
):
    r"""Steady profiles at several loads, one column per model (paper Figs. 2 and 7).

    Rows are the fields (porosity, displacement, effective stress and pressure
    by default), plotted against the Lagrangian coordinate X (for the linear
    model the paper's Lagrangian interpretation); within a panel the loads go
    from light (smallest) to dark (largest) in the model's colour.

    Parameters
    ----------
    states : sequence of SteadyState
        One per column, each computed for a 1-D array of loads (or one load).
    fields : sequence of str
        The rows, from the names :func:`steady_profiles` takes.
    axes : 2-D array of Axes, optional
        A ``len(fields) x len(states)`` grid to draw into.
    legend : bool
        Label the loads beside the last column.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For no states, an unknown field or a wrong grid of axes.
    """
    states = list(states)
    if not states:
        raise ValueError("states must hold at least one SteadyState, got an empty sequence")
    fields = list(fields)
    unknown = [f for f in fields if f not in _FIELDS]
    if unknown or not fields:
        raise ValueError(f"fields must be a non-empty list of {', '.join(_FIELDS)}, got {fields!r}")
    fig, grid = _grid(len(fields), len(states), axes, "fields x states")
    for j, state in enumerate(states):
        mat = state.model.material
        style = model_style(state.model)
        loads = _load_values(state)
        X = np.reshape(state.fields.X, (-1, np.shape(state.fields.X)[-1])) / mat.L
        order = np.argsort(np.abs(loads))
        colors = _shades(style["color"], len(loads))
        for i, name in enumerate(fields):
            ax = grid[i, j]
            ylabel, scale_name = _FIELDS[name]
            scale = 1.0 if scale_name is None else getattr(mat, scale_name)
            Y = np.reshape(getattr(state.fields, name), X.shape) / scale
            for rank, k in enumerate(order):
                ax.plot(
                    X[k],
                    Y[k],
                    color=colors[rank],
                    linestyle=style["linestyle"],
                    label=_load_label(state, loads[k]),
                )
            _widen_flat_limits(ax)
            ax.set_xlim(0.0, 1.0)
            if j == 0:
                ax.set_ylabel(ylabel)
            if i == len(fields) - 1:
                ax.set_xlabel(r"$X/L$")
        grid[0, j].set_title(state.model.name, color=style["color"], fontsize="medium")
    if legend:
        grid[0, -1].legend(
            fontsize="x-small", frameon=False, loc="upper left", bbox_to_anchor=(1.0, 1.0)
        )
    return fig


def _reference(run: _Run) -> np.ndarray:
    """The Lagrangian coordinate of the nodes at each time, over L.

    Exact kinematics: X = x - u_s. Linear kinematics: the paper's Lagrangian
    interpretation, the fixed coordinate of the linear model read as X.
    """
    key = "X" if run.exact else "x"
    return run.values(key) / run.scales["L"]


def profiles_grid(
    solutions,
    times: Sequence[float] | np.ndarray | None = None,
    fields: Sequence[str] = DEFAULT_FIELDS,
    *,
    axes=None,
    legend: bool = True,
):
    r"""Profiles of several runs at the paper's times, one column per run (Figs. 4 and 9).

    Rows are the fields, plotted against the Lagrangian coordinate X: X = x - u_s
    under exact kinematics and, for the linear model, the paper's Lagrangian
    interpretation (its fixed coordinate read as X). Times go from light to
    dark in each model's colour.

    Parameters
    ----------
    solutions : sequence of Solution or xarray.Dataset
        One per column.
    times : array_like, optional
        Times to draw [s] (the nearest output times); default
        :func:`default_times` of each run.
    fields : sequence of str
        The rows, from the names :func:`profiles` takes.
    axes : 2-D array of Axes, optional
        A ``len(fields) x len(solutions)`` grid to draw into.
    legend : bool
        Label the times beside the last column.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For an unknown field, times outside a run or a wrong grid of axes.
    TypeError
        If a solution is neither a Solution nor a Dataset of one.
    """
    runs = _runs(solutions, "solutions")
    fields = list(fields)
    unknown = [f for f in fields if f not in SOLUTION_FIELDS]
    if unknown or not fields:
        raise ValueError(
            f"fields must be a non-empty list of {', '.join(SOLUTION_FIELDS)}, got {fields!r}"
        )
    fig, grid = _grid(len(fields), len(runs), axes, "fields x solutions")
    for j, run in enumerate(runs):
        idx = _default_indices(run) if times is None else _nearest(run.t, times)
        X = _reference(run)[idx]
        colors = _shades(run.style["color"], len(idx))
        for i, name in enumerate(fields):
            ax = grid[i, j]
            ylabel, scale_name = SOLUTION_FIELDS[name]
            Y = run.values(name)[idx] / run.scale(scale_name)
            for xr, yr, color, when in zip(X, Y, colors, run.tau[idx], strict=True):
                ax.plot(
                    xr,
                    yr,
                    color=color,
                    linestyle=run.style["linestyle"],
                    label=rf"$t/T_\mathrm{{pe}} = {when:.3g}$",
                )
            _widen_flat_limits(ax)
            ax.set_xlim(0.0, 1.0)
            if j == 0:
                ax.set_ylabel(ylabel)
            if i == len(fields) - 1:
                ax.set_xlabel(r"$X/L$")
        grid[0, j].set_title(run.name, color=run.style["color"], fontsize="medium")
    if legend:
        grid[0, -1].legend(
            fontsize="x-small", frameon=False, loc="upper left", bbox_to_anchor=(1.0, 1.0)
        )
    return fig


def relaxation_history(
    solutions,
    steady: Sequence[float] | None = None,
    *,
    left: str = "delta",
    taus: Sequence[float] | None = None,
    floor: float = 1e-5,
    axes=None,
):
    r"""The approach of delta(t) to delta* on a linear and a semilogarithmic scale (Figs. 5, 10).

    The right panel is the relative difference :math:`(\delta^\star-\delta(t))/\delta^\star`
    on a logarithmic axis, where an exponential relaxation is a straight line;
    the left panel is :math:`\delta(t)/L` (``left="delta"``, Fig. 5, with
    delta* dotted) or the same relative difference on a linear axis
    (``left="relative"``, Fig. 10).

    Parameters
    ----------
    solutions : sequence of Solution or xarray.Dataset
        The runs, each drawn in its model's colour.
    steady : sequence of float, optional
        delta* [m] of each run. Default: the exact steady state
        (:func:`poromech.steady_state`) for a Solution, the last deflection
        for a Dataset.
    left : {"delta", "relative"}
        What the left panel shows.
    taus : sequence of float, optional
        Relaxation times [s]; each adds :math:`e^{-(t-t_0)/\tau}` as a thin
        dotted guide in the right panel, matched to the run at the time t_0
        where its relative difference is 1e-2.
    floor : float
        Lower limit of the logarithmic axis.
    axes : pair of Axes, optional
        Draw into these.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For an unknown ``left``, or ``steady``/``taus`` of the wrong length.
    TypeError
        If a solution is neither a Solution nor a Dataset of one.
    """
    if left not in ("delta", "relative"):
        raise ValueError(f"left must be 'delta' or 'relative', got {left!r}")
    runs = _runs(solutions, "solutions")
    raw = solutions if isinstance(solutions, Sequence) else [solutions]
    for name, seq in (("steady", steady), ("taus", taus)):
        if seq is not None and len(seq) != len(runs):
            raise ValueError(
                f"{name} must hold one value per solution ({len(runs)}), got {len(seq)}"
            )
    if steady is None:
        steady = []
        for data, run in zip(raw, runs, strict=True):
            if hasattr(data, "profile_names") and not hasattr(data, "data_vars"):
                from poromech.steady import steady_state

                steady.append(float(steady_state(data.model, data.problem, points=2).delta))
            else:
                steady.append(float(run.values("delta")[-1]))
    fig, axes = _axes(axes, 2, "panel", ncol=2)
    for run, d_star, k in zip(runs, steady, range(len(runs)), strict=True):
        tau = run.tau
        delta = run.values("delta")
        rel = (d_star - delta) / d_star
        L = run.scales["L"]
        if left == "delta":
            axes[0].plot(tau, delta / L, **run.style)
            axes[0].axhline(d_star / L, color=run.style["color"], lw=0.8, ls=":")
        else:
            axes[0].plot(tau, rel, **run.style)
        keep = np.abs(rel) > 0
        axes[1].plot(tau[keep], np.abs(rel[keep]), **run.style)
        if taus is not None:
            below = np.nonzero(np.abs(rel) < 1e-2)[0]
            if below.size:
                t0 = tau[below[0]]
                tt = np.linspace(t0, tau[-1], 50)
                guide = np.abs(rel[below[0]]) * np.exp(-(tt - t0) * run.scales["T_pe"] / taus[k])
                axes[1].plot(tt, guide, color="black", lw=0.8, ls=":")
    axes[0].set_ylabel(
        r"$\delta/L$" if left == "delta" else r"$(\delta^\star-\delta)/\delta^\star$"
    )
    axes[1].set_ylabel(r"$|\delta^\star-\delta|/\delta^\star$")
    axes[1].set_yscale("log")
    axes[1].set_ylim(floor, 1.5)
    for ax in axes[:2]:
        ax.set_xlabel(_TIME_LABEL)
        ax.set_xlim(0.0, max(run.tau[-1] for run in runs))
    axes[0].legend(fontsize="small", frameon=False)
    return fig


def _curves(ax_lin, ax_ratio, x, curves, reference: int | None):
    """Values against x on a linear axis, and their ratio to ``curves[reference]`` on a log one."""
    ref = None if reference is None else np.asarray(curves[reference][1], dtype=float)
    for style, y in curves:
        y = np.asarray(y, dtype=float)
        ax_lin.plot(x, y, **style)
        if ref is not None:
            ok = (ref != 0) & np.isfinite(ref) & np.isfinite(y)
            ratio = np.full(y.shape, np.nan)
            ratio[ok] = y[ok] / ref[ok]
            ax_ratio.plot(x, ratio, **style)
    ax_ratio.set_yscale("log")


def _reference_index(names: Sequence[str], reference: str) -> int:
    if reference not in names:
        raise ValueError(
            f"reference must name one of the models drawn ({', '.join(names)}), got {reference!r}"
        )
    return list(names).index(reference)


def steady_sweep(
    states: Sequence,
    quantity: str = "delta",
    *,
    reference: str = "linear",
    magnitude: bool = False,
    axes=None,
    legend: bool = True,
):
    r"""A steady quantity against the load, and its ratio to a reference model (Figs. 3, 8).

    Left: delta*/L or q* mu L/(k0 M) against the load (sigma'*/M for
    consolidation, Delta p*/M for fluid-driven deformation); right: its ratio
    to the reference model's on a logarithmic axis.

    Parameters
    ----------
    states : sequence of SteadyState
        One per model, each computed for the same 1-D array of loads; one of
        them must be the reference model.
    quantity : {"delta", "flux", "pressure_drop"}
        What to plot.
    reference : str
        Name of the model the ratios are taken to.
    magnitude : bool
        Plot against the magnitude of the load.
    axes : pair of Axes, optional
        Draw into these.
    legend : bool
        Label the models.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For no states, an unknown quantity or reference, or different loads.
    """
    states = list(states)
    if not states:
        raise ValueError("states must hold at least one SteadyState, got an empty sequence")
    labels = {
        "delta": (r"$\delta^\star/L$", "L"),
        "flux": (r"$q^\star\mu L/(k_0\mathcal{M})$", "flux_scale"),
        "pressure_drop": (r"$\Delta p^\star/\mathcal{M}$", "M"),
    }
    if quantity not in labels:
        raise ValueError(f"quantity must be one of {', '.join(labels)}, got {quantity!r}")
    x = _load_values(states[0])
    for s in states[1:]:
        if not np.array_equal(_load_values(s), x):
            raise ValueError("states must all be computed for the same loads")
    ref = _reference_index([s.model.name for s in states], reference)
    ylabel, scale_name = labels[quantity]
    curves = []
    for s in states:
        scale = getattr(s.model.material, scale_name)
        curves.append((model_style(s.model), np.atleast_1d(getattr(s, quantity)) / scale))
    fig, axes = _axes(axes, 2, "panel", ncol=2)
    xs = np.abs(x) if magnitude else x
    _curves(axes[0], axes[1], xs, curves, ref)
    consolidation = type(states[0].problem).__name__ == "Consolidation"
    xlabel = (
        (_LOAD_LABEL["consolidation"] if magnitude else r"$\sigma'^\star/\mathcal{M}$")
        if consolidation
        else _LOAD_LABEL["fluid-driven"]
    )
    short = {"delta": r"\delta^\star", "flux": r"q^\star", "pressure_drop": r"\Delta p^\star"}
    axes[0].set_ylabel(ylabel)
    axes[1].set_ylabel(rf"${short[quantity]}/{short[quantity]}_\mathrm{{{reference}}}$")
    for ax in axes[:2]:
        ax.set_xlabel(xlabel)
    if legend:
        axes[0].legend(fontsize="small", frameon=False)
    return fig


def timescale_sweep(
    models: Sequence,
    loads,
    taus,
    *,
    problem: str = "consolidation",
    reference: str = "linear",
    axes=None,
    legend: bool = True,
):
    r"""Relaxation time against the load, and its ratio to a reference model (Figs. 6, 11).

    Left: tau/T_pe against |sigma'*/M| (consolidation) or Delta p*/M
    (fluid-driven deformation) on linear axes; right: tau/tau_reference on a
    logarithmic axis.

    Parameters
    ----------
    models : sequence of Model
        One per curve.
    loads : array_like
        The loads in the paper's groups (|sigma'*|/M or Delta p*/M), shape (n,).
    taus : array_like
        Relaxation times [s] (:func:`poromech.relaxation_time`), shape
        ``(len(models), n)``; NaN where none was computed.
    problem : {"consolidation", "fluid-driven"}
        Labels the load axis.
    reference : str
        Name of the model the ratios are taken to.
    axes : pair of Axes, optional
        Draw into these.
    legend : bool
        Label the models.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For shapes that do not match, an unknown problem or reference.
    """
    models = list(models)
    loads = np.asarray(loads, dtype=float)
    taus = np.asarray(taus, dtype=float)
    if problem not in _LOAD_LABEL:
        raise ValueError(f"problem must be one of {', '.join(_LOAD_LABEL)}, got {problem!r}")
    if loads.ndim != 1 or taus.shape != (len(models), loads.size) or not models:
        raise ValueError(
            f"taus must have shape (len(models), len(loads)) = ({len(models)}, {loads.size}), "
            f"got {taus.shape}"
        )
    ref = _reference_index([m.name for m in models], reference)
    curves = [(model_style(m), t / m.material.T_pe) for m, t in zip(models, taus, strict=True)]
    fig, axes = _axes(axes, 2, "panel", ncol=2)
    _curves(axes[0], axes[1], loads, curves, ref)
    axes[0].set_ylabel(r"$\tau/T_\mathrm{pe}$")
    axes[1].set_ylabel(rf"$\tau/\tau_\mathrm{{{reference}}}$")
    for ax in axes[:2]:
        ax.set_xlabel(_LOAD_LABEL[problem])
    if legend:
        axes[0].legend(fontsize="small", frameon=False)
    return fig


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
            fig.savefig(path, dpi=dpi)
            paths.append(path)
            # the layout is done: keep it for the other formats instead of solving it again
            fig.set_layout_engine("none")
    finally:
        close(fig)
    return paths


# --- animations ----------------------------------------------------------------------------------


def _frame_indices(run: _Run, frames: int) -> np.ndarray:
    """Output times of the frames: t = 0, then log-spaced (the layers grow as sqrt t)."""
    t = run.t
    positive = t[t > 0]
    if positive.size == 0 or frames < 2:
        return np.arange(t.size)[:1]
    wanted = np.geomspace(max(positive[0], 1e-4 * t[-1]), t[-1], frames - 1)
    idx = [int(np.argmin(np.abs(t - w))) for w in wanted]
    return np.unique([0, *idx])


def animate(
    solution,
    path,
    *,
    frames: int = 60,
    fps: int = 12,
    dpi: int = 90,
    material_lines: int = 21,
    fields: Sequence[str] = ("phi", "sigma_xx", "p"),
):
    r"""Write an animation of a run: the sample with material lines, beside its profiles.

    Left: the sample between the free edge x = delta(t) (dashed orange) and
    the permeable wall x = L (thick dashed black), coloured by the porosity,
    with ``material_lines`` lines that move with the solid (equally spaced in
    the Lagrangian X). Right: the profiles of ``fields`` against X at the
    current time (for the linear model, its Lagrangian interpretation), over
    the initial and final profiles in grey. Frames are log-spaced in time.

    Parameters
    ----------
    solution : Solution or xarray.Dataset
        A result of :func:`poromech.solve`, with output times that resolve
        the run (for example 100 log-spaced ones).
    path : str or pathlib.Path
        Output file: ``.gif`` (Pillow) or ``.mp4`` (needs ffmpeg).
    frames : int
        Number of frames (at most the number of output times).
    fps : int
        Frames per second.
    dpi : int
        Resolution.
    material_lines : int
        Number of material lines drawn.
    fields : sequence of str
        The profiles beside the sample.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ValueError
        For an unknown suffix, mp4 without ffmpeg, or an unknown field.
    """
    from pathlib import Path

    from matplotlib import animation as mpl_animation
    from matplotlib.colors import Normalize

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".gif":
        writer = mpl_animation.PillowWriter(fps=fps)
    elif suffix == ".mp4":
        if not mpl_animation.writers.is_available("ffmpeg"):
            raise ValueError(f"path: writing {path.name!r} needs ffmpeg, which is not available")
        writer = mpl_animation.FFMpegWriter(fps=fps)
    else:
        raise ValueError(f"path must end in .gif or .mp4, got {str(path)!r}")
    fields = list(fields)
    unknown = [f for f in fields if f not in SOLUTION_FIELDS]
    if unknown or not fields:
        raise ValueError(
            f"fields must be a non-empty list of {', '.join(SOLUTION_FIELDS)}, got {fields!r}"
        )
    run = _Run(solution)
    plt = _pyplot()
    L = run.scales["L"]
    idx = _frame_indices(run, frames)
    ref = _reference(run)  # Lagrangian X / L at the nodes
    if run.exact:
        pos = run.values("x") / L
    else:  # the Lagrangian interpretation: the point X sits at X + u_s(X)
        pos = ref + run.values("u_s") / L
    phi = run.values("phi")
    norm = Normalize(float(np.min(phi)), float(np.max(phi)))
    marks = np.linspace(0.0, 1.0, material_lines)

    fig = plt.figure(figsize=(10.0, 4.2), layout="constrained")
    left, right = fig.subfigures(1, 2, width_ratios=[1.25, 1.0])
    ax = left.subplots()
    side = right.subplots(len(fields), 1, sharex=True, squeeze=False)[:, 0]
    mappable = plt.cm.ScalarMappable(norm=norm, cmap=POROSITY_CMAP)
    left.colorbar(mappable, ax=ax, label=r"porosity $\phi_f$", location="bottom", shrink=0.8)
    left.suptitle(run.describe(), fontsize="medium")
    clock = ax.text(0.0, 1.17, "", fontsize="medium")
    lines = []
    for a, name in zip(side, fields, strict=True):
        ylabel, scale_name = SOLUTION_FIELDS[name]
        values = run.values(name) / run.scale(scale_name)
        for k, shade in ((0, "0.8"), (-1, "0.55")):
            a.plot(ref[k], values[k], color=shade, lw=0.9)
        (line,) = a.plot([], [], color=run.style["color"], linestyle=run.style["linestyle"])
        lines.append((line, values))
        lo, hi = float(np.min(values)), float(np.max(values))
        pad = 0.06 * (hi - lo) if hi > lo else 0.05 * max(abs(hi), 1.0)
        a.set_ylim(lo - pad, hi + pad)
        a.set_ylabel(ylabel, fontsize="small")
        a.tick_params(labelsize="small")
    side[-1].set_xlabel(r"Lagrangian coordinate $X/L$")
    side[-1].set_xlim(0.0, 1.0)

    xs = np.linspace(0.0, 1.0, 400)  # resampling of the porosity across the sample
    image = ax.imshow(
        np.zeros((1, xs.size)),
        extent=(0.0, 1.0, 0.0, 1.0),
        aspect="auto",
        cmap=POROSITY_CMAP,
        norm=norm,
        origin="lower",
        interpolation="bilinear",
    )
    from matplotlib.collections import LineCollection

    material = LineCollection([], colors="white", linewidths=0.8, alpha=0.9)
    ax.add_collection(material)
    for y in (0.0, 1.0):
        ax.plot([-0.05, 1.05], [y, y], color="0.25", lw=2.5)
    ax.plot([1.0, 1.0], [-0.08, 1.08], color="black", lw=3.5, ls="--")
    (edge,) = ax.plot([0.0, 0.0], [-0.08, 1.08], color=EDGE_COLOR, lw=1.8, ls="--")
    ax.set_xlim(-0.05, 1.08)
    ax.set_ylim(-0.15, 1.3)
    ax.set_yticks([])
    ax.set_xlabel(r"position $x/L$")

    def draw(frame: int):
        k = idx[frame]
        x = pos[k]
        image.set_data(np.interp(x[0] + (x[-1] - x[0]) * xs, x, phi[k])[None, :])
        image.set_extent((x[0], x[-1], 0.0, 1.0))
        xm = np.interp(marks, ref[k], x)
        material.set_segments([[(v, 0.0), (v, 1.0)] for v in xm])
        edge.set_xdata([x[0], x[0]])
        delta = run.values("delta")[k] / L
        clock.set_text(
            f"t/T_pe = {run.tau[k]:.3g}     \N{GREEK SMALL LETTER DELTA}/L = {delta:.3f}"
        )
        for line, values in lines:
            line.set_data(ref[k], values[k])
        return []

    draw(len(idx) - 1)
    fig.canvas.draw()  # lay the figure out once, with the longest title, then keep it
    fig.set_layout_engine("none")
    anim = mpl_animation.FuncAnimation(fig, draw, frames=len(idx), blit=False)
    try:
        anim.save(path, writer=writer, dpi=dpi)
    finally:
        close(fig)
    return path


def sweep_curves(
    models: Sequence,
    x,
    values,
    *,
    xlabel: str,
    ylabel: str,
    ratio_label: str | None = None,
    reference: str = "linear",
    axes=None,
    legend: bool = True,
):
    r"""Any swept quantity against a load, and its ratio to a reference model (Figs. 3, 6, 8, 11).

    The general form of :func:`steady_sweep` and :func:`timescale_sweep`, for
    values already in the units to be shown, such as the variables of a
    :func:`poromech.sweep.sweep` Dataset.

    Parameters
    ----------
    models : sequence of Model
        One per curve, styled by :func:`model_style`.
    x : array_like
        The loads, shape (n,).
    values : array_like
        Shape ``(len(models), n)``; NaN where a point failed.
    xlabel, ylabel : str
        Axis labels (the ratio panel shares ``xlabel``).
    ratio_label : str, optional
        Label of the ratio axis; default ``ylabel`` over the reference's.
    reference : str
        Name of the model the ratios are taken to.
    axes : pair of Axes, optional
        Draw into these.
    legend : bool
        Label the models.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For shapes that do not match or an unknown reference.
    """
    models = list(models)
    x = np.asarray(x, dtype=float)
    values = np.asarray(values, dtype=float)
    if x.ndim != 1 or values.shape != (len(models), x.size) or not models:
        raise ValueError(
            f"values must have shape (len(models), len(x)) = ({len(models)}, {x.size}), "
            f"got {values.shape}"
        )
    ref = _reference_index([m.name for m in models], reference)
    fig, axes = _axes(axes, 2, "panel", ncol=2)
    _curves(
        axes[0], axes[1], x, [(model_style(m), v) for m, v in zip(models, values, strict=True)], ref
    )
    axes[0].set_ylabel(ylabel)
    axes[1].set_ylabel(ratio_label or f"ratio to {reference}")
    for ax in axes[:2]:
        ax.set_xlabel(xlabel)
    if legend:
        axes[0].legend(fontsize="small", frameon=False)
    return fig

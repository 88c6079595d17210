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
    return _style(
        model.exact,
        type(model.elasticity).__name__,
        type(model.permeability).__name__,
        model.name,
    )


def _style(exact: bool, elasticity: str, permeability: str, label: str) -> dict:
    """The paper's line style from the kinematics and the class names of the laws."""
    if not exact:
        color = LINEAR_COLOR
    elif permeability == "Constant":
        color = CONSTANT_K_COLOR
    elif permeability == "KozenyCarman":
        color = KOZENY_CARMAN_COLOR
    else:
        color = OTHER_COLOR
    dashed = exact and elasticity == "LinearElastic"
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
        law = str(attrs.get("elasticity", "")).split("(", 1)[0]
        perm = str(attrs.get("permeability", "")).split("(", 1)[0]
        self.name = str(attrs["model"])
        self.style = _style(str(attrs["kinematics"]) != "linear", law, perm, self.name)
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

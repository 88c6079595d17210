"""Swept quantities against a load and their ratio to a reference model (Figs. 3, 6, 8, 11)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from poromech.plot.figures import _grid
from poromech.plot.style import model_style


def sweep_curves(
    models: Sequence,
    x=None,
    values=None,
    *,
    xlabel: str | None = None,
    ylabel: str | Sequence[str] | None = None,
    ratio_label: str | Sequence[str] | None = None,
    reference: str = "linear",
    axes=None,
    legend: bool = True,
    palette: str = "paper",
):
    r"""Swept quantities against a load, and their ratio to a reference model (Figs. 3, 6, 8, 11).

    One row per quantity: on the left the values against ``x`` on linear
    axes, on the right their ratio to the reference model's on a logarithmic
    axis. Each model is drawn in its style (:func:`~poromech.plot.model_style`).
    The values are in the units to be shown, for example the variables of a
    :func:`poromech.sweep.sweep` Dataset over their scales (Fig. 8 is two rows:
    delta*/L and q* mu L/(k0 M) against Delta p*/M).

    Parameters
    ----------
    models : sequence of Model
        One per curve.
    x : array_like
        The loads, shape (n,).
    values : array_like
        Shape ``(len(models), n)`` for one quantity, or ``(rows, len(models), n)``;
        NaN where a point failed.
    xlabel : str
        Label of the load axis (of both panels of a row).
    ylabel : str or sequence of str
        Label of each row's values.
    ratio_label : str or sequence of str, optional
        Label of each row's ratio axis; default "ratio to" the reference.
    reference : str
        Name of the model the ratios are taken to.
    axes : array of Axes, optional
        A ``rows x 2`` grid (or a pair for one row) to draw into.
    legend : bool
        Label the models (in the first panel).
    palette : {"paper", "colorblind"}
        The paper's colours, or colour-blind-safe ones (:mod:`~poromech.plot.style`).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For shapes that do not match, labels not one per row, an unknown
        reference or palette.
    """
    if hasattr(models, "dims"):  # an xarray object: a sweep's result, not the paper's arrays
        raise TypeError(
            "sweep_curves draws the paper's figures from models, loads and values; draw a "
            "sweep's result (a Dataset or one of its variables) with plot.sweep_result"
        )
    missing = [n for n, v in (("x", x), ("values", values), ("xlabel", xlabel),
                              ("ylabel", ylabel)) if v is None]  # fmt: skip
    if missing:
        raise TypeError(f"sweep_curves needs {', '.join(missing)} (see its docstring)")
    models = list(models)
    x = np.asarray(x, dtype=float)
    values = np.asarray(values, dtype=float)
    one = values.ndim == 2
    rows = values[None] if one else values
    if x.ndim != 1 or rows.ndim != 3 or rows.shape[1:] != (len(models), x.size) or not models:
        raise ValueError(
            f"values must have shape (len(models), len(x)) = ({len(models)}, {x.size}) "
            f"or (rows, {len(models)}, {x.size}), got {values.shape}"
        )
    nrow = rows.shape[0]
    ylabels = _per_row(ylabel, nrow, "ylabel")
    if ratio_label is None:
        ratio_label = [f"ratio to {reference}"] * nrow
    ratio_labels = _per_row(ratio_label, nrow, "ratio_label")
    names = [m.name for m in models]
    if reference not in names:
        raise ValueError(
            f"reference must name one of the models drawn ({', '.join(names)}), got {reference!r}"
        )
    ref = names.index(reference)
    width = 3.2 if nrow > 1 else 2.6  # one row: 6.4 x 2.8 in; Fig. 8: 7.6 x 5.6 in
    fig, grid = _grid(
        nrow, 2, axes, "rows x (values, ratio)", width=width, sharey=False, height=2.8
    )
    styles = [model_style(m, palette) for m in models]
    for row, ax_lin, ax_ratio, label, rlabel in zip(
        rows, grid[:, 0], grid[:, 1], ylabels, ratio_labels, strict=True
    ):
        base = row[ref]
        for style, y in zip(styles, row, strict=True):
            ax_lin.plot(x, y, **style)
            ok = (base != 0) & np.isfinite(base) & np.isfinite(y)
            ratio = np.full(y.shape, np.nan)
            ratio[ok] = y[ok] / base[ok]
            ax_ratio.plot(x, ratio, **style)
        ax_ratio.set_yscale("log")
        ax_lin.set_ylabel(label)
        ax_ratio.set_ylabel(rlabel)
    for ax in grid[-1]:
        ax.set_xlabel(xlabel)
    if legend:
        grid[0, 0].legend(fontsize="small", frameon=False)
    return fig


def _per_row(labels, nrow: int, name: str) -> list[str]:
    labels = [labels] if isinstance(labels, str) else list(labels)
    if len(labels) != nrow:
        raise ValueError(f"{name} must hold one label per row ({nrow}), got {len(labels)}")
    return labels


def sweep_result(data, y: str | None = None, *, x: str | None = None, ax=None):
    """A sweep's result (:func:`poromech.sweep`, ``poromech sweep``): one variable against
    the first swept axis, a curve per value of the second (the failed points left out).

    Parameters
    ----------
    data : xarray.Dataset or xarray.DataArray
        The sweep's Dataset (its ``error`` variable marks the failed points) or one of its
        variables; at most two swept axes.
    y : str, optional
        The variable of a Dataset (default: its first numeric one).
    x : str, optional
        The axis along the horizontal (default: the first numeric one).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For a variable that is not there, more than two axes, or an unknown ``x``.
    """
    import matplotlib.pyplot as plt

    failed = None
    if hasattr(data, "data_vars"):  # a Dataset
        numeric = [n for n, v in data.data_vars.items() if v.dtype.kind in "fiu" and v.ndim]
        if y is None and not numeric:
            raise ValueError("the sweep holds no numeric variable to draw")
        name = numeric[0] if y is None else y
        if name not in data.data_vars:
            raise ValueError(f"y = {name!r} is not a variable of the sweep ({', '.join(numeric)})")
        if "error" in data.data_vars:
            failed = data["error"] != ""
        da = data[name]
    else:
        da = data
    if da.ndim not in (1, 2):
        raise ValueError(
            f"{da.name} has {da.ndim} swept axes ({', '.join(da.dims)}); select down to two "
            "with .sel(...) first"
        )
    if failed is not None:
        da = da.where(~failed)
    if x is None:
        numeric_dims = [d for d in da.dims if d in da.coords and da[d].dtype.kind in "fiu"]
        x = (numeric_dims or list(da.dims))[0]
    if x not in da.dims:
        raise ValueError(f"x = {x!r} is not an axis of {da.name} ({', '.join(da.dims)})")
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.0, 4.0), layout="constrained")
    else:
        fig = ax.figure
    hue = next((d for d in da.dims if d != x), None)
    da.plot.line(x=x, hue=hue, ax=ax, marker="o", add_legend=hue is not None)
    if ax.get_legend() is not None:
        ax.get_legend().set_title(hue)  # (the axis' name, not its long description)
    ax.set_title(da.attrs.get("long_name", da.name or ""))
    return fig

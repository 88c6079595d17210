"""The Dataset of a sweep: one dimension per swept parameter, NaN where a point failed."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from poromech.sweep.points import PARAMETERS
from poromech.sweep.tasks import Outcome, Output


def assemble(axes, fixed, key_of, results: Mapping[str, Outcome], task: str, builtin: bool):
    """One Dataset of all the points: a dimension per axis, NaN where a point failed."""
    import xarray as xr

    shape = tuple(len(v) for v in axes.values())
    dims = tuple(axes)
    templates: dict[str, Output] = {}
    arrays: dict[str, np.ndarray] = {}
    error = np.full(shape, "", dtype=object)
    for index, key in key_of.items():
        outcome = results.get(key)
        if outcome is None:
            error[index] = "not computed"
            continue
        error[index] = outcome.error
        for name, out in outcome.outputs.items():
            if name not in templates:
                templates[name] = out
                arrays[name] = np.full(shape + out.data.shape, np.nan)
            t = templates[name]
            if out.dims != t.dims or out.data.shape != t.data.shape:
                raise ValueError(
                    f"output {name!r} has dimensions {out.dims} and shape {out.data.shape} at "
                    f"one point but {t.dims} and {t.data.shape} at another"
                )
            arrays[name][index] = out.data

    def attrs_of(name: str) -> dict:
        if not builtin or name not in PARAMETERS:
            return {}
        units, long_name = PARAMETERS[name]
        return {"units": units, "long_name": long_name} if units else {"long_name": long_name}

    coords: dict[str, Any] = {}
    for name, values in axes.items():
        coords[name] = xr.Variable(name, np.asarray(values), attrs_of(name))
    for name, value in fixed.items():
        coords[name] = xr.Variable((), np.asarray(value), attrs_of(name))
    data_vars = {}
    for name, t in templates.items():
        data_vars[name] = xr.Variable(dims + t.dims, arrays[name], t.attrs)
        for d, (values, attrs) in t.coords.items():
            coords.setdefault(d, xr.Variable(d, values, attrs))
    data_vars["error"] = xr.Variable(
        dims, error.astype(str), {"long_name": "error of the point ('' if none)"}
    )
    return xr.Dataset(data_vars, coords=coords, attrs={"task": task})

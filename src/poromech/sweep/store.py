"""The store: a directory of finished points, written as they finish, read to resume.

The format (version 1)::

    STORE/
      sweep.json          {"format": "poromech-sweep", "version": 1, "task": <task key>,
                           "axes": {name: [values]}, "fixed": {name: value}}
      points/<key>.nc     one finished point (NetCDF, h5netcdf engine)

``task`` is :func:`~poromech.sweep.tasks.task_key` of the task, ``axes`` and
``fixed`` are the parameters of the last sweep that used the store, and
``<key>`` is :func:`~poromech.sweep.points.point_key` of the point's
parameters. A point's file holds one variable per output of the task (on its
own dimensions and coordinates) and the attributes ``task``, ``error`` (the
point's error, ``""`` if none) and ``parameters`` (JSON). Every file is
written to a temporary name (``.tmp-*``) and renamed, so that it is either
complete or absent; a store never rewrites a point except to retry a failed
one.
"""

from __future__ import annotations

import json
import numbers
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from poromech._files import is_temporary, replacing, write_bytes
from poromech.sweep.dataset import assemble
from poromech.sweep.points import Scalar, grid, point_key
from poromech.sweep.tasks import BUILTIN_PREFIX, Outcome, Output

#: Format tag and version of a store's ``sweep.json``.
STORE_FORMAT = "poromech-sweep"
STORE_VERSION = 1


class Store:
    """A directory of finished points, one NetCDF file each, never rewritten.

    Parameters
    ----------
    path : str or PathLike
        The directory (created if missing).
    task : str
        The task key (:func:`task_key`); a store holds the points of one task.

    Raises
    ------
    ValueError
        If the directory holds the points of another task, or is not a store.
    """

    def __init__(self, path, task: str):
        self.path = Path(path)
        self.points = self.path / "points"
        manifest = self.path / "sweep.json"
        if manifest.exists():
            meta = read_manifest(manifest)
            if meta.get("format") != STORE_FORMAT:
                raise ValueError(f"store = {str(self.path)!r} is not a poromech sweep store")
            if meta.get("task") != task:
                raise ValueError(
                    f"store = {str(self.path)!r} holds points of the task {meta.get('task')!r}, "
                    f"not {task!r}; use another store for another task"
                )
        elif self.path.exists() and any(self.path.iterdir()):
            raise ValueError(
                f"store = {str(self.path)!r} is a directory that is not empty and not a "
                "poromech sweep store (it has no sweep.json)"
            )
        self.task = task
        self.points.mkdir(parents=True, exist_ok=True)
        if not manifest.exists():
            self.describe({}, {})
        for stale in self.points.iterdir():  # left by a process killed while writing
            if stale.name.startswith(".tmp-") or is_temporary(stale):
                stale.unlink(missing_ok=True)
        self._done = {p.stem for p in self.points.glob("*.nc") if not is_temporary(p)}

    def describe(self, axes: Mapping[str, list], fixed: Mapping[str, Scalar]) -> None:
        """Record the task and the current sweep's parameters in ``sweep.json``."""
        meta = {
            "format": STORE_FORMAT,
            "version": STORE_VERSION,
            "task": self.task,
            "axes": {k: [_json_scalar(v) for v in vs] for k, vs in axes.items()},
            "fixed": {k: _json_scalar(v) for k, v in fixed.items()},
        }
        atomic_write(self.path / "sweep.json", json.dumps(meta, indent=1).encode())

    def __contains__(self, key: str) -> bool:
        return key in self._done

    def write(self, key: str, parameters: Mapping[str, Scalar], outcome: Outcome) -> None:
        """Write one finished point (complete or not at all)."""
        ds = _point_dataset(outcome)
        ds.attrs.update(
            task=self.task,
            error=outcome.error,
            parameters=json.dumps({k: _json_scalar(v) for k, v in parameters.items()}),
        )
        with replacing(self.points / f"{key}.nc") as tmp:
            ds.to_netcdf(tmp, engine="h5netcdf")
        self._done.add(key)

    def read(self, key: str) -> Outcome:
        """The outcome of a stored point.

        Raises
        ------
        UnreadablePoint
            Naming the file, if it is truncated or not a point of a store.
        """
        import xarray as xr

        path = self.points / f"{key}.nc"
        try:
            ds = xr.load_dataset(path, engine="h5netcdf")
        except (OSError, ValueError, KeyError) as exc:
            reason = " ".join(str(exc).split())[:120] or type(exc).__name__
            raise UnreadablePoint(
                f"{str(path)!r}: a stored point cannot be read ({reason})"
            ) from None
        with ds:
            outputs = {}
            for name, var in ds.data_vars.items():
                coords = {
                    d: (np.asarray(ds[d].values), dict(ds[d].attrs)) for d in var.dims if d in ds
                }
                outputs[str(name)] = Output(
                    tuple(str(d) for d in var.dims),
                    np.asarray(var.values, dtype=float),
                    coords,
                    dict(var.attrs),
                )
            return Outcome(outputs, str(ds.attrs.get("error", "")))


def _point_dataset(outcome: Outcome):
    import xarray as xr

    data_vars, coords = {}, {}
    for name, out in outcome.outputs.items():
        data_vars[name] = xr.Variable(out.dims, out.data, out.attrs)
        for d, (values, attrs) in out.coords.items():
            coords[d] = xr.Variable(d, values, attrs)
    return xr.Dataset(data_vars, coords=coords)


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename: all or nothing."""
    write_bytes(path, data)


def _json_scalar(value: Scalar):
    if isinstance(value, str | bool):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    return float(value)


class UnreadablePoint(ValueError):
    """A point file of a store that cannot be read (truncated, or not a point's)."""


def read_manifest(path: Path) -> dict:
    """A store's ``sweep.json``; ValueError naming the file if it cannot be read."""
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        reason = " ".join(str(exc).split())[:120]
        raise ValueError(
            f"{str(path)!r}: a sweep store's manifest cannot be read ({reason})"
        ) from None
    missing = [
        k
        for k in ("format", "task", "axes", "fixed")
        if not isinstance(meta, dict) or k not in meta
    ]
    if missing:
        raise ValueError(f"{str(path)!r}: a sweep store's manifest lacks {', '.join(missing)}")
    return meta


def load_store(path: str | os.PathLike):
    """The Dataset of the last sweep recorded in a store, as far as it got.

    Points not computed yet have NaN values and the error ``"not computed"``.

    Raises
    ------
    ValueError
        If ``path`` is not a sweep store.
    """
    manifest = Path(path) / "sweep.json"
    if not manifest.exists():
        raise ValueError(f"path = {str(path)!r} is not a poromech sweep store (no sweep.json)")
    meta = read_manifest(manifest)
    db = Store(path, meta["task"])
    axes, fixed = meta["axes"], meta["fixed"]
    key_of, results = {}, {}
    for index, p in grid(axes, fixed):
        key_of[index] = key = point_key(p)
        if key in db:
            try:
                results[key] = db.read(key)
            except UnreadablePoint as exc:  # shown as a failed point, not a crash
                results[key] = Outcome({}, str(exc))
    builtin = meta["task"].startswith(BUILTIN_PREFIX)
    return assemble(axes, fixed, key_of, results, meta["task"], builtin)

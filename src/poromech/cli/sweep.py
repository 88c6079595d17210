"""``poromech sweep``: the parameter sweep of a run file's [sweep] table."""

from __future__ import annotations

import argparse
from pathlib import Path

from .options import progress_wanted
from .output import Formatter

_SWEEP_DESCRIPTION = """\
Run the parameter sweep that the [sweep] table of a TOML file describes
(see poromech.sweep.sweep_config_errors for its keys): one dimension per
swept parameter (model, load, pressure_drop, flux, phi0, material
parameters), a built-in task ("steady", "relaxation" or "dynamics"), and an
executor: "serial", local "processes" (the default) or "dask" with a
scheduler address. Points are written to the store directory as they finish,
a rerun skips the points already done, and a point that fails is recorded
with its error. The Dataset is written as NetCDF beside the file.

example FILE.toml:
  [sweep]
  task = "steady"
  [sweep.axes]
  model = ["linear", "nonlinear-k0", "nonlinear-kKC"]
  pressure_drop = [0.1, 0.2, 0.3, 0.4, 0.5]

examples:
  poromech sweep study.toml
  poromech sweep study.toml --scheduler tcp://host:8786 --out sweep.nc
"""


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "sweep",
        help="run the parameter sweep of a run file's [sweep] table",
        description=_SWEEP_DESCRIPTION,
        formatter_class=Formatter,
    )
    p.add_argument("path", type=Path, metavar="FILE.toml", help="run file with a [sweep] table")
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="Dask scheduler address (tcp://host:8786); overrides the file's executor",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE.nc",
        help="where to write the Dataset (default: FILE.sweep.nc beside the run file)",
    )
    p.add_argument("--no-progress", action="store_true", help="do not show a progress bar")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    import tomllib

    from poromech.sweep import sweep_from_config

    path = args.path
    try:
        with open(path, "rb") as f:
            config = tomllib.load(f)
    except OSError as exc:
        raise ValueError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{str(path)!r} is not valid TOML: {exc}") from None
    if "sweep" not in config:
        raise ValueError(f"{str(path)!r} has no [sweep] table")
    out = args.out or path.with_suffix(".sweep.nc")
    if not out.parent.exists():
        raise ValueError(f"--out: folder {str(out.parent)!r} does not exist")
    ds = sweep_from_config(
        config["sweep"],
        base_dir=path.parent,
        executor=args.scheduler,
        progress=progress_wanted(args),
    )
    ds.to_netcdf(out, engine="h5netcdf")
    failed = int((ds["error"] != "").sum())
    print(f"swept {ds['error'].size} points ({failed} failed) over {', '.join(ds['error'].dims)}")
    print(f"wrote {out}")
    return 0

"""``poromech sweep``: the parameter sweep of a run file's [sweep] table."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from poromech import config
from poromech._files import replacing

from .options import add_no_progress, progress_wanted
from .output import PROG

_SWEEP_DESCRIPTION = """\
Run the parameter sweep that the [sweep] table of a run file describes (see
'poromech init' and poromech.config.sweeps for its keys): one dimension per
swept parameter (model, load, pressure_drop, flux, phi0, material
parameters), a built-in task ("steady", "relaxation" or "dynamics"), and an
executor: "auto" (the default: in this process while the points are
cheap, on local worker processes when the rest would take more than a few
seconds), "serial", local "processes" or "dask" with a scheduler address.
The file's [material], [model] and constant loads of [problem] are the
defaults of every point. The whole file is checked first,
every mistake reported at once. Points are written to the store directory as
they finish, a rerun skips the points already done, and a point that fails
is recorded with its error. The Dataset is written as NetCDF beside the file.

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


#: What ``poromech --help`` says of the command.
HELP = "run the parameter sweep of a run file's [sweep] table"
DESCRIPTION = _SWEEP_DESCRIPTION
EPILOG = None


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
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
    p.add_argument(
        "--allow-network",
        action="store_true",
        help="connect to a Dask scheduler address the run file names (a file alone never does)",
    )
    p.add_argument("--force", action="store_true", help="overwrite the Dataset if it exists")
    add_no_progress(p)


def run(args: argparse.Namespace) -> int:
    path = args.path
    try:
        study = config.load(path, need="sweep")
    except config.RunFileError as exc:
        print(f"{PROG} sweep: error: {exc}", file=sys.stderr)
        return 2
    out = args.out or path.with_suffix(".sweep.nc")
    if not out.parent.exists():
        raise ValueError(f"--out: folder {str(out.parent)!r} does not exist")
    if out.exists() and not args.force:
        raise ValueError(f"--out: {str(out)!r} exists already; give --force to overwrite it")
    ds = study.sweep.run(
        path.parent,
        executor=args.scheduler,
        progress=progress_wanted(args),
        allow_network=args.allow_network,
    )
    with replacing(out) as temp:
        ds.to_netcdf(temp, engine="h5netcdf")
    failed = int((ds["error"] != "").sum())
    print(f"swept {ds['error'].size} points ({failed} failed) over {', '.join(ds['error'].dims)}")
    print(f"wrote {out}")
    return 0

"""``poromech plot``: draw a solution written by ``poromech run``, or a sweep written by
``poromech sweep``, as a PNG."""

from __future__ import annotations

import argparse
from pathlib import Path

from poromech._files import replacing
from poromech.results import read_netcdf

from .options import positive, times
from .output import wrap

_PLOT_DESCRIPTION = """\
Draw a solution written by 'poromech run' as a PNG: the deflection delta(t)
of the free edge on a linear and on a logarithmic time axis (compare the
paper's Figs. 5 and 10), and the porosity, displacement, effective stress and
pressure against the Lagrangian coordinate X at a few times, light to dark
(Figs. 4 and 9). Colours are the paper's: linear model blue, nonlinear-k0
red, nonlinear-kKC green; the intermediate models dashed. A sweep written by
'poromech sweep' is drawn as its first variable against its first swept axis,
a curve for each value of the second, the failed points left out.

examples:
  poromech plot run.nc
  poromech plot run.nc --out figures/run.png --times 0.01,0.1,1
  poromech plot study.sweep.nc
"""


#: What ``poromech --help`` says of the command.
HELP = "draw a NetCDF file written by 'run' (delta(t) and profiles) or 'sweep' as a PNG"
DESCRIPTION = _PLOT_DESCRIPTION
EPILOG = wrap(
    "Axes are in the paper's dimensionless groups: t/T_pe, lengths over L, "
    "stresses and pressures over M."
)


#: The largest resolution a PNG is drawn at (a figure's pixels grow as its square).
MAX_DPI = 1200


def dpi(text: str) -> float:
    """An argument type: a resolution in (0, MAX_DPI]."""
    value = positive(text)
    if value > MAX_DPI:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_DPI}, got {text!r}")
    return value


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument("file", type=Path, metavar="FILE.nc", help="a NetCDF file written by 'run'")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE.png",
        help="the PNG to write (default: FILE.nc with the suffix .png)",
    )
    p.add_argument(
        "--times",
        type=times,
        default=None,
        metavar="T1,T2,...",
        help="comma-separated times [s] of the profiles, each drawn at the nearest output "
        "time (default: the paper's t/T_pe = 0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1 "
        "within the run)",
    )
    p.add_argument(
        "--instrument",
        action="store_true",
        help="draw what the instrument measures instead: the load (or force) on the piston, "
        "the pore pressure at the wall and the fluid expelled, against time",
    )
    p.add_argument(
        "--dpi",
        type=dpi,
        default=120.0,
        metavar="DPI",
        help=f"resolution of the PNG, in (0, {MAX_DPI}]",
    )


def run(args: argparse.Namespace) -> int:
    from poromech import plot

    if not args.file.is_file():
        raise ValueError(f"cannot read {str(args.file)!r}: no such file")
    try:
        solution = read_netcdf(args.file)
    except OSError as exc:
        reason = exc.strerror or " ".join(str(exc).split())
        raise ValueError(f"cannot read {str(args.file)!r}: {reason}") from None
    except ValueError as exc:  # a NetCDF file, but not a poromech solution: a sweep's?
        swept = _sweep(args.file)
        if swept is None:
            raise ValueError(
                f"{str(args.file)!r} is neither a solution written by 'poromech run' nor a "
                f"sweep written by 'poromech sweep': {exc}"
            ) from None
        return _plot_sweep(swept, args)
    out = args.out if args.out is not None else args.file.with_suffix(".png")
    try:
        if args.instrument:
            fig = plot.instrument_history(solution)
        else:
            fig = plot.solution_overview(solution, args.times)
    except ValueError as exc:
        raise ValueError(f"--times: {exc}" if args.times is not None else str(exc)) from None
    _save(fig, out, args.dpi)
    print(f"wrote the plot of {args.file} ({solution.model.name} model) to {out}")
    return 0


def _sweep(path):
    """The Dataset of a sweep's NetCDF file (``poromech sweep``), or None for another file."""
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            if "error" in ds.data_vars and "task" in ds.attrs:
                return ds.load()
    except (OSError, ValueError):
        return None
    return None


def _plot_sweep(ds, args) -> int:
    from poromech import plot

    if args.instrument or args.times is not None:
        raise ValueError("--instrument and --times draw a run; this file is a sweep")
    out = args.out if args.out is not None else args.file.with_suffix(".png")
    fig = plot.sweep_result(ds)
    _save(fig, out, args.dpi)
    failed = int((ds["error"] != "").sum())
    print(f"wrote the plot of the sweep {args.file} ({failed} failed points left out) to {out}")
    return 0


def _save(fig, out, dpi: float) -> None:
    """Write the figure as ``out`` (whole or not at all), then close it."""
    from poromech import plot

    try:
        with replacing(out) as temp:
            fig.savefig(temp, dpi=dpi)
    except OSError as exc:
        raise ValueError(f"--out: cannot write {str(out)!r}: {exc.strerror or exc}") from None
    finally:
        plot.close(fig)

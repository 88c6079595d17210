"""``poromech reproduce``: the paper's figures and numbers, with a report."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .options import add_no_progress, add_out_dir, at_least, make_out_dir, progress_wanted

_REPRODUCE_DESCRIPTION = """\
Regenerate the paper's Figs. 1-11 (PNG and PDF, named after what they show,
e.g. fig04_consolidation_dynamics.png) and its headline numbers for phi0 = 0.5
in the paper's dimensionless units, and write DIR/report.md, DIR/report.html
(standalone, figures embedded) and DIR/numbers.json (every compared number).
Each row of the report's tables gives the paper's value, the interval its
stated precision allows, ours, and whether they agree.

The load sweeps of Figs. 3, 6, 8 and 11 (all five models) run on the local
cores with a progress bar. The full reproduction takes about a minute on two
cores; --fast does a coarse version (a few loads, small grids) in seconds.

exit status: 0 when every comparison agrees with the paper, 1 otherwise (the
report says which), 2 for bad arguments.
"""


#: What ``poromech --help`` says of the command.
HELP = "regenerate the paper's figures and numbers, with a report"
DESCRIPTION = _REPRODUCE_DESCRIPTION
EPILOG = None


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    add_out_dir(p, "the figures and the report")
    p.add_argument(
        "--fast",
        action="store_true",
        help="coarse version: a few loads per sweep and small grids (seconds, for tests)",
    )
    p.add_argument(
        "--workers",
        type=at_least(1),
        default=None,
        metavar="N",
        help="worker processes for the sweeps and the figures (default: the usable cores)",
    )
    add_no_progress(p, "the sweeps' progress bars")


def run(args: argparse.Namespace) -> int:
    from poromech.reproduce import reproduce

    make_out_dir(args.out)
    progress = progress_wanted(args)
    what = "coarse reproduction (--fast)" if args.fast else "reproduction"
    print(f"poromech {what} of the paper's Figs. 1-11 into {args.out}")
    result = reproduce(
        args.out, fast=args.fast, workers=args.workers, progress=progress, echo=print
    )
    rows = json.loads(Path(result["numbers"]).read_text(encoding="utf-8"))["rows"]
    agree = sum(r["agrees"] for r in rows)
    print(f"{agree} of {len(rows)} comparisons with the paper agree within its precision")
    for r in rows:
        if not r["agrees"]:
            print(
                f"  differs: Fig. {r['figure']}, {r['quantity']}: paper {r['paper']}, "
                f"ours {r['ours_text']}"
            )
    print(f"done in {result['seconds']:.0f} s")
    print(f"report: {result['html']} (also {result['markdown']}, numbers in {result['numbers']})")
    return 0 if agree == len(rows) else 1

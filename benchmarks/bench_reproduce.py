"""Time the full reproduction of the paper (``poromech reproduce``) and each of its parts.

Runs :func:`poromech.reproduce.reproduce` (the full settings, or ``--fast``)
into a temporary directory, ``--repeat`` times, and prints the wall time of
each part as the reproduction records it (the four sweeps of Figs. 3, 6, 8
and 11 through poromech.sweep on the local cores, the time integrations, the
figures, the report), the total, and the machine's load while it ran (other
processes on the same cores slow it down). Target: the full reproduction in
at most 120 s on two cores.

Usage: python benchmarks/bench_reproduce.py [--fast] [--repeat N] [--workers N]
Runtime: about a minute per repeat (full), 15 s (--fast).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

TARGET_SECONDS = 120.0


def run(fast: bool = False, workers: int | None = None) -> dict:
    """One reproduction; returns its recorded timings [s], the total and the load."""
    from poromech.reproduce import reproduce

    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        load0 = os.getloadavg()[0]
        result = reproduce(out, fast=fast, workers=workers, progress=False)
        total = time.perf_counter() - start
        numbers = json.loads(Path(result["numbers"]).read_text(encoding="utf-8"))
    rows = numbers["rows"]
    return {
        "timings": numbers["timings"],
        "total": total,
        "agree": sum(r["agrees"] for r in rows),
        "rows": len(rows),
        "load": (load0, os.getloadavg()[0]),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fast", action="store_true", help="time the coarse version")
    parser.add_argument("--repeat", type=int, default=1, help="number of runs (best is kept)")
    parser.add_argument("--workers", type=int, default=None, help="worker processes")
    args = parser.parse_args(argv)
    results = [run(args.fast, args.workers) for _ in range(args.repeat)]
    best = min(results, key=lambda r: r["total"])
    print(
        f"{platform.processor() or platform.machine()}, {len(os.sched_getaffinity(0))} usable "
        f"cores, Python {platform.python_version()}; load average "
        f"{best['load'][0]:.1f} before, {best['load'][1]:.1f} after"
    )
    print(f"{'part':<42} {'time [s]':>9}")
    for part, seconds in best["timings"].items():
        if part != "total":
            print(f"{part:<42} {seconds:9.1f}")
    print(f"{'total (reproduce, end to end)':<42} {best['total']:9.1f}")
    print(f"comparisons agreeing with the paper: {best['agree']} of {best['rows']}")
    if not args.fast:
        verdict = "met" if best["total"] <= TARGET_SECONDS else "NOT met"
        print(f"target <= {TARGET_SECONDS:.0f} s: {verdict}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

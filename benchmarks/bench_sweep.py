"""Throughput of the Fig. 6 sweep: relaxation time against load, five models.

``poromech.sweep.sweep("relaxation", model=<the five models>,
problem="consolidation", phi0=0.5, load=-|sigma'*|/M)`` at the loads of the
full reproduction (``poromech.reproduce.FULL.tau_loads``: 0.02 to 0.8 in steps
of 0.02, 40 loads, 200 points), on one core (executor "serial", in a child
process with one BLAS thread) and on two (executor "processes", two workers,
one BLAS thread each, as the sweep starts them). Both give the same numbers;
the run checks that they agree.

Run: ``python benchmarks/bench_sweep.py`` (a few minutes) and ``--write`` to
update the "Sweep throughput" section of benchmarks/README.md; ``--quick`` for
a handful of points.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from poromech.models import MODELS
from poromech.reproduce import FULL
from poromech.sweep import WORKER_ENV, sweep

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common  # noqa: E402  (the helpers beside this file)


def loads(quick: bool) -> list[float]:
    levels = FULL.tau_loads[::20] if quick else FULL.tau_loads
    return [-v for v in levels]


def fig6(executor: str, workers: int | None, quick: bool):
    """The sweep and its wall time [s]."""
    t0 = time.perf_counter()
    ds = sweep(
        "relaxation",
        executor=executor,
        workers=workers,
        progress=False,
        model=list(MODELS),
        problem="consolidation",
        phi0=0.5,
        load=loads(quick),
    )
    return ds, time.perf_counter() - t0


def serial_in_child(quick: bool) -> tuple[np.ndarray, float]:
    """The serial sweep in a child process with one BLAS thread: (tau, seconds)."""
    env = {**os.environ, **WORKER_ENV}  # one BLAS thread, as the workers have
    args = [sys.executable, __file__, "--child"] + (["--quick"] if quick else [])
    out = subprocess.run(args, env=env, check=True, capture_output=True, text=True).stdout
    data = json.loads(out.strip().splitlines()[-1])
    return np.array(data["tau"]), float(data["seconds"])


def run(quick: bool = False) -> dict:
    load_start = _common.load_average()
    tau1, t1 = serial_in_child(quick)
    ds1p, t1p = fig6("processes", 1, quick)
    ds2, t2 = fig6("processes", 2, quick)
    tau2 = ds2["tau"].values.ravel()
    points = tau2.size
    failed = int(np.sum(ds2["error"].values != ""))
    agree = bool(
        np.allclose(tau1, tau2, rtol=1e-12, atol=0.0, equal_nan=True)
        and np.allclose(ds1p["tau"].values.ravel(), tau2, rtol=1e-12, atol=0.0, equal_nan=True)
    )
    return {
        "points": points,
        "failed": failed,
        "serial": t1,
        "processes": t2,
        "processes_1": t1p,
        "load_start": load_start,
        "agree": agree,
        "quick": quick,
        "load": _common.load_average(),
    }


def report(r: dict) -> str:
    n = r["points"]
    s1, s2 = n / r["serial"], n / r["processes"]
    lines = [
        "## Sweep throughput",
        "",
        "`python benchmarks/bench_sweep.py --write` (a few minutes; part of `make bench`) runs",
        'the Fig. 6 sweep, `sweep("relaxation", model=<5 models>, problem="consolidation",',
        "phi0=0.5, load=...)` at the loads of the full reproduction (|sigma'*|/M = 0.02 to",
        f"0.8 in steps of 0.02; {n} points, each an eigenvalue relaxation time on 200 and 400",
        "cells), on one core (executor `serial` in a child process with one BLAS thread) and",
        "on two (executor `processes`, 2 workers with one BLAS thread each); the process",
        "pool with one worker shows what the pool itself costs.",
        "",
        f"Measured on {_common.machine()} (2 cores); load average "
        f"{r.get('load_start', math.nan):.1f} at the start and {r['load']:.1f} at the end of",
        "the run: other work on the machine takes from the second core.",
        "",
        "| executor | cores | time [s] | runs / s |",
        "|---|---:|---:|---:|",
        f"| serial | 1 | {r['serial']:.1f} | {s1:.2f} |",
        f"| processes, 1 worker | 1 | {r.get('processes_1', math.nan):.1f} "
        f"| {n / r.get('processes_1', math.nan):.2f} |",
        f"| processes, 2 workers | 2 | {r['processes']:.1f} | {s2:.2f} |",
        "",
        f"Speed-up on two cores: {r['serial'] / r['processes']:.2f}. Points failed: "
        f"{r['failed']}; the two executors' relaxation times "
        f"{'agree to 1e-12' if r['agree'] else 'DIFFER'}.",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="update benchmarks/README.md")
    parser.add_argument("--quick", action="store_true", help="a handful of points")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        ds, seconds = fig6("serial", None, args.quick)
        tau = [float(v) for v in ds["tau"].values.ravel()]
        print(json.dumps({"tau": tau, "seconds": seconds}))
        return 0
    results = run(quick=args.quick)
    text = report(results)
    print(text)
    if args.write:
        _common.write_section(text, "Sweep throughput")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

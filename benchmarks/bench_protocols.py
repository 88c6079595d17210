"""Time the laboratory protocols: stress relaxation against creep, at the same accuracy.

For creep (a step load, drained through both faces and through the piston
only) and for a ramp-and-hold of the piston (both drainages), on nonlinear-kKC
with phi0 = 0.5, the script finds the cheapest of a ladder of settings (cells,
rtol; Richardson over cells and twice as many) that meets 1e-6 relative on the
measured quantity at the output times (delta for creep, the reaction for
relaxation), against a Richardson reference on fine grids, and reports the cost
of each and the ratios to creep (drained through both faces, and drained as the
run is). It also times a dynamic-modulus sweep over 50 frequencies. Targets (the
protocols issue): a ramp-and-hold to 1e-6 at most twice a creep run to the same
accuracy; the 50-frequency sweep under 1 s.

Usage: python benchmarks/bench_protocols.py [--write]
Runtime: a few minutes.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy

import poromech as pm

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import best_time, richardson, write_between  # noqa: E402, I001  (the helpers beside this file)

README = Path(__file__).with_name("README.md")
START, END = "<!-- protocols:start -->", "<!-- protocols:end -->"
MODEL = pm.model("nonlinear-kKC", phi0=0.5)
TIMES = np.array([0.05, 0.1, 0.2, 0.5, 1.0])
TARGET = 1e-6
#: The settings tried, cheapest first: (cells, rtol); each is Richardson's extrapolation of
#: runs on ``cells`` and ``2 cells`` (the scheme is second order), and costs both.
LADDER = (
    (50, 1e-8),
    (70, 1e-8),
    (100, 1e-8),
    (100, 1e-9),
    (140, 1e-9),
    (200, 1e-9),
    (200, 1e-10),
    (400, 1e-10),
)
REFERENCE_CELLS = (800, 1600)
#: Creep under the load at which the relaxation ends, so both sample the same states.
HELD = float(pm.steady_state(MODEL, pm.Consolidation(displacement=0.1)).load)
CASES = (
    ("creep", pm.Consolidation(HELD), "delta"),
    ("creep, piston only", pm.Consolidation(HELD, drainage="piston"), "delta"),
    ("ramp-and-hold, both faces", pm.Consolidation(displacement=pm.RampHold(0.1, 0.2)), "load"),
    (
        "ramp-and-hold, piston only",
        pm.Consolidation(displacement=pm.RampHold(0.1, 0.2), drainage="piston"),
        "load",
    ),
)


def measure(problem, quantity: str, cells: int, rtol: float) -> np.ndarray:
    run = pm.solve(
        MODEL, problem, TIMES[-1], t_eval=TIMES, cells=cells, rtol=rtol, atol=rtol * 1e-2
    )
    return np.asarray(getattr(run, quantity))


def extrapolated(problem, quantity: str, cells: int, rtol: float) -> np.ndarray:
    """Richardson's extrapolation of the runs on ``cells`` and ``2 cells``."""
    return richardson(*(measure(problem, quantity, n, rtol) for n in (cells, 2 * cells)))


def case(label: str, problem, quantity: str, ladder=LADDER, reference_cells=REFERENCE_CELLS):
    """The cheapest setting of the ladder that meets TARGET, its cost and error."""
    coarse, fine = (measure(problem, quantity, n, 1e-11) for n in reference_cells)
    ref = richardson(coarse, fine)
    for cells, rtol in ladder:
        value = extrapolated(problem, quantity, cells, rtol)
        error = float(np.max(np.abs(value - ref) / np.abs(ref)))
        if error <= TARGET:
            seconds = best_time(lambda c=cells, r=rtol: extrapolated(problem, quantity, c, r), 3)
            return {"case": label, "cells": cells, "rtol": rtol, "error": error, "s": seconds}
    return {"case": label, "cells": None, "rtol": None, "error": error, "s": float("nan")}


def modulus_sweep() -> float:
    omega = np.geomspace(1e-2, 1e2, 50)
    return best_time(lambda: pm.dynamic_modulus(MODEL, omega, prestrain=0.1, drainage="piston"))


def table(rows: list[dict], sweep_s: float) -> str:
    creep = {"both": rows[0]["s"], "piston": rows[1]["s"]}
    lines = [
        f"Measured on {platform.processor() or platform.machine()}, Python "
        f"{platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, one "
        f"core; nonlinear-kKC, phi0 = 0.5, {TARGET:g} relative at t/T_pe = "
        f"{', '.join(f'{t:g}' for t in TIMES)}; best of 3:",
        "",
        "| run | cells (and twice) | rtol | error | time [ms] | / creep | / creep, same drainage |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        cells = "not met" if r["cells"] is None else str(r["cells"])
        rtol = "" if r["rtol"] is None else f"{r['rtol']:g}"
        lines.append(
            f"| {r['case']} | {cells} | {rtol} | {r['error']:.1e} | {1e3 * r['s']:.0f} | "
            f"{r['s'] / creep['both']:.2f} | "
            f"{r['s'] / creep['piston' if 'piston' in r['case'] else 'both']:.2f} |"
        )
    lines += ["", f"Dynamic modulus at 50 frequencies: {1e3 * sweep_s:.2f} ms."]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="update benchmarks/README.md")
    args = parser.parse_args()
    t0 = time.perf_counter()
    text = table([case(*c) for c in CASES], modulus_sweep())
    print(text)
    print(f"({time.perf_counter() - t0:.0f} s)")
    if args.write:
        write_between(text, START, END, README)


if __name__ == "__main__":
    main()

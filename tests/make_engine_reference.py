"""Regenerate tests/data/engine_reference.json: delta(t) references for the engine's tests.

For the five models at phi0 = 0.5 and each problem of :func:`cases`, today's finite
volumes (``method="finite-volume"``) at 800 and 1600 cells, rtol = 1e-10, atol = 1e-12,
combined by Richardson extrapolation (4 d_1600 - d_800)/3 (the scheme is second order).
The spread |d_R - d_1600| is stored as an upper bound of the reference's own error.

Run from the repository root (about 10 minutes on one core)::

    PYTHONPATH=src python tests/make_engine_reference.py
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

import poromech as pm

OUT = Path(__file__).parent / "data" / "engine_reference.json"
#: The output times, in units of T_pe (the paper's).
TIMES = (0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0)
CELLS = (800, 1600)


def cases(model: pm.Model) -> dict[str, pm.Consolidation | pm.FluidDriven]:
    """The problems of the test matrix for one model (loads in units of M and k0 M/(mu L))."""
    mat = model.material
    q_max = float(pm.max_values(model, 0.0).flux) / mat.flux_scale
    q_max_loaded = float(pm.max_values(model, -0.1 * mat.M).flux) / mat.flux_scale
    return {
        "consolidation": pm.Consolidation(-0.5 * mat.M),
        "pressure-drop": pm.FluidDriven(pressure_drop=0.5 * mat.M),
        "flux": pm.FluidDriven(flux=min(0.2, 0.5 * q_max) * mat.flux_scale),
        "tension": pm.Consolidation(0.2 * mat.M),
        "load-and-flux": pm.FluidDriven(
            flux=min(0.1, 0.4 * q_max_loaded) * mat.flux_scale, load=-0.1 * mat.M
        ),
    }


def main() -> int:
    data = {"times_T_pe": list(TIMES), "cells": list(CELLS), "cases": {}}
    for name in pm.MODELS:
        m = pm.model(name, phi0=0.5)
        t = np.array(TIMES) * m.material.T_pe
        for kind, problem in cases(m).items():
            start = time.perf_counter()
            runs = [
                pm.solve(m, problem, t[-1], t, cells=n, rtol=1e-10, atol=1e-12).delta for n in CELLS
            ]
            ref = (4 * runs[1] - runs[0]) / 3
            data["cases"][f"{name}/{kind}"] = {
                "delta": ref.tolist(),
                "spread": np.abs(ref - runs[1]).tolist(),
            }
            print(f"{name}/{kind}: {time.perf_counter() - start:.1f} s", file=sys.stderr)
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

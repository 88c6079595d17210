"""Regenerate tests/data/engine_reference.json: delta(t) references for the engine's tests.

For the five models at each phi0 of :data:`PHI0S` and each problem of :func:`cases`,
today's finite volumes (``method="finite-volume"``) at 800 and 1600 cells,
rtol = 1e-10, atol = 1e-12, combined by Richardson extrapolation (4 d_1600 - d_800)/3
(the scheme is second order). The spread |d_R - d_1600| is stored as an upper bound
of the reference's own error (it is about the error of d_1600, a few 1e-6 relative:
a loose bound). The extrapolated value's own error is estimated by ``"change"``,
|d_R - d_R'| with d_R' the extrapolation from 400 and 800 cells
(:data:`CHECK_CELLS`): about the error of d_R', the coarser of the two (at most
1.2e-7 relative over the matrix). Cases are keyed ``"<model>/<phi0:g>/<problem>"``.

Run from the repository root (about 4 minutes in all on one core)::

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
#: The coarser run for the check of the extrapolation: R(400, 800) against R(800, 1600).
CHECK_CELLS = 400
#: The relaxed porosities of the matrix.
PHI0S = (0.3, 0.5, 0.8)


def key(name: str, phi0: float, kind: str) -> str:
    """The case's key in the stored references, e.g. ``"nonlinear-kKC/0.3/consolidation"``."""
    return f"{name}/{phi0:g}/{kind}"


def cases(model: pm.Model) -> dict[str, pm.Consolidation | pm.FluidDriven]:
    """The problems of the test matrix for one model (loads in units of M and k0 M/(mu L)).

    The compressive load and the pressure drop are -0.5 M and 0.5 M, or half the largest
    pressure drop Delta p_max (the stress that closes the pores, App. E) where that is
    smaller: at phi0 = 0.3, 0.21 M for the linear and intermediate models (-0.5 M would
    close the pores) and 0.25 M for the nonlinear ones (-0.5 M is 98% of the way to
    closing them, phi = 0.005 at the edge). The flux is 0.2 or half the largest steady
    flux q_max, and with the load -0.1 M, 0.1 or 0.4 q_max under that load, whichever is
    smaller (the kKC models at phi0 = 0.3 and 0.5). The tension 0.2 M (0.54 of the
    Hencky models' largest, M/e, at every phi0) and the load -0.1 M stay as they are.
    At phi0 = 0.5 only the kKC fluxes are reduced, as before; at 0.8 nothing is.
    """
    mat = model.material
    limits = pm.max_values(model, 0.0)
    dp_max = float(limits.pressure_drop) / mat.M
    q_max = float(limits.flux) / mat.flux_scale
    q_max_loaded = float(pm.max_values(model, -0.1 * mat.M).flux) / mat.flux_scale
    return {
        "consolidation": pm.Consolidation(-min(0.5, 0.5 * dp_max) * mat.M),
        "pressure-drop": pm.FluidDriven(pressure_drop=min(0.5, 0.5 * dp_max) * mat.M),
        "flux": pm.FluidDriven(flux=min(0.2, 0.5 * q_max) * mat.flux_scale),
        "tension": pm.Consolidation(0.2 * mat.M),
        "load-and-flux": pm.FluidDriven(
            flux=min(0.1, 0.4 * q_max_loaded) * mat.flux_scale, load=-0.1 * mat.M
        ),
    }


def fv_delta(model: pm.Model, problem, cells: int) -> np.ndarray:
    """delta(t) at :data:`TIMES` [m] from the finite volumes on ``cells`` cells."""
    t = np.array(TIMES) * model.material.T_pe
    return pm.solve(model, problem, t[-1], t, cells=cells, rtol=1e-10, atol=1e-12).delta


def series_errors(solution, truth, counted) -> dict[str, float]:
    """The largest relative error of each series at the counted times, measured as
    poromech.solving.accuracy defines it (scales from the truth, floored)."""
    mat = solution.model.material
    natural = {"delta": mat.L, "flux": mat.flux_scale, "pressure_drop": mat.M, "load": mat.M}
    out = {}
    for name in pm.solving.accuracy.SERIES:
        value, exact = getattr(solution, name)[counted], getattr(truth, name)[counted]
        largest = np.max(np.abs(exact))
        floor = pm.solving.accuracy.NATURAL_FLOOR * natural[name]
        if name == "delta":
            scale = np.maximum(np.abs(exact), max(pm.solving.accuracy.FLOOR * largest, floor))
        else:
            scale = max(largest, floor)
        out[name] = float(np.max(np.abs(value - exact) / scale))
    return out


def richardson(coarse: np.ndarray, fine: np.ndarray) -> np.ndarray:
    """(4 d_fine - d_coarse)/3: the second-order error cancelled (cells doubled)."""
    return (4 * fine - coarse) / 3


def main() -> int:
    data = {
        "times_T_pe": list(TIMES),
        "cells": list(CELLS),
        "check_cells": CHECK_CELLS,
        "phi0": list(PHI0S),
        "cases": {},
    }
    for phi0 in PHI0S:
        for name in pm.MODELS:
            m = pm.model(name, phi0=phi0)
            for kind, problem in cases(m).items():
                start = time.perf_counter()
                check, coarse, fine = (fv_delta(m, problem, n) for n in (CHECK_CELLS, *CELLS))
                ref = richardson(coarse, fine)
                data["cases"][key(name, phi0, kind)] = {
                    "delta": ref.tolist(),
                    "spread": np.abs(ref - fine).tolist(),
                    "change": np.abs(ref - richardson(check, coarse)).tolist(),
                }
                print(
                    f"{key(name, phi0, kind)}: {time.perf_counter() - start:.1f} s",
                    file=sys.stderr,
                    flush=True,
                )
        OUT.write_text(json.dumps(data, indent=1) + "\n")  # each phi0 kept as it is done
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

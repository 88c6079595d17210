"""Cylinders and spheres: the steady injection from a cavity by the two methods, and
Cryer's sphere on the radial collocation, in one process.

    python benchmarks/bench_radial.py            # some ten seconds; prints the table
    python benchmarks/bench_radial.py --write    # and updates benchmarks/README.md

The steady states are timed at large deformation (pressure drop 0.15 M, nonlinear-kKC,
phi0 = 0.5, outer/inner = 4), best of five, each method's largest difference from the
other in r (of the outer radius) beside it. Cryer's sphere is timed at the defaults (32
points, rtol 1e-8) at a load of 1e-5 M, its centre pressure against Cryer's series (the
one of tests/problems/test_sphere.py), and at 0.3 M to rest (c t / b^2 = 40); an
unconfined ramp-and-hold relaxation, a creep and a cavity injection transient at the
defaults. Then each transient by the collocation and by the finite volumes
(``method="finite-volume"``) at equal accuracy, and the ratio of their times.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests" / "problems"))
import _common  # noqa: E402
from test_sphere import TIMES, cryer  # noqa: E402

import poromech as pm  # noqa: E402

START, END = "<!-- radial:start -->", "<!-- radial:end -->"
MODEL = pm.model("nonlinear-kKC", phi0=0.5)


def steady_rows() -> list[str]:
    out = []
    for geometry in (pm.Cylinder(inner=0.25, outer=1.0), pm.Sphere(inner=0.25, outer=1.0)):
        for outer in ("free", "fixed"):
            problem = pm.CavityInjection(geometry=geometry, pressure_drop=0.15, outer=outer)
            runs, times = {}, {}
            for method in ("collocation", "bvp"):
                runs[method] = pm.steady_state(MODEL, problem, 41, method=method)
                times[method] = _common.best_time(
                    lambda m=method, p=problem: pm.steady_state(MODEL, p, 41, method=m)
                )
            gap = float(np.max(np.abs(runs["collocation"].r - runs["bvp"].r)))
            out.append(
                f"| steady injection, {geometry.name}, {outer} outside | "
                f"{times['collocation'] * 1e3:.1f} ms | {times['bvp'] * 1e3:.0f} ms | "
                f"{gap:.1e} | {times['bvp'] / times['collocation']:.1f}x |"
            )
            print(out[-1], flush=True)
    return out


def sphere_rows() -> list[str]:
    mat = MODEL.material
    load = -1e-5 * mat.M
    problem = pm.SphereConsolidation(load=load)
    seconds = _common.best_time(lambda: pm.solve(MODEL, problem, TIMES[-1], TIMES), repeat=3)
    run = pm.solve(MODEL, problem, TIMES[-1], TIMES)
    exact = cryer(TIMES, mat.M, 0.5 * (mat.M - mat.Lambda), 1.0, 1.0)
    err = float(np.max(np.abs(run.centre_pressure / -load - exact)))
    heavy = pm.SphereConsolidation(load=-0.3 * mat.M)
    big = _common.best_time(lambda: pm.solve(MODEL, heavy, 40.0, [0.1, 1.0, 40.0]), repeat=3)
    # unconfined compression: a 10% ramp-and-hold relaxation (ramp 0.2, to c t/b^2 = 20)
    disc = pm.UnconfinedCompression(displacement=pm.RampHold(0.01, 0.2), thickness=0.1)
    relax = _common.best_time(lambda: pm.solve(MODEL, disc, 20.0, [0.2, 1.0, 20.0]), repeat=3)
    # the injection from a hollow cylinder's cavity at a flux, from rest to its steady state
    tube = pm.Cylinder(inner=0.25, outer=1.0)
    flux = pm.steady_state(
        MODEL, pm.CavityInjection(geometry=tube, pressure_drop=0.1, outer="fixed")
    ).flux
    fed = pm.CavityInjection(geometry=tube, flux=flux, outer="fixed")
    inject = _common.best_time(lambda: pm.solve(MODEL, fed, 20.0, [0.1, 1.0, 20.0]), repeat=3)
    creep = pm.UnconfinedCompression(load=pm.RampHold(-0.05, 0.2), thickness=0.1)
    crept = _common.best_time(lambda: pm.solve(MODEL, creep, 20.0, [0.2, 1.0, 20.0]), repeat=3)
    return [
        f"| Cryer's sphere, load 1e-5 M, to c t/b^2 = 0.5 | {seconds * 1e3:.0f} ms | | "
        f"{err:.1e} (centre pressure / load, against the series) | |",
        f"| Cryer's sphere, load 0.3 M, to rest (c t/b^2 = 40) | {big * 1e3:.0f} ms | | | |",
        f"| unconfined ramp-and-hold, 10% strain, to c t/b^2 = 20 | {relax * 1e3:.0f} ms | | | "
        "target 20 ms: not met |",
        f"| unconfined creep, ramp to 0.05 M and hold, to c t/b^2 = 20 | {crept * 1e3:.0f} ms "
        "| | | |",
        f"| cavity injection at a flux (tube, held outside), to steady | {inject * 1e3:.0f} ms "
        "| | | target 20 ms: not met |",
    ]


#: The accuracy the two methods are timed at: the inner edge's pressure to this fraction of
#: the stress scale, at every output, against a converged collocation (64 points, 1e-11).
TARGET = 1e-4
NODES = (8, 12, 16, 24, 32, 48)
CELLS = (25, 50, 100, 200, 400, 800)


def _cheapest(problem, t, reference, scale, method):
    """(the resolution, its time, its error) of the first that meets TARGET."""
    for n in NODES if method == "engine" else CELLS:
        options = {"nodes": n} if method == "engine" else {"method": method, "cells": n}

        def run(o=options):
            return pm.solve(MODEL, problem, t[-1], t, rtol=1e-9, **o)

        err = float(np.max(np.abs(run().centre_pressure - reference.centre_pressure))) / scale
        if err < TARGET:
            return n, _common.best_time(run, repeat=3), err
    return None, float("nan"), err


def method_rows() -> list[str]:
    """Each transient by the collocation and by the finite volumes at equal accuracy."""
    rod = pm.Cylinder(outer=1.0)
    cases = {
        "Cryer's sphere, load 0.3 M": (pm.SphereConsolidation(load=-0.3), 0.3),
        "disc ramp-and-hold, 10%": (
            pm.UnconfinedCompression(displacement=pm.RampHold(0.01, 0.2), thickness=0.1),
            0.1,
        ),
        "disc creep, load 0.05 M": (pm.UnconfinedCompression(load=-0.05, thickness=0.1), 0.05),
        "free rod drying, 0.3 M": (pm.FreeSwelling(geometry=rod, bath_pressure=-0.3), 0.3),
    }
    t = np.array([0.05, 0.3, 1.0])
    out = []
    for name, (problem, scale) in cases.items():
        reference = pm.solve(MODEL, problem, t[-1], t, nodes=64, rtol=1e-11, atol=1e-13)
        n, col, e1 = _cheapest(problem, t, reference, scale, "engine")
        c, fv, e2 = _cheapest(problem, t, reference, scale, "finite-volume")
        out.append(
            f"| {name} | {n} points: {col * 1e3:.0f} ms ({e1:.0e}) | {c} cells: "
            f"{fv * 1e3:.0f} ms ({e2:.0e}) | {fv / col:.1f}x |"
        )
        print(out[-1], flush=True)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true")
    args = parser.parse_args()
    table = [
        "| run | collocation | solve_bvp | difference | ratio |",
        "|---|---:|---:|---:|---:|",
        *steady_rows(),
        *sphere_rows(),
    ]
    methods = [
        "",
        f"The transients by the two methods at equal accuracy: each at the fewest points or "
        f"cells (of {NODES} and {CELLS}) whose inner-edge pressure is within {TARGET:g} of the "
        "stress scale of a converged collocation at every output (t = 0.05, 0.3, 1), rtol "
        "1e-9, best of three:",
        "",
        "| run | collocation | finite volumes | ratio |",
        "|---|---:|---:|---:|",
        *method_rows(),
    ]
    text = "\n".join([f"Measured on {_common.machine()}, one core.", "", *table, *methods])
    print(text)
    if args.write:
        _common.write_between(text, START, END)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

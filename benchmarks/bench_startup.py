"""Time ``import poromech`` and a first solve in fresh processes (the engine issue's item 6).

Each measurement is a new Python process (nothing imported, nothing cached in memory),
best of ``--repeat``: the time to ``import poromech``, then to a first
``solve(..., method="engine")`` of the engine benchmark's problem (nonlinear-kKC
consolidation under -0.5 M to T_pe, at the paper's seven output times). For scale, the
same processes time ``import numpy`` and ``import scipy.linalg`` alone, which poromech needs
(the engine's LU factorisations are LAPACK's, through scipy.linalg), and ``import
scipy.integrate``, which only the finite volumes (BDF) and a flux-driven engine run (its wall
layer) import: the part of the import that is not poromech's own. Bytecode is cached first
(one untimed process, ``PYTHONDONTWRITEBYTECODE`` dropped), so that the runs time an
installed package's start-up, not the compilation of its sources.

    python benchmarks/bench_startup.py            # best of 5
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import load_average, machine  # noqa: E402

#: Issue 10's target for import plus a first solve, once cached [s].
TARGET = 0.5

PROBE = """
import json, time
t0 = time.perf_counter()
import {module}
t1 = time.perf_counter()
out = {{"import": t1 - t0}}
if "{module}" == "poromech":
    m = poromech.model("nonlinear-kKC", phi0=0.5)
    times = [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0]
    poromech.solve(m, poromech.Consolidation(-0.5 * m.material.M), 1.0, times,
                   method="engine")
    out["solve"] = time.perf_counter() - t1
print(json.dumps(out))
"""


def probe(module: str) -> dict:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # timed once cached, as installed
    done = subprocess.run(
        [sys.executable, "-c", PROBE.format(module=module)],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    print(f"# {machine()}; load average {load_average():.2f}; best of {args.repeat}")
    rows = {}
    for module in ("numpy", "scipy.linalg", "scipy.integrate", "poromech"):
        probe(module)  # untimed: caches the bytecode
        runs = [probe(module) for _ in range(args.repeat)]
        rows[module] = {k: min(r[k] for r in runs) for k in runs[0]}
    ours = rows["poromech"]
    total = ours["import"] + ours["solve"]
    print("| step | time [s] |")
    print("|---|---|")
    print(f"| import numpy (alone) | {rows['numpy']['import']:.3f} |")
    print(f"| import scipy.linalg (alone) | {rows['scipy.linalg']['import']:.3f} |")
    print(f"| import scipy.integrate (alone) | {rows['scipy.integrate']['import']:.3f} |")
    print(f"| import poromech | {ours['import']:.3f} |")
    print(f"| first solve (engine) | {ours['solve']:.3f} |")
    print(f"| import + first solve | {total:.3f} (target {TARGET}, x {total / TARGET:.2f}) |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

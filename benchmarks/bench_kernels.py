"""Time the engine with and without the compiled law kernels (numba), in one process.

The problem of benchmarks/bench_engine.py (nonlinear-kKC consolidation under
sigma'*/M = -0.5, phi0 = 0.5, to t/T_pe = 1, delta at the paper's seven output
times), at bench_engine.py's fastest runs to its targets (an error of 1e-6: rtol = 3e-5,
N = 24; of 1e-8: rtol = 1e-6, the engine's N, also the defaults) and at rtol = 1e-8: the
best of REPEAT solves with poromech.engine.kernels.ENABLED on and off, alternated, and
the largest difference of delta between the two. Then, in fresh processes: the first
solve with an empty numba cache (the kernels compiled) and with the cache filled
(loaded), against the first solve without the kernels. One core: OpenBLAS is held to
one thread before numpy loads.

    python benchmarks/bench_kernels.py           # about 30 s; prints the table
    python benchmarks/bench_kernels.py --quick   # one repeat, no fresh processes
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
import _common  # noqa: E402

import poromech as pm  # noqa: E402
from poromech.engine import kernels  # noqa: E402

MODEL = "nonlinear-kKC"
LOAD = -0.5
T_END = 1.0
#: (what, rtol, atol, nodes or None for the engine's choice)
ROWS = (
    ("error 1e-6 (fastest)", 3e-5, 3e-7, 24),
    ("error 1e-8 (fastest), defaults", 1e-6, 1e-8, None),
    ("rtol 1e-8", 1e-8, 1e-10, None),
)
REPEAT = 7
ROUNDS = 3  # on/off alternated, so that a slow spell of the machine hits both

#: A fresh process: import, one solve, the times as JSON (the kernels as the env says).
FRESH = """
import json, os, time
t0 = time.perf_counter()
import poromech as pm
t1 = time.perf_counter()
m = pm.model("nonlinear-kKC", phi0=0.5)
pm.solve(m, pm.Consolidation(-0.5), 1.0, [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0],
         method="lagrangian", rtol=1e-6, atol=1e-8)
t2 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "first solve": t2 - t1}))
"""


def solve(rtol, atol, nodes=None):
    m = pm.model(MODEL, phi0=0.5)
    return pm.solve(
        m,
        pm.Consolidation(LOAD * m.material.M),
        T_END,
        _common.T_EVAL,
        method="lagrangian",
        rtol=rtol,
        atol=atol,
        nodes=nodes,
    )


def timed(rtol, atol, nodes, enabled: bool, repeat: int) -> tuple[float, np.ndarray]:
    saved, kernels.ENABLED = kernels.ENABLED, enabled
    try:
        delta = solve(rtol, atol, nodes).delta  # warm: the similarity layer, the kernels
        return _common.best_time(lambda: solve(rtol, atol, nodes), repeat), delta
    finally:
        kernels.ENABLED = saved


def rows(repeat: int, rounds: int) -> list[dict]:
    out = []
    for what, rtol, atol, nodes in ROWS:
        on, off = [], []
        for _ in range(rounds):
            t_off, d_off = timed(rtol, atol, nodes, False, repeat)
            t_on, d_on = timed(rtol, atol, nodes, True, repeat)
            off.append(t_off)
            on.append(t_on)
        diff = float(np.max(np.abs(d_on - d_off) / np.abs(d_off)))
        out.append(
            dict(
                what=what,
                settings=f"rtol={rtol:g} atol={atol:g} N={'auto' if nodes is None else nodes}",
                rtol=rtol,
                numpy=min(off),
                kernels=min(on),
                delta_rel_diff=diff,
            )
        )
    return out


def fresh(env_extra: dict) -> dict:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", **env_extra)
    done = subprocess.run(
        [sys.executable, "-c", FRESH], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def start_up() -> dict:
    """First solves in fresh processes: no kernels, kernels compiled, kernels from cache."""
    with tempfile.TemporaryDirectory() as cache:
        compiled = fresh({"NUMBA_CACHE_DIR": cache})
        cached = min(
            (fresh({"NUMBA_CACHE_DIR": cache}) for _ in range(3)), key=lambda r: r["first solve"]
        )
    plain = min(
        (fresh({"POROMECH_KERNELS": "0"}) for _ in range(3)), key=lambda r: r["first solve"]
    )
    return {"without kernels": plain, "compiled (empty cache)": compiled, "from cache": cached}


def report(res: list[dict], startup: dict | None) -> str:
    lines = [
        f"Engine on {MODEL} consolidation, sigma'*/M = {LOAD}, to t/T_pe = {T_END:g}, "
        "best of the runs",
        "",
        "| row | settings | numpy laws [ms] | compiled kernels [ms] | speed-up "
        "| max rel. diff. of delta |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in res:
        lines.append(
            f"| {r['what']} | {r['settings']} | {1e3 * r['numpy']:.1f} | "
            f"{1e3 * r['kernels']:.1f} | {r['numpy'] / r['kernels']:.2f}x | "
            f"{r['delta_rel_diff']:.1e} |"
        )
    if startup:
        lines += [
            "",
            "| fresh process | import [s] | first solve, rtol = 1e-6 [s] |",
            "| --- | --- | --- |",
        ]
        for label, r in startup.items():
            lines.append(f"| {label} | {r['import']:.3f} | {r['first solve']:.3f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repeat, no fresh processes")
    args = parser.parse_args(argv)
    if not kernels.ENABLED:
        print("numba is not installed (or POROMECH_KERNELS=0): nothing to compare")
        return 1
    t0 = time.perf_counter()
    res = rows(1 if args.quick else REPEAT, 1 if args.quick else ROUNDS)
    startup = None if args.quick else start_up()
    print(report(res, startup))
    print(f"\n({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

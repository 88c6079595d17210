"""Time the engine with and without the compiled law kernels and Radau IIA (numba), in one process.

The problem of benchmarks/bench_engine.py (nonlinear-kKC consolidation under
sigma'*/M = -0.5, phi0 = 0.5, to t/T_pe = 1, delta at the paper's seven output
times), at bench_engine.py's fastest runs to its targets (an error of 1e-6: rtol = 3e-5,
N = 24; of 1e-8: rtol = 1e-6, the engine's N, also the defaults), at rtol = 1e-8, and
as ``solve`` makes it by default (tol = 1e-6: a run and its check run): the best of
REPEAT solves three ways, alternated: the laws through numpy (POROMECH_KERNELS=0), the
compiled law kernels in the numpy Radau IIA (poromech.engine.kernels), and the whole
interval between outputs compiled (poromech.engine.compiled, the default with numba);
the largest difference of delta from the numpy run. For the fastest run, where its time
goes (the compiled intervals, the rest in Python). Then, in fresh processes: the first
solve with an empty numba cache (compiled) and with the cache filled (loaded), against
the first solve without numba. One core: OpenBLAS is held to one thread before numpy loads.

    python benchmarks/bench_kernels.py           # about 30 s; prints the table
    python benchmarks/bench_kernels.py --quick   # one repeat, no fresh processes
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import functools  # noqa: E402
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
from poromech.engine import driver, fast_radau, kernels, start  # noqa: E402

MODEL = "nonlinear-kKC"
LOAD = -0.5
T_END = 1.0
#: (what, rtol, atol, nodes or None for the engine's choice)
ROWS = (
    ("error 1e-6 (fastest)", 3e-5, 3e-7, 24),
    ("error 1e-8 (fastest), defaults", 1e-6, 1e-8, None),
    ("rtol 1e-8", 1e-8, 1e-10, None),
    ("solve's default: tol 1e-6", None, None, None),
)
#: The three ways: (label, kernels on, compiled interval on).
WAYS = (("numpy", False, False), ("kernels", True, False), ("compiled", True, True))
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
         method="engine", rtol=1e-6, atol=1e-8)
t2 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "first solve": t2 - t1}))
"""


@functools.cache
def case():
    """The model and the problem, made once: what is timed is the solve."""
    m = pm.model(MODEL, phi0=0.5)
    return m, pm.Consolidation(LOAD * m.material.M)


def solve(rtol, atol, nodes=None):
    m, problem = case()
    if rtol is None:  # the default: tol = 1e-6, a run and its check run
        return pm.solve(m, problem, T_END, _common.T_EVAL, compiled=COMPILED[0])
    return pm.solve(
        m, problem, T_END, _common.T_EVAL, method="engine", rtol=rtol, atol=atol, nodes=nodes,
        compiled=COMPILED[0],
    )  # fmt: skip


#: The ``compiled`` option of the solves timed now (set by :func:`switched`).
COMPILED = [True]


def switched(fun, kernels_on: bool, compiled_on: bool):
    """fun() with the compiled kernels on or off (solve's ``compiled``), and with the
    compiled intervals (fast_radau) or the numpy integrator under the kernels."""
    saved = COMPILED[0], fast_radau.usable
    COMPILED[0] = kernels_on
    if not compiled_on:
        fast_radau.usable = lambda system: False
    try:
        return fun()
    finally:
        COMPILED[0], fast_radau.usable = saved


def timed(rtol, atol, nodes, way, repeat: int) -> tuple[float, np.ndarray]:
    _, on, whole = way

    def run():
        delta = solve(rtol, atol, nodes).delta  # warm: the similarity layer, the kernels
        return _common.best_time(lambda: solve(rtol, atol, nodes), repeat), delta

    return switched(run, on, whole)


def rows(repeat: int, rounds: int) -> list[dict]:
    out = []
    for what, rtol, atol, nodes in ROWS:
        best = {label: np.inf for label, _, _ in WAYS}
        deltas = {}
        for _ in range(rounds):
            for way in WAYS:
                t, deltas[way[0]] = timed(rtol, atol, nodes, way, repeat)
                best[way[0]] = min(best[way[0]], t)
        diff = max(
            float(np.max(np.abs(deltas[k][1:] - deltas["numpy"][1:]) / deltas["numpy"][1:]))
            for k in ("kernels", "compiled")
        )
        settings = "tol=1e-6" if rtol is None else f"rtol={rtol:g} atol={atol:g} "
        if rtol is not None:
            settings += f"N={'auto' if nodes is None else nodes}"
        out.append(dict(what=what, settings=settings, rtol=rtol, **best, delta_rel_diff=diff))
    return out


class _Timed(fast_radau.CompiledRadau):
    """The compiled integrator, timed: the integrators made, the seconds in their steps."""

    made: list = []
    seconds = 0.0

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        _Timed.made.append(self)

    def step(self):
        t0 = time.perf_counter()
        try:
            return super().step()
        finally:
            _Timed.seconds += time.perf_counter() - t0

    def land(self, targets):  # (the landings' compiled calls, timed as they are made)
        it = super().land(targets)
        while True:
            t0 = time.perf_counter()
            try:
                item = next(it)
            except StopIteration:
                _Timed.seconds += time.perf_counter() - t0
                return
            _Timed.seconds += time.perf_counter() - t0
            yield item


#: The Python parts of a run timed besides the compiled intervals: (label, class, method).
PARTS = (
    ("start", start.Start, "profiles"),  # the similarity profiles of the early outputs, t_s
    ("outputs", driver._Recorder, "_rows"),  # the outputs' fields and checks
)


def _timing(seconds: dict, label: str, method):
    def timed_method(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return method(*args, **kwargs)
        finally:
            seconds[label] += time.perf_counter() - t0

    return timed_method


def parts(rtol=3e-5, atol=3e-7, nodes=24, repeat: int = REPEAT) -> dict:
    """The fastest run's time, its steps, its time in the compiled intervals, and in the
    Python parts of ``PARTS``."""
    saved = fast_radau.CompiledRadau
    methods = [(cls, name, getattr(cls, name)) for _, cls, name in PARTS]
    seconds = {label: 0.0 for label, _, _ in PARTS}
    fast_radau.CompiledRadau = _Timed
    for (label, _, _), (cls, name, method) in zip(PARTS, methods, strict=True):
        setattr(cls, name, _timing(seconds, label, method))
    try:
        solve(rtol, atol, nodes)
        best = None
        for _ in range(repeat):
            _Timed.made, _Timed.seconds = [], 0.0
            seconds.update({k: 0.0 for k in seconds})
            t0 = time.perf_counter()
            sol = solve(rtol, atol, nodes)
            total = time.perf_counter() - t0
            if best is None or total < best["total"]:
                steps = sum(c.steps for c in _Timed.made)
                best = dict(total=total, compiled=_Timed.seconds, steps=steps, **seconds)
    finally:
        fast_radau.CompiledRadau = saved
        for cls, name, method in methods:
            setattr(cls, name, method)
    best["nodes"] = sol.x.shape[1] - 1
    return best


def fresh(env_extra: dict) -> dict:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", **env_extra)
    done = subprocess.run(
        [sys.executable, "-c", FRESH], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def start_up() -> dict:
    """First solves in fresh processes: no kernels, kernels compiled, kernels from cache
    (numba loaded at the first solve, POROMECH_KERNELS=1, so that it is what is timed)."""
    with tempfile.TemporaryDirectory() as cache:
        now = {"NUMBA_CACHE_DIR": cache, "POROMECH_KERNELS": "1"}
        compiled = fresh(now)
        cached = min((fresh(now) for _ in range(3)), key=lambda r: r["first solve"])
    plain = min(
        (fresh({"POROMECH_KERNELS": "0"}) for _ in range(3)), key=lambda r: r["first solve"]
    )
    return {"without kernels": plain, "compiled (empty cache)": compiled, "from cache": cached}


def report(res: list[dict], startup: dict | None, split: dict | None = None) -> str:
    lines = [
        f"Engine on {MODEL} consolidation, sigma'*/M = {LOAD}, to t/T_pe = {T_END:g}, "
        "best of the runs",
        "",
        "| row | settings | numpy laws [ms] | compiled kernels [ms] | compiled intervals [ms] "
        "| speed-up | max rel. diff. of delta |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in res:
        lines.append(
            f"| {r['what']} | {r['settings']} | {1e3 * r['numpy']:.1f} | "
            f"{1e3 * r['kernels']:.1f} | {1e3 * r['compiled']:.1f} | "
            f"{r['numpy'] / r['compiled']:.1f}x | {r['delta_rel_diff']:.1e} |"
        )
    if split:
        rest = split["total"] - split["compiled"] - split["start"] - split["outputs"]
        lines += [
            "",
            f"The fastest run (rtol=3e-5, N={split['nodes']}), compiled: "
            f"{1e3 * split['total']:.2f} ms in all, {1e3 * split['compiled']:.2f} ms in the "
            f"compiled intervals ({split['steps']} steps, "
            f"{1e6 * split['compiled'] / max(split['steps'], 1):.0f} us per step); in Python "
            f"{1e3 * split['start']:.2f} ms in the similarity profiles of the early outputs "
            f"and the start, {1e3 * split['outputs']:.2f} ms in the outputs' fields and "
            f"checks, {1e3 * rest:.2f} ms in the rest (the driver, the integrators' set-up, "
            "the outputs' edge values, solve's arguments and result).",
        ]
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
    if not kernels.ready():
        print("numba is not installed (or POROMECH_KERNELS=0): nothing to compare")
        return 1
    t0 = time.perf_counter()
    res = rows(1 if args.quick else REPEAT, 1 if args.quick else ROUNDS)
    split = parts(repeat=1 if args.quick else REPEAT)
    startup = None if args.quick else start_up()
    print(report(res, startup, split))
    print(f"\n({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

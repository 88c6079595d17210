"""Unconfined compression against a finite-element reference written here (scikit-fem): a
disc's ramp-and-hold force relaxation at a strain of 1e-5, where both follow the linear
theory (Armstrong, Lai & Mow 1984), timed at equal accuracy against that theory.

    python benchmarks/bench_radial_fe.py            # a minute or two; prints the table
    python benchmarks/bench_radial_fe.py --write    # and updates benchmarks/README.md

The reference is the linear theory's force, F/(pi b^2) = E(s) eps(s) with the disc's
modulus E(s) of poromech.analysis.disc_cycles and the ramp's eps(s) = eps0 (1 - e^{-s t0})
/ (t0 s^2), inverted by Talbot's method (mpmath) at the outputs. The finite elements are
what a finite-element code does for this problem (FEBio's biphasic unconfined compression,
in one dimension): the linear biphasic mixture in the radius, the displacement on
quadratic and the pressure on linear elements (Taylor-Hood, scikit-fem's 1-D mesh with the
weight r), the side drained and free, the axial strain imposed, and BDF2 in time (a first
backward-Euler step) on a grid of steps that is even over the ramp and grows geometrically
over the hold; the force is 2 pi int (sigma'_z - p) r dr. Each method is run at the
coarsest of its settings whose force is within TARGET of the peak force at every output,
best of three, one core; the ratio is the elements' time over poromech's.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import _common  # noqa: E402

import poromech as pm  # noqa: E402

START, END = "<!-- radial-fe:start -->", "<!-- radial-fe:end -->"
MODEL = pm.model("nonlinear-kKC", phi0=0.5)  # M = k0 = mu = L = 1, poisson 1/4
STRAIN, RAMP, T_END = 1e-5, 0.2, 4.0
T = np.array([0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 4.0])
#: The accuracy both are timed at: the force within this of the peak force at every output.
TARGET = 1e-4


def linear_force(t) -> np.ndarray:
    """The linear theory's F/(pi b^2) at the times t (Talbot's inversion)."""
    import mpmath

    mat = MODEL.material
    M, G = mat.M, 0.5 * (mat.M - mat.Lambda)
    c = mat.k0 * M / mat.mu

    def ramp(s):  # E(s) eps0/(t0 s^2), the ramp's start; its end is this, shifted by t0
        x = mat.L * mpmath.sqrt(s / c)
        ratio = mpmath.besseli(1, x) / (x * mpmath.besseli(0, x))
        return G * (2 + (M - 4 * G * ratio) / (M - 2 * G * ratio)) * STRAIN / (RAMP * s * s)

    def at(ti):
        value = mpmath.invertlaplace(ramp, ti, method="talbot")
        if ti > RAMP:
            value -= mpmath.invertlaplace(ramp, ti - RAMP, method="talbot")
        return -float(value)  # (compression: the force is negative)

    return np.array([at(float(ti)) for ti in t])


def fe_force(elements: int, ramp_steps: int, growth: float) -> np.ndarray:
    """F/(pi b^2) at T by Taylor-Hood elements and BDF2 (see the module docstring)."""
    from scipy.sparse import bmat, csc_matrix
    from scipy.sparse.linalg import splu
    from skfem import Basis, BilinearForm, ElementLineP1, ElementLineP2, LinearForm, MeshLine

    mat = MODEL.material
    lam, G = mat.Lambda, 0.5 * (mat.M - mat.Lambda)
    k = mat.k0 / mat.mu
    b = mat.L
    mesh = MeshLine(np.linspace(0.0, b, elements + 1))
    bu = Basis(mesh, ElementLineP2(), intorder=4)
    bp = Basis(mesh, ElementLineP1(), intorder=4)

    @BilinearForm
    def stiffness(u, v, w):
        r = w.x[0]
        du, dv = u.grad[0], v.grad[0]
        return ((lam + 2 * G) * (du * dv + u * v / r**2) + lam * (u * dv + du * v) / r) * r

    @BilinearForm
    def coupling(p, v, w):  # int p (v' + v/r) r dr
        r = w.x[0]
        return p * (v.grad[0] + v / r) * r

    @BilinearForm
    def darcy(p, q, w):
        return k * p.grad[0] * q.grad[0] * w.x[0]

    @LinearForm
    def strain_load(v, w):  # int lambda (v' + v/r) r dr, per unit axial strain
        return lam * (v.grad[0] + v / w.x[0]) * w.x[0]

    @LinearForm
    def volume(q, w):  # int q r dr
        return q * w.x[0]

    K, C = stiffness.assemble(bu), coupling.assemble(bp, bu)
    H = darcy.assemble(bp)
    f_e, g_e = strain_load.assemble(bu), volume.assemble(bp)
    # Dirichlet: u(0) = 0 (the centre), p(b) = 0 (the drained side)
    fixed_u = bu.get_dofs(lambda x: np.isclose(x[0], 0.0)).all()
    fixed_p = bp.get_dofs(lambda x: np.isclose(x[0], b)).all()
    keep_u = np.setdiff1d(np.arange(bu.N), fixed_u)
    keep_p = np.setdiff1d(np.arange(bp.N), fixed_p)
    K, C, H = K[keep_u][:, keep_u], C[keep_u][:, keep_p], H[keep_p][:, keep_p]
    f_e, g_e = f_e[keep_u], g_e[keep_p]
    nu = keep_u.size
    # the force: 2 pi int (sigma'_z - p) r dr, sigma'_z = lambda (u' + u/r) + (lambda + 2G) eps
    ones_p = volume.assemble(bp)[keep_p]
    area = 0.5 * b**2

    def force(u, p, eps):
        return 2.0 * (f_e @ u + (lam + 2 * G) * eps * area - ones_p @ p) / b**2

    def strain(t):
        return -STRAIN * min(t, RAMP) / RAMP

    # the steps: even over the ramp, then growing by ``growth`` to T_END, landing on T
    times = list(np.linspace(0.0, RAMP, ramp_steps + 1))
    dt = RAMP / ramp_steps
    while times[-1] < T_END:
        dt *= growth
        times.append(min(times[-1] + dt, T_END))
    times = np.unique(np.concatenate([times, T]))
    u, p = np.zeros(nu), np.zeros(keep_p.size)
    history = [(0.0, u, p)]
    out = []
    for n in range(1, times.size):
        t1, h = times[n], times[n] - times[n - 1]
        eps, eps0 = strain(t1), strain(times[n - 1])
        if n == 1:  # backward Euler first
            a0, rhs_u, rhs_e = 1.0 / h, history[-1][1] / h, eps0 / h
        else:  # BDF2 of variable steps, omega = h_n / h_(n-1)
            w = h / (times[n - 1] - times[n - 2])
            u1, u2, e2 = history[-1][1], history[-2][1], strain(times[n - 2])
            a0 = (1 + 2 * w) / ((1 + w) * h)
            rhs_u = ((1 + w) * u1 - w * w / (1 + w) * u2) / h
            rhs_e = ((1 + w) * eps0 - w * w / (1 + w) * e2) / h
        # [[K, -C], [a0 C^T, H]] [u, p] = [-eps f, C^T rhs_u - (a0 eps - rhs_e) g]
        A = csc_matrix(bmat([[K, -C], [C.T * a0, H]]))
        rhs = np.concatenate([-eps * f_e, C.T @ rhs_u - (a0 * eps - rhs_e) * g_e])
        x = splu(A).solve(rhs)
        u, p = x[:nu], x[nu:]
        history.append((t1, u, p))
        if np.any(np.isclose(t1, T, rtol=1e-12, atol=0.0)):
            out.append(force(u, p, eps))
    return np.array(out)


def poromech_force(nodes: int, rtol: float) -> np.ndarray:
    disc = pm.UnconfinedCompression(displacement=pm.RampHold(STRAIN * 0.1, RAMP), thickness=0.1)
    run = pm.solve(MODEL, disc, T_END, T, nodes=nodes, rtol=rtol)
    return disc.measured(run, "load")


def _cheapest(settings, run, exact):
    peak = np.max(np.abs(exact))
    for setting in settings:
        err = float(np.max(np.abs(run(*setting) - exact))) / peak
        if err < TARGET:
            seconds = _common.best_time(lambda s=setting: run(*s), repeat=3)
            return setting, seconds, err
    return None, float("nan"), err


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true")
    args = parser.parse_args()
    start = time.perf_counter()
    exact = linear_force(T)
    print(f"the linear theory at {T.size} times: {time.perf_counter() - start:.1f} s", flush=True)
    fe = _cheapest([(n, m, g) for n, m, g in ((10, 10, 1.3), (20, 20, 1.2), (40, 40, 1.1),
                                              (80, 80, 1.05), (160, 160, 1.02))],
                   fe_force, exact)  # fmt: skip
    ours = _cheapest([(n, r) for n in (6, 8, 12) for r in (1e-4, 1e-5, 1e-6)], poromech_force,
                     exact)  # fmt: skip
    rows = [
        "| method | setting | force error (of the peak) | time |",
        "|---|---|---:|---:|",
        f"| finite elements (Taylor-Hood, BDF2) | {fe[0][0]} elements, {fe[0][1]} ramp steps, "
        f"growth {fe[0][2]} | {fe[2]:.1e} | {fe[1] * 1e3:.0f} ms |",
        f"| poromech (radial collocation) | {ours[0][0]} points, rtol {ours[0][1]:g} | "
        f"{ours[2]:.1e} | {ours[1] * 1e3:.0f} ms |",
        "",
        f"Ratio at equal accuracy ({TARGET:g} of the peak force): the elements take "
        f"{fe[1] / ours[1]:.1f}x poromech's time.",
    ]
    text = "\n".join([f"Measured on {_common.machine()}, one core.", "", *rows])
    print(text)
    if args.write:
        _common.write_between(text, START, END)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

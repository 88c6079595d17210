"""Timing of the exact steady states (paper App. D-F).

Measures, in one process:

* closed-form steady states vectorised over 1e5 pressure drops, per load, for
  the four kinematically exact shipped models and the linear model, with the
  fields at 2 and at 101 points (target: <= 20 microseconds per load at 101
  points); baseline: one ``numpy.log`` over the same 1e5 loads;
* a quadrature steady state of one load for user-defined laws (a neo-Hookean
  type elasticity without ``J_of_stress`` and an exponential permeability),
  with imposed pressure drop and imposed flux (target: <= 5 ms); baseline: one
  ``scipy.integrate.quad`` of the integrand of Eq. D1 over the same interval.

Run: ``python benchmarks/bench_steady.py`` (about half a minute).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad

from poromech.material import Material
from poromech.models import Model, model
from poromech.problems import FluidDriven
from poromech.steady import max_values, steady_state

N_LOADS = 100_000
REPEAT = 3


def best_time(fun, repeat: int = REPEAT, number: int = 1) -> float:
    """Smallest wall time of ``number`` calls, over ``repeat`` runs, per call [s]."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fun()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


@dataclass(frozen=True)
class NeoHookean:
    """sigma'_xx = (M/2)(J - 1/J); no J_of_stress, so the numerical inverse is used."""

    def stress(self, J, material):
        J = np.asarray(J, dtype=float)
        return 0.5 * material.M * (J - 1.0 / J)

    def lateral_stress(self, J, material):
        J = np.asarray(J, dtype=float)
        return 0.5 * material.Lambda * (J - 1.0 / J)

    def dstress(self, J, material):
        J = np.asarray(J, dtype=float)
        return 0.5 * material.M * (1.0 + 1.0 / J**2)


@dataclass(frozen=True)
class ExponentialPermeability:
    """k = k0 exp(beta (phi - phi0)/(1 - phi0))."""

    beta: float = 3.0

    def k(self, phi, material):
        phi0 = material.phi0
        return material.k0 * np.exp(self.beta * (np.asarray(phi, dtype=float) - phi0) / (1 - phi0))

    def dk(self, phi, material):
        return self.beta / (1.0 - material.phi0) * self.k(phi, material)


def vectorised_rows():
    rows = []
    for name in ("nonlinear-k0", "nonlinear-kKC", "intermediate-k0", "intermediate-kKC", "linear"):
        m = model(name, phi0=0.5)
        dp = np.linspace(0.02, 0.9, N_LOADS) * float(max_values(m).pressure_drop)
        base = best_time(lambda dp=dp: np.log(dp))
        method = "closed" if m.exact else "auto"
        for points in (2, 101):
            problem = FluidDriven(pressure_drop=dp)

            def run(m=m, problem=problem, points=points, method=method):
                steady_state(m, problem, points=points, method=method)

            run()  # warm up (page in the memory of the result)
            t = best_time(run)
            rows.append(
                (f"{name}, closed form, {points} points", t / N_LOADS * 1e6, "us/load", t / base)
            )
    return rows, "numpy.log over 1e5 loads"


def quadrature_rows():
    mat = Material(phi0=0.5)
    user = Model(mat, NeoHookean(), ExponentialPermeability(), name="user")
    rows = []
    # Baseline: scipy's adaptive quad of the integrand k dsigma/dphi over the same interval.
    phi_l = float(user.phi_of_stress(-0.3))

    def integrand(phi):
        return float(user.k(phi) * user.dstress(phi))

    base = best_time(lambda: quad(integrand, phi_l, 0.5), number=20)
    for label, problem in (
        ("pressure drop", FluidDriven(pressure_drop=0.3)),
        ("flux", FluidDriven(flux=0.1)),
    ):
        for points in (2, 101):

            def run(problem=problem, points=points):
                steady_state(user, problem, points=points)

            run()
            t = best_time(run, number=10)
            rows.append(
                (f"user laws, quadrature, {label}, {points} points", t * 1e3, "ms", t / base)
            )
    return rows, "one scipy.integrate.quad of k dsigma/dphi"


def main() -> None:
    print(f"{'case':<48}{'time':>10}  {'unit':<8}{'x baseline':>11}")
    for rows, baseline in (vectorised_rows(), quadrature_rows()):
        for label, value, unit, ratio in rows:
            print(f"{label:<48}{value:>10.2f}  {unit:<8}{ratio:>11.1f}")
        print(f"  (baseline: {baseline})")


if __name__ == "__main__":
    main()

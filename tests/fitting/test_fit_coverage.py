"""The honesty of the intervals: over 50 noise realisations of one creep test, the 95 %
intervals of M and k0 hold the truth in 90-99 % of them (issue 13's coverage check).

Cheap settings (16 cells, 20 points) keep the 50 fits to a few seconds each ten; the data
are made with the same settings, so the check is of the statistics, not of the solver.
"""

import numpy as np
import pytest

import poromech as pm

TRUE = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
START = pm.Material(phi0=0.8, M=70e3, poisson=0.25, k0=1.5e-14, mu=1e-3, L=1.2e-3)
SOLVER = {"method": "engine", "rtol": 1e-4}
REALISATIONS = 50


@pytest.mark.slow
def test_ci95_coverage_of_m_and_k0_over_50_realisations():
    problem = pm.Consolidation(load=-20e3, drainage="piston")
    t = np.geomspace(0.01, 3.0, 20) * TRUE.T_pe
    y = pm.solve(pm.model("nonlinear-kKC", material=TRUE), problem, t[-1], t_eval=t,
                 **SOLVER).delta  # fmt: skip
    sigma = 0.01 * y.max()
    hits = {"M": 0, "k0": 0}
    widths = []
    for seed in range(REALISATIONS):
        data = y + sigma * np.random.default_rng(1000 + seed).standard_normal(y.size)
        r = pm.fit("nonlinear-kKC", pm.Experiment(problem, t=t, delta=data), ["M", "k0"],
                   START, solver=SOLVER)  # fmt: skip
        for name in hits:
            lo, hi = r.ci95[name]
            hits[name] += lo <= getattr(TRUE, name) <= hi
        widths.append(r.ci95["M"][1] / r.ci95["M"][0])
    for name, n in hits.items():
        assert 0.90 * REALISATIONS <= n <= 0.99 * REALISATIONS, (name, n)
    # the intervals are not honest by being wide: M to a few percent
    assert np.median(widths) < 1.1

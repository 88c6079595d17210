"""The engine's forward sensitivities, against central differences of whole runs.

The reference for each derivative is independent of the sensitivity equations: two runs of
the engine at p +- 1e-4 (in the parameter's coordinate) at a tight tolerance, on the same
nodes, differenced. The sensitivities come from one run at the default tolerance of a fit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import poromech as pm
from poromech.engine.sensitivity import Variants
from poromech.fitting import forward
from poromech.fitting.parameters import apply, free_parameters
from poromech.laws import elasticity_law

MATERIAL = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
T = MATERIAL.T_pe


def _neighbours(model, names, step):
    params = free_parameters(model, names)
    u = np.array([float(p.to_fitted(_value(model, p))) for p in params])
    values = [float(p.from_fitted(x)) for p, x in zip(params, u, strict=True)]

    def at(j, h):
        trial = list(values)
        trial[j] = float(params[j].from_fitted(u[j] + h))
        return apply(model, params, trial)

    plus = tuple(at(j, step) for j in range(len(params)))
    minus = tuple(at(j, -step) for j in range(len(params)))
    return plus, minus


def _value(model, p):
    owner = model.material if p.owner == "material" else getattr(model, p.owner)
    if p.name == "poisson":
        return model.material.poisson_ratio
    return getattr(owner, p.name)


CASES = [
    ("creep, piston", pm.Consolidation(load=-20e3, drainage="piston"), "delta"),
    ("creep, both faces", pm.Consolidation(load=-20e3), "delta"),
    (
        "relaxation, piston",
        pm.Consolidation(displacement=pm.RampHold(0.1e-3, ramp_time=T), drainage="piston"),
        "load",
    ),
    ("relaxation, both faces", pm.Consolidation(displacement=pm.RampHold(0.1e-3, T)), "load"),
    ("imposed flux", pm.FluidDriven(flux=2e-8, load=-5e3), "pressure_drop"),
    ("imposed pressure drop", pm.FluidDriven(pressure_drop=10e3), "flux"),
]


@pytest.mark.parametrize(("label", "problem", "observed"), CASES, ids=[c[0] for c in CASES])
def test_sensitivities_are_the_derivatives_of_whole_runs(label, problem, observed):
    model = pm.model("nonlinear-kKC", material=MATERIAL)
    names = ["M", "k0", "phi0"]
    t = np.geomspace(1e-3, 3.0, 40) * T if problem.control == "load" else None
    if t is None:
        t = np.linspace(0.05, 4.0, 40) * T
    plus, minus = _neighbours(model, names, 1e-3)
    run, slopes = pm.solver.sensitivities(
        model, problem, t[-1], t, Variants(plus, minus, 1e-3), rtol=1e-7, atol=1e-10
    )
    nodes = run.phi.shape[1] - 1
    h = 1e-4
    fine_plus, fine_minus = _neighbours(model, names, h)
    for j, name in enumerate(names):
        ys = [
            getattr(
                pm.solve(m, problem, t[-1], t_eval=t, method="engine", rtol=1e-11, atol=1e-13,
                         nodes=nodes),
                observed,
            )
            for m in (fine_plus[j], fine_minus[j])
        ]  # fmt: skip
        reference = (ys[0] - ys[1]) / (2 * h)
        scale = np.max(np.abs(reference))
        assert scale > 0
        np.testing.assert_allclose(
            slopes[observed][j], reference, rtol=0, atol=1e-5 * scale, err_msg=f"{label}: {name}"
        )


def test_the_sensitivity_to_the_permeability_is_the_exact_scaling():
    # creep of a shipped law: d delta / d ln k0 = t d delta/dt, since k0 enters through T_pe alone
    model = pm.model("nonlinear-kKC", material=MATERIAL)
    problem = pm.Consolidation(load=-20e3, drainage="piston")
    t = np.geomspace(1e-4, 3.0, 50) * T  # early outputs too: from the similarity layers
    plus, minus = _neighbours(model, ["k0"], 1e-3)
    run, slopes = pm.solver.sensitivities(
        model, problem, t[-1], t, Variants(plus, minus, 1e-3), rtol=1e-8, atol=1e-11
    )
    exact = t * run.v_s[:, 0]
    np.testing.assert_allclose(slopes["delta"][0], exact, rtol=0, atol=1e-6 * exact.max())


def test_a_shape_parameter_s_sensitivity_is_the_derivative_of_whole_runs():
    model = pm.model("nonlinear-kKC", material=MATERIAL)
    model = model.replace(elasticity=elasticity_law("holmes-mow", beta=0.5))
    problem = pm.Consolidation(load=-20e3, drainage="piston")
    t = np.geomspace(1e-3, 3.0, 30) * T
    plus, minus = _neighbours(model, ["beta"], 1e-3)
    run, slopes = pm.solver.sensitivities(
        model, problem, t[-1], t, Variants(plus, minus, 1e-3), rtol=1e-7, atol=1e-10
    )
    nodes = run.phi.shape[1] - 1
    fine = _neighbours(model, ["beta"], 1e-4)
    ys = [
        pm.solve(m[0], problem, t[-1], t_eval=t, method="engine", rtol=1e-11, atol=1e-13,
                 nodes=nodes).delta
        for m in fine
    ]  # fmt: skip
    reference = (ys[0] - ys[1]) / 2e-4
    np.testing.assert_allclose(
        slopes["delta"][0], reference, rtol=0, atol=1e-5 * np.abs(reference).max()
    )


def test_a_failed_run_carries_the_sensitivities_of_what_it_computed():
    model = pm.model("nonlinear-kKC", material=pm.Material(phi0=0.5))
    problem = pm.Consolidation(displacement=pm.RampHold(0.1, 0.05), drainage="piston")
    plus, minus = _neighbours(model, ["M"], 1e-3)
    with pytest.raises(pm.SolverError, match="pores at the piston") as err:
        pm.solver.sensitivities(
            model, problem, 1.0, np.linspace(0.01, 1.0, 100), Variants(plus, minus, 1e-3)
        )
    n = err.value.partial.t.size
    assert n > 0 and err.value.slopes["load"].shape == (1, n)
    assert np.all(np.isfinite(err.value.slopes["load"]))


def test_neighbours_are_checked():
    model = pm.model("nonlinear-kKC", material=pm.Material(phi0=0.5))
    with pytest.raises(ValueError, match="one neighbour each way"):
        Variants((model,), (), 1e-3)
    with pytest.raises(ValueError, match="step must be > 0"):
        Variants((model,), (model,), 0.0)
    longer = model.replace(material=model.material.replace(L=2.0))
    with pytest.raises(ValueError, match="share the model's length"):
        pm.solver.sensitivities(
            model, pm.Consolidation(-0.1), 1.0, [0.5, 1.0], Variants((longer,), (model,), 1e-3)
        )


def test_a_fit_s_slopes_come_from_the_sensitivities_not_differences():
    # the slope in M of a creep fit, from one run of the sensitivities at the fit's tolerance:
    # closer to the derivative of whole runs than a difference at the fit's step sqrt(rtol)
    # (measured: 6e-4 of the largest slope off for the difference, 1e-5 for the sensitivities)
    model = pm.model("nonlinear-kKC", material=MATERIAL)
    t = np.geomspace(0.01, 3.0, 60) * T
    problem = pm.Consolidation(load=-20e3, drainage="piston")
    experiment = pm.Experiment(problem, t=t, delta=np.zeros(t.size))
    params = free_parameters(model, ["M", "k0"])
    u = np.array([math.log(MATERIAL.M), math.log(MATERIAL.k0)])
    solver = pm.fitting.FIT_SOLVER
    counter = forward.Counter()
    base = forward.evaluate(model, experiment, solver, counter)
    jac, notes, differenced = forward.jacobian(model, params, u, experiment, base, solver, counter)
    assert not notes and list(differenced) == [True, False]  # M needs a run, k0 scales
    assert counter.solves == 2  # the base run and one run of the sensitivities
    fine = _neighbours(model, ["M"], 1e-4)
    ys = [
        pm.solve(m[0], problem, t[-1], t_eval=t, method="engine", rtol=1e-11, atol=1e-13).delta
        for m in fine
    ]
    reference = (ys[0] - ys[1]) / 2e-4
    scale = np.abs(reference).max()
    ours = np.max(np.abs(jac[:, 0] - reference)) / scale
    step = forward.fd_step(experiment, solver)
    shifted = apply(model, params, [MATERIAL.M * math.exp(step), MATERIAL.k0])
    difference = (forward.evaluate(shifted, experiment, solver).values - base.values) / step
    theirs = np.max(np.abs(difference - reference)) / scale
    assert ours < 2e-5 and ours < theirs / 10, (ours, theirs)


def test_pure_scales_of_the_diffusivity_are_found_and_others_are_not():
    # k0 and mu scale D, and so does M for a stress proportional to it; phi0 and shape
    # parameters do not: their explicit derivatives are the neighbours' differences
    from poromech.engine.collocation import Collocation
    from poromech.engine.driver import _Loads
    from poromech.engine.formulation import Lagrangian
    from poromech.engine.sensitivity import Augmented

    model = pm.model("nonlinear-kKC", material=MATERIAL)
    model = model.replace(elasticity=elasticity_law("holmes-mow", beta=0.5))
    names = ["M", "k0", "mu", "phi0", "beta"]
    f = Lagrangian(model)
    problem = pm.Consolidation(load=-20e3)
    aug = Augmented(
        Variants(*_neighbours(model, names, 1e-3), 1e-3),
        model,
        problem,
        Collocation(f, 16, "values"),
        _Loads(f, problem),
    )
    a = dict(zip(names, aug.scales, strict=True))
    assert a["M"] == pytest.approx(1.0, rel=1e-9) and a["k0"] == pytest.approx(1.0, rel=1e-9)
    assert a["mu"] == pytest.approx(-1.0, rel=1e-9)
    assert a["phi0"] is None and a["beta"] is None

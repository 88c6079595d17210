"""The radial bodies' second method (poromech.finite_volume.radial, pm.solve with
method="finite-volume") against the first, the Chebyshev collocation of
poromech.engine.radial, which shares only the laws with it: every radial problem agrees at
100 cells, and the difference falls at second order in the cells."""

from __future__ import annotations

import numpy as np
import pytest

import poromech as pm

MODEL = pm.model("nonlinear-kKC", phi0=0.5)
TUBE = pm.Cylinder(inner=0.25, outer=1.0)
ROD = pm.Cylinder(outer=1.0)
#: (problem, its stress scale [Pa]): each at large deformation
PROBLEMS = {
    "sphere": (pm.SphereConsolidation(load=-0.3), 0.3),
    "held-rod-swelling": (pm.FreeSwelling(geometry=ROD, bath_pressure=0.15, axial="fixed"), 0.15),
    "free-rod-drying": (pm.FreeSwelling(geometry=ROD, bath_pressure=-0.3), 0.3),
    "disc-relaxation": (
        pm.UnconfinedCompression(displacement=pm.RampHold(0.01, 0.2), thickness=0.1),
        0.1,
    ),
    "disc-creep": (pm.UnconfinedCompression(load=-0.05, thickness=0.1), 0.05),
    "cavity-flux": (pm.CavityInjection(geometry=TUBE, flux=0.05, outer="fixed"), 0.05),
}
T = np.array([0.05, 0.3, 1.0])


def gaps(problem, cells, reference):
    fv = pm.solve(MODEL, problem, T[-1], T, method="finite-volume", cells=cells, rtol=1e-9)
    assert fv.success
    return (
        np.max(np.abs(fv.centre_pressure - reference.centre_pressure)),
        np.max(np.abs(fv.radius - reference.radius)),
        np.max(np.abs(fv.lambda_z - reference.lambda_z)),
        np.max(np.abs(fv.force - reference.force)) if np.all(np.isfinite(fv.force)) else 0.0,
        np.max(np.abs(fv.outflow - reference.outflow)),
    )


@pytest.mark.parametrize("name", PROBLEMS)
def test_the_finite_volumes_agree_with_the_collocation(name):
    """At 100 cells: the inner edge's pressure (Cryer's centre, a cavity's wall) to 6e-4
    of the stress scale, the outer radius and a disc's axial stretch to 1e-5 (a step at
    the surface converges at first order in the radius: its first instants, when the
    drained layer is thinner than a cell; the rest at second), a cylinder's axial force
    (the pore pressure itself, a bath's included) to 1e-3 of the stress over the section,
    and the outflow at the surface to 5e-4 of its largest (measured 1.4e-4: Cryer's, a
    derivative at the surface of a steep profile at the first output; a held surface's is
    the injection's exactly)."""
    problem, scale = PROBLEMS[name]
    reference = pm.solve(MODEL, problem, T[-1], T, nodes=48, rtol=1e-9)
    pressure, radius, axial, force, outflow = gaps(problem, 100, reference)
    assert pressure < 6e-4 * scale
    assert radius < 1e-5 and axial < 1e-5
    assert force < 1e-3 * scale * np.pi
    assert outflow < 5e-4 * np.max(np.abs(reference.outflow))
    if name == "cavity-flux":  # (held outside: the volume cannot change)
        C = problem.flux * TUBE.inner
        np.testing.assert_allclose(reference.outflow, C / TUBE.outer, rtol=1e-9)


@pytest.mark.parametrize("name", ["sphere", "disc-relaxation", "cavity-flux"])
def test_the_finite_volumes_converge_at_second_order(name):
    problem, _ = PROBLEMS[name]
    reference = pm.solve(MODEL, problem, T[-1], T, nodes=48, rtol=1e-9)
    coarse, fine = gaps(problem, 40, reference)[0], gaps(problem, 80, reference)[0]
    assert np.log2(coarse / fine) == pytest.approx(2.0, abs=0.25)


def test_without_output_times_every_step_is_an_output_as_on_the_collocation():
    problem, _ = PROBLEMS["disc-relaxation"]
    fv = pm.solve(MODEL, problem, 1.0, method="finite-volume", cells=30, rtol=1e-6)
    assert fv.t.size > 10 and fv.t[-1] == 1.0 and np.all(np.diff(fv.t) > 0)
    assert fv.method == "finite-volume"

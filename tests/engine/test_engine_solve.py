"""solve(..., method="engine") against the series, the finite volumes and the steady states."""

import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from scipy.special import erfc

import poromech as pm
from poromech.engine import Lagrangian
from poromech.engine.chebyshev import Chebyshev
from poromech.engine.flux_layer import FluxLayer
from poromech.engine.similarity import EdgeLayer

sys.path.insert(0, str(Path(__file__).parents[1]))
from make_engine_reference import (  # noqa: E402
    CELLS,
    OUT,
    PHI0S,
    TIMES,
    cases,
    fv_delta,
    key,
    richardson,
)

MODELS = list(pm.MODELS)
LINEAR_PROBLEMS = {
    "consolidation": pm.Consolidation(-0.5),
    "pressure-drop": pm.FluidDriven(pressure_drop=0.5),
    "flux": pm.FluidDriven(flux=0.2),
    "tension": pm.Consolidation(0.2),
    "load-and-flux": pm.FluidDriven(flux=0.1, load=-0.1),
    "load-and-pressure-drop": pm.FluidDriven(pressure_drop=0.3, load=-0.1),
}
REFERENCE = json.loads(OUT.read_text())


def lagrangian(model, problem, t_end, t_eval=None, **kwargs):
    return pm.solve(model, problem, t_end, t_eval, method="engine", **kwargs)


# --- the early layers ---------------------------------------------------------------------------


def test_the_edge_layer_of_the_linear_model_is_an_erfc():
    f = Lagrangian(pm.model("linear"))
    v_e = float(f.v_of_stress(-0.5))
    layer = EdgeLayer(f, v_e)
    s = np.linspace(0.0, 12.0, 61)
    np.testing.assert_allclose(layer.excess(s), (v_e - 1) * erfc(s / 2), atol=1e-13)
    assert layer.integral == pytest.approx(2 * (1 - v_e) / np.sqrt(np.pi), rel=1e-12)
    assert layer.cumulative(50.0) == pytest.approx(-layer.integral, rel=1e-12)
    assert EdgeLayer(f, 1.0).trivial and EdgeLayer(f, 1.0).integral == 0.0


@pytest.mark.parametrize("name", ["nonlinear-kKC", "intermediate-k0"])
@pytest.mark.parametrize("load", [-0.5, 0.2])
def test_the_edge_layer_solves_the_similarity_ode(name, load):
    """(D(F) F')' + (s/2) F' = 0, checked on a finer grid than the one it was solved on."""
    f = Lagrangian(pm.model(name))
    layer = EdgeLayer(f, float(f.v_of_stress(load)))
    c = Chebyshev(300, layer.width)
    F = 1 + layer.excess(c.X)
    residual = c.D1 @ (f.diffusivity(F) * (c.D1 @ F)) + 0.5 * c.X * (c.D1 @ F)
    assert np.max(np.abs(residual[1:-1])) < 1e-7
    assert F[0] == pytest.approx(layer.v_edge, abs=1e-13)
    # the range is cut where F - 1 has fallen to round-off; beyond it F = 1
    end = np.abs(layer.excess(np.array([0.97, 1.0, 1.5]) * layer.width))
    assert end[0] < 1e-12 * abs(layer.v_edge - 1) and end[-1] == 0.0


def test_the_flux_layer_of_the_linear_model_is_an_ierfc():
    f = Lagrangian(pm.model("linear"))
    layer = FluxLayer(f, 0.2)
    (H,) = layer.march(np.array([0.01]), 1e-10, 1e-12)
    x = layer.cheb.X / 2
    exact = -0.4 * (np.exp(-(x**2)) / np.sqrt(np.pi) - x * erfc(x))
    np.testing.assert_allclose(H, exact, atol=1e-9)


@pytest.mark.parametrize("name, q", [("nonlinear-kKC", 0.05), ("intermediate-k0", -0.3)])
def test_the_flux_layer_meets_its_wall_condition_and_its_equation(name, q):
    """H_sigma = 2 (D(1 + tau H) H_s)_s + s H_s - H inside, D (D_1 H)_0 = q at the wall,
    with H_sigma from a centred difference of three outputs (independent of the integrator)."""
    f = Lagrangian(pm.model(name))
    layer = FluxLayer(f, q)
    t, d = 0.01, 1e-3  # d: the step in sigma = ln sqrt(t)
    lo, H, hi = layer.march(t * np.exp(2 * d * np.array([-1.0, 0.0, 1.0])), 1e-11, 1e-13)
    tau, D1, s = np.sqrt(t), layer.cheb.D1, layer.cheb.X
    dsigma = (hi - lo) / (2 * d)
    flux = f.diffusivity(1 + tau * H) * (D1 @ H)
    assert flux[0] == pytest.approx(q, rel=1e-10)
    flux[0] = q
    rhs = 2 * (D1 @ flux) + s * (D1 @ H) - H
    scale = np.max(np.abs(dsigma))
    assert scale > 1e-3 * np.max(np.abs(H))  # the layer is still changing: a real test
    np.testing.assert_allclose(dsigma[1:-1], rhs[1:-1], atol=1e-5 * scale)
    assert H[-1] == 0.0


@pytest.mark.parametrize("name, q", [("nonlinear-kKC", 0.05), ("intermediate-k0", -0.3)])
def test_the_flux_layer_s_first_order_start_is_off_by_tau_squared(name, q):
    """H = H_0 + tau H_1 + O(tau^2): against the layer marched at rtol 1e-12 from the
    earliest start, the error falls 4x when tau halves; the march from the first-order
    start (START_TOL) agrees with it."""
    f = Lagrangian(pm.model(name))
    layer = FluxLayer(f, q)
    taus = layer.tau0 * 1e5 * np.array([1.0, 2.0, 4.0])
    marched = layer.march(taus**2, 1e-12, 1e-14)
    assert layer.start(taus[0], 1e-12) < 1e-2 * taus[0]
    H0, H1 = layer.linear(), layer.first_order
    errors = [np.max(np.abs(H0 + t * H1 - H)) for t, H in zip(taus, marched, strict=True)]
    assert errors[0] > 100 * 1e-12 * np.max(np.abs(H0))  # above the march's accuracy
    for small, big in zip(errors, errors[1:], strict=False):
        assert 3.5 < big / small < 4.5
    with pytest.raises(ValueError, match="positive and increasing"):
        layer.march(taus[::-1] ** 2, 1e-8, 1e-10)
    late = FluxLayer(f, q).march(np.array([1e-4, 1e-2]), 1e-8, 1e-10)
    early = FluxLayer(f, q)
    early.start = lambda tau_first, rtol: early.tau0  # from START_FRACTION, as it was
    np.testing.assert_allclose(late[-1], early.march(np.array([1e-4, 1e-2]), 1e-8, 1e-10)[-1],
                               atol=1e-9 * np.max(np.abs(late[-1])))  # fmt: skip


# --- the linear model: the analytic series ------------------------------------------------------


@pytest.mark.parametrize("kind", list(LINEAR_PROBLEMS))
def test_the_linear_model_matches_the_series_to_1e8(kind):
    m, problem = pm.model("linear"), LINEAR_PROBLEMS[kind]
    t = np.array(TIMES)
    sol = lagrangian(m, problem, 1.0, t, rtol=1e-10, atol=1e-12)
    series = pm.linear_solution(m, problem, t, sol.X[-1])
    np.testing.assert_allclose(sol.delta, series.delta, rtol=1e-8)
    np.testing.assert_allclose(sol.phi, series.phi, atol=1e-8)
    np.testing.assert_allclose(sol.x, series.x, atol=1e-8)
    np.testing.assert_allclose(sol.pressure_drop, series.pressure_drop, atol=1e-8)
    np.testing.assert_allclose(sol.flux, series.flux, rtol=1e-7, atol=1e-9)


# --- every model, every problem: the finite volumes' converged reference ------------------------


#: The cases that miss 1e-6 at the engine's defaults, with the measured error and where:
#: strict, so that a fix shows.
MATRIX_XFAIL: dict[tuple[str, float, str], str] = {}


def _matrix():
    for phi0 in PHI0S:
        for name in MODELS:
            for kind in cases(pm.model(name, phi0=phi0)):
                reason = MATRIX_XFAIL.get((name, phi0, kind))
                marks = () if reason is None else pytest.mark.xfail(strict=True, reason=reason)
                yield pytest.param(name, phi0, kind, marks=marks, id=key(name, phi0, kind))


@pytest.mark.parametrize("name, phi0, kind", list(_matrix()))
def test_delta_within_1e6_of_the_finite_volume_reference_at_the_defaults(name, phi0, kind):
    m = pm.model(name, phi0=phi0)
    problem = cases(m)[kind]
    ref = np.array(REFERENCE["cases"][key(name, phi0, kind)]["delta"])
    t = np.array(REFERENCE["times_T_pe"]) * m.material.T_pe
    sol = lagrangian(m, problem, t[-1], t)
    np.testing.assert_array_equal(sol.t, t)
    error = np.abs(sol.delta / ref - 1)
    assert np.max(error) < 1e-6, error


def test_the_reference_covers_the_matrix():
    assert REFERENCE["phi0"] == list(PHI0S) and REFERENCE["cells"] == list(CELLS)
    assert len(REFERENCE["cases"]) == len(PHI0S) * len(MODELS) * len(cases(pm.model("linear")))


@pytest.mark.slow
@pytest.mark.parametrize("phi0", PHI0S)
def test_the_stored_reference_regenerates(phi0):
    """One case recomputed as make_engine_reference.py does: the stored numbers are its output,
    to the reference's own stated uncertainty.

    The runs are adaptive (rtol 1e-10), so their last digits follow the CPU's floating-point
    paths; what the file claims is its error estimate ``change`` (the largest over the matrix,
    relative: about 1.2e-7), and a regenerated value must agree with the stored one within it.
    """
    m = pm.model("nonlinear-kKC", phi0=phi0)
    problem = cases(m)["consolidation"]
    ref = REFERENCE["cases"][key("nonlinear-kKC", phi0, "consolidation")]["delta"]
    coarse, fine = (fv_delta(m, problem, n) for n in CELLS)
    np.testing.assert_allclose(richardson(coarse, fine), ref, rtol=REFERENCE_UNCERTAINTY)


def _uncertainty() -> float:
    """The stored references' own error estimate, relative, the largest over the matrix."""
    stored = REFERENCE["cases"].values()
    return max(float(np.max(np.array(c["change"]) / np.abs(c["delta"]))) for c in stored)


REFERENCE_UNCERTAINTY = _uncertainty()


STEADY = [("nonlinear-kKC", "flux"), ("intermediate-k0", "pressure-drop")]


@pytest.mark.parametrize(
    "name, kind",
    [
        pytest.param(n, k, marks=() if (n, k) in STEADY else pytest.mark.slow)
        for n in MODELS
        for k in ("consolidation", "pressure-drop", "flux", "load-and-flux")
    ],
)
def test_late_times_reach_the_exact_steady_state(name, kind):
    m = pm.model(name, phi0=0.5)
    problem = cases(m)[kind]
    sol = lagrangian(m, problem, 12.0, [12.0], rtol=1e-9, atol=1e-11)
    exact = pm.steady_state(m, problem, points=sol.x.shape[1])
    assert sol.delta[-1] == pytest.approx(float(exact.delta), rel=1e-7)
    assert sol.flux[-1] == pytest.approx(float(exact.flux), rel=1e-7, abs=1e-10)
    assert sol.pressure_drop[-1] == pytest.approx(float(exact.pressure_drop), rel=1e-7, abs=1e-9)


# --- conservation and the fields ----------------------------------------------------------------


@pytest.mark.parametrize("name", [n for n in MODELS if pm.model(n).exact])
def test_solid_volume_is_conserved_to_round_off(name):
    """int (1 - phi) dx over the sample is (1 - phi0) L: the mapping x(X) is consistent with phi.

    (The linear model conserves it only to first order in the strain: no check.)
    """
    m = pm.model(name, phi0=0.5)
    sol = lagrangian(m, cases(m)["load-and-flux"], 1.0, TIMES)
    c = Chebyshev(sol.x.shape[1] - 1, 1.0)
    dx_dX = sol.x @ c.D1.T
    volume = ((1 - sol.phi) * dx_dX) @ c.weights
    np.testing.assert_allclose(volume, 0.5, atol=1e-12)


def test_the_fluid_balance_holds_to_the_tolerance():
    """delta(t) = int_0^t (w(L) - w(0)) dt': the edge moves with the Darcy fluxes (Eq. 35)."""
    from scipy.integrate import cumulative_simpson

    m = pm.model("nonlinear-kKC")
    t = np.linspace(0.02, 1.0, 491)
    sol = lagrangian(m, pm.FluidDriven(flux=0.1), 1.0, t, rtol=1e-10, atol=1e-12)
    w_left = sol.flux - sol.v_s[:, 0]  # v_s = q - w
    moved = sol.delta[0] + cumulative_simpson(sol.flux - w_left, x=t, initial=0.0)
    assert np.max(np.abs(moved - sol.delta)) < 1e-8 * np.max(sol.delta) + 1e-10


def test_fields_are_consistent():
    m = pm.model("nonlinear-kKC")
    sol = lagrangian(m, pm.FluidDriven(pressure_drop=0.5), 0.05, [0.0, 0.002, 0.05])
    assert sol.x_faces.shape == (3, 0) and sol.X_faces.shape == (3, 0) and sol.cells == 0
    np.testing.assert_allclose(sol.X, sol.x - sol.u_s, atol=1e-15)
    np.testing.assert_allclose(sol.J, m.J_of_phi(sol.phi))
    assert sol.X[0, 0] == 0.0 and sol.X[0, -1] == pytest.approx(1.0)
    np.testing.assert_allclose(sol.x[:, 0], sol.delta)  # x(X = 0) = u_s(0) = delta
    assert sol.p[1, -1] == 0.0 and sol.p[1, 0] == pytest.approx(0.5)
    q = sol.phi * sol.v_f + (1 - sol.phi) * sol.v_s
    np.testing.assert_allclose(q, np.broadcast_to(sol.flux[:, None], q.shape), atol=1e-12)
    assert np.all(sol.v_s[:, -1] == 0.0)  # the wall does not move
    assert sol.delta[0] == 0.0 and sol.success and sol.nfev > 0
    state = sol.final_state  # its intervals as cells (tests/engine/test_engine_restart.py)
    assert state.delta == sol.delta[-1] and state.phi.size == sol.x.shape[1] - 1


def test_the_early_outputs_come_from_the_similarity_solution():
    """Before the layers meet, delta = I sqrt(t) from both edges, whatever the nodes."""
    m = pm.model("nonlinear-kKC")
    f = Lagrangian(m)
    layer = EdgeLayer(f, float(f.v_of_stress(-0.5)))
    t = np.array([1e-6, 1e-4, 1e-3])
    for nodes in (16, 32):
        sol = lagrangian(m, pm.Consolidation(-0.5), 0.01, t, nodes=nodes)
        np.testing.assert_allclose(sol.delta, 2 * layer.integral * np.sqrt(t), rtol=1e-12)


# --- time-dependent loads -----------------------------------------------------------------------


RAMP = pm.Consolidation(pm.problems.Ramp(0.0, -0.5, 0.2))
RAMP_TIMES = [0.1, 0.2, 0.5, 1.0]


def test_a_ramp_converges_spectrally_in_the_nodes():
    m = pm.model("nonlinear-kKC")
    a, b = (lagrangian(m, RAMP, 1.0, RAMP_TIMES, nodes=n, rtol=1e-10, atol=1e-12) for n in (24, 48))
    np.testing.assert_allclose(a.delta, b.delta, rtol=1e-8)
    end = pm.steady_state(m, pm.Consolidation(-0.5)).delta
    assert lagrangian(m, RAMP, 12.0, [12.0]).delta[-1] == pytest.approx(end, rel=1e-6)


@pytest.mark.slow
def test_a_ramp_agrees_with_the_finite_volumes():
    m = pm.model("nonlinear-kKC")
    sol = lagrangian(m, RAMP, 1.0, RAMP_TIMES, rtol=1e-10, atol=1e-12)
    runs = [pm.solve(m, RAMP, 1.0, RAMP_TIMES, cells=n, rtol=1e-11, atol=1e-13) for n in CELLS]
    ref = (4 * runs[1].delta - runs[0].delta) / 3
    np.testing.assert_allclose(sol.delta, ref, rtol=1e-7)


def test_loading_then_unloading_returns_to_the_relaxed_state():
    m = pm.model("nonlinear-kKC")
    cycle = pm.Consolidation(lambda t: -0.4 * np.sin(np.pi * t / 0.5) ** 2 if t < 0.5 else 0.0)
    sol = lagrangian(m, cycle, 8.0, [0.25, 8.0])
    assert sol.delta[0] > 0.01
    assert abs(sol.delta[-1]) < 1e-7
    assert np.max(np.abs(sol.phi[-1] - 0.5)) < 1e-7


def test_user_defined_laws_work():
    from user_laws import NeoHookean  # (cannot be hashed: the layer is not cached)

    @dataclass(frozen=True)
    class Exponential:
        beta: float = 3.0

        def k(self, phi, material):
            phi0 = material.phi0
            return material.k0 * np.exp(self.beta * (np.asarray(phi) - phi0) / (1 - phi0))

        def dk(self, phi, material):
            return self.k(phi, material) * self.beta / (1 - material.phi0)

    m = pm.Model(pm.Material(), NeoHookean(), Exponential())
    problem = pm.FluidDriven(pressure_drop=0.4)
    sol = lagrangian(m, problem, 20.0, [0.01, 20.0], rtol=1e-9, atol=1e-11)
    exact = pm.steady_state(m, problem)
    assert sol.delta[-1] == pytest.approx(exact.delta, rel=1e-7)
    fv = pm.solve(m, problem, 0.01, [0.01], cells=400, rtol=1e-10, atol=1e-12)
    assert sol.delta[0] == pytest.approx(fv.delta[0], rel=1e-4)  # FV error ~N^-2


# --- failures -----------------------------------------------------------------------------------


def test_porosity_leaving_the_unit_interval_raises_with_the_partial_solution():
    m = pm.model("nonlinear-kKC")
    problem = pm.FluidDriven(flux=1.5 * pm.max_values(m).flux)
    with pytest.raises(pm.SolverError) as info:
        lagrangian(m, problem, 5.0)
    err = info.value
    assert err.kind == "porosity" and "porosity" in str(err) and 0.4 < err.t < 0.55
    assert not err.partial.success and 0 < err.partial.t[-1] <= err.t
    # located inside the step of that run (its settings: tol = 1e-6 makes rtol = 1e-6)
    before = lagrangian(m, problem, err.t * (1 - 1e-6), rtol=1e-6, atol=1e-8)
    assert before.success and before.phi[-1].min() > 0


def test_time_dependent_load_past_the_limit_raises_with_the_time():
    m = pm.model("nonlinear-k0")  # Hencky carries at most M/e in tension
    with pytest.raises(pm.SolverError) as info:
        lagrangian(m, pm.Consolidation(lambda t: 0.2 + t), 1.0)
    err = info.value
    assert err.kind == "load" and "M/e" in str(err)
    assert err.t == pytest.approx(1 / np.e - 0.2, rel=1e-8)
    assert err.partial.t.size > 0 and np.all(err.partial.load <= 1 / np.e)


def test_an_exception_from_a_law_is_classified_and_chained():
    class Buggy:
        def k(self, phi, material):
            if np.any(np.asarray(phi) < 0.49):
                raise ValueError("a bug in the law")
            return 1.0 + 0 * np.asarray(phi)

        def dk(self, phi, material):
            return 0 * np.asarray(phi)

    m = pm.Model(pm.Material(), pm.Hencky(), Buggy())
    with pytest.raises(pm.SolverError) as info:
        lagrangian(m, pm.Consolidation(lambda t: -t), 1.0)
    assert info.value.kind == "model" and "ValueError: a bug in the law" in info.value.cause
    assert isinstance(info.value.__cause__, ValueError)


def test_arguments_of_the_method():
    m = pm.model("nonlinear-kKC")
    with pytest.raises(ValueError, match="unknown method 'spectral'"):
        pm.solve(m, pm.Consolidation(-0.5), 1.0, method="spectral")
    with pytest.raises(ValueError, match="nodes applies"):
        pm.solve(m, pm.Consolidation(-0.5), 1.0, nodes=20, method="finite-volume")
    for option in ({"cells": 100}, {"grading": 3.0}, {"relax": 0.1}):
        with pytest.raises(ValueError, match=f"{next(iter(option))} applies to the finite"):
            lagrangian(m, pm.Consolidation(-0.5), 1.0, **option)
    default = pm.solve(m, pm.Consolidation(-0.5), 1.0, [1.0])
    assert default.cells == 0 and default.error is not None  # the engine, to tol
    assert pm.solve(m, pm.Consolidation(-0.5), 1.0, [1.0], cells=50).cells == 50
    with pytest.raises(ValueError, match="load"):
        lagrangian(pm.model("nonlinear-k0"), pm.Consolidation(0.5), 1.0)
    sol = lagrangian(m, pm.Consolidation(-0.5), 1.0, [1.0], nodes=20)
    assert sol.x.shape == (1, 21)


# --- the integrator -----------------------------------------------------------------------------


def test_radau_iia_integrates_a_stiff_linear_system_to_its_tolerance():
    from scipy.linalg import expm

    from poromech.engine.radau import RadauIIA

    A = np.array([[-1000.0, 1.0, 0.0], [0.0, -1.0, 2.0], [0.0, -2.0, -1.0]])
    y0 = np.array([1.0, 1.0, 0.5])
    solver = RadauIIA(
        lambda t, y: A @ y, 0.0, y0, 2.0, jac=lambda t, y: A,
        stages=lambda ts, Y: Y @ A.T, rtol=1e-9, atol=1e-12,
    )  # fmt: skip
    while solver.status == "running":
        solver.step()
        if solver.t == 1.0 or solver.t_old < 1.0 < solver.t:
            np.testing.assert_allclose(solver.dense_output()(1.0), expm(A) @ y0, atol=1e-7)
    assert solver.status == "finished"
    np.testing.assert_allclose(solver.y, expm(2 * A) @ y0, rtol=1e-8, atol=1e-12)
    # the same method and step control as scipy's Radau: the same work, within a few per cent
    from scipy.integrate import Radau

    theirs = Radau(lambda t, y: A @ y, 0.0, y0, 2.0, jac=lambda t, y: A, rtol=1e-9, atol=1e-12)
    while theirs.status == "running":
        theirs.step()
    assert abs(solver.nfev / theirs.nfev - 1) < 0.05 and solver.nlu <= theirs.nlu


def test_radau_iia_solves_an_index_1_dae_with_a_mass_matrix():
    """y' = -z, 0 = z - y^2 (y = 1/(1 + t)), with a stiff y2' = -500 (y2 - z): the algebraic
    equation holds at every step's end (to Newton's tolerance), and the error falls with
    the tolerance."""
    from poromech.engine.radau import RadauIIA

    def stages(ts, Y):
        y, z, y2 = Y.T
        return np.stack([-z, z - y**2, -500 * (y2 - z)], axis=-1)

    def jac(t, Y):
        y = Y[0]
        return np.array([[0.0, -1.0, 0.0], [-2 * y, 1.0, 0.0], [0.0, 500.0, -500.0]])

    errors = []
    for rtol in (1e-6, 1e-9):
        solver = RadauIIA(
            lambda t, y: stages(None, y[None])[0], 0.0, np.array([1.0, 1.0, 1.0]), 2.0,
            jac=jac, stages=stages, rtol=rtol, atol=rtol * 1e-2, mass=[1.0, 0.0, 1.0],
        )  # fmt: skip
        while solver.status == "running":
            assert solver.step() is None
            assert abs(solver.y[1] - solver.y[0] ** 2) < 1e-3 * rtol  # (Newton's tolerance)
        y, z, _ = solver.y
        errors.append(max(abs(y - 1 / 3), abs(z - 1 / 9)))
    assert errors[0] < 1e-5 and errors[1] < 1e-8 and errors[1] < 1e-2 * errors[0]
    # a mass of ones is no mass: the same steps and the same numbers
    A = np.array([[-3.0, 1.0], [0.5, -2.0]])
    runs = [
        RadauIIA(
            lambda t, y: A @ y,
            0.0,
            np.array([1.0, 2.0]),
            1.0,
            jac=lambda t, y: A,
            stages=lambda ts, Y: Y @ A.T,
            rtol=1e-8,
            atol=1e-10,
            mass=mass,
        )  # fmt: skip
        for mass in (None, [1.0, 1.0])
    ]
    for r in runs:
        while r.status == "running":
            r.step()
    assert runs[0].nfev == runs[1].nfev and np.array_equal(runs[0].y, runs[1].y)
    with pytest.raises(ValueError, match=r"mass must be the diagonal, shape \(2,\)"):
        RadauIIA(
            lambda t, y: A @ y, 0.0, np.array([1.0, 2.0]), 1.0, jac=lambda t, y: A,
            stages=lambda ts, Y: Y @ A.T, rtol=1e-8, atol=1e-10, mass=[1.0, 0.0, 1.0],
        )  # fmt: skip


def test_the_numpy_and_scipy_integrators_agree():
    from poromech.engine.driver import solve_lagrangian

    m, problem = pm.model("intermediate-kKC"), pm.FluidDriven(flux=0.05, load=-0.2)
    ours = lagrangian(m, problem, 1.0, TIMES, rtol=1e-9, atol=1e-11)
    theirs = solve_lagrangian(
        m, problem, 1.0, np.asarray(TIMES), rtol=1e-9, atol=1e-11, integrator="scipy"
    )
    assert ours.method == theirs.method == "engine"
    np.testing.assert_allclose(ours.delta, theirs.delta, rtol=1e-8)
    np.testing.assert_allclose(ours.phi, theirs.phi, atol=1e-8)


@pytest.mark.parametrize("flux", [1.0, 1.5])
def test_a_flux_past_the_largest_steady_flux_is_the_engines_own_error(flux):
    # found by the property tests: the early wall layer of a closing wall
    m = pm.model("nonlinear-kKC", phi0=0.25)
    with pytest.raises(pm.SolverError, match="exceeds the largest steady flux") as err:
        pm.solve(m, pm.FluidDriven(flux=flux), 0.05, [0.01, 0.05], method="engine")
    assert err.value.kind == "porosity"
    assert flux > pm.max_values(m).flux


def test_ctrl_c_in_the_lagrangian_method_keeps_what_was_computed(monkeypatch):
    from poromech.engine import fast_radau
    from poromech.engine.collocation import Collocation

    monkeypatch.setattr(fast_radau, "usable", lambda system: False)  # the numpy steps call rhs (the
    # compiled integrator's own Ctrl-C: tests/engine/test_compiled.py)
    calls = {"n": 0}
    for name in ("rhs", "rhs_stages"):
        real = getattr(Collocation, name)

        def interrupt_late(self, *args, _real=real):  # Ctrl-C after some work
            calls["n"] += 1
            if calls["n"] > 60:
                raise KeyboardInterrupt
            return _real(self, *args)

        monkeypatch.setattr(Collocation, name, interrupt_late)
    m = pm.model("nonlinear-k0", phi0=0.5)
    times = [0.0, 0.01, 0.03, 0.1, 0.3, 1.0]
    with pytest.raises(KeyboardInterrupt) as info:
        pm.solve(m, pm.Consolidation(-0.5), 1.0, times, method="engine")
    partial = info.value.partial
    assert not partial.success and partial.t.size > 0 and partial.t[-1] < 1.0
    assert any("solve interrupted at t = " in n for n in info.value.__notes__)


def test_an_impermeable_wall_stays_open_under_a_law_without_a_tension_limit():
    # intermediate-k0 has no tension limit (J up to 1e6): the range of the potential, which
    # tells an open wall from a closed one, was integrated by a fixed rule over [1, 1e6] and
    # came out 5e-14 instead of 3e-7, so that this creep stopped as "the wall closed"
    mat = pm.Material(phi0=0.8, M=30e3, poisson=0.25, k0=2e-14, mu=1e-3, L=1.2e-3)
    m = pm.model("intermediate-k0", material=mat)
    problem = pm.Consolidation(load=-20e3, drainage="piston")
    t = np.geomspace(0.01, 3.0, 20) * mat.T_pe
    ours = pm.solve(m, problem, t[-1], t_eval=t, method="engine", rtol=1e-8)
    theirs = pm.solve(m, problem, t[-1], t_eval=t, cells=400, rtol=1e-8)
    np.testing.assert_allclose(ours.delta, theirs.delta, rtol=0, atol=1e-4 * theirs.delta.max())


# --- found in review ------------------------------------------------------------------------------


def test_a_state_at_rest_runs_on_the_engine():
    # an error norm of exactly 0 (nothing moves) must let the step grow, not divide by zero
    m = pm.model("nonlinear-kKC", phi0=0.5)
    for problem in (
        pm.Consolidation(load=0.0),
        pm.Consolidation(load=0.0, drainage="piston"),
        pm.Consolidation(displacement=0.0),  # a constant displacement: its steady state
        pm.FluidDriven(flux=0.0, load=0.0),
    ):
        run = lagrangian(m, problem, 0.6)
        assert run.success and np.all(run.delta == 0.0), problem


def test_a_protocol_starting_with_a_hold_runs_on_the_engine():
    m = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.Protocol(pm.Hold(0.5), pm.Step(load=-0.3), pm.Hold(0.1), drainage="piston")
    run = lagrangian(m, problem, 0.6, [0.6])
    reference = pm.solve(m, problem, 0.6, [0.6], cells=400)
    assert run.delta[-1] == pytest.approx(reference.delta[-1], rel=1e-3)


def test_a_law_that_stops_while_the_outputs_are_made_is_the_model_s_failure():
    # the fields of the outputs are made in batches: a law that raises there (a fit's budget
    # of evaluations spent) is a SolverError of kind "model" with what was computed before
    from poromech.fitting.forward import Budgeted

    mat = pm.Material(phi0=0.8, M=50e3, poisson=0.25, k0=1e-14, mu=1e-3, L=1.2e-3)
    m = pm.model("nonlinear-kKC", material=mat)
    problem = pm.Consolidation(load=-20e3, drainage="piston")
    t = np.geomspace(1e-3, 3.0, 150) * mat.T_pe
    counted = Budgeted(m.elasticity, None)
    lagrangian(m.replace(elasticity=counted), problem, t[-1], t, rtol=1e-5)
    for budget in (counted.used // 2, counted.used - 2):
        with pytest.raises(pm.SolverError) as err:
            lagrangian(
                m.replace(elasticity=Budgeted(m.elasticity, budget)), problem, t[-1], t, rtol=1e-5
            )
        assert err.value.kind == "model" and "budget" in err.value.cause
        assert 0 < err.value.partial.t.size < t.size


def test_a_later_step_of_a_protocol_is_resolved_a_hundredth_of_t_pe_after_it():
    # a segment's step starts from the state reached, without similarity layers: just after
    # it the nodes chosen for the first segment do not resolve the new layer (measured:
    # 3e-4 at 1e-6 T_pe after it, 1e-5 at 1e-3, 1.2e-6 at 3e-3); from 1e-2 T_pe on, delta is
    # within 1e-6 of a run converged in space and time
    m = pm.model("nonlinear-kKC", phi0=0.5)
    p = pm.Protocol(
        pm.Step(load=-0.3), pm.Hold(1.0), pm.Step(load=-0.05), pm.Hold(1.0), drainage="piston"
    )
    t = np.array([1.01, 1.03, 1.1, 1.5, 2.0])
    run = lagrangian(m, p, 2.0, t)
    fine = lagrangian(m, p, 2.0, t, nodes=128, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(run.delta, fine.delta, rtol=1e-6, atol=0)


def test_a_run_that_ends_within_the_early_layers_records_its_end_once():
    # t_end before the layers interact: the outputs come from the similarity start alone
    m = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.Consolidation(-0.3)
    run = lagrangian(m, problem, 1e-4)
    np.testing.assert_array_equal(run.t, [0.0, 1e-4])
    at = lagrangian(m, problem, 1e-4, [5e-5, 1e-4])
    np.testing.assert_array_equal(at.t, [5e-5, 1e-4])
    longer = lagrangian(m, problem, 1e-3, [5e-5, 1e-4])
    # (the end of the short run is read on its nodes, the start of its collocation; the
    # longer run reads 1e-4 from the layers themselves: the same to the tolerance)
    np.testing.assert_allclose(at.delta, longer.delta, rtol=1e-6)

"""The compiled Radau IIA (poromech.engine.compiled, fast_radau) against the numpy one.

Every solve is made twice, with the compiled integrator and without it: the same steps
(the counts of steps, evaluations, Jacobians and LUs equal), the same outputs to
rounding, the same failures at the same times. Every test but the fallback's needs numba
(the ``fast`` and ``test`` extras) and is skipped without it.
"""

import os
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg

import poromech as pm
from poromech.engine import compiled, driver, fast_radau, radau
from poromech.engine.collocation import Collocation, edge_kind
from poromech.engine.formulation import Lagrangian
from poromech.laws import KozenyCarman
from poromech.models import MODELS, Model
from poromech.solving.stepping import Failure, step
from user_laws import StiffHencky

T_EVAL = [0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0]
#: The outputs and fields agree to this, relative (rounding, carried over the steps).
RTOL = 1e-10
#: The natural scale of each field (M, L, the flux scale; none: 1).
SCALES = dict(p="M", sigma_xx="M", sigma_yy="M", load="M", pressure_drop="M", x="L", X="L")
SCALES.update(u_s="L", delta="L", flux="q", v_s="q", v_f="q")


@pytest.fixture
def numba():
    pytest.importorskip("numba")
    assert compiled.functions() is not None


class _Counted:
    """Counts the compiled integrators made and their steps, and the numpy one's steps."""

    def __init__(self, monkeypatch):
        self.compiled = []
        self.numpy_steps = 0
        counter = self

        class CountingCompiled(fast_radau.CompiledRadau):
            def __init__(self, *args, **kwargs):
                super().__init__(*args, **kwargs)
                counter.compiled.append(self)

        class CountingNumpy(radau.RadauIIA):
            def step(self):
                counter.numpy_steps += 1
                return super().step()

        monkeypatch.setattr(fast_radau, "CompiledRadau", CountingCompiled)
        monkeypatch.setattr(driver, "RadauIIA", CountingNumpy)

    @property
    def compiled_steps(self) -> int:
        return sum(c.steps for c in self.compiled)


USABLE = fast_radau.usable


def _both(monkeypatch, run):
    """run() with the compiled integrator and with the numpy one: (compiled, numpy, counts)."""
    counted = _Counted(monkeypatch)
    monkeypatch.setattr(fast_radau, "usable", USABLE)
    on = run()
    monkeypatch.setattr(fast_radau, "usable", lambda system: False)  # the numpy integrator
    made = len(counted.compiled)
    off = run()
    assert len(counted.compiled) == made, "switched off, it is not used"
    return on, off, counted


def _assert_same(on, off):
    """The same output times, work, and outputs and fields to RTOL."""
    np.testing.assert_array_equal(on.t, off.t)
    assert (on.nfev, on.njev, on.nlu) == (off.nfev, off.njev, off.nlu)
    assert on.success == off.success and on.message == off.message
    mat = on.model.material
    natural = dict(M=mat.M, L=mat.L, q=mat.flux_scale)
    for name in on.profile_names + on.series_names:
        a, b = getattr(on, name), getattr(off, name)
        # a field that crosses zero: the rounding of its natural scale or of its largest
        # value (a pressure is a load minus an effective stress), times N^2 (a velocity is a
        # derivative on the nodes: D_1 amplifies the rounding so)
        size = max(natural.get(SCALES.get(name), 1.0), np.max(np.abs(b), initial=0.0))
        floor = 1e-15 * on.phi.shape[1] ** 2 * size
        np.testing.assert_allclose(a, b, rtol=RTOL, atol=floor, err_msg=name)


def _problems(m):
    M = m.material.M
    q = float(pm.max_values(m, -0.1 * M).flux)
    return {
        "creep": pm.Consolidation(-0.5 * M),
        "swelling": pm.Consolidation(0.2 * M),
        "creep, piston": pm.Consolidation(-0.3 * M, drainage="piston"),
        "pressure drop": pm.FluidDriven(pressure_drop=0.4 * M),
        "flux": pm.FluidDriven(flux=0.5 * q, load=-0.1 * M),
    }


CASES = [(name, label) for name in MODELS for label in _problems(pm.model(name, phi0=0.5))]


@pytest.mark.parametrize(("name", "label"), CASES)
def test_the_compiled_steps_are_the_numpy_steps(numba, monkeypatch, name, label):
    m = pm.model(name, phi0=0.5)
    problem = _problems(m)[label]
    T = m.material.T_pe

    def run():
        return pm.solve(m, problem, T, np.array(T_EVAL) * T, method="engine", rtol=1e-7)

    on, off, counted = _both(monkeypatch, run)
    assert counted.compiled, "the compiled integrator was used"
    assert counted.compiled_steps == counted.numpy_steps > 0
    _assert_same(on, off)


@pytest.mark.parametrize("settings", [dict(rtol=3e-5, atol=3e-7, nodes=24), dict(nodes=48)])
def test_the_benchmark_s_runs_agree_and_so_does_the_default_accuracy(numba, monkeypatch, settings):
    m = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.Consolidation(-0.5 * m.material.M)
    on, off, counted = _both(monkeypatch, lambda: pm.solve(m, problem, 1.0, T_EVAL, **settings))
    assert counted.compiled_steps == counted.numpy_steps
    _assert_same(on, off)
    if "rtol" not in settings:  # at nodes=48 alone: rtol and atol are the defaults
        return
    on, off, _ = _both(monkeypatch, lambda: pm.solve(m, problem, 1.0, T_EVAL))  # tol = 1e-6
    _assert_same(on, off)
    # twice the difference of two runs: the rounding of delta, over delta's scale
    atol = 1e-13 * np.max(np.abs(off.delta))
    np.testing.assert_allclose(on.error.delta, off.error.delta, rtol=0, atol=atol)
    assert (on.error.rtol, on.error.nodes, on.error.rounds) == (
        off.error.rtol,
        off.error.nodes,
        off.error.rounds,
    )


def test_a_protocol_s_constant_segments_and_a_restart_agree(numba, monkeypatch):
    m = pm.model("nonlinear-kKC", phi0=0.5)
    p = pm.Protocol(pm.Step(load=-0.3), pm.Hold(1.0), pm.Step(load=-0.05), pm.Hold(1.0))
    times = [0.5, 1.0, 1.01, 1.1, 2.0]
    on, off, counted = _both(monkeypatch, lambda: pm.solve(m, p, 2.0, times, rtol=1e-7))
    assert counted.compiled and counted.compiled_steps == counted.numpy_steps
    _assert_same(on, off)
    state = on.final_state
    load = pm.Consolidation(-0.05)
    on, off, counted = _both(
        monkeypatch, lambda: pm.solve(m, load, 1.0, [0.1, 1.0], rtol=1e-7, initial=state)
    )
    assert counted.compiled
    _assert_same(on, off)


def test_the_wall_closing_under_a_flux_is_the_same_error_at_the_same_time(numba, monkeypatch):
    m = pm.model("nonlinear-kKC")
    problem = pm.FluidDriven(flux=1.5 * pm.max_values(m).flux)
    errors = []
    for on in (True, False):
        monkeypatch.setattr(fast_radau, "usable", USABLE if on else lambda system: False)
        with pytest.raises(pm.SolverError) as info:
            pm.solve(m, problem, 5.0, [0.1, 0.2, 0.3, 1.0, 5.0], method="engine", rtol=1e-6)
        errors.append(info.value)
    a, b = errors
    assert a.kind == b.kind == "porosity" and a.cause == b.cause
    assert 0.4 < a.t < 0.55 and a.t == pytest.approx(b.t, rel=1e-9)
    _assert_same(a.partial, b.partial)
    assert a.partial.t.size == 3


def test_the_compiled_integrator_says_when_its_steps_passed_the_checks(numba):
    """``checked`` lets the driver skip its own checks: True only when every step's end
    passed them; the call that stops at a failing step says False, and that state fails."""
    m = pm.model("nonlinear-kKC", phi0=0.5)
    for q, passes in ((0.05, True), (1.5 * pm.max_values(m).flux, False)):
        system, _, fast = _started(pm.FluidDriven(flux=q), np.ones(15), 1e-4)
        with np.errstate(all="ignore"):
            fast.step()  # one call: to t_bound, or to the first step that fails the checks
        phi = system.porosity(fast.t, fast.y)
        ok = bool(np.all((phi > 0) & (phi < 1)) and system.wall_open(fast.t, fast.y))
        assert fast.checked == ok == passes
        assert fast.status == ("finished" if passes else "running")


def _started(kind_problem, y0, h):
    """The numpy and the compiled integrators of the engine's system, from y0 at t = 0 with
    a first step h."""
    m = pm.model("nonlinear-kKC", phi0=0.5)
    f = Lagrangian(m, compiled=True)
    loads = driver._Loads(f, kind_problem)
    e = loads(0.0)
    col = Collocation(f, 16, edge_kind(e))
    system = driver._System(col, loads)
    args = ("numpy", system, 0.0, y0, 1.0, 1e-6, 1e-8, h)
    numpy = driver._integrator(*args)
    fast = driver._integrator(*args, whole=True)
    assert isinstance(fast, fast_radau.CompiledRadau) and isinstance(numpy, radau.RadauIIA)
    return system, numpy, fast


def _failure(system, integrator):
    # numpy's overflows as a user sees them, not as the suite's FloatingPointError
    with pytest.raises(Failure) as info, np.errstate(all="ignore"):
        while integrator.status == "running":
            step(integrator, system, driver._Sink(), None)
    return info.value


def test_a_failed_integration_is_the_same_failure(numba):
    # a state past the closed pores (v < 0): Hencky's logarithm is NaN, Newton never
    # converges, the step halves to its floor at t = 0 (the first step given: its estimate
    # from f would be NaN)
    y0 = np.linspace(-0.5, 1.0, 15)
    system, numpy, fast = _started(pm.Consolidation(-0.5), y0, 0.01)
    a, b = _failure(system, fast), _failure(system, numpy)
    assert (a.cause, a.t, a.kind) == (b.cause, b.t, b.kind)
    assert a.kind in ("integration", "porosity") and radau.RadauIIA.TOO_SMALL_STEP in a.cause
    assert (fast.nfev, fast.njev, fast.nlu) == (numpy.nfev, numpy.njev, numpy.nlu)
    assert fast.status == numpy.status == "failed"


def test_ctrl_c_between_the_compiled_calls_keeps_what_was_computed(numba, monkeypatch):
    """The landings run in compiled calls of at most LAND_STEPS steps: an interrupt between
    two keeps the outputs landed on before it, as the whole run has them."""
    from poromech.engine import compiled

    m = pm.model("nonlinear-k0", phi0=0.5)
    problem = pm.Consolidation(-0.5)
    whole = pm.solve(m, problem, 1.0, T_EVAL, method="engine", rtol=1e-6)
    advance, start, land = compiled.functions()
    calls = {"n": 0, "after": 3}

    def interrupt_late(*args):
        calls["n"] += 1
        if calls["n"] > calls["after"]:
            raise KeyboardInterrupt
        return land(*args)

    monkeypatch.setattr(fast_radau, "LAND_STEPS", 1)  # (a call per interval here)
    monkeypatch.setattr(compiled, "functions", lambda: (advance, start, interrupt_late))
    kept = {}
    for after in (0, 3):
        calls.update(n=0, after=after)
        with pytest.raises(KeyboardInterrupt) as info:
            pm.solve(m, problem, 1.0, T_EVAL, method="engine", rtol=1e-6)
        partial = info.value.partial
        n = kept[after] = partial.t.size
        assert not partial.success and n < len(T_EVAL)
        np.testing.assert_array_equal(partial.t, whole.t[:n])
        # (the same states; their fields made in a batch of another size: to rounding)
        np.testing.assert_allclose(partial.delta, whole.delta[:n], rtol=1e-13)
    assert kept[3] > kept[0]  # the three calls' outputs, beyond the early layers' alone


# --- the LU factorisations -------------------------------------------------------------------


@pytest.mark.parametrize("dtype", [float, complex])
def test_the_lu_is_lapack_s_with_its_pivots(numba, dtype):
    rng = np.random.default_rng(7)
    for n in (1, 5, 23, 63):
        A = rng.normal(size=(n, n))
        if dtype is complex:
            A = A + 1j * rng.normal(size=(n, n))
        A[0, 0] = 0.0 if n > 1 else 1.0  # a pivot is needed at the first column
        lu, piv = scipy.linalg.lu_factor(A)
        ours, pivots = np.asfortranarray(A), np.empty(n, dtype=compiled.PIVOT)
        factor = compiled._factor_complex if dtype is complex else compiled._factor_real
        factor(ours, pivots)
        np.testing.assert_array_equal(pivots - 1, piv)  # (LAPACK's own: 1-based)
        np.testing.assert_allclose(ours, lu, rtol=0, atol=1e-12 * np.abs(lu).max())
        b = rng.normal(size=n).astype(dtype)
        x = b.copy()
        compiled._solve(ours, pivots, x)
        np.testing.assert_allclose(x, scipy.linalg.lu_solve((lu, piv), b), rtol=1e-10)
        np.testing.assert_allclose(A @ x, b, rtol=0, atol=1e-11 * np.abs(b).max() * n)


def test_a_singular_matrix_gives_non_finite_solutions(numba):
    A = np.asfortranarray([[1.0, 2.0], [2.0, 4.0]])
    pivots = np.empty(2, dtype=compiled.PIVOT)
    compiled._factor_real(A, pivots)
    x = np.array([1.0, 1.0])
    with np.errstate(all="ignore"):
        compiled._solve(A, pivots, x)
    assert not np.all(np.isfinite(x))


# --- where it is not used ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "case",
    ["a user's law", "kernels off", "a ramp", "every step", "displacement", "scipy"],
)
def test_the_numpy_integrator_where_the_compiled_one_does_not_apply(monkeypatch, case):
    m = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.Consolidation(-0.5)
    t_eval = T_EVAL
    options = {}
    if case == "a user's law":
        m = Model(pm.Material(phi0=0.5), StiffHencky(), KozenyCarman())
    elif case == "kernels off":  # as POROMECH_KERNELS=0 does by default
        options["compiled"] = False
    elif case == "a ramp":
        problem = pm.Consolidation(lambda t: -0.5 * min(t, 0.1) / 0.1)
    elif case == "every step":
        t_eval = None
    elif case == "displacement":
        problem = pm.Consolidation(displacement=pm.RampHold(0.05, ramp_time=0.1))
    counted = _Counted(monkeypatch)
    if case == "scipy":  # the cross-check integrator of the engine's driver
        sol = driver.solve_lagrangian(
            m, problem, 1.0, np.asarray(t_eval), rtol=1e-5, atol=1e-8, compiled=True,
            integrator="scipy",
        )  # fmt: skip
    else:
        sol = pm.solve(m, problem, 1.0, t_eval, method="engine", rtol=1e-5, **options)
    assert sol.success and not counted.compiled


def test_sensitivities_take_the_numpy_integrator(numba, monkeypatch):
    from poromech.engine.sensitivity import Variants

    mat = pm.Material(phi0=0.5)
    m = pm.model("nonlinear-kKC", material=mat)
    plus = (pm.model("nonlinear-kKC", material=mat.replace(k0=1.001)),)
    minus = (pm.model("nonlinear-kKC", material=mat.replace(k0=0.999)),)
    counted = _Counted(monkeypatch)
    run, slopes = pm.solver.sensitivities(
        m, pm.Consolidation(-0.5), 1.0, T_EVAL, Variants(plus, minus, 1e-3), rtol=1e-6
    )
    assert run.success and not counted.compiled and counted.numpy_steps > 0


FALLBACK = """
import sys
import poromech as pm
m = pm.model("nonlinear-kKC", phi0=0.5)
sol = pm.solve(m, pm.Consolidation(-0.5), 1.0, [0.1, 1.0], method="engine", rtol=1e-6)
assert sol.success and sol.delta[-1] > 0
print(sys.modules.get("numba") is not None)
"""


@pytest.mark.parametrize("hidden", ["POROMECH_KERNELS=0", "numba absent"])
def test_without_the_kernels_numba_is_not_even_imported(hidden):
    env = dict(os.environ)
    code = FALLBACK
    if hidden == "POROMECH_KERNELS=0":
        env["POROMECH_KERNELS"] = "0"
    else:
        code = 'import sys\nsys.modules["numba"] = None\n' + FALLBACK
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.split()[-1] == "False"


CHOSEN = """
import sys
import poromech as pm
m, p = pm.model("nonlinear-kKC"), pm.Consolidation(-0.5)
first = pm.solve(m, p, 1.0, [0.1, 1.0])
for _ in range(5):
    again = pm.solve(m, p, 1.0, [0.1, 1.0])
    assert again == first, "a later call differs from the first"
print("numba" in sys.modules)
"""


@pytest.mark.parametrize(("setting", "expected"), [(None, "True"), ("0", "False")])
def test_the_compiled_path_is_chosen_once_by_the_option_not_by_time(numba, setting, expected):
    """By default the first solve of a process runs compiled (numba imported), and every
    later one the same, bit for bit; POROMECH_KERNELS=0 keeps numba out from the start."""
    env = {k: v for k, v in os.environ.items() if k != "POROMECH_KERNELS"}
    if setting is not None:
        env["POROMECH_KERNELS"] = setting
    run = subprocess.run(
        [sys.executable, "-c", CHOSEN], capture_output=True, text=True, env=env, timeout=300
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == [expected]


@pytest.mark.parametrize("compiled_path", [False, True])
@pytest.mark.parametrize("problem", [pm.Consolidation(-0.5), pm.FluidDriven(pressure_drop=0.3)])
def test_the_same_call_twice_gives_the_same_bits(compiled_path, problem):
    if compiled_path:
        pytest.importorskip("numba")
    m = pm.model("nonlinear-kKC", phi0=0.5)
    runs = [pm.solve(m, problem, 1.0, T_EVAL, compiled=compiled_path) for _ in range(3)]
    for run in runs[1:]:
        assert run == runs[0]  # every array bit for bit, the error estimate too
        assert run.error == runs[0].error


def test_compiled_and_numpy_agree_to_rounding():
    pytest.importorskip("numba")
    m = pm.model("nonlinear-kKC", phi0=0.5)
    runs = [pm.solve(m, pm.Consolidation(-0.5), 1.0, T_EVAL, compiled=c) for c in (False, True)]
    np.testing.assert_allclose(runs[1].delta, runs[0].delta, rtol=RTOL, atol=0)

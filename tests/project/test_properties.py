"""Property-based tests (Hypothesis): every call either raises the library's own error or
returns a result that passes the library's checks.

Over random models, relaxed porosities, loads inside and outside the limits and
tolerances, ``steady_state``, ``max_values``, ``relaxation_time`` and short runs of
``solve`` either raise ``ValueError`` / ``SolverError`` or return finite results
with the porosity in (0, 1), the solid volume conserved and, for the steady
states, the uniform Darcy flux of Eq. D2. Random run files (structure and values)
never raise anything but ``RunFileError``.

The examples per test are few in CI (the ``ci`` profile, a few seconds each); run
them longer with ``HYPOTHESIS_PROFILE=long python -m pytest tests/project/test_properties.py``.
"""

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import poromech as pm
from poromech import config
from poromech.engine import Lagrangian

settings.register_profile(
    "ci", max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "long", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
#: The long profile multiplies the examples of the tests that set their own count.
SCALE = 50 if os.environ.get("HYPOTHESIS_PROFILE") == "long" else 1


def examples(n: int) -> int:
    """n examples in CI, 50 n with ``HYPOTHESIS_PROFILE=long``."""
    return n * SCALE


MODEL_NAMES = st.sampled_from(list(pm.MODELS))
PHI0 = st.floats(0.05, 0.95)
LOAD = st.floats(-3.0, 1.5)  # over M: both limits inside this range for every model
DRIVE = st.floats(-2.0, 3.0)


@st.composite
def problems(draw):
    kind = draw(st.sampled_from(["consolidation", "pressure", "flux"]))
    load = draw(LOAD)
    if kind == "consolidation":
        return pm.Consolidation(load)
    if kind == "pressure":
        return pm.FluidDriven(pressure_drop=draw(DRIVE), load=load)
    return pm.FluidDriven(flux=draw(DRIVE), load=load)


def _finite(*values) -> bool:
    return all(np.all(np.isfinite(np.asarray(v, dtype=float))) for v in values)


@given(MODEL_NAMES, PHI0, problems())
def test_steady_states_are_right_or_refused(name, phi0, problem):
    m = pm.model(name, phi0=phi0)
    try:
        s = pm.steady_state(m, problem, points=401)
    except ValueError:
        return
    f = s.fields
    assert _finite(s.delta, s.flux, s.pressure_drop, f.x, f.X, f.phi, f.u_s, f.sigma_xx, f.p)
    assert np.all((f.phi > 0) & (f.phi < 1))
    assert f.X[0] == pytest.approx(0.0, abs=1e-9) and f.X[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(f.x, f.X + f.u_s, atol=1e-9)
    # Darcy at rest: -D(v) dv/dX = q* where the profile is smooth (Eq. D2 in X)
    form = Lagrangian(m)
    v = form.v_of_phi(f.phi)
    dX = np.diff(f.X)
    if np.all(dX > 0) and abs(s.flux) > 1e-8:
        w = form.darcy(0.5 * (v[1:] + v[:-1]), np.diff(v) / dX)
        middle = slice(len(w) // 4, 3 * len(w) // 4)
        np.testing.assert_allclose(w[middle], s.flux, rtol=2e-3)


@given(MODEL_NAMES, PHI0, LOAD)
def test_maximum_values_are_finite_or_refused(name, phi0, load):
    m = pm.model(name, phi0=phi0)
    try:
        mx = pm.max_values(m, load)
    except ValueError:
        return
    assert _finite(mx.flux, mx.pressure_drop, mx.delta)
    assert mx.pressure_drop > 0 and mx.flux > 0


@given(MODEL_NAMES, PHI0, problems())
# (found by the search: a subnormal flux overflowed the closed forms' rounding estimate)
@example("nonlinear-k0", 0.5, pm.FluidDriven(flux=5e-324))
def test_relaxation_times_are_positive_or_refused(name, phi0, problem):
    m = pm.model(name, phi0=phi0)
    try:
        tau = pm.relaxation_time(m, problem)
    except (ValueError, RuntimeError):
        return
    assert math.isfinite(tau) and tau > 0


@settings(max_examples=examples(15))
@given(
    MODEL_NAMES,
    st.floats(0.2, 0.8),
    problems(),
    st.sampled_from([1e-4, 1e-6]),
)
def test_short_runs_are_consistent_or_refused(name, phi0, problem, rtol):
    m = pm.model(name, phi0=phi0)
    try:
        sol = pm.solve(m, problem, 0.05, [0.01, 0.05], cells=20, rtol=rtol, atol=rtol * 1e-2)
    except (ValueError, pm.SolverError):
        return
    assert sol.success and _finite(sol.delta, sol.flux, sol.pressure_drop, sol.phi, sol.x)
    assert np.all((sol.phi > 0) & (sol.phi < 1))
    if m.exact:
        assert np.max(np.abs(sol.solid_volume() - (1 - phi0))) < 1e-10  # Eq. 41


# --- protocols and the second method ------------------------------------------------------------


@st.composite
def protocols(draw):
    """One to three segments, under load or displacement control, inside and outside the limits."""
    segments = []
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["step", "ramp-load", "ramp-displacement", "hold", "sine"]))
        if kind == "step":
            segments.append(pm.Step(load=draw(LOAD)))
        elif kind == "ramp-load":
            segments.append(pm.RampTo(load=draw(LOAD), over=draw(st.floats(0.01, 0.1))))
        elif kind == "ramp-displacement":
            segments.append(
                pm.RampTo(displacement=draw(st.floats(-0.5, 0.7)), over=draw(st.floats(0.01, 0.1)))
            )
        elif kind == "hold":
            segments.append(pm.Hold(draw(st.floats(0.01, 0.1))))
        else:
            segments.append(
                pm.Oscillate(
                    displacement=draw(st.floats(-0.05, 0.05)).__abs__() + 1e-4,
                    frequency=draw(st.floats(10.0, 100.0)),
                    cycles=draw(st.integers(1, 2)),
                )
            )
    return pm.Protocol(*segments, drainage=draw(st.sampled_from(["both", "piston"])))


@settings(max_examples=examples(15))
@given(MODEL_NAMES, st.floats(0.2, 0.8), protocols())
def test_protocols_run_consistently_or_are_refused(name, phi0, protocol):
    m = pm.model(name, phi0=phi0)
    try:
        sol = pm.solve(m, protocol, protocol.duration, cells=20)
    except (ValueError, pm.SolverError):
        return
    assert sol.success and _finite(sol.delta, sol.load, sol.phi, sol.x, sol.wall_pressure)
    assert np.all((sol.phi > 0) & (sol.phi < 1))
    assert np.all(np.diff(sol.t) > 0) and sol.t[-1] == pytest.approx(protocol.duration)
    if m.exact:
        assert np.max(np.abs(sol.solid_volume() - (1 - phi0))) < 1e-4  # Eq. 41, to 100 rtol


@settings(max_examples=examples(10))
@given(
    st.sampled_from(["linear", "nonlinear-k0", "nonlinear-kKC"]), st.floats(0.2, 0.8), problems()
)
def test_the_lagrangian_method_is_consistent_or_refuses(name, phi0, problem):
    m = pm.model(name, phi0=phi0)
    try:
        sol = pm.solve(m, problem, 0.05, [0.01, 0.05], method="engine")
    except (ValueError, pm.SolverError):
        return
    assert sol.success and _finite(sol.delta, sol.flux, sol.pressure_drop, sol.phi, sol.x)
    assert np.all((sol.phi > 0) & (sol.phi < 1))


# --- run files: random structure and values, never a traceback -----------------------------------

SECTIONS = ["title", "material", "model", "problem", "run", "output", "sweep", "junk"]
KEYS = [
    "phi0", "M", "Lambda", "poisson", "k0", "mu", "L", "name", "elasticity", "permeability",
    "kinematics", "type", "load", "pressure_drop", "flux", "t_end", "times", "cells", "rtol",
    "atol", "netcdf", "inputs", "task", "axes", "fixed", "executor", "store", "points", "value",
    "start", "end", "duration", "method", "tol", "nodes",
]  # fmt: skip
SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=30),
    st.sampled_from(
        [
            "10 kPa",
            "-5 kPa",
            "1e-12 m^2",
            "5 mm",
            "9**9**9 Pa",
            "../x.nc",
            "table",
            "engine",
            "finite-volume",
        ]
    ),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(KEYS), inner, max_size=4)
    ),
    max_leaves=12,
)
RUN_FILES = st.dictionaries(
    st.sampled_from(SECTIONS),
    st.one_of(VALUES, st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=6)),
    max_size=6,
)


@settings(max_examples=examples(150))
@given(RUN_FILES)
def test_random_run_files_give_only_run_file_errors(data):
    try:
        config.from_dict(data)
    except config.RunFileError as exc:
        assert exc.errors and "Traceback" not in str(exc)


@settings(max_examples=examples(60))
@given(st.text(max_size=200))
def test_random_text_is_a_run_file_error_or_a_study(text):
    try:
        config.loads(text)
    except config.RunFileError:
        pass

"""Units: quantities in, SI inside, quantities out; dimensional runs against dimensionless ones.

The dimensional problem is the dimensionless one rescaled by the material's
scales (Sec. III.D): lengths by L, times by T_pe = mu L^2/(k0 M), stresses and
pressures by M, fluxes and velocities by k0 M/(mu L). A run in laboratory
units, rescaled, must therefore give the run in the paper's groups.
"""

import numpy as np
import pint
import pytest

from poromech import units
from poromech.linear import linear_solution
from poromech.material import Material
from poromech.models import MODELS, model
from poromech.problems import Consolidation, FluidDriven
from poromech.solver import solve
from poromech.steady import max_values, steady_state

ureg = units.ureg
Q = ureg.Quantity

# A soft gel in laboratory units, and the same material in the paper's groups.
LAB = dict(phi0=0.3, M="10 kPa", poisson=0.2, k0="1e-12 m^2", mu="1 mPa s", L="5 mm")
LAB_SI = dict(phi0=0.3, M=1e4, poisson=0.2, k0=1e-12, mu=1e-3, L=5e-3)


def lab() -> Material:
    return Material(**LAB)


def groups() -> Material:
    return Material(phi0=0.3, poisson=0.2)


# --- conversion ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name, value, si",
    [
        ("M", "10 kPa", 1e4),
        ("M", "0.01 MPa", 1e4),
        ("load", "-5 kPa", -5e3),
        ("k0", "1e-12 m^2", 1e-12),
        ("k0", "1 um^2", 1e-12),
        ("mu", "1 mPa s", 1e-3),
        ("mu", "1 cP", 1e-3),
        ("L", "5 mm", 5e-3),
        ("L", "0.5 cm", 5e-3),
        ("flux", "2 um/s", 2e-6),
        ("flux", "7.2 mm/h", 2e-6),
        ("t_end", "2 min", 120.0),
        ("phi0", "30 %", 0.3),
        ("phi0", "0.3", 0.3),
        ("load", "-5000", -5e3),
    ],
)
def test_strings_with_units_to_si(name, value, si):
    assert units.to_si(name, value) == pytest.approx(si, rel=1e-14)


def test_plain_numbers_arrays_and_functions_are_si_and_unchanged():
    assert units.to_si("M", 3.0) == 3.0
    arr = np.array([1.0, 2.0])
    assert units.to_si("load", arr) is arr
    f = lambda t: -t  # noqa: E731
    assert units.to_si("load", f) is f
    assert units.to_si("Lambda", None) is None


def test_quantities_of_any_registry_and_arrays():
    other = pint.UnitRegistry()
    assert units.to_si("L", other.Quantity(5, "mm")) == pytest.approx(5e-3, rel=1e-15)
    assert units.to_si("L", Q(5, "mm")) == pytest.approx(5e-3, rel=1e-15)
    np.testing.assert_allclose(
        units.to_si("load", Q(np.array([-1.0, -2.0]), "kPa")), [-1e3, -2e3], rtol=1e-15
    )
    np.testing.assert_allclose(
        units.to_si("load", ["-1 kPa", Q(-2, "kPa"), -3000.0]), [-1e3, -2e3, -3e3], rtol=1e-15
    )


def test_one_shared_registry():
    assert units.ureg is units.ureg is units.registry()
    assert units.Quantity is units.ureg.Quantity
    q = units.with_units(steady_state(model("linear"), Consolidation(-0.1))).delta
    assert q._REGISTRY is units.ureg


@pytest.mark.parametrize(
    "make, name, value, expected",
    [
        (lambda v: Material(L=v), "L", "10 kPa", "a length [m]"),
        (lambda v: Material(M=v), "M", "5 mm", "a stress or pressure [Pa]"),
        (lambda v: Material(k0=v), "k0", "1e-12 m", "[m^2]"),
        (lambda v: Material(mu=v), "mu", "1 mPa", "a dynamic viscosity [Pa s]"),
        (lambda v: Material(phi0=v), "phi0", "0.3 m", "a dimensionless number"),
        (lambda v: Material(poisson=v), "poisson", "1 Pa", "a dimensionless number"),
        (lambda v: Material(Lambda=v), "Lambda", "1 m", "[Pa]"),
        (lambda v: Consolidation(load=v), "load", "1 m/s", "[Pa]"),
        (lambda v: FluidDriven(pressure_drop=v), "pressure_drop", "1 um", "[Pa]"),
        (lambda v: FluidDriven(flux=v), "flux", "1 kPa", "a velocity"),
        (lambda v: FluidDriven(flux=0.1, load=v), "load", "3 s", "[Pa]"),
        (lambda v: Material(L=v), "L", Q(3, "kPa"), "a length [m]"),
    ],
)
def test_inconsistent_units_name_parameter_value_and_dimension(make, name, value, expected):
    with pytest.raises(ValueError) as info:
        make(value)
    message = str(info.value)
    assert isinstance(info.value, units.UnitsError)
    assert message.startswith(f"{name} = ")
    assert str(value) in message
    assert expected in message
    assert info.value.parameter == name


def test_not_a_quantity():
    with pytest.raises(ValueError, match=r"M = 'ten kPa' is neither a number nor a quantity"):
        Material(M="ten kPa")
    with pytest.raises(ValueError, match="L = ''"):
        Material(L="")


def test_range_checks_apply_after_conversion():
    with pytest.raises(ValueError, match="M must be a positive number"):
        Material(M="-10 kPa")
    with pytest.raises(ValueError, match="phi0 must lie in"):
        Material(phi0="150 %")


def test_material_from_quantities_equals_si():
    assert lab() == Material(**LAB_SI)
    q = dict(LAB, M=Q(10, "kPa"), k0=Q(1, "um**2"), mu=Q(1, "cP"), L=Q(0.5, "cm"))
    a, b = Material(**q), Material(**LAB_SI)
    for name in ("phi0", "M", "Lambda", "k0", "mu", "L"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-15)
    assert Material(M="10 kPa", Lambda="2 kPa").Lambda == 2000.0


# --- results with units -----------------------------------------------------------------------


def test_with_units_of_a_steady_state():
    state = steady_state(model("nonlinear-kKC", material=lab()), FluidDriven(pressure_drop="3 kPa"))
    q = units.with_units(state)
    assert q.delta.to("m").magnitude == state.delta
    assert q["delta"] is q.delta
    assert q.delta.to("mm").magnitude == pytest.approx(state.delta * 1e3, rel=1e-15)
    assert q.pressure_drop.to("kPa").magnitude == pytest.approx(3.0, rel=1e-15)
    assert q.flux.to("um/s").magnitude == pytest.approx(state.flux * 1e6, rel=1e-15)
    np.testing.assert_array_equal(q.p.to("Pa").magnitude, state.fields.p)
    np.testing.assert_array_equal(q.x.to("m").magnitude, state.fields.x)
    assert q.phi.dimensionless and q.J.dimensionless
    assert q.sigma_yy.check("[pressure]")
    assert set(state.fields.names) <= set(q)
    with pytest.raises(AttributeError):
        q.delta = 0


def test_with_units_of_a_solution_max_values_and_linear_solution():
    m = model("nonlinear-k0", material=lab())
    sol = solve(m, Consolidation("-2 kPa"), 1.0, [0.0, 0.5, 1.0], cells=20)
    q = units.with_units(sol)
    assert q.t.check("[time]") and q.v_f.check("[velocity]") and q.load.check("[pressure]")
    np.testing.assert_array_equal(q.delta.magnitude, sol.delta)
    np.testing.assert_array_equal(q.x_faces.magnitude, sol.x_faces)
    np.testing.assert_array_equal(q.X_faces.magnitude, sol.X_faces)
    mv = units.with_units(max_values(m))
    assert set(mv) == {"flux", "pressure_drop", "delta"}
    assert mv.flux.check("[velocity]")
    lin = linear_solution(model("linear", phi0=0.3), Consolidation(-0.1), [0.1], [0.0, 0.5, 1.0])
    ql = units.with_units(lin)
    assert ql.u_s.check("[length]") and ql.sigma_xx.check("[pressure]")
    # units match those that Solution.to_xarray writes
    ds = sol.to_xarray()
    for name in ("delta", "flux", "pressure_drop", "x", "sigma_xx", "v_s"):
        assert q[name].units == ureg.Unit(ds[name].attrs["units"])
    with pytest.raises(ValueError, match="result"):
        units.with_units(object())


# --- dimensional = dimensionless rescaled ---------------------------------------------------------

CASES = [
    ("consolidation", lambda: Consolidation("-2 kPa"), lambda: Consolidation(-0.2)),
    ("pressure drop", lambda: FluidDriven(pressure_drop="3 kPa"), lambda: FluidDriven(0.3)),
    (
        "flux and load",
        lambda: FluidDriven(flux="1 um/s", load="-1 kPa"),
        lambda: FluidDriven(flux=1e-6 / lab().flux_scale, load=-0.1),
    ),
]

SCALES = {
    "length": ("delta", "x", "X", "u_s"),
    "stress": ("load", "pressure_drop", "sigma_xx", "sigma_yy", "p"),
    "flux": ("flux", "v_s", "v_f"),
    "one": ("phi", "J"),
}


def scale_of(material: Material) -> dict[str, float]:
    s = {"length": material.L, "stress": material.M, "flux": material.flux_scale, "one": 1.0}
    return {name: s[kind] for kind, names in SCALES.items() for name in names}


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("case, dimensional, dimensionless", CASES, ids=[c[0] for c in CASES])
def test_dimensional_steady_state_is_the_rescaled_dimensionless_one(
    name, case, dimensional, dimensionless
):
    a = steady_state(model(name, material=lab()), dimensional(), points=41)
    b = steady_state(model(name, material=groups()), dimensionless(), points=41)
    scale = scale_of(lab())
    for field in ("load", "delta", "flux", "pressure_drop"):
        got = getattr(a, field) / scale[field]
        assert got == pytest.approx(getattr(b, field), rel=1e-12, abs=1e-12), field
    for field in a.fields.names:
        got = getattr(a.fields, field) / scale[field]
        np.testing.assert_allclose(got, getattr(b.fields, field), rtol=1e-12, atol=1e-12)


def _compare_runs(a, b, material, rtol, atol, velocity_rtol):
    """Run ``a`` (dimensional) rescaled against run ``b`` (dimensionless)."""
    np.testing.assert_allclose(a.t / material.T_pe, b.t, rtol=1e-15, atol=0)
    scale = scale_of(material)
    for field in (*a.series_names, *a.profile_names):
        got, want = getattr(a, field) / scale[field], getattr(b, field)
        if field in SCALES["flux"]:  # gradients at the edges and across cells
            tol = velocity_rtol * np.max(np.abs(want))
            np.testing.assert_allclose(got, want, rtol=0, atol=tol, err_msg=field)
        else:
            np.testing.assert_allclose(got, want, rtol=rtol, atol=atol, err_msg=field)


@pytest.mark.parametrize("name", ["nonlinear-kKC", "linear"])
def test_dimensional_solve_with_binary_scales_is_the_dimensionless_one(name):
    """Scales that are powers of two make the rescaling exact in floating point.

    M = 8.192 kPa = 2^13 Pa, L = 2^-7 m, k0 = 2^-40 m^2, mu = 2^-10 Pa s, so
    T_pe = 8 s and the flux scale is 2^-10 m/s: every operation of the
    dimensional run is the dimensionless one's times a power of two, the time
    integrator takes the same steps (its atol is scaled by L inside solve), and
    the rescaled run must agree to 1e-12 (in fact to the last bit).
    """
    mat = Material(
        phi0=0.3,
        M="8.192 kPa",
        poisson=0.2,
        k0=Q(2.0**-40, "m^2"),
        mu=Q(2.0**-10 * 1e3, "mPa s"),
        L="7.8125 mm",
    )
    assert (mat.M, mat.L, mat.T_pe, mat.flux_scale) == (2.0**13, 2.0**-7, 8.0, 2.0**-10)
    t = np.array([0.0, 1e-3, 1e-2, 0.1, 0.5])
    for dimensional, dimensionless in [
        (Consolidation("-2.048 kPa"), Consolidation(-0.25)),
        (FluidDriven(flux=Q(2.0**-14, "m/s")), FluidDriven(flux=2.0**-4)),
    ]:
        a = solve(model(name, material=mat), dimensional, 0.5 * 8.0, t * 8.0, cells=40)
        b = solve(model(name, material=groups()), dimensionless, 0.5, t, cells=40)
        assert a.nfev == b.nfev
        _compare_runs(a, b, mat, rtol=1e-12, atol=1e-12, velocity_rtol=1e-12)


@pytest.mark.parametrize("name", ["nonlinear-kKC", "linear"])
@pytest.mark.parametrize("case, dimensional, dimensionless", CASES, ids=[c[0] for c in CASES])
def test_dimensional_solve_in_lab_units_is_the_dimensionless_one(
    name, case, dimensional, dimensionless
):
    """The same with decimal laboratory units, where rounding differs.

    The scaled problem is mathematically identical and solve scales its
    absolute tolerance by L, so the integrator starts with the same step and
    takes the same number of steps; only the rounding of the products by M, L
    and T_pe differs (about 1e-16 relative). The BDF method carries that
    rounding through its Newton iterations, which stop at a fraction of the
    error tolerance rather than at the last bit, and over hundreds of steps
    (tightening rtol does not help: the step sequences then part, with
    differences of the same size). Measured: states agree to 3e-10 (in the
    paper's groups); velocities, differences of fluxes across cells a
    thousand times thinner than L, and the flux, a gradient at the edge, to
    1e-9 of their largest value. The bounds below are a thousandth of the
    integrator's rtol = 1e-6 (a hundredth for the fluxes): a scale off by one
    part in a million would fail.
    """
    mat = lab()
    t = np.array([0.0, 1e-3, 1e-2, 0.1, 1.0])
    a = solve(model(name, material=mat), dimensional(), mat.T_pe, t * mat.T_pe, cells=40)
    b = solve(model(name, material=groups()), dimensionless(), 1.0, t, cells=40)
    assert a.nfev == b.nfev
    _compare_runs(a, b, mat, rtol=0, atol=1e-9, velocity_rtol=1e-8)


# --- strings from untrusted files: a bounded parser -----------------------------------------------

HOSTILE = [
    "9**9**9 Pa",  # pint would evaluate the power tower
    "1 Pa^99999",
    "1 Pa**0.5**0.5",
    "(" * 40 + "Pa" + ")" * 40,  # deep nesting
    "1 Pa (",  # unbalanced
    "Pa)",
    "1/0 Pa",
    "1e999 Pa",
    "nan Pa",
    "1 2 Pa",
    "__import__('os').system('true')",
    "1 Pa; 2",
    "x" * 500,
    "1 Hg mm",
    "** Pa",
]


@pytest.mark.parametrize("text", HOSTILE, ids=range(len(HOSTILE)))
def test_hostile_unit_strings_give_one_clear_error(text):
    with pytest.raises(ValueError) as info:
        units.to_si("load", text)
    message = str(info.value)
    assert message.startswith("load = ") and "neither a number nor a quantity" in message
    assert "\n" not in message and len(message) < 400


def test_the_grammar_keeps_what_labs_write():
    for text, si in [
        ("10 kPa", 1e4),
        ("-5 kPa", -5e3),
        ("1 mPa s", 1e-3),
        ("1e5 kg/(m s^2)", 1e5),
        ("2 MPa", 2e6),
        ("3 N/m**2", 3.0),
        ("0.5 bar", 5e4),
    ]:
        unit = "Pa*s" if "s" in text.split()[-1] and "kg" not in text else "Pa"
        assert units.to_si("x", text, unit) == pytest.approx(si)
    assert units.to_si("k0", "1e-12 m^2") == pytest.approx(1e-12)
    assert units.to_si("flux", "2 um/s") == pytest.approx(2e-6)
    assert units.to_si("L", "5 mm") == pytest.approx(5e-3)


def test_the_sweeps_parameter_units_are_the_si_units_spelled_for_attributes():
    from poromech.sweep.points import PARAMETERS
    from poromech.units import SI_UNITS, attribute_unit, registry

    quantities = {name: unit for name, (unit, _) in PARAMETERS.items() if unit}
    assert set(quantities) <= set(SI_UNITS) and {"phi0", "M", "mu", "flux"} <= set(quantities)
    for name, unit in quantities.items():
        assert unit == attribute_unit(name)
        one = registry().Quantity(1.0, "dimensionless" if unit == "1" else unit)
        assert one.to(SI_UNITS[name]).magnitude == pytest.approx(1.0, rel=1e-15), name
    assert attribute_unit("mu") == "Pa s" and attribute_unit("phi0") == "1"


def test_the_material_holds_every_range_of_the_parameter_table():
    """units.PARAMETERS owns the ranges: the material refuses each open range's end."""
    ranged = {name: p.range for name, p in units.PARAMETERS.items() if p.range is not None}
    assert set(ranged) == {"phi0", "poisson", "M", "k0", "mu", "L", "area"}
    for name, (lo, hi) in ranged.items():
        for end in (lo, hi):
            if np.isfinite(end):
                with pytest.raises(ValueError, match=name):
                    Material(**{name: end})
        inside = 0.5 * (lo + hi) if np.isfinite(hi) else lo + 1.0
        m = Material(**{name: inside})
        if name == "poisson":  # held as the Lame parameter, Lambda = M nu / (1 - nu)
            assert m.Lambda == pytest.approx(m.M * inside / (1 - inside), rel=1e-15)
        else:
            assert float(getattr(m, name)) == inside

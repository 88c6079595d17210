r"""Exact steady states and their maximum values (paper Secs. IV.A, V.A, Apps. D-F).

At steady state the skeleton is at rest, :math:`v_s = 0`, and the total flux
:math:`q^\star` is uniform, so that (Eq. D2)

.. math:: q^\star + \frac{k(\phi_f)}{\mu}\,\frac{\mathrm{d}\sigma'_{xx}}{\mathrm{d}x} = 0 .

With the two (dimensional) integrals of Eq. D1,

.. math:: G_1(\phi_f) = \int k\,\frac{\mathrm{d}\sigma'_{xx}}{\mathrm{d}\phi_f}\,\mathrm{d}\phi_f,
          \qquad
          G_2(\phi_f) = \int \frac{\phi_f-\phi_{f,0}}{1-\phi_{f,0}}\,
                        k\,\frac{\mathrm{d}\sigma'_{xx}}{\mathrm{d}\phi_f}\,\mathrm{d}\phi_f

(:math:`G_i = k_0\mathcal{M}\,\mathcal{I}_i` in the paper's notation), and
:math:`[G] = G(\phi_f(L)) - G(\phi_f(\delta^\star))`, the steady state of the
kinematically exact model follows for *any* elasticity and permeability law:

* :math:`\mu q^\star L = [G_2] - [G_1]` (Eq. D5),
* :math:`\delta^\star = [G_2]/(\mu q^\star)` (Eq. D6),
* :math:`x - \delta^\star = -[G_1(\phi_f(x))]/(\mu q^\star)`, an implicit equation for
  :math:`\phi_f(x)` (Eq. D3),
* :math:`u_s(x) = \delta^\star - [G_2(\phi_f(x))]/(\mu q^\star)` (Eq. D4),
* :math:`p(x) = \sigma'_{xx}(x) - (\sigma'^\star - \Delta p^\star)` (Eq. D7),

where :math:`\phi_f(\delta^\star)` and :math:`\phi_f(L)` follow from the stresses at the
edges, :math:`\sigma'^\star` and :math:`\sigma'^\star-\Delta p^\star` (Eq. 37). For an
imposed flux, Eq. D5 is solved for :math:`\phi_f(L)` instead.

The integrals are evaluated in the variable :math:`y = \ln J`, in which the
integrands of the shipped laws are entire functions: by the closed forms of
Appendix F (normalised by :math:`k_0\mathcal{M}` of the material) for the four shipped
combinations of laws, and by composite Gauss-Legendre quadrature for any other
law that follows the :class:`~poromech.laws.Elasticity` and
:class:`~poromech.laws.Permeability` protocols. Everything vectorises over
arrays of loads.

Without flow (consolidation, or a zero pressure drop or flux) the state is
uniform (Eqs. 52-53). The linear model has its own linear steady states
(Eqs. 54, 62-66), given on the Lagrangian coordinate.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from poromech.fields import coordinates
from poromech.laws.elasticity import JMAX_SEARCH, Hencky, LinearElastic
from poromech.laws.permeability import Constant, KozenyCarman
from poromech.models import Model
from poromech.problems import Consolidation, FluidDriven
from poromech.results import MaxValues, SteadyFields, SteadyState

Method = Literal["auto", "closed", "quadrature"]

#: Composite Gauss-Legendre rule in y = ln J: number of equal panels and nodes per panel.
QUAD_PANELS = 8
QUAD_ORDER = 12
#: Largest number of quadrature nodes evaluated at once (bounds the memory of vectorised calls).
QUAD_MAX_NODES = 1 << 21
#: Rows of fields computed at once are chosen to hold about this many values (cache-sized blocks).
FIELD_CHUNK = 1 << 14
#: Intervals of the table of G1 inverted for the first guesses of the field solve (Eq. D3).
GUESS_TABLE = 32
#: Newton iterations: cap of the safeguarded ones, of the plain ones that come first, and the
#: tolerance relative to the width of the bracket.
NEWTON_MAX_ITER = 100
NEWTON_FAST_ITER = 8
NEWTON_RTOL = 1e-13
#: With method="auto", a state uses the closed forms only where their estimated relative
#: rounding error stays below this: nearly uniform states, and states at small porosity with
#: Kozeny-Carman permeability, lose digits to cancellation in the closed forms, while
#: quadrature, which integrates over the interval itself, keeps them.
CLOSED_FORM_RTOL = 1e-12
#: Points of the scan for the largest tensile J of a law that gives no ``max_stress``.
TENSION_SCAN_POINTS = 481

_METHODS = ("auto", "closed", "quadrature")


# --- closed forms of Appendix F, in y = ln J --------------------------------------------------
# Each returns the dimensionless I(phi) of Eq. D1; phi = 1 - (1 - phi0) e^{-y}, ln J = y.


def _i1_intermediate_k0(y, phi0):
    return -np.expm1(-y)


def _i2_intermediate_k0(y, phi0):
    return 0.5 * np.expm1(-y) ** 2


def _i1_intermediate_kc(y, phi0):
    # Eq. F4a in r = 1 - phi and y = ln J (ln(1 - phi) = ln(1 - phi0) - y), up to a constant.
    r = (1.0 - phi0) * np.exp(-y)
    return (1.0 - phi0) / phi0**3 * (r * (0.5 * r - 3.0) + 1.0 / r - 3.0 * y)


def _i2_intermediate_kc(y, phi0):
    e = np.exp(-y)
    r = (1.0 - phi0) * e  # 1 - phi
    log1m = math.log1p(-phi0) - y
    poly = r * (r * (0.5 * (4.0 - phi0) - r / 3.0) - 3.0 * (2.0 - phi0))
    return (poly + (1.0 - phi0) / r + (4.0 - 3.0 * phi0) * log1m) / phi0**3


def _i1_nonlinear_k0(y, phi0):
    return y * np.exp(-y)


def _i2_nonlinear_k0(y, phi0):
    e = np.exp(-y)
    e2 = e * e
    return 0.25 * e2 + (e - 0.5 * e2) * y


def _i1_nonlinear_kc(y, phi0):
    # Eq. F6a in r = 1 - phi and y = ln J, up to a constant.
    r = (1.0 - phi0) * np.exp(-y)
    ir = 1.0 / r
    return (
        (1.0 - phi0)
        / (4.0 * phi0**3)
        * (r * r + 8.0 * ir + 2.0 * y * (3.0 * y + r * (6.0 - r) - 6.0 - 2.0 * ir))
    )


def _di1_intermediate_kc(y, phi0):
    r = (1.0 - phi0) * np.exp(-y)
    phi = 1.0 - r
    return phi * phi * phi * ((1.0 - phi0) / phi0**3) / r


def _di1_nonlinear_kc(y, phi0):
    return _di1_intermediate_kc(y, phi0) * (1.0 - y)


def _i2_nonlinear_kc(y, phi0):
    e = np.exp(-y)
    phi = 1.0 - (1.0 - phi0) * e
    inv = 1.0 / ((1.0 - phi0) * e)
    log1m = math.log1p(-phi0) - y
    a = 4.0 - 3.0 * phi0
    # 2 phi^4 + a (3 + phi) phi^2 - 6 (3 - 2 phi0) phi - 6 (1 - phi0), in Horner form
    poly = phi * (phi * (phi * (2.0 * phi + a) + 3.0 * a) - 6.0 * (3.0 - 2.0 * phi0))
    poly -= 6.0 * (1.0 - phi0)
    return (
        phi * (phi * (8.0 * phi + 3.0 * a) - 6.0 * (8.0 - 3.0 * phi0))
        - 6.0 * (2.0 + 3.0 * phi0) * log1m
        + (6.0 * poly * y + 72.0 * (1.0 - phi0)) * inv
        + 18.0 * a * y * y
    ) / (36.0 * phi0**3)


@dataclass(frozen=True)
class ClosedForm:
    """The integrals I1, I2 of Eq. D1 in closed form for one pair of law types (App. F).

    ``I1(y, phi0)`` and ``I2(y, phi0)`` are the dimensionless integrals as
    functions of ``y = ln J``, normalised by ``k0 * M`` of the material, and
    ``dI1(y, phi0)`` is dI1/dy = k(phi) (d sigma'/dJ) J / (k0 M). ``I1_inverse``,
    where given, is the inverse of ``I1`` in y.
    """

    I1: Callable
    I2: Callable
    dI1: Callable
    equation: str
    I1_inverse: Callable | None = None


#: Closed forms of Appendix F, keyed on (elasticity type, permeability type).
CLOSED_FORMS: dict[tuple[type, type], ClosedForm] = {
    (LinearElastic, Constant): ClosedForm(
        _i1_intermediate_k0,
        _i2_intermediate_k0,
        lambda y, phi0: np.exp(-y),
        "F3",
        I1_inverse=lambda i1, phi0: -np.log1p(-i1),
    ),
    (LinearElastic, KozenyCarman): ClosedForm(
        _i1_intermediate_kc,
        _i2_intermediate_kc,
        _di1_intermediate_kc,
        "F4",
    ),
    (Hencky, Constant): ClosedForm(
        _i1_nonlinear_k0, _i2_nonlinear_k0, lambda y, phi0: (1.0 - y) * np.exp(-y), "F5"
    ),
    (Hencky, KozenyCarman): ClosedForm(
        _i1_nonlinear_kc,
        _i2_nonlinear_kc,
        _di1_nonlinear_kc,
        "F6",
    ),
}


def closed_form(model: Model) -> ClosedForm | None:
    """The closed form of Appendix F that applies to ``model``, or None.

    A closed form applies to the exact kinematics with exactly the law types of
    a registry key.
    """
    if not model.exact:
        return None
    form = CLOSED_FORMS.get((type(model.elasticity), type(model.permeability)))
    if form is None:
        return None
    return form


# --- integrals between two values of y = ln J ---------------------------------------------------


class _Integrals:
    """Definite integrals G1, G2 (Eq. D1, dimensional) between y_a and y_b, elementwise."""

    def __init__(self, model: Model):
        self.model = model
        self.phi0 = model.phi0

    def g(self, y):
        """dG1/dy = k(phi) (d sigma'/dJ) J, positive where the stress increases with J."""
        J = np.exp(y)
        phi = 1.0 - (1.0 - self.phi0) / J
        return self.model.k(phi) * self.model.dstress_dJ(J) * J

    def first(self, ya, yb):
        raise NotImplementedError

    def magnitude(self, ya, yb):
        """Size of the terms whose differences form G1 and G2 (0: no cancellation)."""
        return 0.0

    def both(self, ya, yb):
        raise NotImplementedError

    def second(self, ya, yb):
        return self.both(ya, yb)[1]

    def _residual(self, ya, target):
        """(f(y), f'(y)) with f(y) = G1(ya, y) - target, and the rounding level of f."""

        def fun(y):
            return self.first(ya, y) - target, self.g(y)

        return fun, _ROUND * np.abs(target)

    def solve_first(self, ya, yb, g1, s):
        """y between ya and yb with G1(ya, y) = s G1(ya, yb) (Eq. D3), by safeguarded Newton.

        ``ya``, ``yb`` and ``g1 = G1(ya, yb)`` are columns (n, 1), ``s`` a row of fractions.
        """
        lo, hi = np.minimum(ya, yb), np.maximum(ya, yb)
        fun, ftol = self._residual(ya, s * g1)
        nodes = np.linspace(0.0, 1.0, GUESS_TABLE + 1)
        y_nodes = ya + nodes * (yb - ya)
        frac = self.first(ya, y_nodes) / g1
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            slope = g1 / (self.g(y_nodes) * (yb - ya))  # d(node fraction)/d(frac)
        y0 = ya + _inverse_table(frac, slope, s) * (yb - ya)
        return _newton(fun, lo, hi, y0, NEWTON_RTOL * (hi - lo), ftol)


def _inverse_table(frac, slope, s):
    """Invert, row by row, a table of an increasing F on [0, 1] with F(0) = 0, F(1) = 1.

    ``frac[:, k] = F(k/K)`` and ``slope[:, k] = 1/F'(k/K)``; returns t with F(t) = s for
    each fraction ``s``, by cubic Hermite interpolation of the inverse on each interval
    of the table (linear where the slopes are unusable).
    """
    rows, K = frac.shape[0], frac.shape[1] - 1
    start = (K + 1) * np.arange(rows)[:, None]  # flat index of each row's first node
    frac = np.clip(frac, 0.0, 1.0).ravel()
    slope = slope.ravel()
    # Rows of keys kept apart by an offset of 2, so that one linear interpolation of the
    # flat node index serves all rows.
    offset = 2.0 * np.arange(rows)
    pos = np.interp(s + offset[:, None], frac + np.repeat(offset, K + 1), np.arange(frac.size))
    j = np.minimum(np.maximum(pos.astype(np.intp), start), start + (K - 1))  # left node
    w = np.clip(pos - j, 0.0, 1.0)
    h = frac.take(j + 1) - frac.take(j)
    with np.errstate(invalid="ignore", over="ignore"):
        # Hermite basis for the inverse, in units of one table interval (1/K).
        hk = h * K
        w2 = w * w
        dt = w2 * (3.0 - 2.0 * w) + (w2 * w - 2.0 * w2 + w) * (slope.take(j) * hk)
        dt += (w2 * w - w2) * (slope.take(j + 1) * hk)
    bad = ~((dt >= 0.0) & (dt <= 1.0))  # also nan
    if bad.any():
        dt = np.where(bad, w, dt)
    return (j - start + dt) / K


class _Quadrature(_Integrals):
    """Composite Gauss-Legendre quadrature in y (works for any law)."""

    def __init__(self, model: Model, panels: int = QUAD_PANELS, order: int = QUAD_ORDER):
        super().__init__(model)
        t, w = np.polynomial.legendre.leggauss(order)
        t, w = 0.5 * (t + 1.0), 0.5 * w
        self._t = ((np.arange(panels)[:, None] + t) / panels).ravel()
        self._w = np.tile(w / panels, panels)

    def _integrate(self, ya, yb, second: bool):
        ya, yb = np.broadcast_arrays(np.asarray(ya, dtype=float), np.asarray(yb, dtype=float))
        shape = ya.shape
        ya, yb = ya.ravel(), yb.ravel()
        out1 = np.empty(ya.size)
        out2 = np.empty(ya.size) if second else None
        chunk = max(1, QUAD_MAX_NODES // self._t.size)
        for start in range(0, ya.size, chunk):
            sl = slice(start, start + chunk)
            h = yb[sl] - ya[sl]
            y = ya[sl, None] + h[:, None] * self._t
            g = self.g(y)
            out1[sl] = h * (g @ self._w)
            if second:
                out2[sl] = h * ((g * -np.expm1(-y)) @ self._w)
        if second:
            return out1.reshape(shape), out2.reshape(shape)
        return out1.reshape(shape)

    def first(self, ya, yb):
        return self._integrate(ya, yb, second=False)

    def both(self, ya, yb):
        return self._integrate(ya, yb, second=True)


class _Closed(_Integrals):
    """The closed forms of Appendix F (Eqs. F3-F6), times k0 M."""

    def __init__(self, model: Model, form: ClosedForm):
        super().__init__(model)
        self.form = form
        self.scale = model.material.k0 * model.material.M

    def g(self, y):
        return self.scale * self.form.dI1(y, self.phi0)

    def magnitude(self, ya, yb):
        f1, f2, phi0 = self.form.I1, self.form.I2, self.phi0
        return self.scale * sum(np.abs(f(y, phi0)) for f in (f1, f2) for y in (ya, yb))

    def first(self, ya, yb):
        f = self.form.I1
        return self.scale * (f(yb, self.phi0) - f(ya, self.phi0))

    def both(self, ya, yb):
        f1, f2 = self.form.I1, self.form.I2
        g1 = self.scale * (f1(yb, self.phi0) - f1(ya, self.phi0))
        g2 = self.scale * (f2(yb, self.phi0) - f2(ya, self.phi0))
        return g1, g2

    def second(self, ya, yb):
        f2 = self.form.I2
        return self.scale * (f2(yb, self.phi0) - f2(ya, self.phi0))

    def _residual(self, ya, target):
        i1, di1, phi0 = self.form.I1, self.form.dI1, self.phi0
        i1a = i1(ya, phi0)
        c = i1a + target / self.scale

        def fun(y):
            return i1(y, phi0) - c, di1(y, phi0)

        return fun, _ROUND * (np.abs(i1a) + np.abs(c))

    def solve_first(self, ya, yb, g1, s):
        if self.form.I1_inverse is None:
            return super().solve_first(ya, yb, g1, s)
        y = self.form.I1_inverse(self.form.I1(ya, self.phi0) + s * g1 / self.scale, self.phi0)
        return np.clip(y, np.minimum(ya, yb), np.maximum(ya, yb))


#: Rounding level of a residual, relative to the magnitude of the terms it is formed from.
_ROUND = 16.0 * np.finfo(float).eps


def _newton(fun, lo, hi, y, tol, ftol=0.0):
    """Solve f(y) = 0 elementwise for f increasing on [lo, hi], f(lo) <= 0 <= f(hi).

    Plain Newton steps while they all stay in the bracket (the fast path, from a
    good first guess); then, if needed, Newton steps replaced by bisection
    whenever they leave the bracket, which shrinks at every iteration. An
    element has converged when its step is below ``tol`` or its residual below
    its rounding level ``ftol``.
    """
    y = np.clip(y, lo, hi)
    tol = np.maximum(tol, 4.0 * np.finfo(float).eps * np.abs(y))
    for _ in range(NEWTON_FAST_ITER):
        f, df = fun(y)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = f / df
        y_new = y - step
        if not ((y_new >= lo) & (y_new <= hi)).all():  # False for nan
            break
        y = y_new
        done = np.abs(step) <= tol
        if done.all() or (done | (np.abs(f) <= ftol)).all():
            return y
    for _ in range(NEWTON_MAX_ITER):
        f, df = fun(y)
        below = f < 0
        lo = np.where(below, y, lo)
        hi = np.where(below, hi, y)
        with np.errstate(divide="ignore", invalid="ignore"):
            y_new = y - f / df
        inside = (y_new >= lo) & (y_new <= hi)  # False for nan
        if not inside.all():
            y_new = np.where(inside, y_new, 0.5 * (lo + hi))
        done = np.abs(y_new - y) <= tol
        y = y_new
        if done.all() or (done | (np.abs(f) <= ftol)).all():
            break
    return y


# --- checks -------------------------------------------------------------------------------------


def _short(v) -> str:
    arr = np.asarray(v, dtype=float)
    if arr.ndim == 0:
        return f"{float(arr):g}"
    return f"array(min={arr.min():g}, max={arr.max():g})" if arr.size else "array([])"


def _first(mask, *arrays):
    """The first element of each array where ``mask`` holds (for error messages)."""
    i = int(np.flatnonzero(mask)[0])
    return tuple(float(np.ravel(a)[i]) for a in arrays)


def _check_model(model) -> Model:
    if not isinstance(model, Model):
        raise ValueError(
            f"model must be a poromech Model (see poromech.model), got {type(model).__name__}"
        )
    return model


def _check_method(method) -> str:
    if method not in _METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, _METHODS))}, got {method!r}")
    return method


def _fractions(points) -> np.ndarray:
    """The fractions s in [0, 1] across the sample at which the fields are given."""
    if isinstance(points, bool):
        raise ValueError(f"points must be an int >= 2 or a 1-D array in [0, 1], got {points!r}")
    if isinstance(points, int | np.integer):
        if points < 2:
            raise ValueError(f"points must be at least 2 (valid range: points >= 2), got {points}")
        return np.linspace(0.0, 1.0, int(points))
    try:
        s = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"points must be an int >= 2 or a 1-D array of fractions in [0, 1], got {points!r}"
        ) from None
    if s.ndim != 1 or s.size == 0:
        raise ValueError(
            f"points must be an int >= 2 or a non-empty 1-D array of fractions in [0, 1], "
            f"got an array of shape {s.shape}"
        )
    if not np.all(np.isfinite(s)) or s.min() < 0.0 or s.max() > 1.0:
        raise ValueError(f"points must be fractions in [0, 1], got {_short(s)}")
    return s


def _constant(name: str, value) -> np.ndarray:
    if callable(value):
        raise ValueError(
            f"{name} is a function of time, but a steady state needs constant loads; "
            f"give {name} as a number or an array (or use poromech.solve for time-dependent loads)"
        )
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {_short(arr)}")
    return arr


def _loads(problem):
    """(load, drive, imposed) of a problem, checked to be constant."""
    if isinstance(problem, Consolidation):
        return _constant("load", problem.load), np.asarray(0.0), "pressure_drop"
    if isinstance(problem, FluidDriven):
        imposed = problem.imposed
        drive = problem.pressure_drop if imposed == "pressure_drop" else problem.flux
        return _constant("load", problem.load), _constant(imposed, drive), imposed
    raise ValueError(
        f"problem must be a Consolidation or a FluidDriven problem, got {type(problem).__name__}"
    )


def _compression_limit(model: Model) -> float:
    """The effective stress at which the porosity vanishes, sigma'_xx(phi = 0) [Pa]."""
    with np.errstate(all="ignore"):
        return float(model.stress_of_J(1.0 - model.phi0))


def _J_of_stress(model: Model, s, name: str, value, s_min: float):
    """J at effective stress ``s`` (Eq. 38), naming ``name = value`` in errors."""
    el = model.elasticity
    max_stress = model.max_stress
    if max_stress is not None and np.any(s > max_stress):
        v, si = _first(s > max_stress, value, s)
        raise ValueError(
            f"{name} = {v:g} gives an effective stress {si:g} beyond the largest tensile stress "
            f"{max_stress:g} that the elasticity law {type(el).__name__} of model "
            f"{model.name!r} can carry (valid range: effective stress in ({s_min:g}, "
            f"{max_stress:g}])"
        )
    try:
        J = np.asarray(model.J_of_stress(s), dtype=float)
    except ValueError as exc:
        raise ValueError(f"{name} = {_short(value)}: {exc}") from None
    return J


def _edge_J(model: Model, load, s_min: float):
    """J at the free edge, where sigma'_xx = load (Eq. 37), with the load checked."""
    if np.any(load <= s_min):
        (v,) = _first(load <= s_min, load)
        raise ValueError(
            f"load = {v:g} would close the pores at the free edge of model {model.name!r} with "
            f"phi0 = {model.phi0:g}: the porosity vanishes at an effective stress of {s_min:g} "
            f"(valid range: load > {s_min:g})"
        )
    return _J_of_stress(model, load, "load", load, s_min)


# --- exact kinematics ---------------------------------------------------------------------------


def _integrators(model: Model, method: str):
    """(closed-form integrals or None, quadrature integrals)."""
    form = closed_form(model)
    if method == "closed" and form is None:
        combos = ", ".join(f"({e.__name__}, {p.__name__})" for e, p in CLOSED_FORMS)
        raise ValueError(
            f"method='closed' needs a closed form, but model {model.name!r} has "
            f"({type(model.elasticity).__name__}, {type(model.permeability).__name__}) laws "
            f"and {model.kinematics} kinematics; closed forms exist for exact kinematics with "
            f"{combos}; use method='auto' or 'quadrature'"
        )
    closed = None if form is None or method == "quadrature" else _Closed(model, form)
    return closed, _Quadrature(model)


def _closed_is_accurate(closed, method: str, ya, yb):
    """Boolean mask of the states between ya and yb to compute with the closed forms.

    With method="auto", those whose estimated rounding error (the size of the terms of the
    closed forms against the differences formed from them) stays below CLOSED_FORM_RTOL.
    """
    if closed is None:
        return np.zeros(ya.shape, dtype=bool)
    if method == "closed":
        return np.ones(ya.shape, dtype=bool)
    g1, g2 = closed.both(ya, yb)
    size = np.minimum(np.abs(g2 - g1), np.abs(g1))
    with np.errstate(divide="ignore", invalid="ignore"):
        err = _ROUND * closed.magnitude(ya, yb) / size
    return err <= CLOSED_FORM_RTOL


def _tension_limit(model: Model) -> float:
    """The largest J the elasticity law reaches while its stress still increases."""
    max_stress = model.max_stress
    if max_stress is not None:
        try:
            return min(float(model.J_of_stress(max_stress)), JMAX_SEARCH)
        except ValueError:
            pass
    J = np.geomspace(1.0, JMAX_SEARCH, TENSION_SCAN_POINTS)
    with np.errstate(all="ignore"):
        d = np.asarray(model.dstress_dJ(J), dtype=float)
        s = np.asarray(model.stress_of_J(J), dtype=float)
    bad = ~(np.isfinite(d) & np.isfinite(s) & (d > 0))
    if not bad.any():
        return JMAX_SEARCH
    i = int(np.argmax(bad))
    return float(J[max(i - 1, 0)])


def _solve_flux(ig: _Integrals, model: Model, load, yd, q, s_min):
    """ln J at the wall for an imposed flux: solve Eq. D5 for phi(L), elementwise."""
    mat = model.material
    muL = mat.mu * mat.L
    mql = muL * q
    y0 = math.log1p(-model.phi0)  # phi = 0
    lo = yd.copy()
    hi = yd.copy()
    pos = mql > 0
    if pos.any():
        g1, g2 = ig.both(yd[pos], np.full(pos.sum(), y0))
        dmax = g2 - g1
        over = mql[pos] >= dmax
        if over.any():
            v, qmax, ld = _first(over, q[pos], dmax / muL, load[pos])
            raise ValueError(
                f"flux = {v:g} exceeds the largest steady flux of model {model.name!r} for "
                f"load = {ld:g}, q_max = {qmax:g}, at which the porosity vanishes at the wall "
                f"(valid range: flux < {qmax:g}; Eq. E1)"
            )
        lo[pos] = y0
    neg = mql < 0
    if neg.any():
        y_top = math.log(_tension_limit(model))
        g1, g2 = ig.both(yd[neg], np.full(neg.sum(), y_top))
        dmin = g2 - g1
        under = mql[neg] <= dmin
        if under.any():
            v, qmin, ld = _first(under, q[neg], dmin / muL, load[neg])
            raise ValueError(
                f"flux = {v:g} is beyond the largest tensile steady flux of model "
                f"{model.name!r} for load = {ld:g}, q_min = {qmin:g}, reached at the tensile "
                f"limit J = {math.exp(y_top):g} of its elasticity law "
                f"(valid range: flux > {qmin:g})"
            )
        hi[neg] = y_top
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        guess = yd - mql * np.exp(yd) / ig.g(yd)
    guess = np.where(np.isfinite(guess) & (guess > lo) & (guess < hi), guess, 0.5 * (lo + hi))

    def fun(y):
        g1, g2 = ig.both(yd, y)
        return mql - (g2 - g1), np.exp(-y) * ig.g(y)

    ftol = _ROUND * (np.abs(mql) + ig.magnitude(lo, hi))
    yl = _newton(fun, lo, hi, guess, NEWTON_RTOL * (hi - lo), ftol)
    return np.where(mql == 0, yd, yl)


def _exact(model: Model, load, drive, imposed: str, s, method: str):
    mat = model.material
    L, mu, phi0 = mat.L, mat.mu, model.phi0
    s_min = _compression_limit(model)
    Jd = _edge_J(model, load, s_min)
    yd = np.log(Jd)
    n = load.size
    closed, quad = _integrators(model, method)

    if imposed == "pressure_drop":
        dp = drive
        dp_max = load - s_min
        if np.any(dp >= dp_max):
            v, m, ld = _first(dp >= dp_max, dp, dp_max, load)
            raise ValueError(
                f"pressure_drop = {v:g} reaches the largest steady pressure drop of model "
                f"{model.name!r} for load = {ld:g}, dp_max = {m:g}, at which the porosity "
                f"vanishes at the wall (valid range: pressure_drop < {m:g}; Eq. E2)"
            )
        yl = np.log(_J_of_stress(model, load - dp, "pressure_drop", dp, s_min))
        use_closed = _closed_is_accurate(closed, method, yd, yl)
        q = np.empty(n)
    else:
        q = drive
        if closed is not None:
            yl = _solve_flux(closed, model, load, yd, q, s_min)
            use_closed = _closed_is_accurate(closed, method, yd, yl)
        else:
            yl = np.empty(n)
            use_closed = np.zeros(n, dtype=bool)
        redo = ~use_closed
        if redo.any():
            yl[redo] = _solve_flux(quad, model, load[redo], yd[redo], q[redo], s_min)
        dp = np.empty(n)

    delta = np.empty(n)
    g1 = np.zeros(n)
    g2 = np.zeros(n)
    zero = yl == yd
    # Uniform state without flow (Eqs. 52-53); a flow too weak to change J in floating
    # point keeps Darcy's law over the uniform length L J.
    if zero.any():
        Jz = Jd[zero]
        k = model.k(model.phi_of_J(Jz))
        delta[zero] = L * (1.0 - Jz)
        if imposed == "pressure_drop":
            q[zero] = k * dp[zero] / (mu * L * Jz)
        else:
            dp[zero] = mu * q[zero] * L * Jz / k
    which = np.where(zero, 0, np.where(use_closed, 1, 2))
    for code, ig in ((1, closed), (2, quad)):
        mask = which == code
        if mask.any():
            g1[mask], g2[mask] = ig.both(yd[mask], yl[mask])
            d = g2[mask] - g1[mask]  # mu q L (Eq. D5)
            delta[mask] = L * g2[mask] / d  # Eq. D6
            if imposed == "pressure_drop":
                q[mask] = d / (mu * L)
            else:
                dp[mask] = load[mask] - model.stress_of_J(np.exp(yl[mask]))

    flds = np.empty((8, n, s.size))
    at_free, at_wall = s == 0.0, s == 1.0
    rows = max(1, FIELD_CHUNK // s.size)
    for start in range(0, n, rows):
        b = slice(start, min(start + rows, n))
        x, X, phi, J, u, sxx, syy, p = flds[:, b]
        np.multiply(s, (L - delta[b])[:, None], out=x)
        x += delta[b, None]
        y = np.empty_like(x)
        wb = which[b]
        codes = np.unique(wb)
        for code in codes:
            m = slice(None) if codes.size == 1 else wb == code
            ya, yb = yd[b][m, None], yl[b][m, None]
            if code == 0:
                y[m] = ya
                u[m] = -(1.0 - 1.0 / Jd[b][m, None]) * (L - x[m])
                continue
            ig = closed if code == 1 else quad
            g1m, g2m, dlm = g1[b][m, None], g2[b][m, None], delta[b][m, None]
            yx = ig.solve_first(ya, yb, g1m, s)  # Eq. D3
            yx[:, at_free] = ya
            yx[:, at_wall] = yb
            y[m] = yx
            u[m] = dlm - L * ig.second(ya, yx) / (g2m - g1m)  # Eq. D4
        np.exp(y, out=J)
        X[...] = coordinates(model, x, u)[1]
        np.divide(phi0 - 1.0, J, out=phi)
        phi += 1.0
        sxx[...] = model.stress_of_J(J)
        syy[...] = model.lateral_stress_of_J(J)
        np.subtract(sxx, (load[b] - dp[b])[:, None], out=p)  # Eq. D7
    return delta, q, dp, tuple(flds)


# --- linear kinematics --------------------------------------------------------------------------


def _linear_constants(model: Model):
    """(M, k0, s_min, s_max) of the linear model: the law linearised at the relaxed state."""
    M = float(model.dstress_dJ(1.0))
    k0 = float(np.asarray(model.k(model.phi0)))
    phi0 = model.phi0
    return M, k0, -M * phi0 / (1.0 - phi0), M


def _linear_load(model: Model, load, s_min, s_max):
    bad = (load <= s_min) | (load >= s_max)
    if bad.any():
        (v,) = _first(bad, load)
        raise ValueError(
            f"load = {v:g} would drive the porosity of the linear model out of (0, 1) at the "
            f"free edge (phi0 = {model.phi0:g}; valid range: {s_min:g} < load < {s_max:g})"
        )


def _linear(model: Model, load, drive, imposed: str, s):
    """Steady states of the linear model (Eqs. 54, 62-66), on the Lagrangian X = s L."""
    mat = model.material
    L, mu, phi0 = mat.L, mat.mu, model.phi0
    M, k0, s_min, s_max = _linear_constants(model)
    _linear_load(model, load, s_min, s_max)
    dp_max, dp_min = load - s_min, load - s_max
    if imposed == "pressure_drop":
        dp = drive
        q = k0 * dp / (mu * L)  # Eq. 64
        name, value, scale = "pressure_drop", dp, 1.0
    else:
        q = drive
        dp = mu * q * L / k0
        name, value, scale = "flux", q, k0 / (mu * L)
    for bad, limit, word, op in (
        (dp >= dp_max, dp_max, "largest", "<"),
        (dp <= dp_min, dp_min, "most negative", ">"),
    ):
        if bad.any():
            v, m, ld = _first(bad, value, limit * scale, load)
            raise ValueError(
                f"{name} = {v:g} reaches the {word} steady {name.replace('_', ' ')} of the "
                f"linear model for load = {ld:g}, {m:g}, at which the porosity leaves (0, 1) at "
                f"the wall (valid range: {name} {op} {m:g})"
            )
    delta = L * (0.5 * dp - load) / M  # Eq. 66 with a load
    X = s * L
    sxx = load[:, None] - dp[:, None] * s  # Eq. 62
    phi = phi0 + (1.0 - phi0) * sxx / M  # Eq. 48
    u = -(load[:, None] * (L - X) - dp[:, None] * (L**2 - X**2) / (2.0 * L)) / M  # Eq. 65
    J = model.J_of_phi(phi)
    syy = model.lateral_stress(phi)
    p = dp[:, None] * (1.0 - s)  # Eq. 62
    X = np.broadcast_to(X, phi.shape)
    x, X = coordinates(model, X, u)
    return delta, q, dp, (x, X, phi, J, u, sxx, syy, p)


# --- public API ---------------------------------------------------------------------------------


def steady_state(
    model: Model,
    problem: Consolidation | FluidDriven,
    points: int | np.ndarray = 101,
    *,
    method: Method = "auto",
) -> SteadyState:
    r"""The exact steady state of a model under a problem (Secs. IV.A, V.A, App. D).

    Parameters
    ----------
    model : Model
        Any model, with the shipped or user-defined laws.
    problem : Consolidation or FluidDriven
        With constant loads: numbers or numpy arrays, which broadcast together.
        For a :class:`FluidDriven` problem the pressure drop or the flux is
        imposed, with the effective stress ``load`` at the free edge.
    points : int or array_like
        Where the fields are given: a number (>= 2) of equally spaced points
        across the deformed sample, or a 1-D array of fractions ``s`` in
        [0, 1]. For exact kinematics :math:`x = \delta^\star + s(L-\delta^\star)`;
        for the linear model the points are on the Lagrangian coordinate,
        :math:`X = sL`, and :math:`x = X + u_s` (the paper's Lagrangian
        interpretation, Sec. III.C).
    method : {"auto", "closed", "quadrature"}
        How the integrals of Eq. D1 are evaluated. ``"closed"``: the closed
        forms of Appendix F (Eqs. F3-F6, with Eqs. 57-61 for the nonlinear-k0
        model), available for exact kinematics with the shipped law types.
        ``"quadrature"``: Gauss-Legendre quadrature, for any law. ``"auto"``:
        the closed forms where they apply and their estimated rounding error
        is small (see ``CLOSED_FORM_RTOL``), quadrature otherwise.
        Ignored by the linear model, whose steady states are linear.

    Returns
    -------
    SteadyState
        ``delta``, ``flux``, ``pressure_drop`` and ``load`` (floats, or arrays
        shaped like the broadcast loads) and the fields, each shaped
        ``load_shape + (npoints,)``.

    Raises
    ------
    ValueError
        For a load that is a function of time; non-finite loads; a load or a
        stress at the wall the elasticity law cannot carry, or that closes the
        pores; a pressure drop at or above the maximum ``dp_max`` (Eq. E2) or
        a flux at or above ``q_max`` (Eq. E1) (the message states the limit);
        bad ``points`` or ``method``; ``method="closed"`` without a closed form.

    Notes
    -----
    Without flow the state is uniform: :math:`J = J^\star` with
    :math:`\sigma'_{xx}(J^\star) = \sigma'^\star`, :math:`\delta^\star = L(1-J^\star)`
    (Eqs. 52-53). With flow the steady state follows from Eqs. D3-D7.
    The linear model gives :math:`\sigma'_{xx} = \sigma'^\star - \Delta p^\star X/L`,
    :math:`q^\star = k_0\Delta p^\star/(\mu L)`, and
    :math:`\delta^\star = L(\Delta p^\star/2 - \sigma'^\star)/\mathcal{M}`
    (Eqs. 54, 62-66), with :math:`\mathcal{M}` the law's stiffness at :math:`J=1`.

    Examples
    --------
    >>> from poromech.models import model
    >>> from poromech.problems import FluidDriven
    >>> state = steady_state(model("nonlinear-k0"), FluidDriven(pressure_drop=0.5))
    >>> round(state.delta, 3)
    0.181
    """
    model = _check_model(model)
    method = _check_method(method)
    s = _fractions(points)
    load, drive, imposed = _loads(problem)
    load, drive = np.broadcast_arrays(load, drive)
    shape = load.shape
    load_f = np.array(load, dtype=float).ravel()
    drive_f = np.array(drive, dtype=float).ravel()
    solver = _exact if model.exact else _linear
    args = (method,) if model.exact else ()
    delta, q, dp, flds = solver(model, load_f, drive_f, imposed, s, *args)
    if not all(np.all(np.isfinite(v)) for v in (delta, q, dp, *flds)):
        raise ValueError(
            f"the steady state of model {model.name!r} came out non-finite for load = "
            f"{_short(load_f)} and {imposed} = {_short(drive_f)}; the laws must be finite, "
            "with the axial stress increasing in J, over the states the sample visits"
        )
    fields = SteadyFields(*(np.reshape(f, shape + (s.size,)) for f in flds))
    return SteadyState(
        model=model,
        problem=problem,
        load=load_f.reshape(shape),
        delta=delta.reshape(shape),
        flux=q.reshape(shape),
        pressure_drop=dp.reshape(shape),
        fields=fields,
    )


def max_values(model: Model, load=0.0, *, method: Method = "auto") -> MaxValues:
    r"""The largest steady flux, pressure drop and deflection under a load (App. E).

    They occur together when the porosity vanishes at the wall,
    :math:`\phi_f(L) = 0`:

    .. math:: \mu q^\star_\mathrm{max} L = [G_2]-[G_1],\qquad
              \Delta p^\star_\mathrm{max} = \sigma'^\star - \sigma'_{xx}(\phi_f=0),\qquad
              \delta^\star_\mathrm{max} = [G_2]/(\mu q^\star_\mathrm{max})

    (Eqs. E1-E3), with the brackets taken from :math:`\phi_f(\delta^\star)` to 0. For
    the linear model, the linear analogue: the pressure drop at which the
    linear porosity profile reaches zero at the wall, with Eqs. 64 and 66.

    Parameters
    ----------
    model : Model
        Any model.
    load : float or array_like
        Effective stress :math:`\sigma'^\star` at the free edge [Pa].
    method : {"auto", "closed", "quadrature"}
        As in :func:`steady_state`.

    Returns
    -------
    MaxValues
        ``flux``, ``pressure_drop`` and ``delta`` (floats, or arrays shaped like ``load``).

    Raises
    ------
    ValueError
        For a non-finite load, a callable load, or a load the model cannot carry.
    """
    model = _check_model(model)
    method = _check_method(method)
    load = _constant("load", load)
    shape = load.shape
    ld = np.array(load, dtype=float).ravel()
    mat = model.material
    L, mu = mat.L, mat.mu
    if not model.exact:
        M, k0, s_min, s_max = _linear_constants(model)
        _linear_load(model, ld, s_min, s_max)
        dp = ld - s_min
        q = k0 * dp / (mu * L)
        delta = L * (0.5 * dp - ld) / M
    else:
        s_min = _compression_limit(model)
        yd = np.log(_edge_J(model, ld, s_min))
        y0 = np.full_like(yd, math.log1p(-model.phi0))
        closed, quad = _integrators(model, method)
        use_closed = _closed_is_accurate(closed, method, yd, y0)
        q = np.empty(ld.size)
        delta = np.empty(ld.size)
        for mask, ig in ((use_closed, closed), (~use_closed, quad)):
            if mask.any():
                g1, g2 = ig.both(yd[mask], y0[mask])
                q[mask] = (g2 - g1) / (mu * L)  # Eq. E1
                delta[mask] = L * g2 / (g2 - g1)  # Eq. E3
        dp = ld - s_min  # Eq. E2
    return MaxValues(
        flux=q.reshape(shape), pressure_drop=dp.reshape(shape), delta=delta.reshape(shape)
    )

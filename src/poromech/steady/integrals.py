"""Definite integrals G1, G2 of Eq. D1 between two values of y = ln J, and their inverse.

By composite Gauss-Legendre quadrature for any law, or by the closed forms of
Appendix F; the field solve of Eq. D3 inverts G1 by safeguarded Newton iteration.
"""

from __future__ import annotations

import numpy as np

from poromech.models import Model
from poromech.steady.closed_forms import ClosedForm

#: Newton iterations: cap of the safeguarded ones, of the plain ones that come first, and the
#: tolerance relative to the width of the bracket.
NEWTON_MAX_ITER = 100
NEWTON_FAST_ITER = 8
NEWTON_RTOL = 1e-13

#: Intervals of the table of G1 inverted for the first guesses of the field solve (Eq. D3).
GUESS_TABLE = 32

#: Largest number of quadrature nodes evaluated at once (bounds the memory of vectorised calls).
QUAD_MAX_NODES = 1 << 21

#: Composite Gauss-Legendre rule in y = ln J: number of equal panels and nodes per panel.
QUAD_PANELS = 8
QUAD_ORDER = 12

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
            bad = ~np.isfinite(g) | (g < 0)
            if bad.any():
                raise ValueError(_law_failure(self.model, float(y[bad][0])))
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


def _law_failure(model: Model, y: float) -> str:
    """Why the integrand k(phi) (d sigma'/dJ) J of Eq. D1 is negative or not finite at y = ln J."""
    J = float(np.exp(y))
    phi = float(model.phi_of_J(J))
    with np.errstate(all="ignore"):
        k = float(np.asarray(model.k(phi)))
        slope = float(np.asarray(model.dstress_dJ(J)))
    return (
        f"the laws of model {model.name!r} fail at J = {J:.6g} (porosity {phi:.6g}): "
        f"k = {k:.6g} m^2 from the permeability law {model.permeability!r} and "
        f"d sigma'/dJ = {slope:.6g} Pa from the elasticity law {model.elasticity!r}; a "
        "permeability must be positive and finite and the stress must increase with J "
        "(see poromech.laws.Permeability and Elasticity)"
    )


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

"""Steady states under the exact kinematics (Eqs. D3-D7), for any pair of laws."""

from __future__ import annotations

import math

import numpy as np

from poromech.fields import coordinates
from poromech.models import Model
from poromech.steady._checks import _compression_limit, _edge_J, _first, _J_of_stress
from poromech.steady.closed_forms import CLOSED_FORMS, closed_form
from poromech.steady.integrals import _ROUND, NEWTON_RTOL, _Closed, _Integrals, _newton, _Quadrature

#: With method="auto", a state uses the closed forms only where their estimated relative
#: rounding error stays below this: nearly uniform states, and states at small porosity with
#: Kozeny-Carman permeability, lose digits to cancellation in the closed forms, while
#: quadrature, which integrates over the interval itself, keeps them.
CLOSED_FORM_RTOL = 1e-12

#: Rows of fields computed at once are chosen to hold about this many values (cache-sized blocks).
FIELD_CHUNK = 1 << 14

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
    # (a vanishing difference, as under a subnormal flux, gives an infinite estimate: the
    # closed forms are not used there)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        err = _ROUND * closed.magnitude(ya, yb) / size
    return err <= CLOSED_FORM_RTOL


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
        y_top = math.log(model.tension_limit_J)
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

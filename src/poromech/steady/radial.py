r"""Steady states of a hollow cylinder or sphere under injection from its cavity, at large
deformation (:class:`~poromech.CavityInjection`), by two independent methods.

With lengths over the outer reference radius B, stresses over the material's
:math:`\mathcal{M}` and permeabilities over :math:`k_0`, the unknown is the current radius
r(R) of the material at the reference radius R in [A, B] (exact kinematics: the stretches
:math:`\lambda_r = r'`, :math:`\lambda_\theta = r/R`, Eq. 27's porosity of
:math:`J = \lambda_r\lambda_\theta^a`), and the flux through every shell is
:math:`r^a w = C`. Darcy's law gives the pressure's gradient in R,

.. math:: \frac{\mathrm{d}p}{\mathrm{d}R} = -G, \qquad
          G = \frac{\mu C\,\lambda_r}{k(\phi_f)\,r^a},

and equilibrium (the problem's module, :mod:`poromech.problems.cavity`), times
:math:`\lambda_r`,

.. math:: \frac{\mathrm{d}\sigma'_r}{\mathrm{d}R}
          + a\,\lambda_r\,\frac{\sigma'_r - \sigma'_\theta}{r} + G = 0,

with :math:`\sigma'_r(A) = 0`, :math:`p(A) = \Delta p`, :math:`p(B) = 0`, and
:math:`\sigma'_r(B) = 0` (free) or :math:`r(B) = B` (fixed). Given the pressure drop, C is
an unknown and :math:`\int_A^B G\,\mathrm{d}R = \Delta p` closes the problem.

- ``"collocation"``: the displacement r - R at the N + 1 Chebyshev points of [A, B] (their
  operators made here from numpy's Chebyshev series); equilibrium at the interior
  nodes, the edge conditions at the ends, the pressure drop by Clenshaw-Curtis
  quadrature; Newton's method (MINPACK's hybrid method, scipy's ``root``) from the
  reference state, with continuation in the load where the full load fails.
- ``"bvp"``: the first-order system in (r, :math:`\lambda_r`, p), with
  :math:`\lambda_r'` from the chain rule of :math:`\sigma'_r(\lambda_r,\lambda_\theta)`
  (its partial derivatives by central differences), by scipy's ``solve_bvp`` (a
  collocation of order four on an adaptive mesh).

The two share nothing but the laws; their agreement is the check of each.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_bvp
from scipy.optimize import brentq, root

from poromech.laws.principal import principal_stresses
from poromech.problems.cavity import CavityInjection
from poromech.results.radial import RadialSteadyState

__all__ = ["RADIAL_METHODS", "disc_rest", "isotropic_rest", "plane_rest", "radial_steady_state"]

#: The methods, and the default.
RADIAL_METHODS = ("collocation", "bvp")
#: Chebyshev intervals of the collocation.
NODES = 48
#: The largest residual (in M and B) of a converged Newton iteration: NEWTON_RTOL of the
#: drive (the scaled pressure drop or flux) and the displacement's size together, and the
#: rounding of the stresses amplified by the differentiation matrix, ROUNDING eps max|D|.
NEWTON_RTOL, ROUNDING = 1e-8, 10.0
#: The residual of a trial state the laws refuse (stretches not positive, pores closed).
REFUSED = 1e6
#: solve_bvp's tolerance on its relative residuals (the unknowns over the drive: their
#: rounding, through the stresses of stretches 1 + O(drive), is some 1e-10).
BVP_TOL = 1e-8
#: The relative step of the stresses' central differences (bvp).
DIFF_STEP = 1e-6


class _Scaled:
    """The model's laws in the scaled variables: lengths over B, stresses over M, k over k0."""

    def __init__(self, model, problem: CavityInjection):
        geometry = problem.geometry
        self.model, self.material, self.geometry = model, model.material, geometry
        self.a = geometry.metric
        self.A, self.B = geometry.inner / geometry.outer, 1.0

    def stresses(self, lam_r, lam_t):
        """(sigma'_r, sigma'_theta) / M at the stretches; NaN where a stretch is not
        positive (a trial of the iterations that turns the material inside out)."""
        lam = self.geometry.stretches(lam_r, lam_t)
        if not np.all(lam > 0):
            nan = np.full(lam.shape[1:], np.nan)
            return nan, nan
        s = principal_stresses(self.model.elasticity, lam, self.material) / self.material.M
        return s[0], s[1]

    def permeability(self, J):
        """k / k0 at the volume ratio J (Eq. 27's porosity); NaN where the porosity leaves
        (0, 1) (pores closed: a trial of the iterations, never a steady state)."""
        mat = self.material
        phi = 1.0 - (1.0 - mat.phi0) / J
        inside = (phi > 0.0) & (phi < 1.0)
        with np.errstate(all="ignore"):
            k = np.where(inside, self.model.permeability.k(np.where(inside, phi, mat.phi0),
                                                           mat), np.nan)  # fmt: skip
        return k / mat.k0, phi

    def fields(self, R, r, lam_r, c, p, method: str, problem) -> RadialSteadyState:
        lam_t = r / R
        J = lam_r * lam_t**self.a
        k, phi = self.permeability(J)
        bad = ~((phi > 0.0) & (phi < 1.0))
        if np.any(bad):  # (a root of the discrete equations that no material has)
            i = int(np.flatnonzero(bad)[0])
            where = R[i] * self.geometry.outer
            raise _failure(problem, f"the porosity {phi[i]:.3g} at R = {where:.4g} m leaves "
                           "(0, 1) on the way")  # fmt: skip
        s_r, s_t = self.stresses(lam_r, lam_t)
        M, B = self.material.M, self.geometry.outer
        mat = self.material
        flux = c * mat.k0 * M * B ** (self.a - 1) / mat.mu / (self.A * B) ** self.a
        return RadialSteadyState(
            R=R * B, r=r * B, lambda_r=lam_r, lambda_theta=lam_t, J=J, phi=phi,
            sigma_r=s_r * M, sigma_theta=s_t * M, p=p * M, pressure_drop=float(p[0] * M),
            flux=float(flux), geometry=self.geometry, outer=problem.outer, method=method,
        )  # fmt: skip

    def given(self, problem):
        """(the scaled pressure drop or None, the scaled C or None)."""
        mat, B = self.material, self.geometry.outer
        if problem.imposed == "pressure_drop":
            return problem.pressure_drop / mat.M, None
        C = problem.flux * (self.A * B) ** self.a  # r^a w [m^a m/s]
        return None, C * mat.mu / (mat.k0 * mat.M * B ** (self.a - 1))

    def linear_c(self, dp: float) -> float:
        """The scaled C of the reference state under the scaled pressure drop dp."""
        R = np.linspace(self.A, self.B, 2001)
        return dp / np.trapezoid(R ** (-self.a), R)


def radial_steady_state(model, problem: CavityInjection, points, method: str):
    """The steady state of :func:`poromech.steady_state` for a :class:`CavityInjection`."""
    if method == "auto":
        method = "collocation"
    if method not in RADIAL_METHODS:
        raise ValueError(
            f"unknown method {method!r} for a radial steady state; choose one of "
            f"{', '.join(map(repr, ('auto', *RADIAL_METHODS)))}"
        )
    if not model.exact:
        raise ValueError(
            f"model {model.name!r} has linear kinematics: the radial steady states take a "
            "model with exact kinematics (the linear theory is its small-load limit)"
        )
    scaled = _Scaled(model, problem)
    s = _fractions(points)
    R = scaled.A + s * (scaled.B - scaled.A)
    solve = _collocation if method == "collocation" else _bvp
    return solve(scaled, problem, R)


def _fractions(points) -> np.ndarray:
    if isinstance(points, int | np.integer) and not isinstance(points, bool):
        if points < 2:
            raise ValueError(f"points must be >= 2, got {points}")
        return np.linspace(0.0, 1.0, int(points))
    s = np.asarray(points, dtype=float)
    if s.ndim != 1 or s.size < 1 or not np.all((s >= 0) & (s <= 1)):
        raise ValueError("points must be a number >= 2 or a 1-D array of fractions in [0, 1]")
    return s


def _failure(problem, why: str) -> ValueError:
    drive = problem.pressure_drop if problem.imposed == "pressure_drop" else problem.flux
    return ValueError(
        f"no steady state found for the {problem.geometry.name} under {problem.imposed} = "
        f"{drive:g}: {why} (a load past what the law carries, or pores that close, has none)"
    )


# --- collocation ---------------------------------------------------------------------------


class _Spectral:
    """The N + 1 Chebyshev points of [A, B] (A first) with their operators, from the
    polynomials' values and derivatives (numpy's Chebyshev series): d/dR, the
    Clenshaw-Curtis weights, the integrals from each point to B, and the interpolation."""

    def __init__(self, n: int, A: float, B: float):
        cheb = np.polynomial.chebyshev
        self.x = np.cos(np.pi * np.arange(n + 1) / n)  # 1 at R = A, -1 at R = B
        self.A, self.half = A, 0.5 * (B - A)
        self.R = A + self.half * (1.0 - self.x)
        self.inverse = np.linalg.inv(cheb.chebvander(self.x, n))  # values -> coefficients
        eye = np.eye(n + 1)
        slopes = np.stack([cheb.chebval(self.x, cheb.chebder(e)) for e in eye], axis=1)
        self.D = -slopes @ self.inverse / self.half  # (dR = -half dx)
        areas = np.array([cheb.chebval(1.0, cheb.chebint(e, lbnd=-1.0)) for e in eye])
        self.weights = self.half * areas @ self.inverse
        below = np.stack([cheb.chebval(self.x, cheb.chebint(e, lbnd=-1.0)) for e in eye], axis=1)
        self.to_outer = self.half * below @ self.inverse  # int_R^B f dR = half int_-1^x f dx

    def interpolate(self, values, R):
        x = 1.0 - (np.asarray(R, dtype=float) - self.A) / self.half
        return np.polynomial.chebyshev.chebval(x, self.inverse @ values)


def _collocation(scaled: _Scaled, problem, R_out) -> RadialSteadyState:
    grid = _Spectral(NODES, scaled.A, scaled.B)
    R, D, w, a = grid.R, grid.D, grid.weights, scaled.a
    dp_given, c_given = scaled.given(problem)
    fixed = problem.outer == "fixed"

    def fields(x, load):
        u = x[: R.size]  # the displacement r - R: small loads keep their digits
        c = x[-1] if dp_given is not None else c_given * load
        lam_r, lam_t = 1.0 + D @ u, 1.0 + u / R
        r = R + u
        s_r, s_t = scaled.stresses(lam_r, lam_t)
        k, _ = scaled.permeability(lam_r * lam_t**a)
        return u, r, lam_r, s_r, s_t, c * lam_r / (k * r**a), c

    def residual(x, load):
        with np.errstate(all="ignore"):
            u, r, lam_r, s_r, s_t, G, _ = fields(x, load)
            out = D @ s_r + a * lam_r * (s_r - s_t) / r + G
        out[0] = s_r[0]
        out[-1] = u[-1] if fixed else s_r[-1]
        if dp_given is not None:
            out = np.append(out, w @ G - dp_given * load)
        return np.where(np.isfinite(out), out, REFUSED)

    drive = abs(dp_given if dp_given is not None else c_given)
    floor = ROUNDING * np.finfo(float).eps * np.max(np.abs(D))

    def newton(x0, load):
        sol = root(residual, x0, args=(load,), method="hybr", options={"xtol": 1e-12})
        rest = np.max(np.abs(residual(sol.x, load)))
        size = drive * load + np.max(np.abs(sol.x[: R.size]))
        good = np.all(np.isfinite(sol.x)) and rest <= NEWTON_RTOL * size + floor
        return sol.x, good

    c0 = scaled.linear_c(dp_given) if dp_given is not None else 0.0
    x = np.append(np.zeros(R.size), c0) if dp_given is not None else np.zeros(R.size)
    done, step = 0.0, 1.0
    while done < 1.0:
        load = min(1.0, done + step)
        guess = x * (load / done) if done > 0 else x.copy()  # (the linear response's scaling)
        trial, good = newton(guess, load)
        if good:
            x, done = trial, load
            step = min(2 * step, 1.0 - done) if done < 1.0 else step
        else:
            step /= 4.0
            if step < 1e-3:
                raise _failure(problem, f"Newton's method failed at {load:.4g} of the load")
    with np.errstate(all="ignore"):
        u, r, lam_r, _, _, G, c = fields(x, 1.0)
    p = grid.to_outer @ G
    r_out = R_out + grid.interpolate(u, R_out)
    lam_out = 1.0 + grid.interpolate(lam_r - 1.0, R_out)
    p_out = grid.interpolate(p, R_out)
    return scaled.fields(R_out, r_out, lam_out, c, p_out, "collocation", problem)


# --- scipy's solve_bvp ---------------------------------------------------------------------


def _bvp(scaled: _Scaled, problem, R_out) -> RadialSteadyState:
    a = scaled.a
    dp_given, c_given = scaled.given(problem)
    fixed = problem.outer == "fixed"
    # the unknowns (u, lambda_r - 1, p) over the drive: solve_bvp's tolerance is relative to
    # them, and small loads keep their digits
    scale = max(abs(dp_given if dp_given is not None else c_given), 1e-300)

    def partials(lam_r, lam_t):
        h_r, h_t = DIFF_STEP * lam_r, DIFF_STEP * lam_t
        up = scaled.stresses(lam_r + h_r, lam_t)[0]
        down = scaled.stresses(lam_r - h_r, lam_t)[0]
        d_r = (up - down) / (2 * h_r)
        up = scaled.stresses(lam_r, lam_t + h_t)[0]
        down = scaled.stresses(lam_r, lam_t - h_t)[0]
        return d_r, (up - down) / (2 * h_t)

    def rhs(R, y, params=()):
        u, e = scale * y[0], scale * y[1]
        c = params[0] * scale if dp_given is not None else c_given
        lam_r, lam_t, r = 1.0 + e, 1.0 + u / R, R + u
        with np.errstate(all="ignore"):
            s_r, s_t = scaled.stresses(lam_r, lam_t)
            k, _ = scaled.permeability(lam_r * lam_t**a)
            G = c * lam_r / (k * r**a)
            d_r, d_t = partials(lam_r, lam_t)
            slope = (-a * lam_r * (s_r - s_t) / r - G - d_t * (lam_r - lam_t) / R) / d_r
        return np.vstack([e, slope, -G]) / scale

    def bc(ya, yb, params=()):
        s_a = scaled.stresses(1.0 + scale * ya[1], 1.0 + scale * ya[0] / scaled.A)[0]
        s_b = scaled.stresses(1.0 + scale * yb[1], 1.0 + scale * yb[0] / scaled.B)[0]
        out = [s_a / scale, yb[2], yb[0] if fixed else s_b / scale]
        if dp_given is not None:
            out.append(ya[2] - dp_given / scale)
        return np.array(out, dtype=float)

    mesh = np.linspace(scaled.A, scaled.B, 41)
    c0 = scaled.linear_c(dp_given) if dp_given is not None else c_given
    dp0 = dp_given if dp_given is not None else c_given * np.trapezoid(mesh ** (-a), mesh)
    p0 = dp0 * (1.0 - (mesh - scaled.A) / (scaled.B - scaled.A))
    y0 = np.vstack([np.zeros_like(mesh), np.zeros_like(mesh), p0 / scale])
    params = [c0 / scale] if dp_given is not None else None
    with np.errstate(all="ignore"):
        sol = solve_bvp(rhs, bc, mesh, y0, p=params, tol=BVP_TOL, max_nodes=20000)
    if not sol.success:
        raise _failure(problem, f"scipy's solve_bvp: {sol.message}")
    u, e, p = scale * sol.sol(R_out)
    c = float(sol.p[0]) * scale if dp_given is not None else c_given
    return scaled.fields(R_out, R_out + u, 1.0 + e, c, p, "bvp", problem)


def _stresses(model, lam_r: float, lam_t: float, lam_z: float) -> np.ndarray:
    """The law's principal stresses at one uniform stretch (lam_r, lam_t, lam_z)."""
    lam = np.array([[lam_r], [lam_t], [lam_z]])
    return principal_stresses(model.elasticity, lam, model.material)[:, 0]


def _walk(model, target: float, carried, name: str, kind: str) -> float:
    """The stretch x at which ``carried(x)`` (a stress, NaN where the pores close or the law
    refuses) is ``target``: walked from x = 1 toward the target's side by 2 % steps while
    the stress moves toward it, then brentq. A ValueError naming ``name`` and its range
    where the stable branch turns, or the pores close, first."""
    factor = 0.98 if target < 0 else 1.02
    x, value, peak = 1.0, 0.0, 0.0
    for _ in range(2000):
        nxt = x * factor
        with np.errstate(all="ignore"):
            new = carried(nxt)
        if not np.isfinite(new) or (new - value) * target <= 0.0:
            side = "compression" if target < 0 else "tension"
            raise ValueError(
                f"{name} = {target:g} Pa lies past what model {model.name!r} carries in "
                f"{kind} {side}: the body has no rest under it (its stress reaches "
                f"{peak:.6g} Pa on its stable branch"
                f"{' before the pores close' if target < 0 else ''}; valid range: "
                f"{name + ' > ' if target < 0 else name + ' < '}{peak:.6g} Pa)"
            )
        if (new - target) * target >= 0.0:
            return brentq(lambda a: carried(a) - target, x, nxt, xtol=1e-15, rtol=1e-15)
        x, value, peak = nxt, new, new
    raise ValueError(f"{name} = {target:g} Pa: no rest found")


def _guarded(model, stress, volume):
    """``stress(x)`` where the volume ratio ``volume(x)`` leaves the pores open, else NaN
    (also where the law refuses)."""
    closed = 1.0 - model.material.phi0

    def carried(x: float) -> float:
        try:
            return float(stress(x)) if volume(x) > closed else np.nan
        except ValueError:
            return np.nan

    return carried


def isotropic_rest(model, stress: float, name: str = "load") -> float:
    """The stretch of the uniform isotropic rest whose effective principal stresses are
    ``stress`` [Pa] (a loaded sphere's, a swelling sphere's or free cylinder's), on the
    stable branch from 1; a ValueError naming ``name`` past it."""
    carried = _guarded(model, lambda s: _stresses(model, s, s, s)[0], lambda s: s**3)
    return _walk(model, stress, carried, name, "isotropic")


def plane_rest(model, stress: float, name: str = "bath_pressure") -> float:
    """The stretch of the uniform rest in plane strain (lambda_z = 1) whose radial and hoop
    effective stresses are ``stress`` [Pa] (a swelling cylinder held at its length)."""
    carried = _guarded(model, lambda s: _stresses(model, s, s, 1.0)[0], lambda s: s**2)
    return _walk(model, stress, carried, name, "plane-strain")


def disc_rest(model, *, axial: float | None = None, load: float | None = None):
    r"""The rest of a disc between frictionless platens (:class:`~poromech.UnconfinedCompression`
    settled): the uniform stretches :math:`(\lambda, \lambda, \lambda_z)` with the side
    free, :math:`\sigma'_r = \sigma'_\theta = 0`, at the axial stretch ``axial``, or
    (creep) with the platens' force over the reference section,
    :math:`\sigma'_z\lambda^2 =` ``load`` [Pa]. Returns (lambda_z, lambda).

    Raises
    ------
    ValueError
        Naming the load where the law carries no such uniaxial stress (past its tensile
        peak, or the pores closed first).
    """

    def lateral(lam_z: float) -> float:  # (the side free: the lateral stretch)
        return brentq(lambda s: _stresses(model, s, s, lam_z)[0], 0.2, 5.0, xtol=1e-15, rtol=1e-15)

    def nominal(lam_z: float) -> float:
        s = lateral(lam_z)
        return _stresses(model, s, s, lam_z)[2] * s * s

    if (axial is None) == (load is None):
        raise ValueError("give exactly one of axial and load")
    if load is not None:
        carried = _guarded(model, nominal, lambda a: a * lateral(a) ** 2)
        axial = _walk(model, load, carried, "load", "uniaxial")
    try:
        side = lateral(axial)
    except ValueError:
        side = np.nan
    closed = 1.0 - model.material.phi0
    if not axial * side * side > closed:  # (NaN too: no free side at all)
        raise ValueError(
            f"axial stretch {axial:g}: the disc has no drained rest (its volume ratio there, "
            f"{axial * side * side:.4g}, is at or below 1 - phi0 = {closed:g}: the pores close)"
        )
    return float(axial), float(side)

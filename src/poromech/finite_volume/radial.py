r"""Radial bodies in time by Lagrangian finite volumes: the second method beside the
Chebyshev collocation of :mod:`poromech.engine.radial`, sharing only the laws with it.

The reference radius [A, B] is cut into ``cells`` equal cells; the unknowns are the
current radii :math:`r_j` of the faces that move (a centre stays at 0, a held surface at
B). Each cell's volume ratio is exact,
:math:`J_i = \lambda_z (r_i^{a+1} - r_{i-1}^{a+1})/(R_i^{a+1} - R_{i-1}^{a+1})`, so the
solid's volume is kept to rounding; its hoop stretch is
:math:`\lambda_\theta = (r_{i-1} + r_i)/(R_{i-1} + R_i)` and its radial one
:math:`J_i/(\lambda_\theta^a\lambda_z)` (:math:`\lambda_\theta\lambda_z` for a cylinder,
:math:`\lambda_\theta^2` for a sphere), at which the law gives the principal stresses. At
each face, equilibrium (Eq. 10 in the radius) gives the pressure's gradient,

.. math:: \frac{\partial p}{\partial R} = \frac{\partial\sigma'_r}{\partial R}
          + a\lambda_r\frac{\sigma'_r - \sigma'_\theta}{r},

by differences of the cells' stresses (at an edge that carries a stress, of the edge's
value and the two cells beside it, to second order), Darcy's law the flux relative to the
solid, :math:`w = -(k/\mu)(\partial p/\partial R)/\lambda_r`, and the fluid's balance of
the volume inside the face the face's motion,

.. math:: \lambda_z r_j^a\,\dot r_j = C - \lambda_z r_j^a\,w_j
          - \frac{\dot\lambda_z}{\lambda_z}\frac{\lambda_z r_j^{a+1}}{a+1}

(C the volume injected per unit time through the inner edge, per radian or steradian).
A disc's :math:`\lambda_z` is imposed, or under a load the root of the force balance
:math:`F = \sum_i (\sigma'_z - (\sigma'_r + \sigma'_\theta)/2)_i\,\pi(r_i^2 - r_{i-1}^2)`
at every evaluation; its rate then follows from the balance's derivative along the
motion. The time integration is scipy's ``solve_ivp`` (Radau) with the Jacobian's banded
sparsity. Second order in the cells (measured in tests/finite_volume/test_radial_volumes.py).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.sparse import diags

from poromech.finite_volume.edges import bracket, secant
from poromech.laws.principal import principal_stresses
from poromech.problems.cavity import UnconfinedCompression
from poromech.problems.radial import radial_conditions
from poromech.results.radial import RadialSolution
from poromech.solving.stepping import SolverError

__all__ = ["CELLS", "run_radial_fv"]

#: The cells by default.
CELLS = 200
#: The axial stretches a load's balance seeks its root in.
LAMBDA_Z_RANGE = (1e-3, 1e3)
#: The relative step of the difference that gives a loaded disc's d lambda_z/dt.
RATE_STEP = 1e-7


class _Cells:
    """The finite volumes of one radial body: its faces, its cells, their rates."""

    def __init__(self, model, problem, cells: int):
        self.model, self.material = model, model.material
        geometry, load, C, axial, force, self.bath = radial_conditions(model, problem)
        self.geometry, self.load, self.C = geometry, load, C
        self.axial, self.force = axial, force  # (t -> lambda_z, or t -> the force [N])
        self.axial_rate = _axial_rate(problem)
        self.a, A, B = geometry.metric, geometry.inner, geometry.outer
        self.Rf = np.linspace(A, B, cells + 1)  # the faces
        self.Rc = 0.5 * (self.Rf[1:] + self.Rf[:-1])  # the cells' centres
        self.V0 = np.diff(self.Rf ** (self.a + 1))
        # the faces that move: not a centre, not a held surface
        self.moving = np.ones(cells + 1, dtype=bool)
        self.moving[0] = A > 0.0
        self.moving[-1] = load is not None
        self.lam_z = 1.0 if axial is None else axial(0.0)
        # (the force's rise with lambda_z, undrained: some 3 G pi B^2; the secant's start)
        self.slope = 1.5 * (self.material.M - self.material.Lambda) * np.pi * B**2

    def faces(self, y) -> np.ndarray:
        r = self.Rf.copy()
        r[self.moving] = y
        return r

    def cells(self, r, lam_z):
        """(lambda_r, lambda_theta, J, the three principal stresses) of every cell."""
        a = self.a
        J = lam_z * np.diff(r ** (a + 1)) / self.V0
        lam_t = (r[1:] + r[:-1]) / (self.Rf[1:] + self.Rf[:-1])
        third = lam_t if a == 2 else np.full_like(lam_t, lam_z)
        lam_r = J / (lam_t * third)
        if not np.all(J > 1.0 - self.material.phi0):  # (closed pores: a trial, no material)
            raise ValueError("the pores close in a cell")
        s = principal_stresses(self.model.elasticity, np.stack([lam_r, lam_t, third]),
                               self.material)  # fmt: skip
        return lam_r, lam_t, J, s

    def axial_force(self, r, lam_z) -> float:
        _, _, _, s = self.cells(r, lam_z)
        return float(np.sum((s[2] - 0.5 * (s[0] + s[1])) * np.pi * np.diff(r**2)))

    def state(self, t: float, y) -> tuple[np.ndarray, float]:
        """(the faces' radii, lambda_z) at t: lambda_z imposed (or 1), or under a load the
        root of the force balance, the unknowns then rho = r sqrt(lambda_z)."""
        if self.axial is not None:
            return self.faces(y), self.axial(t)
        if self.force is None:
            return self.faces(y), 1.0
        lam = self._balance(self.force(t), self.faces(y))
        return self.faces(y) / np.sqrt(lam), lam

    def _balance(self, target: float, rho) -> float:
        """lambda_z with the faces at rho / sqrt(lambda_z) carrying ``target`` [N]."""

        def miss(lam):
            try:
                return self.axial_force(rho / np.sqrt(lam), lam) - target
            except ValueError:
                return np.nan

        # the secant method from the last root and slope (finite_volume.edges), else brentq
        # on a bracket walked from it (the force rises with lambda_z)
        lam, slope = secant(miss, self.lam_z, *LAMBDA_Z_RANGE, self.slope)
        if lam is None:
            found = bracket(lambda x: -miss(x), self.lam_z, *LAMBDA_Z_RANGE)
            if found is None:
                raise ValueError(f"the axial force {target:g} N has no axial stretch")
            lam = brentq(miss, *found, xtol=1e-15, rtol=4 * np.finfo(float).eps)
        else:
            self.slope = slope
        self.lam_z = lam
        return lam

    def darcy(self, r, lam_z):
        """(the Darcy flux w at every face, relative to the solid; the cells' state)."""
        a = self.a
        lam_r, lam_t, J, s = self.cells(r, lam_z)
        phi = 1.0 - (1.0 - self.material.phi0) / J
        k = self.model.permeability.k(phi, self.material)
        shear_c = a * lam_r * (s[0] - s[1]) / (0.5 * (r[1:] + r[:-1]))
        n = self.Rc.size
        grad = np.zeros(n + 1)  # dp/dR at the faces
        lam_f, k_f = np.ones(n + 1), np.zeros(n + 1)
        inner = slice(1, n)
        grad[inner] = np.diff(s[0]) / np.diff(self.Rc) + 0.5 * (shear_c[1:] + shear_c[:-1])
        lam_f[inner] = 0.5 * (lam_r[1:] + lam_r[:-1])
        k_f[inner] = 0.5 * (k[1:] + k[:-1])
        for face, c1, c2, edge in ((n, n - 1, n - 2, self.load), (0, 0, 1, 0.0)):
            if not self.moving[face] and not (face == n and self.load is None):
                continue  # (a centre: no flux)
            R_e, x1, x2 = self.Rf[face], self.Rc[c1], self.Rc[c2]
            extra = _extrapolate(R_e, x1, x2)
            lam_f[face] = extra @ lam_r[[c1, c2]]
            k_f[face] = extra @ k[[c1, c2]]
            shear_e = extra @ shear_c[[c1, c2]]
            if edge is None:  # (a held surface does not move: all the mixture's flux is the
                # fluid's there, w = C/(lambda_z r^a), and the pressure's gradient Darcy's)
                w_edge = self.C / (lam_z * r[face] ** a)
                grad[face] = -w_edge * self.material.mu * lam_f[face] / k_f[face]
            else:
                grad[face] = _quadratic_slope(R_e, x1, x2) @ [edge, s[0][c1], s[0][c2]] + shear_e
        w = -k_f / self.material.mu * grad / lam_f
        return w, (lam_r, lam_t, J, s, phi, grad)

    def rates(self, t, y):
        """The moving faces' rates (under a load, of rho = r sqrt(lambda_z), in which
        lambda_z's rate drops out: a cylinder's rho' = sqrt(lambda_z) (r' + eps r/2)); NaN
        where a trial state is one the law refuses (the integrator's Newton iteration
        then takes a shorter step)."""
        try:
            r, lam_z = self.state(t, y)
            w, _ = self.darcy(r, lam_z)
        except ValueError:
            return np.full(y.size, np.nan)
        rate = -w
        rate[self.moving] += self.C / (lam_z * r[self.moving] ** self.a)
        if self.axial is not None:
            rate -= self.axial_rate(t) * r / (self.a + 1)
        elif self.force is not None:
            rate *= np.sqrt(lam_z)
        return rate[self.moving]

    def fields(self, t, y) -> dict:
        r, lam_z = self.state(t, y)
        w, (lam_r, lam_t, J, s, phi, grad) = self.darcy(r, lam_z)
        n = self.Rc.size
        # p at the cells' centres from the faces' gradients, p(B) = 0 at the surface (a
        # held one too: it is drained)
        p = np.empty(n)
        p[-1] = -grad[n] * (self.Rf[-1] - self.Rc[-1])
        p[:-1] = p[-1] - np.cumsum((grad[1:n] * np.diff(self.Rc))[::-1])[::-1]
        # the edges' values: r exact, the rest extrapolated from the two cells beside
        R = np.concatenate([[self.Rf[0]], self.Rc, [self.Rf[-1]]])
        rc = np.concatenate([[r[0]], 0.5 * (r[1:] + r[:-1]), [r[-1]]])

        def padded(values, first=None, last=None):
            lo = _extrapolate(self.Rf[0], self.Rc[0], self.Rc[1]) @ values[:2]
            hi = _extrapolate(self.Rf[-1], self.Rc[-1], self.Rc[-2]) @ values[[-1, -2]]
            return np.concatenate([[lo if first is None else first], values,
                                   [hi if last is None else last]])  # fmt: skip

        sigma_r = padded(s[0], 0.0 if self.moving[0] else None, self.load)
        # a cylinder's axial force from the cells' own pressure, int (sigma'_z - p) dA with
        # p the pore pressure itself (a bath's added); none for a sphere
        force = np.nan
        if self.a == 1:
            force = float(np.sum((s[2] - p - self.bath) * np.pi * np.diff(r**2)))
        return dict(u=rc - R, r=rc, lambda_r=padded(lam_r), lambda_theta=padded(lam_t),
                    J=padded(J), phi=padded(phi), sigma_r=sigma_r, sigma_theta=padded(s[1]),
                    sigma_z=padded(s[2]), p=padded(p, last=0.0), outflow=float(w[-1]),
                    force=force, lambda_z=lam_z)  # fmt: skip


def _axial_rate(problem):
    """t -> d ln lambda_z/dt of an imposed displacement (its history's rate, or by a
    difference inside the piece; a step's 0), or None."""
    if not isinstance(problem, UnconfinedCompression) or problem.controlled != "displacement":
        return None
    if problem.step:
        return lambda t: 0.0
    history, h = problem.imposed, problem.thickness
    if hasattr(history, "rate"):
        return lambda t: -float(history.rate(t)) / (h * problem.axial(t))
    step = RATE_STEP

    def rate(t):
        return (np.log(problem.axial(t + step)) - np.log(problem.axial(t))) / step

    return rate


def _extrapolate(x, x1, x2) -> np.ndarray:
    """The weights of the line through (x1, x2) at x."""
    return np.array([(x - x2) / (x1 - x2), (x - x1) / (x2 - x1)])


def _quadratic_slope(x0, x1, x2) -> np.ndarray:
    """The weights of the derivative at x0 of the parabola through x0, x1, x2."""
    return np.array([
        1.0 / (x0 - x1) + 1.0 / (x0 - x2),
        (x0 - x2) / ((x1 - x0) * (x1 - x2)),
        (x0 - x1) / ((x2 - x0) * (x2 - x1)),
    ])  # fmt: skip


def run_radial_fv(model, problem, t_end, t_eval, *, cells, rtol, atol) -> RadialSolution:
    """A radial problem by the finite volumes, from rest (a disc's step: undrained), to
    t_end, recorded at t_eval (a SolverError with what was reached where it fails)."""
    body = _Cells(model, problem, CELLS if cells is None else cells)
    y = body.Rf[body.moving]
    if body.axial is not None:  # (a disc's step: undrained at once, the cells' volumes kept)
        y = y / np.sqrt(body.axial(0.0))
    n = y.size
    sparsity = diags([np.ones(n - abs(k)) for k in range(-2, 3)], range(-2, 3))
    if body.force is not None or body.axial is not None:
        sparsity = None  # (lambda_z couples every face)
    scale = atol * (body.Rf[-1] - body.Rf[0])
    corners = [t for t in getattr(problem, "breakpoints", ()) if 0.0 < t < t_end]
    edges = [0.0, *corners, t_end]
    every = t_eval is None  # (then every step is an output, as on the collocation)
    times = np.asarray([] if every else t_eval, dtype=float)
    rows: list[dict] = []
    if times.size and times[0] == 0.0:
        rows.append({"t": 0.0, **body.fields(0.0, y)})
    for t0, t1 in zip(edges[:-1], edges[1:], strict=True):
        wanted = times[(times > t0) & (times <= t1)]
        grid = None if every else np.unique(np.concatenate([wanted, [t1]]))
        try:
            with np.errstate(all="ignore"):
                sol = solve_ivp(body.rates, (t0, t1), y, method="Radau", rtol=rtol, atol=scale,
                                t_eval=grid, jac_sparsity=sparsity)  # fmt: skip
        except ValueError as exc:
            raise SolverError(str(exc), t=t0, kind="model",
                              partial=_solution(body, rows, str(exc), False)) from None  # fmt: skip
        rows += [{"t": float(t), **body.fields(float(t), sol.y[:, k])}
                 for k, t in enumerate(sol.t) if (t > t0 if every else t in wanted)]  # fmt: skip
        if sol.status != 0:
            raise SolverError(f"the integration failed: {sol.message}", t=float(sol.t[-1]),
                              kind="integration",
                              partial=_solution(body, rows, sol.message, False))  # fmt: skip
        y = sol.y[:, -1]
    return _solution(body, rows, "the integration reached t_end", True)


def _solution(body, rows, message: str, success: bool) -> RadialSolution:
    class _Points:  # (RadialSolution.of reads the points' reference radii and the body)
        R = np.concatenate([[body.Rf[0]], body.Rc, [body.Rf[-1]]])
        geometry = body.geometry

    return RadialSolution.of(_Points, rows, message, success, "finite-volume")

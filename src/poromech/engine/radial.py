r"""Radial bodies in time on Chebyshev collocation in the reference radius, integrated by
scipy's Radau: a solid sphere's consolidation (:class:`~poromech.SphereConsolidation`,
Cryer's problem) and the injection from a cavity at an imposed flux
(:class:`~poromech.CavityInjection`), from rest.

The unknown is :math:`q = r\sqrt{\lambda_z} - R` at the interior Chebyshev points of
[A, B] (:mod:`~poromech.engine.chebyshev`; :math:`\lambda_z = 1` but for a disc, so that
q is the displacement u = r - R); with the mixture's volume conserved, the solid moves at
the rate

.. math:: \frac{1}{\sqrt{\lambda_z}}\frac{\partial q}{\partial t}\Big|_R =
          \frac{\partial r}{\partial t}\Big|_R + \frac{\dot\lambda_z}{\lambda_z}\frac{r}{2}
          = \frac{C}{r^a}
          + \frac{k(\phi_f)}{\mu\,\lambda_r}\left[\frac{\partial\sigma'_r}{\partial R}
          + a\lambda_r\frac{\sigma'_r - \sigma'_\theta}{r}\right]

(C = r^a w the fluid injected through the inner edge, 0 through a centre; Eqs. 27, 29 and
equilibrium, Eq. 10, in the radius). A disc's axial stretch drops out of the rate: it is
imposed (its platens' displacement), or, under an imposed load, the root of the force
balance (:class:`~poromech.UnconfinedCompression`) at every evaluation, so that a creep is
an ordinary differential system in q as a relaxation is; a step of either is q = 0 at
t = 0+ (undrained: the disc deforms at constant volume). At a centre u = 0 and
:math:`\lambda_\theta = \lambda_r`; at an edge that carries a stress (a cavity's wall,
:math:`\sigma'_r = 0`; a loaded surface, :math:`\sigma'_r =` load) the edge's value is the
root of that condition in the edge's stretch (:math:`\lambda_r = 1 + (Du)_i`), solved at
every evaluation, so that the interior points carry an ordinary differential system. A
step load is taken at t = 0+: the surface's point jumps at once (by some
:math:`|\text{load}|/(\mathcal{M} D_{BB})`, shrinking like 1/N^2) and the interior follows on
the integrator's first, very short steps.

This is the radial problems' first method: it runs on scipy's ``Radau`` (step by step) with
its own finite-difference Jacobian, not on the engine's compiled Radau or a similarity
start; its accuracy is the tolerances' and the points' (``nodes``). The second,
:mod:`poromech.finite_volume.radial` (``method="finite-volume"``), shares only the laws
with it and checks it (tests/finite_volume/test_radial_volumes.py).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import Radau
from scipy.optimize import brentq

from poromech.engine.chebyshev import Chebyshev, to_wall
from poromech.laws.principal import principal_stresses
from poromech.problems.cavity import CavityInjection, SphereConsolidation, UnconfinedCompression
from poromech.problems.radial import radial_conditions
from poromech.problems.swelling import FreeSwelling
from poromech.results.radial import RadialSolution
from poromech.solving.stepping import SolverError

__all__ = ["NODES", "run_radial", "slowest_rate"]

#: The Chebyshev intervals of [0, B] by default (Cryer's centre pressure to some 1e-6 of
#: the load; 24 give 2e-5, 16 give 3e-4).
NODES = 32
#: The most evaluations of the rates before the run is stopped (a tolerance below the
#: stresses' rounding makes the steps shrink without end).
MAX_EVALUATIONS = 200_000
#: The samples of an imposed history over the run that measure its size (the tolerances').
SIZE_SAMPLES = 257
#: The relative step of the Jacobian's differences.
JACOBIAN_STEP = 1.5e-8
#: The slowest rate's Jacobian: its steps JACOBIAN_STEP of this fraction of the body.
EIGEN_STEP_SCALE = 0.1
#: The Newton iterations of the surface's condition, and their tolerance: of the load, and
#: in rounding of the stresses (eps M).
SURFACE_ITERATIONS, SURFACE_RTOL, SURFACE_ROUNDING = 30, 1e-12, 16.0


class _Radial:
    """The collocated problem on [A, B]: the stresses, the edges' displacements, the rates.

    The inner edge is the centre (A = 0: u = 0, lambda_theta = lambda_r there) or a
    cavity's wall (sigma'_r = 0: it carries the fluid's pressure only); the outer edge
    carries ``load`` as sigma'_r (p = 0 there) or is held (u = 0). The fluid enters
    through the inner edge at the rate r^a w = C (0 through a centre)."""

    def __init__(self, model, geometry, nodes: int, load: float | None, C: float = 0.0,
                 axial=None, axial_force=None, stress: float = 0.0,
                 bath: float = 0.0):  # fmt: skip
        self.model, self.material, self.geometry = model, model.material, geometry
        # (a cylinder's lambda_z: t -> lambda_z imposed (a disc's platens), or t -> the
        # axial force [N] it carries, lambda_z then the balance's root; else 1)
        self.axial, self.axial_force = axial, axial_force
        self.lam_z = 1.0
        self.a, self.A, self.B = geometry.metric, geometry.inner, geometry.outer
        self.cheb = Chebyshev(nodes, self.B - self.A)
        # (the force's rise with lambda_z at q held, undrained: some 3 G pi B^2; the secant's
        # start, then its last slope)
        self.force_slope = 1.5 * (self.material.M - self.material.Lambda) * np.pi * self.B**2
        self.R = self.A + np.asarray(self.cheb.X)
        self.D = np.asarray(self.cheb.D1)
        self.to_outer = np.asarray(to_wall(nodes, self.B - self.A))  # int from R to B
        self.weights = np.asarray(self.cheb.weights)  # int over [A, B]
        self.load, self.C = load, C  # (load None: the outer edge held)
        self.bath = bath  # (the pore pressure at the surface over the total stress there)
        self.lam = {0: 1.0, -1: 1.0}  # (each edge's last root, its stretch: Newton's start)
        self._last = None  # (a load's balance: its last trial, (lambda_z, its flow))
        self.edge_slope: dict[int, float] = {}  # (each edge's last d sigma'_r / d lambda_r)
        # (the law's own principal stresses, called without the generic checks on the hot
        # path of the edges)
        self._principal = getattr(model.elasticity, "principal_stresses", None)
        # (the edges' tolerance: of the stresses' size, ``stress`` or the load's, and of
        # their rounding)
        scale = max(abs(load or 0.0), stress)
        self.edge_tol = (
            SURFACE_RTOL * scale + SURFACE_ROUNDING * np.finfo(float).eps * self.material.M
        )

    def stresses(self, u):
        """(lambda_r, lambda_theta, sigma'_r, sigma'_theta, sigma'_z) at every point."""
        lam_r = 1.0 + self.D @ u
        lam_t = np.empty_like(lam_r)
        if self.A > 0.0:
            lam_t[:] = 1.0 + u / self.R
        else:
            lam_t[1:] = 1.0 + u[1:] / self.R[1:]
            lam_t[0] = lam_r[0]  # (the centre: u/R -> du/dR)
        lam = self.geometry.stretches(lam_r, lam_t, self.lam_z)
        if not np.all(lam > 0):
            raise ValueError("a principal stretch is not positive")
        s = principal_stresses(self.model.elasticity, lam, self.material)
        return lam_r, lam_t, s[0], s[1], s[2]

    def full(self, y):
        """The displacement at every point from the interior's q at the current lambda_z,
        the edges' from their conditions (the two solved in turn until both hold: they
        couple only through d/dR's corners)."""
        # (u = (R + q)/sqrt(lambda_z) - R without the cancellation, whose rounding of R
        # would be the Jacobian's differences' noise at small strains)
        shrink = np.expm1(-0.5 * np.log1p(self.lam_z - 1.0))
        u = np.concatenate([[0.0], y / np.sqrt(self.lam_z) + self.R[1:-1] * shrink, [0.0]])
        ends = [i for i, free in ((0, self.A > 0.0), (-1, self.load is not None)) if free]
        for _ in range(SURFACE_ITERATIONS):
            for i in ends:
                self._edge(u, i)
            if len(ends) < 2:  # (one edge: its own solve has met its condition)
                return u
            if all(abs(self._stress(u, i) - self._target(i)) <= 4 * self.edge_tol for i in ends):
                return u
        raise ValueError("the edges' stress conditions have no common root")

    def _target(self, i: int) -> float:
        return 0.0 if i == 0 else self.load

    def _edge(self, u, i: int) -> None:
        """u[i] from its edge's condition, the others held: sought in the edge's radial
        stretch, u_i = (lambda_r - 1 - rest) / D_ii, by the secant method from the last root
        and slope (its first step Newton's, by a difference), else by brentq on a bracket
        of the compressive branch. u[i] is left at the root."""
        rest = self.D[i] @ u - self.D[i, i] * u[i]
        target = self._target(i)

        def miss(lam: float) -> float:
            u[i] = (lam - 1.0 - rest) / self.D[i, i]
            return self._stress(u, i) - target

        lam, slope = self.lam[i], self.edge_slope.get(i)
        m = miss(lam)
        for _ in range(SURFACE_ITERATIONS):
            if not np.isfinite(m) or abs(m) <= self.edge_tol:
                break
            if slope is None:
                h = 1e-7 * lam
                slope = (miss(lam + h) - m) / h
            nxt = lam - m / slope
            if not nxt > 0.0:
                break
            m_new = miss(nxt)
            if np.isfinite(m_new) and m_new != m:
                slope = (m_new - m) / (nxt - lam)
            lam, m = nxt, m_new
        if not (np.isfinite(m) and abs(m) <= self.edge_tol):
            lam = _bracketed(miss, target)
            miss(lam)
            slope = None
        elif slope is not None and slope > 0.0:
            self.edge_slope[i] = slope
        self.lam[i] = lam

    def _stress(self, u, i: int) -> float:
        """sigma'_r at point i (NaN where a stretch is not positive)."""
        lam_r = 1.0 + self.D[i] @ u
        lam_t = 1.0 + u[i] / self.R[i]
        third = lam_t if self.a == 2 else self.lam_z
        if not (lam_r > 0.0 and lam_t > 0.0 and third > 0.0):
            return np.nan
        lam = np.array([[lam_r], [lam_t], [third]])
        if self._principal is not None:
            return float(self._principal(lam, self.material)[0, 0])
        return float(principal_stresses(self.model.elasticity, lam, self.material)[0, 0])

    def _porosity(self, lam_r, lam_t):
        """(J, phi) at the points' stretches (Eq. 27: J = lambda_r lambda_theta^a lambda_z)."""
        J = lam_r * lam_t**self.a * self.lam_z
        return J, 1.0 - (1.0 - self.material.phi0) / J

    def _shear(self, lam_r, s_r, s_t, r):
        """a lambda_r (sigma'_r - sigma'_theta) / r, 0 at a centre (isotropic there)."""
        out = np.zeros_like(r)
        inside = r > 0.0
        out[inside] = self.a * lam_r[inside] * (s_r - s_t)[inside] / r[inside]
        return out

    def state(self, t: float, y):
        """The displacement at every point at t: a cylinder's lambda_z set first (imposed,
        or the root of its axial force balance at y)."""
        if self.axial is not None:
            self.lam_z = self.axial(t)
        elif self.axial_force is not None:
            self._balance(y, self.axial_force(t))
        return self.full(y)

    def _flow(self, y) -> tuple[np.ndarray, float]:
        """(the rates of q, the axial force [N]) at the interior's q and the current
        lambda_z. The force is 2 pi int (sigma'_z - (sigma'_r + sigma'_theta)/2) r dr, no
        pressure needed: with the side free of total traction, radial equilibrium makes
        int (sigma_r + sigma_theta) r dr vanish (:class:`~poromech.UnconfinedCompression`;
        :class:`~poromech.FreeSwelling` free to lengthen carries 0)."""
        u = self.full(y)
        lam_r, lam_t, s_r, s_t, s_z = self.stresses(u)
        _, phi = self._porosity(lam_r, lam_t)
        k = self.model.permeability.k(phi, self.material)
        r = self.R + u
        inner = slice(1, -1)
        bracket = (self.D @ s_r + self._shear(lam_r, s_r, s_t, r))[inner]
        drift = self.C / r[inner] ** self.a
        rate = drift + k[inner] / (self.material.mu * lam_r[inner]) * bracket
        if not np.all((phi > 0.0) & (phi < 1.0)):  # (a trial with closed pores: no material's)
            rate = np.full_like(rate, np.nan)
        force = float(self.weights @ ((s_z - 0.5 * (s_r + s_t)) * 2.0 * np.pi * r * lam_r))
        return np.sqrt(self.lam_z) * rate, force

    def _balance(self, y, target: float) -> None:
        """lambda_z at the interior's q such that the platens carry ``target`` [N]: by the
        secant method from the last root (the force rises with lambda_z), else by brentq on
        a bracket about it."""

        def miss(lam: float) -> float:
            self.lam_z = lam
            try:
                self._last = (lam, self._flow(y))
            except ValueError:
                return np.nan
            return self._last[1][1] - target

        tol = SURFACE_RTOL * abs(target) + SURFACE_ROUNDING * np.finfo(float).eps * (
            self.material.M * np.pi * self.B**2
        )
        lam, m = self.lam_z, miss(self.lam_z)
        slope = self.force_slope
        for _ in range(SURFACE_ITERATIONS):
            if not np.isfinite(m) or abs(m) <= tol:
                break
            step = -m / slope
            nxt = lam + step
            if not nxt > 0.0:
                break
            m_new = miss(nxt)
            if not np.isfinite(m_new):
                break
            if m_new != m:
                slope = (m_new - m) / step
            lam, m = nxt, m_new
        if not (np.isfinite(m) and abs(m) <= tol):
            lo = hi = self.lam_z if np.isfinite(m) else 1.0
            for _ in range(100):
                lo *= 0.98
                if miss(lo) < 0.0:
                    break
            for _ in range(100):
                hi *= 1.02
                if miss(hi) > 0.0:
                    break
            if not (miss(lo) < 0.0 < miss(hi)):
                raise ValueError(
                    f"the platens' force {target:g} N has no axial stretch on the disc's branch"
                )
            lam = brentq(miss, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)
        if slope > 0.0:
            self.force_slope = slope
        self.lam_z = lam

    @property
    def _loaded(self) -> bool:
        """Whether lambda_z is the force balance's root (a disc under a load, a cylinder
        free to lengthen)."""
        return self.axial_force is not None

    def closed(self, t: float, y) -> str:
        """Why the state at t is not a material's (the porosity outside (0, 1) at a point,
        the pores closed or the solid gone), or "" for a valid one."""
        lam_r, lam_t, _, _, _ = self.stresses(self.state(t, y))
        _, phi = self._porosity(lam_r, lam_t)
        bad = np.flatnonzero(~((phi > 0.0) & (phi < 1.0)))
        if not bad.size:
            return ""
        i = int(bad[0])
        return (
            f"the porosity leaves (0, 1): {phi[i]:.4g} at R = {self.R[i]:.4g} m (the pores "
            "close there: the load or displacement is past what the body can carry drained)"
        )

    def rates(self, t, y):
        self._last = None
        self.state(t, y)
        last = self._last  # (a balance's last trial: this y at this lambda_z)
        if last is not None and last[0] == self.lam_z:
            return last[1][0]
        return self._flow(y)[0]

    def jacobian(self, t, y, scale: float) -> np.ndarray:
        """d(rates)/dy by forward differences, each step sqrt(eps) of the displacement's size
        ``scale`` or of |y_j| (scipy's own steps, tied to atol, are far too small here), at
        the lambda_z of y; under a load, with lambda_z's own dependence on y by the implicit
        function theorem, d lambda_z/dy = -(dF/dy)/(dF/d lambda_z), the force's derivatives
        by the same differences (no balance solved per column, whose tolerance would be
        the differences' noise)."""
        self.state(t, y)
        f0, F0 = self._flow(y)
        J = np.empty((y.size, y.size))
        dF = np.empty(y.size)
        for j in range(y.size):
            h = JACOBIAN_STEP * max(abs(y[j]), scale)
            step = y.copy()
            step[j] += h
            f, F = self._flow(step)
            J[:, j], dF[j] = (f - f0) / h, (F - F0) / h
        if self._loaded:
            lam, h = self.lam_z, JACOBIAN_STEP * self.lam_z
            self.lam_z = lam + h
            f, F = self._flow(y)
            self.lam_z = lam
            J -= np.outer((f - f0) / h, dF / ((F - F0) / h))
        return J

    def fields(self, u) -> dict:
        lam_r, lam_t, s_r, s_t, s_z = self.stresses(u)
        J, phi = self._porosity(lam_r, lam_t)
        r = self.R + u
        shear = self._shear(lam_r, s_r, s_t, r)
        # p from equilibrium, dp/dR = d sigma'_r/dR + shear, and p(B) = 0
        p = s_r - s_r[-1] - self.to_outer @ shear
        # the Darcy flux out through the outer surface, w = -(k/mu) dp/dr
        k = self.model.permeability.k(phi[-1], self.material)
        outflow = -k / self.material.mu * ((self.D[-1] @ s_r) + shear[-1]) / lam_r[-1]
        # a cylinder's axial force, int (sigma'_z - p) 2 pi r dr over the current section,
        # p the pore pressure itself (the surface's, a bath's, added); none for a sphere
        force = np.nan
        if self.a == 1:
            force = float(self.weights @ ((s_z - p - self.bath) * 2.0 * np.pi * r * lam_r))
        return dict(u=u, r=r, lambda_r=lam_r, lambda_theta=lam_t, J=J, phi=phi,
                    sigma_r=s_r, sigma_theta=s_t, sigma_z=s_z, p=p, outflow=outflow,
                    force=force, lambda_z=self.lam_z)  # fmt: skip


def _bracketed(miss, target: float) -> float:
    """The root of miss in lambda_r by brentq: its bracket from 1 halved down to where the
    stress is below its target, doubled up to where it is above."""
    lo = hi = 1.0
    for _ in range(200):
        m = miss(lo)
        if np.isfinite(m) and m < 0.0:
            break
        lo *= 0.5
    for _ in range(200):
        m = miss(hi)
        if np.isfinite(m) and m > 0.0:
            break
        hi = 0.5 * (hi + lo) if not np.isfinite(m) else 2.0 * hi
    if not (miss(lo) < 0.0 < miss(hi)):
        raise ValueError(f"the edge's condition sigma'_r = {target:g} Pa has no root")
    return brentq(miss, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)


def _system(model, problem, nodes, t_end: float):
    """(the collocated problem, the displacements' size): its start is q = 0 (rest, or a
    disc's undrained step)."""
    n = NODES if nodes is None else nodes
    mat = model.material
    c = radial_conditions(model, problem)
    B = c.geometry.outer
    if isinstance(problem, UnconfinedCompression):
        # (the imposed quantity's size: at its corners and on a grid between, which a sine
        # needs: it is 0 at whole periods)
        grid = np.linspace(0.0, t_end, SIZE_SAMPLES)
        values = [abs(problem.value(t)) for t in (*problem.breakpoints, *grid)]
        if problem.controlled == "displacement":
            strain = max(values) / problem.thickness
        else:  # (the drained strain's size under the load, |load|/E < 3 |load|/M)
            strain = 3.0 * max(values) / mat.M
        stress, scale = strain * mat.M, max(strain, 1e-300) * B
    elif isinstance(problem, CavityInjection):
        # (the displacements' size: the linear pressure drop mu C int R^-a dR / k0, over M)
        R = np.linspace(c.geometry.inner, B, 201)
        stress = mat.mu * abs(c.C) * np.trapezoid(R ** (-c.geometry.metric), R) / mat.k0
        scale = stress / mat.M * B
    else:  # (a load or a bath's pressure at the surface: the edge's stress)
        stress, scale = 0.0, abs(c.load) / mat.M * B
    system = _Radial(model, c.geometry, n, c.load, c.C, axial=c.axial,
                     axial_force=c.axial_force, stress=stress, bath=c.bath)  # fmt: skip
    return system, scale


def slowest_rate(model, problem, *, nodes=None) -> float:
    """The slowest decay rate [1/s] of the approach to the final state: the eigenvalue of
    the collocated rates' Jacobian nearest 0 at that state (the sphere's uniform rest under
    its load, a swelling body's uniform rest, the disc's uniaxial-stress rest at its last
    axial stretch or under its last load, the cavity's steady state), its real part."""
    from scipy.linalg import eigvals

    late = max((*getattr(problem, "breakpoints", ()), 0.0)) + 1.0
    system, scale = _system(model, problem, nodes, late)
    R = system.R

    from poromech.steady import radial as rest

    if isinstance(problem, SphereConsolidation):
        u = R * (rest.isotropic_rest(model, problem.load) - 1.0)
    elif isinstance(problem, FreeSwelling):
        pressure = problem.bath_pressure
        if problem.isotropic:  # (a free cylinder's q: r sqrt(lambda_z) - R, lambda_z = s)
            stretch = rest.isotropic_rest(model, pressure, "bath_pressure")
            system.lam_z = stretch if system._loaded else 1.0
        else:
            stretch = rest.plane_rest(model, pressure)
        u = R * (stretch * np.sqrt(system.lam_z) - 1.0)
    elif isinstance(problem, UnconfinedCompression):
        if problem.controlled == "displacement":
            imposed = {"axial": problem.axial(late)}
        else:
            imposed = {"load": problem.value(late)}
        lam_z, root = rest.disc_rest(model, **imposed)
        system.lam_z = lam_z
        u = R * (root * np.sqrt(lam_z) - 1.0)  # (q, not u: r sqrt(lambda_z) - R)
    else:
        s = (R - R[0]) / (R[-1] - R[0])
        u = rest.radial_steady_state(model, problem, s, "collocation").r - R
    # (the differences' steps of the body's size, not the load's: at a small load the
    # rates' rounding would swamp steps of the displacements' size)
    jacobian = system.jacobian(late, u[1:-1], EIGEN_STEP_SCALE * (system.B - system.A))
    return float(np.min(np.abs(eigvals(jacobian).real)))


def run_radial(model, problem, t_end, t_eval, *, nodes, rtol, atol) -> RadialSolution:
    """A :class:`~poromech.SphereConsolidation`, an :class:`~poromech.UnconfinedCompression`
    or a :class:`~poromech.CavityInjection` under an imposed flux, from rest (a disc's step:
    from its undrained state) to t_end, recorded at t_eval (a SolverError, with what was
    computed, where it fails)."""
    system, scale = _system(model, problem, nodes, t_end)
    rows: list[dict] = []

    def record(times, values):
        for t, y in zip(times, values.T, strict=True):
            rows.append({"t": float(t), **system.fields(system.state(float(t), y))})

    def failed(cause: str, t: float, kind: str, message: str):
        return SolverError(cause, t=t, kind=kind,
                           partial=RadialSolution.of(system, rows, message, False))  # fmt: skip

    reached, calls = [0.0], [0]

    def rates(t, y):
        reached[0] = max(reached[0], t)
        calls[0] += 1
        if calls[0] > MAX_EVALUATIONS:
            raise ValueError(
                f"{MAX_EVALUATIONS} evaluations without reaching t_end: the tolerances are "
                "below what the stresses' rounding allows at this load (loosen rtol or atol)"
            )
        return system.rates(t, y)

    # piece by piece between the history's corners (the rates jump there), step by step
    # with scipy's Radau, each output recorded as its step is taken (a failure keeps them)
    corners = [t for t in getattr(problem, "breakpoints", ()) if 0.0 < t < t_end]
    edges = [0.0, *corners, t_end]
    y, message = np.zeros(system.R.size - 2), "the integration reached t_end"
    if t_eval is not None and t_eval.size and t_eval[0] == 0.0:
        record([0.0], y[:, None])
    for t0, t1 in zip(edges[:-1], edges[1:], strict=True):
        try:
            with np.errstate(all="ignore"):
                stepper = Radau(rates, t0, y, t1, rtol=rtol, atol=atol * scale,
                                jac=lambda t, y: system.jacobian(t, y, scale))  # fmt: skip
                while stepper.status == "running":
                    stepper.step()
                    if stepper.status == "failed":
                        break
                    t_old, t_new = stepper.t_old, stepper.t
                    closed = system.closed(t_new, stepper.y)
                    if closed:
                        raise failed(closed, t_new, "porosity", closed)
                    if t_eval is None:
                        record([t_new], stepper.y[:, None])
                        continue
                    hit = t_eval[(t_eval > t_old) & (t_eval <= t_new)]
                    if hit.size:
                        dense = stepper.dense_output()
                        record(hit, np.column_stack([dense(t) for t in hit]))
        except ValueError as exc:  # a law's refusal, or an edge's condition without a root
            raise failed(str(exc), reached[0], "model", f"failed: {exc}") from None
        if stepper.status == "failed":
            raise failed(f"the integration failed: {stepper.message}", float(stepper.t),
                         "integration", str(stepper.message))  # fmt: skip
        y = stepper.y
    return RadialSolution.of(system, rows, message, True)

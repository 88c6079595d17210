"""The linear model's analytic solutions (paper Sec. III.C, Eqs. 42-49, 55, 67).

Linear poroelasticity on the fixed domain 0 <= X <= L (the paper writes it
in x; read as the reference domain, its Lagrangian interpretation, the
fields live on X and x = X + u_s, see :mod:`poromech.fields`) reduces to a
linear diffusion equation for the porosity,

    d phi/dt = d/dX [(1 - phi0) (k0/mu) d sigma'/dX],
    sigma' = M (phi - phi0)/(1 - phi0)                         (Eqs. 43a, 48),

that is, in the dimensionless variables xi = X/L, tau = t/T_pe and the
normalised porosity change (the strain) w = (phi - phi0)/(1 - phi0) =
sigma'/M,

    dw/dtau = d^2 w/dxi^2,    w(xi, 0) = 0.

The loads are a step at t = 0+. At the free edge w(0) = a = sigma'*/M; at
the wall either w(1) = b = (sigma'* - Delta p*)/M (an imposed pressure drop;
consolidation is Delta p* = 0, a = b) or dw/dxi(1) = -Q with
Q = mu q* L/(k0 M) (an imposed flux, Eq. 49).

Each solution is evaluated in one of two representations, both exact series
truncated by an error bound:

* for tau < ``SWITCH_TIME``, the method of images (sums of erfc and its
  integrals, whose m-th term is of size exp(-m^2/tau));
* for tau >= ``SWITCH_TIME``, the Fourier series (Eqs. 55, 67, and the
  imposed-flux series derived in :func:`_neumann_fourier`), whose n-th term
  is of size exp(-n^2 pi^2 tau).
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike
from scipy import special

from poromech import _validate, fields
from poromech.models import Model
from poromech.problems import Consolidation, FluidDriven, Problem
from poromech.results import Solution

#: Number of equally spaced reference positions when none are given.
DEFAULT_POINTS = 101
#: Dimensionless time t/T_pe below which the short-time (image) series is used.
SWITCH_TIME = 0.05
#: Bound on the truncation error of either series, in units of the scales.
TRUNCATION_TOL = 1e-13
#: Refuse to sum more Fourier terms than this (only reachable by forcing the
#: Fourier series at tiny times).
MAX_FOURIER_TERMS = 20_000

_SQRT_PI = math.sqrt(math.pi)
# Image arguments are capped here (erfc and its integrals vanish in double
# precision long before) so that squaring them cannot overflow at tiny times.
_Z_MAX = 1e10

Boundary = Literal["dirichlet", "neumann"]
Method = Literal["auto", "short", "fourier"]


class _Fields(NamedTuple):
    """Dimensionless strain w, its gradient dw/dxi, and U = int_xi^1 w dxi'."""

    w: np.ndarray
    w_x: np.ndarray
    U: np.ndarray


def linear_solution(
    model: Model,
    problem: Problem,
    t: ArrayLike,
    X: ArrayLike | None = None,
) -> Solution:
    """Evaluate the linear model's analytic solution (Eqs. 42-49, 55, 67).

    Takes the arguments of :func:`poromech.solve` and returns the same fields,
    on the paper's Lagrangian interpretation of the linear model: the fields
    live on the reference positions X in [0, L], and x = X + u_s
    (:mod:`poromech.fields`). The material starts relaxed, phi = phi0, and the
    (constant) loads of ``problem`` are applied as a step at t = 0+:

    * ``Consolidation(load)``: phi(0, t) = phi(L, t) = phi* =
      phi0 + (1 - phi0) load/M (Eq. 55).
    * ``FluidDriven(pressure_drop=dp, load=s)``: phi(0, t) from s and
      phi(L, t) from s - dp through Eq. 48 (Eq. 67 is the case s = 0).
    * ``FluidDriven(flux=q, load=s)``: phi(0, t) from s and the Neumann
      condition -(k0 M/((1 - phi0) mu)) dphi/dX (L, t) = q (Eq. 49); see
      :func:`_neumann_fourier` for the series.

    The stiffness and permeability are the model's, linearised at the relaxed
    state: M = d sigma'_xx/dJ at J = 1 and k0 = k(phi0), the material's M and
    k0 for the paper's linear model.

    Parameters
    ----------
    model : Model
        A model with linear kinematics (the linear model, ``pm.model("linear")``).
    problem : Consolidation or FluidDriven
        The problem, with constant scalar loads [Pa, m/s].
    t : float or 1-D array
        Times t >= 0 [s]; t = 0 gives the limit t -> 0+ (phi0 inside, the
        boundary value at a Dirichlet boundary).
    X : float or 1-D array, optional
        Reference positions 0 <= X <= L [m]. Default: 101 equally spaced
        positions from 0 to L.

    Returns
    -------
    Solution
        Fields of shape (len(t), len(X)) and histories of shape (len(t),),
        accurate to about ``TRUNCATION_TOL`` plus rounding (1e-12 in units of
        the scales; the flux at tiny t, which grows like t^(-1/2), to that
        relative accuracy). An analytic solution has no cells: its
        ``x_faces`` and ``X_faces`` have shape (len(t), 0). Under an imposed
        pressure the flux at t = 0 is the limit of a response that diverges
        like t^(-1/2); it is returned as +-inf there (0 if the wall strain
        vanishes), and so are the velocities.

    Raises
    ------
    ValueError
        If the model does not have linear kinematics; if a load is a
        function of time or an array; if t is negative or not finite or X
        lies outside [0, L]; or if the loads would drive the porosity out of
        (0, 1) (the message names the load, its value and the valid range).
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be a poromech Model (see poromech.model), got {model!r}")
    if model.exact:
        raise ValueError(
            f"linear_solution solves the linear model, but model {model.name!r} has exact "
            "kinematics; use poromech.solve, or model.replace(kinematics='linear')"
        )
    if not isinstance(problem, Consolidation | FluidDriven):
        raise ValueError(f"problem must be a Consolidation or a FluidDriven, got {problem!r}")
    if not problem.is_constant:
        raise ValueError(
            "linear_solution needs constant loads (a step applied at t = 0+), but a load of "
            f"{problem!r} is a function of time; use poromech.solve for time-dependent loads"
        )
    phi0, mat = model.phi0, model.material
    L, mu = mat.L, mat.mu
    M = float(model.dstress_dJ(1.0))  # the law linearised at the relaxed state
    k0 = float(model.k(phi0))
    T_pe, flux_scale = mu * L**2 / (k0 * M), k0 * M / (mu * L)

    t_arr = _times(t)
    X_arr = np.linspace(0.0, L, DEFAULT_POINTS) if X is None else _positions(X, L)
    kind, a, c = _boundary_data(problem, phi0, M, flux_scale)

    tau = t_arr / T_pe
    xi = np.clip(X_arr / L, 0.0, 1.0)
    # The edges are evaluated with the grid: U(0) gives the deflection, w(1) and
    # dw/dxi(1) the pressure and the flux; grid points on an edge take their values.
    every = _strain(kind, a, c, tau, np.concatenate([xi, [0.0, 1.0]]))
    nx = xi.size
    edges = _Fields(*(f[:, nx:] for f in every))
    series = _Fields(*(f[:, :nx].copy() for f in every))
    for j, on_edge in enumerate((xi == 0.0, xi == 1.0)):
        for f, e in zip(series, edges, strict=True):
            f[:, on_edge] = e[:, j : j + 1]

    phi = phi0 + (1.0 - phi0) * series.w
    load = float(problem.load)
    sigma_wall = M * edges.w[:, 1]
    if kind == "neumann":
        pressure_drop = load - sigma_wall
    else:
        dp = 0.0 if isinstance(problem, Consolidation) else float(problem.pressure_drop)
        pressure_drop = np.full(tau.shape, dp)
    q = -flux_scale * edges.w_x[:, 1]  # Eq. 49
    darcy = -flux_scale * series.w_x  # -(k0/mu) d sigma'/dX
    u_s = -L * series.U + 0.0
    with np.errstate(invalid="ignore"):  # inf - inf at t = 0 under an imposed pressure
        out = fields.node_fields(model, np.broadcast_to(X_arr, phi.shape), phi, u_s, darcy, q)
    out["sigma_xx"] = M * series.w  # Eq. 48
    out["p"] = out["sigma_xx"] - sigma_wall[:, None]
    none = np.empty((t_arr.size, 0))
    return Solution(
        model=model,
        problem=problem,
        t=t_arr,
        delta=-L * edges.U[:, 0] + 0.0,
        flux=q,
        pressure_drop=pressure_drop,
        load=np.full(t_arr.shape, load),
        **out,
        x_faces=none,
        X_faces=none,
        message="the linear model's analytic series (Eqs. 55, 67)",
        method="linear-series",
    )


# --- input handling -----------------------------------------------------------------


def _times(t) -> np.ndarray:
    arr = np.atleast_1d(_validate.finite("t", t))
    if arr.ndim != 1:
        raise ValueError(f"t must be a number or a 1-D array, got shape {arr.shape}")
    if np.any(arr < 0.0):
        raise ValueError(f"t must be >= 0 (valid range: [0, inf)), got min(t) = {arr.min():g}")
    return arr


def _positions(X, L: float) -> np.ndarray:
    arr = np.atleast_1d(_validate.finite("X", X))
    if arr.ndim != 1:
        raise ValueError(f"X must be a number or a 1-D array, got shape {arr.shape}")
    if np.any(arr < 0.0) or np.any(arr > L):
        raise ValueError(
            f"X must lie in [0, L] = [0, {L:g}], got values in [{arr.min():g}, {arr.max():g}]"
        )
    return arr


def _scalar_load(name: str, value) -> float:
    if np.ndim(value) != 0:
        raise ValueError(
            f"linear_solution needs a scalar {name}, got an array of shape {np.shape(value)}"
        )
    return float(value)


def _boundary_data(problem: Problem, phi0: float, M: float, flux_scale: float):
    """Return (kind, a, c): w(0) = a and w(1) = c ("dirichlet") or w_xi(1) = -c ("neumann")."""
    w_lo = -phi0 / (1.0 - phi0)  # w at which the porosity vanishes; w = 1 makes it 1
    s = _scalar_load("load", problem.load)
    a = s / M
    if not w_lo < a < 1.0:
        raise ValueError(
            f"load = {s:g} gives a porosity phi0 + (1 - phi0) load/M = "
            f"{phi0 + (1 - phi0) * a:g} outside (0, 1) (Eq. 48); valid range for load: "
            f"({M * w_lo:g}, {M:g})"
        )
    if isinstance(problem, Consolidation):
        return "dirichlet", a, a
    if problem.imposed == "pressure_drop":
        dp = _scalar_load("pressure_drop", problem.pressure_drop)
        b = (s - dp) / M
        if not w_lo < b < 1.0:
            raise ValueError(
                f"pressure_drop = {dp:g} with load = {s:g} gives a porosity at the wall "
                f"{phi0 + (1 - phi0) * b:g} outside (0, 1) (Eq. 48); valid range for "
                f"pressure_drop: ({s - M:g}, {s - M * w_lo:g})"
            )
        return "dirichlet", a, b
    q = _scalar_load("flux", problem.flux)
    Q = q / flux_scale
    if not w_lo < a - Q < 1.0:
        fs = flux_scale
        raise ValueError(
            f"flux = {q:g} with load = {s:g} gives a steady porosity at the wall "
            f"{phi0 + (1 - phi0) * (a - Q):g} outside (0, 1) (Eqs. 48-49); valid range for "
            f"flux: ({fs * (a - 1.0):g}, {fs * (a - w_lo):g})"
        )
    lo, hi = _wall_strain_range(a, Q)
    if not (w_lo < lo and hi < 1.0):
        raise ValueError(
            f"flux = {q:g} with load = {s:g} drives the porosity to "
            f"[{phi0 + (1 - phi0) * lo:g}, {phi0 + (1 - phi0) * hi:g}] during the transient, "
            f"outside (0, 1) (Eqs. 48-49), although its steady value "
            f"{phi0 + (1 - phi0) * (a - Q):g} is valid; reduce |flux| or |load|"
        )
    return "neumann", a, Q


def _wall_strain_range(a: float, Q: float) -> tuple[float, float]:
    """Extremes over all times of w(1, tau) under an imposed flux (with 0 and a).

    By the maximum principle the extremes of w over the domain and all times
    lie on the parabolic boundary: the initial state (0), the free edge (a)
    or the wall, where w(1, tau) need not be monotone (it overshoots its
    steady value a - Q when a > 2Q/pi). It is sampled in tau and each
    extreme refined by a bounded scalar minimisation.
    """
    from scipy.optimize import minimize_scalar  # here, not at import: it is slow to import

    tau = np.geomspace(1e-8, 40.0, 300)  # w(1) = a - Q to 1e-40 beyond tau = 40
    wall = _strain("neumann", a, Q, tau, np.array([1.0])).w[:, 0]
    extremes = [0.0, a, a - Q]
    for sign in (1.0, -1.0):
        i = int(np.argmin(sign * wall))
        lo, hi = tau[max(i - 1, 0)], tau[min(i + 1, tau.size - 1)]

        def f(t, sign=sign):
            return sign * _strain("neumann", a, Q, np.array([t]), np.array([1.0])).w[0, 0]

        res = minimize_scalar(f, bounds=(lo, hi), method="bounded")
        extremes += [float(wall[i]), sign * float(res.fun)]
    return min(extremes), max(extremes)


# --- the two representations -----------------------------------------------------------


def _strain(
    kind: Boundary, a: float, c: float, tau: np.ndarray, xi: np.ndarray, method: Method = "auto"
) -> _Fields:
    """Dimensionless solution on the grid tau (nt,) x xi (nx,).

    ``method="auto"`` uses the short-time series for tau < SWITCH_TIME and
    the Fourier series otherwise; "short" and "fourier" force one of them
    (for tau > 0). Rows with tau = 0 hold the limit tau -> 0+.
    """
    tau = np.asarray(tau, dtype=float)
    xi = np.asarray(xi, dtype=float)
    shape = (tau.size, xi.size)
    w, w_x, U = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    zero = tau == 0.0
    if method == "auto":
        groups = [("short", ~zero & (tau < SWITCH_TIME)), ("fourier", tau >= SWITCH_TIME)]
    elif method in ("short", "fourier"):
        groups = [(method, ~zero)]
    else:
        raise ValueError(f"method must be 'auto', 'short' or 'fourier', got {method!r}")
    for name, rows in groups:
        if np.any(rows):
            fn = _SERIES[kind, name]
            part = fn(a, c, tau[rows], xi)
            w[rows], w_x[rows], U[rows] = part
    if np.any(zero):
        w0, wx0 = _initial_limit(kind, a, c, xi)
        w[zero], w_x[zero] = w0, wx0
    return _Fields(w, w_x, U)


def _initial_limit(kind: Boundary, a: float, c: float, xi: np.ndarray):
    """The limit tau -> 0+ of w and dw/dxi (U -> 0)."""
    at0, at1 = xi == 0.0, xi == 1.0
    w = np.zeros_like(xi)
    w_x = np.zeros_like(xi)
    w[at0] = a
    # Near a Dirichlet boundary with a jump j the gradient behaves like
    # -+ j/sqrt(pi tau) (a boundary layer of width sqrt(tau)).
    w_x[at0] = -math.inf * a if a != 0.0 else 0.0
    if kind == "dirichlet":
        w[at1] = c
        w_x[at1] = math.inf * c if c != 0.0 else 0.0
    else:
        w_x[at1] = -c
    return w, w_x


def _ierfc(z):
    """First repeated integral of erfc, int_z^inf erfc(s) ds, for z >= 0."""
    return np.exp(-z * z) * (1.0 / _SQRT_PI - z * special.erfcx(z))


def _i2erfc(z):
    """Second repeated integral of erfc, int_z^inf ierfc(s) ds, for z >= 0."""
    return 0.25 * (special.erfc(z) - 2.0 * z * _ierfc(z))


def _image_terms(amplitude: float, tau_max: float) -> int:
    """Number of image pairs m = 0..M-1 for a truncation error below TRUNCATION_TOL.

    Every term with index m >= 1 has arguments >= m/sqrt(tau) and is bounded
    by 2 P exp(-m^2/tau) times the amplitude, with P = max(1, 1/sqrt(pi tau),
    2 sqrt(tau), 4 tau) covering erfc, its derivative and its integrals
    (erfc(z), ierfc(z), i2erfc(z) <= exp(-z^2)); the tail from M on is
    geometric with ratio <= exp(-(2M + 1)/tau).
    """
    if amplitude == 0.0:
        return 1
    P = 2.0 * max(1.0, 1.0 / math.sqrt(math.pi * tau_max), 2.0 * math.sqrt(tau_max), 4 * tau_max)
    m = 1
    while True:
        bound = amplitude * P * math.exp(-(m * m) / tau_max) / -math.expm1(-(2 * m + 1) / tau_max)
        if bound <= TRUNCATION_TOL:
            return m
        m += 1


def _fourier_terms(amplitude: float, tau_min: float, rate, gap) -> int:
    """Number of Fourier terms N for a truncation error below TRUNCATION_TOL.

    Every term n of w, dw/dxi and U is bounded by 2 A exp(-rate(n) tau); the
    tail n > N is geometric with ratio exp(-gap(N) tau).
    """
    if amplitude == 0.0:
        return 0
    log_ratio = max(0.0, math.log(2 * amplitude / TRUNCATION_TOL))
    n = max(1, int(math.sqrt(log_ratio / (math.pi**2 * tau_min))))
    while True:
        bound = 2 * amplitude * math.exp(-rate(n + 1) * tau_min)
        bound /= -math.expm1(-gap(n) * tau_min)
        if bound <= TRUNCATION_TOL:
            return n
        n += 1
        if n > MAX_FOURIER_TERMS:
            raise ValueError(
                f"the Fourier series needs more than {MAX_FOURIER_TERMS} terms at "
                f"t/T_pe = {tau_min:g}; use the short-time series there"
            )


def _g_series(tau: np.ndarray, xi: np.ndarray, amplitude: float):
    """g(xi, tau): g(0) = 1, g(1) = 0, g(xi, 0) = 0; its gradient and antiderivative G.

    g = sum_m [erfc((2m + xi)/s) - erfc((2m + 2 - xi)/s)], s = 2 sqrt(tau);
    G = -s sum_m [ierfc((2m + xi)/s) + ierfc((2m + 2 - xi)/s)], G' = g.
    """
    s = 2.0 * np.sqrt(tau)[:, None]
    gauss = 1.0 / np.sqrt(np.pi * tau)[:, None]
    inv_s = 1.0 / s
    g = np.zeros((tau.size, xi.size))
    g_x, G = np.zeros_like(g), np.zeros_like(g)
    for m in range(_image_terms(amplitude, float(tau.max()))):
        z1 = np.minimum((2 * m + xi) * inv_s, _Z_MAX)
        z2 = np.minimum((2 * m + 2 - xi) * inv_s, _Z_MAX)
        g += special.erfc(z1) - special.erfc(z2)
        g_x -= gauss * (np.exp(-z1 * z1) + np.exp(-z2 * z2))
        G -= s * (_ierfc(z1) + _ierfc(z2))
    return g, g_x, G


def _dirichlet_short(a: float, b: float, tau: np.ndarray, xi: np.ndarray) -> _Fields:
    """Short-time (method of images) solution with w(0) = a, w(1) = b.

    By linearity w = a g(xi) + b g(1 - xi), with g from :func:`_g_series`.
    """
    nx = xi.size
    g, g_x, G = _g_series(tau, np.concatenate([xi, 1.0 - xi, [0.0, 1.0]]), abs(a) + abs(b))
    G0, G1 = G[:, 2 * nx : 2 * nx + 1], G[:, 2 * nx + 1 :]
    w = a * g[:, :nx] + b * g[:, nx : 2 * nx]
    w_x = a * g_x[:, :nx] - b * g_x[:, nx : 2 * nx]
    # int_xi^1 g(xi') dxi' = G(1) - G(xi); int_xi^1 g(1 - xi') dxi' = G(1 - xi) - G(0).
    U = a * (G1 - G[:, :nx]) + b * (G[:, nx : 2 * nx] - G0)
    return _Fields(w, w_x, U)


def _dirichlet_fourier(a: float, b: float, tau: np.ndarray, xi: np.ndarray) -> _Fields:
    """Fourier series with w(0) = a, w(1) = b (Eqs. 55 and 67).

    w = a + (b - a) xi + sum_n B_n exp(-(n pi)^2 tau) sin(n pi xi),
    B_n = -2 [a - (-1)^n b]/(n pi); a = b is Eq. 55, a = 0 is Eq. 67.
    """
    N = _fourier_terms(
        abs(a) + abs(b),
        float(tau.min()),
        rate=lambda n: (n * math.pi) ** 2,
        gap=lambda n: (2 * n + 3) * math.pi**2,
    )
    n = np.arange(1, N + 1)
    k = n * np.pi
    sign = (-1.0) ** n
    coef = -2.0 * (a - sign * b) / k * np.exp(-np.outer(tau, k**2))  # (nt, N)
    kx = np.outer(k, xi)
    w = a + (b - a) * xi + coef @ np.sin(kx)
    w_x = (b - a) + (coef * k) @ np.cos(kx)
    # int_xi^1 sin(k xi') dxi' = [cos(k xi) - (-1)^n]/k
    U = a * (1 - xi) + 0.5 * (b - a) * (1 - xi**2) + (coef / k) @ (np.cos(kx) - sign[:, None])
    return _Fields(np.broadcast_to(w, coef.shape[:1] + xi.shape).copy(), w_x, U)


def _neumann_short(a: float, Q: float, tau: np.ndarray, xi: np.ndarray) -> _Fields:
    """Short-time (method of images) solution with w(0) = a, dw/dxi(1) = -Q.

    w = a h + Q k, where (odd images about xi = 0, even about xi = 1, period 4)

    h = sum_m (-1)^m [erfc((2m + xi)/s) + erfc((2m + 2 - xi)/s)]
        (h(0) = 1, h'(1) = 0),
    k = -s sum_m (-1)^m [ierfc((2m + 1 - xi)/s) - ierfc((2m + 1 + xi)/s)]
        (k(0) = 0, k'(1) = -1), with s = 2 sqrt(tau).
    Their antiderivatives are
    H = -s sum_m (-1)^m [ierfc((2m + xi)/s) - ierfc((2m + 2 - xi)/s)] and
    K = -s^2 sum_m (-1)^m [i2erfc((2m + 1 - xi)/s) + i2erfc((2m + 1 + xi)/s)].
    """
    xs = np.concatenate([xi, [1.0]])
    s = 2.0 * np.sqrt(tau)[:, None]
    gauss = 1.0 / np.sqrt(np.pi * tau)[:, None]
    inv_s = 1.0 / s
    shape = (tau.size, xs.size)
    h, h_x, H = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    k, k_x, K = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    for m in range(_image_terms(abs(a) + abs(Q), float(tau.max()))):
        sgn = -1.0 if m % 2 else 1.0
        z1 = np.minimum((2 * m + xs) * inv_s, _Z_MAX)
        z2 = np.minimum((2 * m + 2 - xs) * inv_s, _Z_MAX)
        h += sgn * (special.erfc(z1) + special.erfc(z2))
        h_x += sgn * gauss * (np.exp(-z2 * z2) - np.exp(-z1 * z1))
        H -= sgn * s * (_ierfc(z1) - _ierfc(z2))
        y1 = np.minimum((2 * m + 1 - xs) * inv_s, _Z_MAX)
        y2 = np.minimum((2 * m + 1 + xs) * inv_s, _Z_MAX)
        k -= sgn * s * (_ierfc(y1) - _ierfc(y2))
        k_x -= sgn * (special.erfc(y1) + special.erfc(y2))
        K -= sgn * s * s * (_i2erfc(y1) + _i2erfc(y2))
    nx = xi.size
    w = a * h[:, :nx] + Q * k[:, :nx]
    w_x = a * h_x[:, :nx] + Q * k_x[:, :nx]
    U = a * (H[:, nx:] - H[:, :nx]) + Q * (K[:, nx:] - K[:, :nx])
    return _Fields(w, w_x, U)


def _neumann_fourier(a: float, Q: float, tau: np.ndarray, xi: np.ndarray) -> _Fields:
    """Fourier series with w(0) = a and an imposed flux, dw/dxi(1) = -Q.

    Derivation. Eq. 49 with q imposed reads dw/dxi(1) = -Q, Q = mu q L/(k0 M).
    The steady state is w* = a - Q xi. The remainder v = w - w* solves
    v_tau = v_xixi with v(0) = 0, v_xi(1) = 0 and v(xi, 0) = -(a - Q xi).
    Separating variables gives the eigenfunctions sin(lam_n xi) with
    cos(lam_n) = 0, lam_n = (n - 1/2) pi, orthogonal on [0, 1] with norm 1/2.
    With int_0^1 sin(lam xi) dxi = 1/lam and
    int_0^1 xi sin(lam xi) dxi = sin(lam)/lam^2 = (-1)^(n+1)/lam^2,

        w = a - Q xi + sum_n C_n exp(-lam_n^2 tau) sin(lam_n xi),
        C_n = -2 a/lam_n + 2 Q (-1)^(n+1)/lam_n^2.

    The slowest mode decays at the rate lam_1^2 = (pi/2)^2, that is with the
    time scale 4 T_pe/pi^2. Integrating termwise,
    int_xi^1 w = a (1 - xi) - Q (1 - xi^2)/2 + sum_n C_n e_n cos(lam_n xi)/lam_n.
    """
    N = _fourier_terms(
        abs(a) + abs(Q),
        float(tau.min()),
        rate=lambda n: ((n - 0.5) * math.pi) ** 2,
        gap=lambda n: (2 * n + 1) * math.pi**2,
    )
    n = np.arange(1, N + 1)
    lam = (n - 0.5) * np.pi
    alt = -((-1.0) ** n)  # (-1)^(n+1)
    coef = (-2.0 * a / lam + 2.0 * Q * alt / lam**2) * np.exp(-np.outer(tau, lam**2))
    lx = np.outer(lam, xi)
    # cos(lam xi) = (-1)^(n+1) sin(lam (1 - xi)) vanishes exactly at the wall.
    cos = alt[:, None] * np.sin(np.outer(lam, 1.0 - xi))
    w = a - Q * xi + coef @ np.sin(lx)
    w_x = -Q + (coef * lam) @ cos
    U = a * (1 - xi) - 0.5 * Q * (1 - xi**2) + (coef / lam) @ cos
    return _Fields(w, np.broadcast_to(w_x, w.shape).copy(), U)


_SERIES = {
    ("dirichlet", "short"): _dirichlet_short,
    ("dirichlet", "fourier"): _dirichlet_fourier,
    ("neumann", "short"): _neumann_short,
    ("neumann", "fourier"): _neumann_fourier,
}


# --- displacement control: the reaction at the piston --------------------------------------------


def linear_reaction(model: Model, displacement, t: ArrayLike, drainage: str = "both") -> np.ndarray:
    r"""The linear model's reaction effective stress at the piston under an imposed displacement.

    With the strain :math:`e = \partial u_s/\partial X` the linear model is
    :math:`e_t = D e_{XX}`, :math:`D = k_0 M/\mu` (Eqs. 43a, 48), the edge displacement
    :math:`\delta = -\int_0^L e\,dX`, and the reaction :math:`\sigma'(0, t) = M e(0, t)`.
    Through the piston alone (``drainage="piston"``: :math:`e_X(L) = 0`) the imposed
    rate is a flux, :math:`D e_X(0, t) = \dot\delta`; through both faces the problem is
    the piston-drained one on the half sample :math:`\ell = L/2` (symmetric about the
    middle). A ramp :math:`\delta = r t` from rest gives, by separation of variables,

    .. math:: \sigma'(0, t) = -\frac{M r}{L}\Big[t + \frac{\ell^2}{3D}
              - \frac{2\ell^2}{\pi^2 D}\sum_{n\ge1}\frac{e^{-n^2\pi^2 D t/\ell^2}}{n^2}\Big],

    with :math:`\ell = L` through the piston only; a piecewise-linear history is the
    superposition of ramps starting at its corners, and a step of size
    :math:`\delta_s` at t = 0+ (the limit of fast ramps) gives
    :math:`\sigma' = -(M\delta_s/L)\,[1 + 2\sum_n e^{-n^2\pi^2 D t/\ell^2}]`, which
    diverges like :math:`t^{-1/2}` as t -> 0+.

    Parameters
    ----------
    model : Model
        A model with linear kinematics.
    displacement : float, Ramp, RampHold or Table
        A number is a step of that size at t = 0+ [m]; a history is piecewise
        linear from 0 at t = 0.
    t : float or 1-D array
        Times [s] (> 0 for a step).
    drainage : {"both", "piston"}

    Returns
    -------
    ndarray
        sigma'(0, t) [Pa], each to about ``TRUNCATION_TOL`` relative.
    """
    from poromech.problems import DRAINAGES
    from poromech.problems.histories import Ramp, RampHold, Table

    if model.exact:
        raise ValueError(
            f"linear_reaction needs a model with linear kinematics, got {model.name!r}"
        )
    if drainage not in DRAINAGES:
        raise ValueError(f"unknown drainage {drainage!r}; valid values are: {', '.join(DRAINAGES)}")
    t = _times(t)
    mat = model.material
    M, L = mat.M, mat.L
    D = mat.k0 * M / mat.mu
    ell = L if drainage == "piston" else 0.5 * L
    rate = D / ell**2
    if not callable(displacement):
        size = _validate.finite("displacement", displacement)
        if np.any(t <= 0):
            raise ValueError("a step of displacement diverges at t = 0: give times t > 0")
        return -(M * size / L) * (1.0 + 2.0 * _exp_sum(rate * t, power=0))
    if isinstance(displacement, RampHold | Ramp):
        corners = np.array(displacement.breakpoints)
        values = np.array([displacement(c) for c in corners])
    elif isinstance(displacement, Table):
        corners = np.asarray(displacement.times, dtype=float)
        values = np.asarray(displacement.values, dtype=float)
    else:
        raise ValueError(
            "the linear reaction is known for steps and piecewise-linear histories "
            f"(Ramp, RampHold, Table), got {displacement!r}"
        )
    if values[0] != 0.0:
        raise ValueError(f"the displacement must start from 0 at t = 0, got {values[0]!r}")
    slopes = np.diff(values) / np.diff(corners)
    changes = np.diff(np.concatenate([[0.0], slopes, [0.0]]))  # at each corner
    out = np.zeros_like(t)
    for corner, dr in zip(corners, changes, strict=True):
        s = t - corner
        on = s > 0
        bracket = (
            s[on] + ell**2 / (3 * D) - (2 * ell**2 / (math.pi**2 * D)) * _exp_sum(rate * s[on])
        )
        out[on] += -(M * dr / L) * bracket
    return out


def _exp_sum(tau: np.ndarray, power: int = 2) -> np.ndarray:
    """sum_{n >= 1} exp(-n^2 pi^2 tau) / n^power, to TRUNCATION_TOL, elementwise (tau > 0)."""
    tau = np.asarray(tau, dtype=float)
    out = np.empty_like(tau)
    for i, x in enumerate(tau.ravel()):
        if x <= 0.0 and power == 2:
            out.flat[i] = math.pi**2 / 6.0
            continue
        terms = int(
            min(
                math.ceil(math.sqrt(-math.log(TRUNCATION_TOL) / (math.pi**2 * x))) + 2,
                10 * MAX_FOURIER_TERMS,
            )
        )
        n = np.arange(1, terms + 1, dtype=float)
        out.flat[i] = float(np.sum(np.exp(-(n**2) * math.pi**2 * x) / n**power))
    return out

"""Radau IIA (three stages, order 5) for small dense systems, its stages in one call.

The method and its step control are those of Hairer & Wanner's RADAU5 as scipy's
:class:`scipy.integrate.Radau` implements them (the same constants, simplified
Newton iteration on the transformed stages, embedded error estimate, Gustafsson's
step-size prediction, collocation-polynomial dense output). What differs is the
cost per step on systems of 20-50 unknowns, where scipy's Python overhead
dominates (benchmarks/README.md): the residual of the three stages is evaluated
in one vectorised call ``stages(t3, Y3)``, the LU factorisations and solves skip
the finiteness checks, and there is no sparse or finite-difference branch. It
has the interface of a :class:`scipy.integrate.OdeSolver` (``step()``, ``status``,
``t``, ``y``, ``t_old``, ``step_size``, ``dense_output()``, ``nfev``/``njev``/``nlu``),
so drivers step it like scipy's own, without importing scipy.integrate (a third of a
second at start-up: benchmarks/README.md, "Start-up").
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import LinAlgError, lapack

__all__ = ["RadauIIA"]

S6 = 6**0.5
#: The nodes, the error-estimate weights, the eigenvalues of A^-1 and its eigenvectors.
C = np.array([(4 - S6) / 10, (4 + S6) / 10, 1.0])
E = np.array([-13 - 7 * S6, -13 + 7 * S6, -1]) / 3
MU_REAL = 3 + 3 ** (2 / 3) - 3 ** (1 / 3)
MU_COMPLEX = 3 + 0.5 * (3 ** (1 / 3) - 3 ** (2 / 3)) - 0.5j * (3 ** (5 / 6) + 3 ** (7 / 6))
T = np.array(
    [
        [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
        [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
        [1, 1, 0],
    ]
)
TI = np.array(
    [
        [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
        [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
        [0.50287263494578682, -2.57192694985560522, 0.59603920482822492],
    ]
)
TI_REAL = TI[0]
TI_COMPLEX = TI[1] + 1j * TI[2]
#: The dense output's polynomial coefficients.
P = np.array(
    [
        [13 / 3 + 7 * S6 / 3, -23 / 3 - 22 * S6 / 3, 10 / 3 + 5 * S6],
        [13 / 3 - 7 * S6 / 3, -23 / 3 + 22 * S6 / 3, 10 / 3 - 5 * S6],
        [1 / 3, -8 / 3, 10 / 3],
    ]
)
NEWTON_MAXITER = 6
#: The last step's polynomial predicts the next stages up to this many of its lengths.
PREDICT_RANGE = 3.0
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0


class RadauIIA:
    """Radau IIA of order 5 with a dense analytic Jacobian and vectorised stages.

    Parameters
    ----------
    fun : callable
        f(t, y) -> dy/dt, shape (n,).
    t0, y0, t_bound
        As for :class:`scipy.integrate.OdeSolver`: the start, a finite state of shape (n,),
        the end.
    jac : callable
        jac(t, y) -> df/dy, a dense (n, n) array.
    stages : callable
        stages(t3, Y3) -> F3: f at the three stage times and states, shape (3, n).
    rtol, atol : float
    first_step : float, optional
        The first step; default from scipy's usual estimate ``0.01 * ||y|| / ||f||``
        bounded by the interval.
    controlled : int, optional
        How many leading entries of y the error control and Newton's stopping test weigh
        (all by default): the rest ride along (e.g. sensitivities, which are linear in
        themselves and follow the state's steps).
    mass : array_like, optional
        The diagonal of a mass matrix M, for M dy/dt = f(t, y) (the identity by default):
        zeros make algebraic equations of index 1 (f_i(t, y) = 0), which Radau IIA, being
        stiffly accurate, satisfies at the end of every step (Hairer & Wanner, VI.1, with
        RADAU5's error estimate LU_real^-1 (f + M Z E / h)). y0 must satisfy them.

    Attributes
    ----------
    status : {"running", "finished", "failed"}
    t, y : float, ndarray
        The time reached and the state there.
    t_old : float or None
        The time before the last step (None before the first).
    nfev, njev, nlu : int
        The evaluations of f (three per call of ``stages``), of the Jacobian, and the LU
        factorisations.
    """

    TOO_SMALL_STEP = "Required step size is less than spacing between numbers."

    def __init__(
        self,
        fun,
        t0,
        y0,
        t_bound,
        *,
        jac,
        stages,
        rtol,
        atol,
        first_step=None,
        controlled=None,
        mass=None,
    ):
        self._start(fun, t0, y0, t_bound)
        self.k = self.n if controlled is None else int(controlled)
        self.y_old = None
        self.rtol, self.atol = rtol, atol
        self._jac, self._stages = jac, stages
        self.f = self.fun(self.t, self.y)
        self.J = self._jac(self.t, self.y)
        self.njev, self.nlu = 1, 0
        if first_step is None:
            scale = atol + rtol * np.abs(self.y)
            d0, d1 = self._norm(self.y, scale), self._norm(self.f, scale)
            first_step = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        self.h_abs = min(float(first_step), abs(t_bound - t0))
        self.h_abs_old = self.error_norm_old = None
        self.newton_tol = max(10 * np.finfo(float).eps / rtol, min(0.03, rtol**0.5))
        self.sol = None
        self.current_jac = True
        self.LU_real = self.LU_complex = None
        self.mass = None if mass is None else np.asarray(mass, dtype=float)
        if self.mass is not None and self.mass.shape != (self.n,):
            raise ValueError(f"mass must be the diagonal, shape ({self.n},), got {self.mass.shape}")
        self.M = np.eye(self.n) if mass is None else np.diag(self.mass)  # the mass matrix

    def _start(self, fun, t0, y0, t_bound) -> None:
        """What :class:`scipy.integrate.OdeSolver`'s constructor sets, for real states."""
        y0 = np.asarray(y0)
        if np.iscomplexobj(y0):
            raise ValueError("y0 must be real, got a complex array")
        y0 = y0.astype(float, copy=False)
        if y0.ndim != 1:
            raise ValueError(f"y0 must be one-dimensional, got shape {y0.shape}")
        if not np.isfinite(y0).all():
            raise ValueError("y0 must be finite in every entry")
        self._fun = fun
        self.t_old, self.t, self.y, self.t_bound = None, t0, y0, t_bound
        self.direction = np.sign(t_bound - t0) if t_bound != t0 else 1
        self.n = self.y.size
        self.status = "running"
        self.nfev = self.njev = self.nlu = 0

    def fun(self, t, y) -> np.ndarray:
        """f(t, y) as a float array, counted in ``nfev``."""
        self.nfev += 1
        return np.asarray(self._fun(t, y), dtype=float)

    @property
    def step_size(self):
        """The length of the last step (None before the first)."""
        return None if self.t_old is None else np.abs(self.t - self.t_old)

    def step(self):
        """One step: None, or why it failed (``status`` then "failed")."""
        if self.status != "running":
            raise RuntimeError("Attempt to step on a failed or finished solver.")
        if self.n == 0 or self.t == self.t_bound:  # nothing to integrate
            self.t_old, self.t, self.status = self.t, self.t_bound, "finished"
            return None
        t = self.t
        success, message = self._step_impl()
        if not success:
            self.status = "failed"
        else:
            self.t_old = t
            if self.direction * (self.t - self.t_bound) >= 0:
                self.status = "finished"
        return message

    def dense_output(self):
        """The interpolant over the last step: y(t) for a time or an array of times."""
        if self.t_old is None:
            raise RuntimeError("Dense output is available after a successful step was made.")
        if self.n == 0 or self.t == self.t_old:
            return _Constant(self.t_old, self.t, self.y)
        return self.sol

    def retarget(self, t_bound: float) -> None:
        """Go on to a later ``t_bound``, keeping the step size, the Jacobian and its LUs."""
        self.t_bound = float(t_bound)
        self.status = "running"

    def _norm(self, x, scale) -> np.floating:
        """The RMS norm of x / scale over the controlled entries (the last axis)."""
        k = self.k
        r = (x / scale if k == self.n else x[..., :k] / scale[:k]).ravel()
        return np.sqrt(r @ r / r.size)  # a numpy float: a norm of 0 gives an infinite factor

    def _lu(self, A):
        self.nlu += 1
        return _factor(A)

    def _collocation(self, t, y, h, Z0, scale):
        """The simplified Newton iteration on the stages: (converged, n_iter, Z, rate)."""
        M_real, M_complex = MU_REAL / h, MU_COMPLEX / h
        W = TI @ Z0
        Z = Z0
        mass = 1.0 if self.mass is None else self.mass
        ts = t + h * C
        dW_norm_old = None
        rate = None
        for k in range(NEWTON_MAXITER):
            F = self._stages(ts, y + Z)
            self.nfev += 3
            if not np.all(np.isfinite(F)):
                break
            f_real = TI_REAL @ F - M_real * (mass * W[0])
            f_complex = TI_COMPLEX @ F - M_complex * (mass * (W[1] + 1j * W[2]))
            dW_real = _solve(self.LU_real, f_real)
            dW_complex = _solve(self.LU_complex, f_complex)
            dW = np.stack([dW_real, dW_complex.real, dW_complex.imag])
            dW_norm = self._norm(dW, scale)
            if dW_norm_old is not None:
                rate = dW_norm / dW_norm_old
            if rate is not None and (
                rate >= 1 or rate ** (NEWTON_MAXITER - k) / (1 - rate) * dW_norm > self.newton_tol
            ):
                break
            W = W + dW
            Z = T @ W
            if dW_norm == 0 or (rate is not None and rate / (1 - rate) * dW_norm < self.newton_tol):
                return True, k + 1, Z, rate
            dW_norm_old = dW_norm
        return False, k + 1, Z, rate

    def _step_impl(self):
        t, y, f = self.t, self.y, self.f
        rtol, atol = self.rtol, self.atol
        min_step = 10 * abs(np.nextafter(t, self.direction * np.inf) - t)
        h_abs, h_abs_old, error_norm_old = self.h_abs, self.h_abs_old, self.error_norm_old
        if h_abs < min_step:
            h_abs, h_abs_old, error_norm_old = min_step, None, None
        J, current_jac = self.J, self.current_jac
        rejected = False
        while True:
            if h_abs < min_step:
                return False, self.TOO_SMALL_STEP
            h = h_abs * self.direction
            t_new = t + h
            planned = h_abs  # a step cut short to land on t_bound does not shrink the next
            if self.direction * (t_new - self.t_bound) > -min_step:  # (or a few ulps short:
                t_new = self.t_bound  # the next step would be below the floor)
            h = t_new - t
            h_abs = abs(h)
            # the last step's polynomial predicts the stages, unless it would extrapolate far
            far = self.sol is None or h_abs > PREDICT_RANGE * abs(self.sol.t - self.sol.t_old)
            Z0 = np.zeros((3, self.n)) if far else self.sol(t + h * C).T - y
            scale = atol + np.abs(y) * rtol
            converged = False
            while not converged:
                if self.LU_real is None or self.LU_complex is None:
                    self.LU_real = self._lu(MU_REAL / h * self.M - J)
                    self.LU_complex = self._lu(MU_COMPLEX / h * self.M - J)
                converged, n_iter, Z, rate = self._collocation(t, y, h, Z0, scale)
                if not converged:
                    if current_jac:
                        break
                    J = self._jac(t, y)
                    self.njev += 1
                    current_jac = True
                    self.LU_real = self.LU_complex = None
            if not converged:
                h_abs *= 0.5
                self.LU_real = self.LU_complex = None
                continue
            y_new = y + Z[-1]
            ZE = E @ Z / h if self.mass is None else self.mass * (E @ Z) / h
            error = _solve(self.LU_real, f + ZE)
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            error_norm = self._norm(error, scale)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            if rejected and error_norm > 1:
                self.nfev += 1
                error = _solve(self.LU_real, self.fun(t, y + error) + ZE)
                error_norm = self._norm(error, scale)
            if error_norm > 1:
                factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
                h_abs *= max(MIN_FACTOR, safety * factor)
                self.LU_real = self.LU_complex = None
                rejected = True
            else:
                break
        recompute_jac = n_iter > 2 and rate > 1e-3
        factor = _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
        factor = min(MAX_FACTOR, safety * factor)
        if not recompute_jac and factor < 1.2:
            factor = 1.0
        else:
            self.LU_real = self.LU_complex = None
        f_new = self.fun(t_new, y_new)
        if recompute_jac:
            J = self._jac(t_new, y_new)
            self.njev += 1
            current_jac = True
        else:
            current_jac = False
        self.h_abs_old, self.error_norm_old = self.h_abs, error_norm
        self.h_abs = max(h_abs * factor, planned) if not rejected else h_abs * factor
        self.y_old, self.t_old = y, t
        self.t, self.y, self.f = t_new, y_new, f_new
        self.J, self.current_jac = J, current_jac
        self.sol = _Dense(t, t_new, y, Z.T @ P)
        return True, None


def _predict_factor(h_abs, h_abs_old, error_norm, error_norm_old):
    """Gustafsson's step-size factor, as in RADAU5."""
    if error_norm_old is None or h_abs_old is None or error_norm == 0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_norm_old / error_norm) ** 0.25
    with np.errstate(divide="ignore"):
        return min(1.0, multiplier) * error_norm**-0.25


class _Dense:
    """The collocation polynomial of the last step: y(t), shape (n,) or (n, len(t))."""

    def __init__(self, t_old, t, y_old, Q):
        self.t_old, self.t = t_old, t
        self.t_min, self.t_max = min(t, t_old), max(t, t_old)
        self.h, self.Q, self.y_old = t - t_old, Q, y_old

    def __call__(self, t):
        t = _times(t)
        x = (t - self.t_old) / self.h
        p = np.cumprod(np.repeat(x[None, ...], 3, axis=0), axis=0)
        y = self.Q @ p
        return y + (self.y_old[:, None] if y.ndim == 2 else self.y_old)


class _Constant:
    """The dense output of a step of length zero: y everywhere."""

    def __init__(self, t_old, t, y):
        self.t_old, self.t = t_old, t
        self.t_min, self.t_max = min(t, t_old), max(t, t_old)
        self.y = y

    def __call__(self, t):
        t = _times(t)
        return self.y if t.ndim == 0 else np.repeat(self.y[:, None], t.shape[0], axis=1)


def _times(t) -> np.ndarray:
    """A time or a 1-D array of times, as an array."""
    t = np.asarray(t)
    if t.ndim > 1:
        raise ValueError(f"t must be a float or a 1-D array, got shape {t.shape}")
    return t


def _factor(A: np.ndarray):
    """The LU factors of A by LAPACK's getrf, called directly: scipy.linalg.lu_factor's
    array wrappers cost more than the factorisation itself at these sizes (30-130)."""
    getrf, getrs = lapack.get_lapack_funcs(("getrf", "getrs"), (A,))
    lu, piv, info = getrf(A, overwrite_a=False)
    if info < 0:
        raise ValueError(f"illegal value in argument {-info} of LAPACK's getrf")
    return lu, piv, getrs  # (a singular factor, info > 0, shows as non-finite solutions)


def _solve(factors, b: np.ndarray) -> np.ndarray:
    """A solve with the factors of :func:`_factor` (LAPACK's getrs)."""
    lu, piv, getrs = factors
    x, info = getrs(lu, piv, b)
    if info != 0:
        raise LinAlgError(f"LAPACK's getrs failed (info = {info})")
    return x

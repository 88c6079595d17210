r"""The population behind several samples' fits: a normal random-effects model, by REML.

Each sample s has a fit of its own: fitted coordinates :math:`\hat u_s` (ln of the positive
parameters) with covariance :math:`C_s` (the Fisher information's inverse). In the normal
approximation of each sample's likelihood about its fit,

.. math:: \hat u_s \sim N(B^\mathsf{T} x_s,\; T + C_s), \qquad T = \mathrm{diag}(\tau^2),

where :math:`x_s` are the sample's covariates (1 and a dummy per non-reference level of each
factor), :math:`B` the population's coefficients (the mean of ln p for the reference group
and the shifts of the others) and :math:`\tau` the spread of ln p between samples (0 for a
shared parameter). For given :math:`\tau`, :math:`B` is the generalised least-squares
estimate, with covariance :math:`H^{-1}`, :math:`H = \sum_s A_s^\mathsf{T} V_s^{-1} A_s`
(:math:`A_s` the design of sample s, :math:`V_s = T + C_s`); :math:`\tau` maximises the
restricted likelihood (REML: Patterson & Thompson 1971, the usual estimate of a
random-effects spread, less biased than maximum likelihood for a few samples),

.. math:: -2\ell_R(\tau) = \sum_s \left[\ln\det V_s + r_s^\mathsf{T} V_s^{-1} r_s\right]
          + \ln\det H, \qquad r_s = \hat u_s - A_s \hat B(\tau).

The intervals: Student's t with n - k degrees of freedom (n samples, k coefficients) on
:math:`H^{-1}` for the coefficients; the profile of :math:`\ell_R` for each spread (the
points where :math:`-2\ell_R` rises by the chi-square quantile of one degree of freedom,
the lower end 0 where it does not rise that much).

This module is numbers only (no forward runs): :mod:`poromech.fitting.population` feeds it
the samples' fits and uses its estimate as each sample's prior.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize
from scipy.special import stdtrit

__all__ = ["Hyper", "estimate"]

#: The spreads searched, in the fitted coordinate (ln p): a factor 1.000001 to e^10.
TAU_RANGE = (1e-6, 10.0)
#: A variance standing for "the data do not identify it" (an unidentified parameter's).
UNIDENTIFIED = 1e8
#: The rise of -2 ln L_R that bounds a spread's 95 % interval (chi-square, 1 dof).
CHI2_95 = 3.841458820694124
LEVEL = 0.95


@dataclass(frozen=True)
class Hyper:
    """The population's estimate, in the fitted coordinates.

    Attributes
    ----------
    coefficients : ndarray
        (k, p): row 0 the reference group's mean, the others the factors' shifts.
    covariance : ndarray
        (k p, k p): of ``coefficients.ravel()``.
    tau : ndarray
        (p,): the spreads (0 where fixed).
    tau_ci95 : ndarray
        (p, 2): their 95 % intervals (0, 0 where fixed).
    quantile : float
        Student's t quantile of the coefficients' intervals.
    deviance : float
        -2 ln L_R at the estimate.
    """

    coefficients: np.ndarray
    covariance: np.ndarray
    tau: np.ndarray
    tau_ci95: np.ndarray
    quantile: float
    deviance: float

    def mean(self, x) -> np.ndarray:
        """The population mean (p,) for covariates x (k,)."""
        return np.asarray(x, dtype=float) @ self.coefficients

    def coefficient_ci95(self) -> np.ndarray:
        """(k, p, 2): the 95 % intervals of the coefficients."""
        se = np.sqrt(np.diag(self.covariance)).reshape(self.coefficients.shape)
        q = self.quantile * se
        return np.stack([self.coefficients - q, self.coefficients + q], axis=-1)


def _clean(C: np.ndarray) -> np.ndarray:
    """The samples' covariances with an unidentified parameter's variance as UNIDENTIFIED
    (and its correlations 0), symmetrised."""
    C = np.array(C, dtype=float)
    for c in C:
        bad = ~np.isfinite(np.diag(c))
        c[~np.isfinite(c)] = 0.0
        c[bad, :] = 0.0
        c[:, bad] = 0.0
        c[bad, bad] = UNIDENTIFIED
        np.fill_diagonal(c, np.maximum(np.diag(c), 0.0))
    return 0.5 * (C + np.transpose(C, (0, 2, 1)))


def _gls(tau, U, C, X):
    """B(tau), H, and -2 ln L_R at tau."""
    n, p = U.shape
    k = X.shape[1]
    T = np.diag(np.asarray(tau, dtype=float) ** 2)
    H = np.zeros((k * p, k * p))
    g = np.zeros(k * p)
    logdet = 0.0
    inverses = []
    for s in range(n):
        V = T + C[s]
        L = np.linalg.cholesky(V)
        logdet += 2.0 * np.sum(np.log(np.diag(L)))
        Vi = np.linalg.inv(V)
        inverses.append(Vi)
        A = np.kron(X[s][None, :], np.eye(p))
        H += A.T @ Vi @ A
        g += A.T @ Vi @ U[s]
    beta = np.linalg.solve(H, g)
    quad = 0.0
    for s in range(n):
        A = np.kron(X[s][None, :], np.eye(p))
        r = U[s] - A @ beta
        quad += r @ inverses[s] @ r
    sign, logdet_h = np.linalg.slogdet(H)
    return beta.reshape(k, p), H, logdet + quad + logdet_h


def estimate(U, C, X, spread) -> Hyper:
    """The population's coefficients and spreads from the samples' fits.

    Parameters
    ----------
    U : array_like
        (n, p): the samples' fitted coordinates.
    C : array_like
        (n, p, p): their covariances (inf or NaN where a parameter is not identified).
    X : array_like
        (n, k): the samples' covariates (column 0 all ones).
    spread : array_like of bool
        (p,): which parameters have a spread to estimate (False: shared, tau = 0).
    """
    U, C, X = np.asarray(U, dtype=float), _clean(C), np.asarray(X, dtype=float)
    if not np.all(np.isfinite(U)):
        raise ValueError("the samples' fitted coordinates must be finite (a fit that failed?)")
    spread = np.asarray(spread, dtype=bool)
    n, p = U.shape
    k = X.shape[1]
    if n <= k:
        raise ValueError(
            f"{n} samples for {k} population coefficients (a mean and the covariates' "
            "shifts): a population needs more samples than coefficients"
        )
    free = np.flatnonzero(spread)
    lo, hi = (math.log(v) for v in TAU_RANGE)

    def tau_of(z):
        tau = np.zeros(p)
        tau[free] = np.exp(z)
        return tau

    def dev(z):
        return _gls(tau_of(z), U, C, X)[2]

    if free.size:
        # a start from the spread of the estimates beyond their own errors (moments)
        resid = U - X @ np.linalg.lstsq(X, U, rcond=None)[0]
        excess = resid[:, free].var(axis=0) * n / (n - k) - np.median(C[:, free, free], axis=0)
        starts = [np.log(np.sqrt(np.clip(excess, TAU_RANGE[0] ** 2, TAU_RANGE[1] ** 2)))]
        starts.append(np.full(free.size, math.log(0.3)))
        best = None
        for z0 in starts:
            res = minimize(dev, z0, method="L-BFGS-B", bounds=[(lo, hi)] * free.size)
            if best is None or res.fun < best.fun:
                best = res
        z = best.x
    else:
        z = np.zeros(0)
    tau = tau_of(z)
    tau[tau <= TAU_RANGE[0] * 1.0001] = 0.0  # (at the floor: no spread seen)
    B, H, d0 = _gls(tau_of(z), U, C, X)
    ci = np.zeros((p, 2))
    for i, j in enumerate(free):
        ci[j] = _profile(dev, z, i, d0, (lo, hi))
    q = float(stdtrit(n - k, 0.5 + 0.5 * LEVEL))
    return Hyper(B, np.linalg.inv(H), tau, ci, q, float(d0))


def _profile(dev, z, i, d0, box) -> tuple[float, float]:
    """The 95 % interval of spread i from the profile of -2 ln L_R (the other spreads
    refitted at each value)."""
    lo, hi = box
    others = [m for m in range(z.size) if m != i]

    def rise(zi):
        if not others:
            return dev(np.array([zi])) - d0 - CHI2_95

        def f(w):
            full = np.empty(z.size)
            full[others] = w
            full[i] = zi
            return dev(full)

        res = minimize(f, z[others], method="L-BFGS-B", bounds=[box] * len(others))
        return res.fun - d0 - CHI2_95

    ends = []
    for bound in (lo, hi):
        if rise(bound) < 0:
            ends.append(0.0 if bound == lo else math.inf)
        else:
            a, b = (bound, z[i]) if bound == lo else (z[i], bound)
            ends.append(math.exp(brentq(rise, a, b)))
    return ends[0], ends[1]


def log_likelihood(B, tau, U, C, X) -> np.ndarray:
    """ln L(B, tau) of the normal model (up to a constant), for many (B, tau) at once:
    ``B`` (w, k, p) and ``tau`` (w, p) give (w,); -1/2 sum_s [ln det V_s + r_s^T V_s^-1 r_s]."""
    B, tau = np.asarray(B, dtype=float), np.asarray(tau, dtype=float)
    U, C, X = np.asarray(U, dtype=float), _clean(C), np.asarray(X, dtype=float)
    V = C[None, :, :, :] + (tau[:, None, :, None] ** 2) * np.eye(U.shape[1])  # (w, n, p, p)
    r = U[None] - np.einsum("sk,wkp->wsp", X, B)  # (w, n, p)
    sign, logdet = np.linalg.slogdet(V)
    quad = np.einsum("wsp,wsp->ws", r, np.linalg.solve(V, r[..., None])[..., 0])
    out = -0.5 * np.sum(logdet + quad, axis=1)
    return np.where(np.all(sign > 0, axis=1), out, -np.inf)


def conditional(B, tau, U, C, X, rng) -> np.ndarray:
    """Draws of each sample's coordinates given the population (B, tau), in the normal
    approximation: u_s ~ N(m_s, W_s), W_s = (C_s^-1 + T^-1)^-1, m_s = W_s (C_s^-1 u_s +
    T^-1 B^T x_s); a coordinate without spread (tau = 0) is its mean B^T x_s. ``B`` (w, k, p)
    and ``tau`` (w, p) give (w, n, p)."""
    B, tau = np.asarray(B, dtype=float), np.asarray(tau, dtype=float)
    U, C, X = np.asarray(U, dtype=float), _clean(C), np.asarray(X, dtype=float)
    w, (n, p) = B.shape[0], U.shape
    mean = np.einsum("sk,wkp->wsp", X, B)
    out = np.array(np.broadcast_to(mean, (w, n, p)))
    free = tau > 0  # (w, p)
    Ci = np.linalg.inv(C)  # (n, p, p)
    for i in range(w):
        f = np.flatnonzero(free[i])
        if not f.size:
            continue
        Ti = np.diag(1.0 / tau[i, f] ** 2)
        for s in range(n):
            # the free coordinates given the held ones at their mean
            A = Ci[s][np.ix_(f, f)] + Ti
            W = np.linalg.inv(A)
            W = 0.5 * (W + W.T)
            held = np.flatnonzero(~free[i])
            b = Ci[s][np.ix_(f, f)] @ U[s, f] + Ti @ mean[i, s, f]
            if held.size:
                b -= Ci[s][np.ix_(f, held)] @ (mean[i, s, held] - U[s, held])
            m = W @ b
            out[i, s, f] = rng.multivariate_normal(m, W)
    return out

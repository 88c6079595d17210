"""The objective of a fit: weighted residuals of every experiment, their Jacobian, the noise.

The residual of point i of experiment e is (y_i(u) - d_i)/sigma_i, with y the forward
model (:mod:`poromech.fitting.forward`) at the fitted coordinates u. A forward run that
fails counts as a poor fit: the points it did not reach get the residual
:data:`PENALTY`, so that the optimiser turns away from such trial parameters and carries on.

Noise levels that are not given are estimated: first from the data alone, by the
difference-based estimator of Gasser, Sroka & Jennen-Steinmetz (1986) (how far each point
lies from the line through its neighbours), then from the fit's residuals,
sigma_e^2 = SSR_e / (n_e - p n_e / N), with the p free parameters shared among the N points.
"""

from __future__ import annotations

import math

import numpy as np

from poromech.fitting.forward import Counter, Outcome, evaluate, jacobian
from poromech.fitting.parameters import FreeParameter, apply

__all__ = ["PENALTY", "Objective", "noise_from_data"]

#: Residual (in units of sigma) of a point that a failed forward run did not reach.
PENALTY = 1e6
#: A transient run may take this many times the law evaluations of the first run of its
#: experiment that succeeded (and at least BUDGET_FLOOR) before it is stopped as a failure.
BUDGET_FACTOR = 10
BUDGET_FLOOR = 5_000


def noise_from_data(x: np.ndarray, y: np.ndarray) -> float:
    """The noise level of smooth data y(x), from the data alone (Gasser et al. 1986).

    Each interior point's distance from the straight line through its neighbours,
    scaled to the noise's standard deviation; exact for linear trends, biased upwards by
    curvature the sampling does not resolve. Returns 0 for fewer than three points.
    """
    order = np.argsort(x, kind="stable")
    x, y = np.asarray(x, dtype=float)[order], np.asarray(y, dtype=float)[order]
    if x.size < 3:
        return 0.0
    x0, x1, x2 = x[:-2], x[1:-1], x[2:]
    width = x2 - x0
    ok = width > 0
    if not ok.any():
        return float(np.std(y))
    a = (x2[ok] - x1[ok]) / width[ok]
    b = (x1[ok] - x0[ok]) / width[ok]
    eps = a * y[:-2][ok] + b * y[2:][ok] - y[1:-1][ok]
    return float(math.sqrt(np.mean(eps * eps / (a * a + b * b + 1.0))))


class Objective:
    """Residuals and Jacobian of a fit, evaluated at fitted coordinates u (cached at the last u).

    Parameters
    ----------
    model : Model
        Carries the fixed parameters (and the starting values of the free ones).
    params : tuple of FreeParameter
    experiments : tuple of Experiment
    sigma : list of ndarray
        The noise level of each experiment's points (given or estimated).
    solver : dict
        Options of :func:`poromech.solve`.
    prior : (mean, width) of ndarray, optional
        A normal prior on the fitted coordinates (a population's, in a population fit:
        :mod:`poromech.fitting.population`): each coordinate j with a finite width adds the
        residual (u_j - mean_j)/width_j after the data's (``size`` counts the data only).
    """

    def __init__(
        self, model, params: tuple[FreeParameter, ...], experiments, sigma, solver, prior=None
    ):
        self.model = model
        self.params = params
        self.experiments = tuple(experiments)
        self.sigma = [np.asarray(s, dtype=float) for s in sigma]
        self.solver = dict(solver)
        self.counter = Counter()
        self.notes: list[str] = []
        sizes = [e.size for e in self.experiments]
        ends = np.cumsum([0, *sizes])
        self.slices = [slice(int(a), int(b)) for a, b in zip(ends[:-1], ends[1:], strict=True)]
        self.size = int(ends[-1])
        self.nfev = 0
        self.njev = 0
        self._key = None
        self._outcomes: list[Outcome] = []
        self._model = None
        self._slopes = None
        self._last = None  # (u, response, unweighted slopes) of the last full slopes
        self._differenced = None
        #: Carry the differenced columns by Broyden's update instead of new differences.
        self.secant = False
        self.budgets: list[int | None] = [None] * len(self.experiments)
        self.prior = None
        if prior is not None:
            mean, width = (np.asarray(a, dtype=float) for a in prior)
            rows = np.flatnonzero(np.isfinite(width))
            self.prior = (rows, mean[rows], width[rows])

    def values(self, u) -> list[float]:
        """The SI values of the free parameters at u."""
        return [float(p.from_fitted(x)) for p, x in zip(self.params, u, strict=True)]

    def model_at(self, u):
        """The model at u (None if the parameters are refused)."""
        self.outcomes(u)
        return self._model

    def outcomes(self, u) -> list[Outcome]:
        """The forward outcome of every experiment at u."""
        u = np.asarray(u, dtype=float)
        key = u.tobytes()
        if key == self._key:
            return self._outcomes
        try:
            model = apply(self.model, self.params, self.values(u))
        except ValueError as exc:
            model = None
            outs = [Outcome(np.full(e.size, np.nan), None, str(exc)) for e in self.experiments]
        else:
            outs = [
                evaluate(model, e, self.solver, self.counter, b)
                for e, b in zip(self.experiments, self.budgets, strict=True)
            ]
            for i, o in enumerate(outs):
                if self.budgets[i] is None and o.failure is None and o.work:
                    self.budgets[i] = max(BUDGET_FLOOR, BUDGET_FACTOR * o.work)
        self._key, self._outcomes, self._model = key, outs, model
        return outs

    def feasible(self, u) -> bool:
        """Whether every forward run succeeds at u."""
        return all(o.failure is None for o in self.outcomes(u))

    def residuals(self, u) -> np.ndarray:
        """The weighted residuals at u; :data:`PENALTY` where a failed run did not reach."""
        self.nfev += 1
        r = self._residuals(self.outcomes(u))
        if self.prior is None:
            return r
        rows, mean, width = self.prior
        return np.concatenate([r, (np.asarray(u, dtype=float)[rows] - mean) / width])

    def _residuals(self, outs) -> np.ndarray:
        r = np.empty(self.size)
        for e, o, s, sl in zip(self.experiments, outs, self.sigma, self.slices, strict=True):
            with np.errstate(invalid="ignore"):
                part = (o.values - e.data) / s
            r[sl] = np.where(np.isfinite(part), part, PENALTY)
        return r

    def cost(self, u) -> float:
        """Half the sum of the squared residuals (what least squares minimises)."""
        r = self.residuals(u)
        return 0.5 * float(r @ r)

    def jacobian(self, u, columns=None) -> np.ndarray:
        """d residuals / d u at u, shape (N, p) (or the given columns only).

        Fresh slopes (exact columns, finite differences) unless :attr:`secant` is set: then
        the differenced columns are carried from the last slopes by Broyden's update
        (:meth:`_secant_update`), which costs no runs. The unweighted slopes at the last u
        are kept, so that new weights (re-estimated noise levels) cost no runs either.
        """
        self.njev += 1
        uu = np.asarray(u, dtype=float)
        key = (uu.tobytes(), None if columns is None else tuple(columns))
        cached = self._slopes is not None and self._slopes[0] == key
        if not cached or (not self.secant and not self._slopes[2]):
            updated = self._secant_update(uu) if self.secant and columns is None else None
            fresh = updated is None
            slopes = self._unweighted(uu, columns) if fresh else updated
            self._slopes = (key, slopes, fresh)
            if columns is None:
                self._last = (uu, self._stacked(uu), slopes)
        slopes = self._slopes[1]
        out = np.zeros((self.size, slopes.shape[1]))
        for s, sl in zip(self.sigma, self.slices, strict=True):
            out[sl] = slopes[sl] / s[:, None]
        if self.prior is None:
            return out
        rows, _, width = self.prior
        cols = list(range(len(self.params))) if columns is None else list(columns)
        extra = np.zeros((rows.size, len(cols)))
        for i, (j, w) in enumerate(zip(rows, width, strict=True)):
            if j in cols:
                extra[i, cols.index(j)] = 1.0 / w
        return np.vstack([out, extra])

    def _stacked(self, u) -> np.ndarray:
        return np.concatenate([o.values for o in self.outcomes(u)])

    def _unweighted(self, u, columns, differences: bool = True) -> np.ndarray:
        outs = self.outcomes(u)
        model = self._model
        params = self.params if columns is None else tuple(self.params[j] for j in columns)
        out = np.zeros((self.size, len(params)))
        self._differenced = np.zeros((self.size, len(params)), dtype=bool)
        if model is None:
            return out
        sub = u if columns is None else u[list(columns)]
        for e, o, sl, b in zip(self.experiments, outs, self.slices, self.budgets, strict=True):
            if o.failure is not None:
                continue  # no slope at a failed point: the optimiser never accepts one
            jac, notes, diff = jacobian(
                model, params, sub, e, o, self.solver, self.counter, b, differences
            )
            for note in notes:
                if note not in self.notes:
                    self.notes.append(note)
            out[sl] = jac
            self._differenced[sl] = diff
        return out

    def _secant_update(self, u) -> np.ndarray | None:
        """The slopes at u with the differenced columns updated from the last slopes.

        The exact columns are taken at u; the differenced block D is corrected so that the
        slopes reproduce the change of the response since the last u (Broyden 1965):
        D += (dy - E du_E - D du_D) du_D^T / |du_D|^2. None where that cannot be done (no
        last slopes, a failed run, no move in the differenced coordinates).
        """
        if self._last is None or any(o.failure for o in self.outcomes(u)):
            return None
        u0, y0, old = self._last
        du = u - u0
        new = self._unweighted(u, None, differences=False)
        diff = self._differenced
        cols = np.any(diff, axis=0)
        if not cols.any():
            return new
        dd = np.where(cols, du, 0.0)
        norm = float(dd @ dd)
        if norm == 0.0:
            return None
        dy = self._stacked(u) - y0
        slopes = np.where(diff, old, new)
        miss = dy - slopes @ du
        slopes = slopes + np.where(diff, np.outer(miss, dd) / norm, 0.0)
        return slopes

    def ssr(self, u) -> list[float]:
        """The sum of squared unweighted residuals of each experiment at u."""
        out = []
        for e, o in zip(self.experiments, self.outcomes(u), strict=True):
            d = o.values - e.data
            out.append(float(d @ d) if np.all(np.isfinite(d)) else math.inf)
        return out

"""FitResult: the fitted parameters with their uncertainty, the fit's statistics, its report.

In the manner of lmfit's ``MinimizerResult``: values, standard errors, covariance,
correlations and intervals, with the statistics (chi-square, AIC, BIC), in one immutable
object; all values in SI.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from poromech.fitting.statistics import (
    LEVEL,
    deviance,
    identifiability_warnings,
    lack_of_fit_warnings,
    quantile,
    uncertainty,
)

__all__ = ["FitResult", "build_result"]


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class FitResult:
    """The result of :func:`poromech.fit`.

    Attributes
    ----------
    model : Model
        The model at the fitted parameters.
    material : Material
        Its material: the fitted values of the free parameters, the given ones of the rest.
    experiments : tuple of Experiment
        The data fitted.
    free : tuple of str
        The names of the free parameters, in order.
    params, init : dict
        The fitted and the starting values, SI, by name.
    stderr : dict
        Standard errors, SI (by the delta method for the log-space parameters); inf
        for a parameter the data do not identify.
    ci95 : dict
        The 95 % interval (lo, hi) of each parameter, SI: from the Fisher information
        (``ci_method == "fisher"``) or the profile likelihood (``"profile"``).
    ci_method : {"fisher", "profile"}
    covariance, correlation : ndarray
        (p, p), SI, in the order of ``free``; NaN rows for unidentified parameters.
    best_fit : tuple of ndarray
        The model's response at each experiment's points, SI.
    residuals : ndarray
        The weighted residuals (y - d)/sigma of every point, experiments in order.
    sigma : tuple of ndarray
        The noise level of each experiment's points, given or estimated.
    sigma_estimated : tuple of bool
    chisqr, redchi : float
        sum of squared residuals, and over ``nfree``.
    loglike, aic, bic : float
        The maximised Gaussian log-likelihood, and AIC = 2k - 2 ln L,
        BIC = k ln N - 2 ln L, with k the free parameters plus the noise levels estimated.
    ndata, nvarys, nfree : int
        The points N, free parameters p, and N - p.
    success : bool
    message : str
    nfev, njev : int
        Evaluations of the residuals and of the Jacobian.
    nsolves, nfailed : int
        Forward runs made (including those of finite differences), and those that failed.
    solve_time, time : float
        Time in the forward runs, and of the whole fit [s].
    warnings : tuple of str
        Parameters the data do not identify (zero information, a combination only, a
        large error, a correlation near one, a flat profile), a changed start, a fit
        that did not converge.
    """

    model: object
    material: object
    experiments: tuple
    free: tuple[str, ...]
    params: dict[str, float]
    init: dict[str, float]
    stderr: dict[str, float]
    ci95: dict[str, tuple[float, float]]
    ci_method: str
    covariance: np.ndarray
    correlation: np.ndarray
    best_fit: tuple[np.ndarray, ...]
    residuals: np.ndarray
    sigma: tuple[np.ndarray, ...]
    sigma_estimated: tuple[bool, ...]
    chisqr: float
    redchi: float
    loglike: float
    aic: float
    bic: float
    ndata: int
    nvarys: int
    nfree: int
    success: bool
    message: str
    nfev: int
    njev: int
    nsolves: int
    nfailed: int
    solve_time: float
    time: float
    warnings: tuple[str, ...]
    parameters: tuple = field(repr=False, default=())
    coordinates: np.ndarray = field(repr=False, default=None)
    fitted_covariance: np.ndarray = field(repr=False, default=None)
    solver: dict = field(repr=False, default_factory=dict)
    quantile: float = field(repr=False, default=1.959963984540054)

    def _repr_html_(self) -> str:
        """The fit as an HTML table with its figure, for Jupyter."""
        from poromech import display

        return display.fit_html(self)

    def report(self, format: str = "text") -> str:
        """The fit as text (``"text"``, in the manner of lmfit's fit_report) or ``"markdown"``."""
        from poromech.fitting.report import report

        return report(self, format)

    def plot(self, fig=None):
        """A figure of the data, the fit and the residuals, a column per experiment."""
        from poromech.plot.fits import plot_fit

        return plot_fit(self, fig)

    def predict(self, test, t=None, *, observed: str | None = None, level: float = LEVEL):
        """The response to another test, with a band propagated from the covariance.

        See :func:`poromech.fitting.predict`.
        """
        from poromech.fitting.predict import predict

        return predict(self, test, t, observed=observed, level=level)

    def split(self, values) -> tuple[np.ndarray, ...]:
        """An array over all points (``residuals``) cut into one per experiment."""
        ends = np.cumsum([0, *(e.size for e in self.experiments)])
        return tuple(np.asarray(values)[a:b] for a, b in zip(ends[:-1], ends[1:], strict=True))


def build_result(obj, ls, estimated, warnings, ci: str, started: float):
    """The FitResult of a finished fit: the objective, least_squares' result and notes."""
    from poromech.fitting.parameters import current
    from poromech.fitting.profile import profile_intervals

    u = np.asarray(ls.x, dtype=float)
    outs = obj.outcomes(u)
    r = obj.residuals(u)[: obj.size]  # the data's (a prior's rows follow them)
    J = obj.jacobian(u)  # with a prior's rows: the covariance is the posterior's
    unc = uncertainty(J)
    names = tuple(p.name for p in obj.params)
    values = obj.values(u)
    n, p = obj.size, len(names)
    nfree = n - p
    q = quantile(nfree, any(estimated))
    warnings = list(warnings)
    warnings += identifiability_warnings(names, obj.params, unc)
    warnings += obj.notes
    stderr, ci95 = {}, {}
    for j, par in enumerate(obj.params):
        se = unc.stderr[j]
        if not np.isfinite(se):
            stderr[par.name] = math.inf
            ci95[par.name] = (par.lower, par.upper)
            continue
        lo_u, hi_u = u[j] - q * se, u[j] + q * se
        lo_b, hi_b = par.fitted_bounds
        with np.errstate(over="ignore"):  # a log-space interval wider than floats reach: inf
            stderr[par.name] = float(values[j] * se if par.log else se)
            ci95[par.name] = (
                float(par.from_fitted(max(lo_u, lo_b))),
                float(par.from_fitted(min(hi_u, hi_b))),
            )
        at = [b for b, v in (("lower", lo_b), ("upper", hi_b)) if abs(u[j] - v) < 1e-9]
        if at:
            warnings.append(
                f"{par.name} = {values[j]:.4g} is at its {at[0]} bound: the fit would go "
                "further, and its interval is not reliable"
            )
    if ci == "profile":
        intervals, notes = profile_intervals(obj, u, unc.stderr, estimated)
        ci95.update(intervals)
        warnings += notes
    scale = np.array([v if par.log else 1.0 for v, par in zip(values, obj.params, strict=True)])
    with np.errstate(invalid="ignore"):
        cov_si = unc.covariance * np.outer(scale, scale)
    res_parts = [r[sl] for sl in obj.slices]
    warnings += lack_of_fit_warnings(
        float(r @ r), nfree, res_parts, estimated, [e.name for e in obj.experiments]
    )
    ssr = obj.ssr(u)
    dev = deviance(ssr, [e.size for e in obj.experiments], obj.sigma, res_parts, estimated)
    k = p + sum(estimated)
    counter = obj.counter
    return FitResult(
        model=obj.model_at(u),
        material=obj.model_at(u).material,
        experiments=obj.experiments,
        free=names,
        params=dict(zip(names, values, strict=True)),
        init={par.name: current(obj.model, par.name, par.owner) for par in obj.params},
        stderr=stderr,
        ci95=ci95,
        ci_method=ci,
        covariance=_frozen(cov_si),
        correlation=_frozen(unc.correlation),
        best_fit=tuple(_frozen(o.values) for o in outs),
        residuals=_frozen(r),
        sigma=tuple(_frozen(s) for s in obj.sigma),
        sigma_estimated=tuple(estimated),
        chisqr=float(r @ r),
        redchi=float(r @ r) / nfree,
        loglike=-0.5 * dev,
        aic=dev + 2.0 * k,
        bic=dev + k * math.log(n),
        ndata=n,
        nvarys=p,
        nfree=nfree,
        success=bool(ls.success),
        message=str(ls.message),
        nfev=obj.nfev,
        njev=obj.njev,
        nsolves=counter.solves,
        nfailed=counter.failures,
        solve_time=counter.seconds,
        time=time.perf_counter() - started,
        warnings=tuple(dict.fromkeys(warnings)),
        parameters=obj.params,
        coordinates=_frozen(u),
        fitted_covariance=_frozen(unc.covariance),
        solver=dict(obj.solver),
        quantile=q,
    )

"""Prediction with uncertainty: the fitted model's response to another test, with a band.

The band is the parameters' uncertainty carried to the response linearly:
var y_i = g_i^T C g_i, with g_i = d y_i / d u the slopes of the response in the fitted
coordinates (taken as in the fit: exactly along the material's scales where that holds,
by finite differences otherwise) and C the covariance of the fitted coordinates. It is
the uncertainty of the model's curve (a confidence band), not of a new measurement,
which would add the noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from poromech.fitting.experiment import (
    OBSERVABLES,
    Experiment,
    _check_steady,
    _times,
    default_observed,
    inputs,
)
from poromech.fitting.forward import evaluate, jacobian
from poromech.fitting.statistics import LEVEL, quantile
from poromech.problems import Consolidation, FluidDriven
from poromech.problems.cavity import UnconfinedCompression
from poromech.problems.protocols import Protocol

__all__ = ["Prediction", "predict"]


@dataclass(frozen=True)
class _Request:
    problem: object
    t: np.ndarray | None
    observed: str
    size: int
    name: str = "the prediction"


@dataclass(frozen=True, eq=False)
class Prediction:
    """The predicted response to a test, with its band.

    Attributes
    ----------
    problem : Consolidation, FluidDriven or Protocol
    t : ndarray or None
        The times [s]; None for a steady test.
    observed : str
        The quantity predicted.
    value : ndarray
        At the fitted parameters, SI.
    stderr : ndarray
        Its standard error from the parameters' covariance (inf where it depends on a
        parameter the data did not identify).
    lower, upper : ndarray
        The band value -+ q stderr.
    level : float
        Its confidence level.
    """

    problem: object
    t: np.ndarray | None
    observed: str
    value: np.ndarray
    stderr: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    level: float

    def covers(self, values) -> np.ndarray:
        """Whether each of ``values`` lies in the band."""
        v = np.asarray(values, dtype=float)
        return (self.lower <= v) & (v <= self.upper)


def predict(result, test, t=None, *, observed: str | None = None, level: float = LEVEL):
    """The fitted model's response to ``test``, with a band from the fit's covariance.

    Parameters
    ----------
    result : FitResult
    test : Experiment, Consolidation, FluidDriven or Protocol
        Another test: its problem (an Experiment's times and quantity are used).
    t : array_like, optional
        The times [s] of a transient test; omit for a steady test (constant loads, with
        arrays for several points).
    observed : str, optional
        The quantity to predict (default: the deflection under load control, the load
        under displacement control, the flux or pressure drop not imposed).
    level : float
        Confidence level of the band, in (0, 1).

    Returns
    -------
    Prediction

    Raises
    ------
    ValueError
        For bad times, an unknown quantity or level.
    SolverError
        If the forward model fails at the fitted parameters.
    """
    if isinstance(test, Experiment):
        problem, t, observed = test.problem, test.t, observed or test.observed
    elif isinstance(test, Consolidation | FluidDriven | Protocol | UnconfinedCompression):
        problem = test
    else:
        raise ValueError(f"test must be an Experiment or a problem, got {test!r}")
    observed = observed or default_observed(problem)
    if observed not in OBSERVABLES:
        raise ValueError(f"unknown observed {observed!r}; choose one of {', '.join(OBSERVABLES)}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must lie in (0, 1), got {level!r}")
    if t is not None:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        t = _times(t, t.size, observed)
        size = t.size
    else:
        size = max(int(np.size(v)) for v in inputs(problem).values()) if inputs(problem) else 1
        _check_steady(problem, size, observed)
    request = _Request(problem, t, observed, size)
    model = result.model
    base = evaluate(model, request, result.solver)
    if base.failure is not None:
        from poromech.solver import SolverError

        raise SolverError(f"the prediction's forward run failed: {base.failure}", 0.0, None,
                          "model")  # fmt: skip
    g, _, _ = jacobian(
        model, result.parameters, np.asarray(result.coordinates), request, base, result.solver
    )
    cov = np.asarray(result.fitted_covariance)
    finite = np.isfinite(np.diag(cov))
    var = np.einsum("ij,jk,ik->i", g[:, finite], cov[np.ix_(finite, finite)], g[:, finite])
    stderr = np.sqrt(np.maximum(var, 0.0))
    depends = np.any(np.abs(g[:, ~finite]) > 0, axis=1) if (~finite).any() else False
    stderr = np.where(depends, np.inf, stderr)
    estimated = any(result.sigma_estimated)
    q = quantile(result.nfree, estimated, level)
    value = base.values
    return Prediction(problem, t, observed, value, stderr, value - q * stderr, value + q * stderr,
                      level)  # fmt: skip

"""Fitting material parameters to measured data, with their uncertainty, and model choice.

The question a lab brings: *what are my material's parameters, how sure are we, and
which model describes it?*

* :class:`Experiment` -- one test: its loading (a problem) and the measured response, from
  arrays (SI or pint), a CSV file with units in its headers, or an xarray Dataset; transient
  (creep, relaxation, protocols) or steady (permeation, equilibrium stress-strain).
* :func:`fit` -- the parameters of a model from one experiment or several jointly, by
  weighted least squares, positive parameters in log space, failures of the forward
  model counted as poor fits; an optional global first stage.
* :class:`FitResult` -- values, standard errors, covariance, correlation, 95 % intervals
  (Fisher or profile likelihood), residuals, chi-square, AIC, BIC, warnings for
  parameters the data cannot identify, the fitted material, a report and a figure.
* :func:`compare_models` -- several models fitted to the same data, ranked by AIC or BIC.
* :meth:`FitResult.predict` -- another test predicted, with a band from the covariance.
* :func:`fit_population` -- several samples at once, each positive parameter log-normal
  across them (partially pooled, shared or per sample, shifted by group covariates).
* :func:`~poromech.fitting.posterior.sample_posterior` -- the Bayesian posterior (emcee).

Modules
-------
experiment
    :class:`Experiment` and its sources.
parameters
    The free parameters: names, fitted coordinates, bounds, setting them on a model.
forward
    The model's response at the data points, and its slopes (exact along the material's
    scales, finite differences otherwise).
objective
    Weighted residuals, their Jacobian, failures as penalties, the noise estimates.
fitter
    :func:`fit`: starts, the global stage, least squares, re-weighting.
statistics
    Covariance, identifiability, intervals, likelihood.
profile
    Profile-likelihood intervals.
result, report, figure
    :class:`FitResult`, its text and markdown report, its figure.
document
    The written report: a markdown document and a self-contained HTML page with the figure
    (what ``poromech fit`` writes).
compare
    :func:`compare_models` and :class:`ModelComparison`.
predict
    :func:`predict` and :class:`Prediction`.
population, hierarchy
    :func:`fit_population` (several samples, their parameters drawn from a population:
    partial pooling by empirical Bayes) and the population's estimate (REML).
"""

from poromech.fitting.compare import ModelComparison, compare_models
from poromech.fitting.experiment import OBSERVABLES, Experiment
from poromech.fitting.fitter import FIT_SOLVER, fit
from poromech.fitting.population import PopulationFit, fit_population
from poromech.fitting.predict import Prediction, predict
from poromech.fitting.result import FitResult

__all__ = [
    "FIT_SOLVER",
    "OBSERVABLES",
    "Experiment",
    "FitResult",
    "ModelComparison",
    "PopulationFit",
    "Prediction",
    "compare_models",
    "fit",
    "fit_population",
    "predict",
]

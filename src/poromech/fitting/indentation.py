"""Fitting force-relaxation indentation data: the shear modulus, the drained Poisson ratio
and the diffusivity of a gel, with intervals (:func:`fit_indentation`).

The forward model is the small-strain master-curve solution of
:mod:`poromech.analysis.indentation`. The fit is a weighted least-squares fit in the
coordinates (ln G, nu, ln D) by scipy's trust-region reflective ``least_squares``; the
intervals are Fisher intervals of those coordinates (:mod:`poromech.fitting.statistics`),
mapped back, with the Student quantile where the noise is estimated from the residuals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from poromech import _validate, units
from poromech.analysis.indentation import Indenter, relaxing_force
from poromech.fitting.statistics import lack_of_fit_warnings, quantile, uncertainty

__all__ = ["IndentationFit", "IndentationTest", "fit_indentation"]

#: The fitted parameters, in order.
NAMES = ("shear_modulus", "poisson", "diffusivity")
#: The Poisson ratio's bounds in the fit: inside (-1, 1/2).
POISSON_BOUNDS = (-0.99, 0.4999)


@dataclass(frozen=True, eq=False)
class IndentationTest:
    """A force-relaxation indentation test: the indenter held at ``depth`` [m] from t = 0,
    the force on it ``force`` [N] measured at times ``t`` [s] (quantities and strings with
    units are converted), with the force's noise ``sigma`` [N] if known.

    What :func:`poromech.fit` fits with an indenter for the model
    (``pm.fit(pm.SphericalIndenter(radius="1 mm"), test, free=NAMES)``); read from a data
    file by :meth:`from_csv`."""

    depth: float
    t: np.ndarray = field(repr=False)
    force: np.ndarray = field(repr=False)
    sigma: float | None = None

    @classmethod
    def from_csv(cls, path, depth, *, sigma=None, delimiter: str | None = None):
        """The test in a data file: a time column and a force column, their units in the
        headers (``t [s]``, ``time (min)``, ``force [mN]``, ``F [N]``: as
        :func:`~poromech.fitting.tables.read_table` reads them; no header unit means SI).
        A ``sigma`` column, if any, gives the noise when ``sigma`` is not given.

        Raises
        ------
        ValueError
            Naming the file: a missing time or force column (the columns found listed),
            or what :func:`~poromech.fitting.tables.read_table` refuses.
        """
        from poromech.fitting.tables import read_table

        table = read_table(path, delimiter=delimiter, forces=True)
        missing = [name for name in ("t", "force") if name not in table.columns]
        if missing:
            raise ValueError(
                f"{table.source}: an indentation test needs a time and a force column; "
                f"no {' or '.join(missing)} column among {table.describe()}"
            )
        t, force = table.in_si("t", "s"), table.in_si("force", "N")
        if sigma is None and "sigma" in table.columns:
            sigma = float(np.mean(table.in_si("sigma", "N")))
        return cls(depth=depth, t=t, force=force, sigma=sigma)


@dataclass(frozen=True)
class IndentationFit:
    """The result of :func:`fit_indentation`.

    Attributes
    ----------
    params, stderr : dict
        ``shear_modulus`` [Pa], ``poisson`` [-], ``diffusivity`` [m^2/s]: the fitted values
        and their standard errors.
    ci95 : dict
        The 95 % interval of each.
    best_fit, residuals : ndarray
        The fitted force at the data's times [N], and the weighted residuals.
    sigma : float
        The noise level [N], given or estimated (``sigma_estimated``).
    chisqr, redchi : float
    ndata, nfree : int
    success : bool
    message : str
    warnings : tuple of str
    """

    indenter: Indenter
    depth: float
    params: dict
    stderr: dict
    ci95: dict
    best_fit: np.ndarray = field(repr=False)
    residuals: np.ndarray = field(repr=False)
    sigma: float
    sigma_estimated: bool
    chisqr: float
    redchi: float
    ndata: int
    nfree: int
    success: bool
    message: str
    warnings: tuple[str, ...]

    def permeability(self, mu) -> float:
        """The permeability k = D mu (1 - 2 nu) / (2 (1 - nu) G) [m^2] of a solvent of
        viscosity ``mu`` [Pa s]."""
        mu = _validate.positive("mu", units.to_si("mu", mu, "Pa*s"))
        G, nu, D = (self.params[n] for n in NAMES)
        return D * mu * (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu) * G)


def fit_indentation(
    indenter: Indenter,
    depth,
    t,
    force,
    *,
    sigma=None,
    start: dict | None = None,
) -> IndentationFit:
    """Fit G, nu and D to the force ``force`` [N] on ``indenter`` held at ``depth`` [m],
    measured at times ``t`` [s] from the moment the depth was reached.

    Parameters
    ----------
    indenter : SphericalIndenter, ConicalIndenter or FlatPunch
    depth : float
    t, force : array_like
        At least 4 points, ``t`` >= 0 and increasing; quantities and strings with units
        are converted.
    sigma : float, optional
        The noise of the force [N]; estimated from the residuals when None.
    start : dict, optional
        Starting values of any of ``shear_modulus``, ``poisson``, ``diffusivity``; by
        default G from the first force, nu from the ratio of the first to the last, and D
        from the time the force takes to fall half-way.

    Raises
    ------
    ValueError
        Naming the argument, for data of the wrong size or sign, or bad values.
    """
    if not isinstance(indenter, Indenter):
        raise ValueError(
            f"indenter must be a SphericalIndenter, ConicalIndenter or FlatPunch, got {indenter!r}"
        )
    h = _validate.positive("depth", units.to_si("depth", depth, "m"))
    t = np.asarray(_validate.finite("t", units.to_si("t", t, "s")), dtype=float).ravel()
    y = np.asarray(_validate.finite("force", units.to_si("force", force, "N")), dtype=float)
    y = y.ravel()
    if t.size != y.size:
        raise ValueError(f"t and force have different lengths ({t.size} and {y.size})")
    if t.size < 4:
        raise ValueError(f"give at least 4 points to fit 3 parameters, got {t.size}")
    if t[0] < 0 or np.any(np.diff(t) <= 0):
        raise ValueError("t must be >= 0 and strictly increasing")
    if np.any(y <= 0):
        raise ValueError("force must be > 0 (a compressive force on the indenter, in N)")
    given = sigma is not None
    if given:
        sigma = float(_validate.positive("sigma", units.to_si("sigma", sigma, "N")))
    a = indenter.contact_radius(h)
    u0 = _start(indenter, h, a, t, y, start or {})

    def model(u):
        return relaxing_force(indenter, h, t, math.exp(u[0]), float(u[1]), math.exp(u[2]))

    scale = sigma if given else float(np.max(y))
    fit = least_squares(
        lambda u: (model(u) - y) / scale,
        u0,
        bounds=([-np.inf, POISSON_BOUNDS[0], -np.inf], [np.inf, POISSON_BOUNDS[1], np.inf]),
        x_scale=[1.0, 0.1, 1.0],
        method="trf",
    )
    u = fit.x
    best = model(u)
    n, p = y.size, 3
    nfree = n - p
    if not given:
        sigma = float(np.sqrt(np.sum((best - y) ** 2) / nfree)) if nfree > 0 else math.nan
    r = (best - y) / sigma
    unc = uncertainty(fit.jac * (scale / sigma))
    q = quantile(nfree, not given)
    values = {"shear_modulus": math.exp(u[0]), "poisson": float(u[1]),
              "diffusivity": math.exp(u[2])}  # fmt: skip
    stderr, ci95 = {}, {}
    for j, name in enumerate(NAMES):
        se = float(unc.stderr[j])
        lo, hi = u[j] - q * se, u[j] + q * se
        if name == "poisson":
            stderr[name] = se
            ci95[name] = (float(max(lo, -1.0)), float(min(hi, 0.5)))
        else:
            stderr[name] = values[name] * se
            ci95[name] = (
                (float(math.exp(lo)), float(math.exp(hi))) if math.isfinite(se) else (0.0, math.inf)
            )
    warnings = []
    if u[1] >= POISSON_BOUNDS[1] - 1e-6:
        warnings.append(
            "poisson is at its upper bound 1/2: the force hardly relaxes, the gel looks "
            "incompressible (or the test ended before the solvent moved)"
        )
    tau_end = values["diffusivity"] * t[-1] / a**2
    if tau_end < 1.0:
        warnings.append(
            f"the test ends at D t / a^2 = {tau_end:.2g}, before most of the relaxation: "
            "poisson and the diffusivity are poorly fixed; hold the depth longer"
        )
    chisqr = float(r @ r)
    warnings += lack_of_fit_warnings(chisqr, nfree, [r], [not given], ["the force"])
    return IndentationFit(
        indenter=indenter,
        depth=h,
        params=values,
        stderr=stderr,
        ci95=ci95,
        best_fit=best,
        residuals=r,
        sigma=float(sigma),
        sigma_estimated=not given,
        chisqr=chisqr,
        redchi=chisqr / nfree if nfree > 0 else math.nan,
        ndata=n,
        nfree=nfree,
        success=bool(fit.success),
        message=str(fit.message),
        warnings=tuple(warnings),
    )


def _start(indenter, h, a, t, y, start) -> np.ndarray:
    """The starting coordinates (ln G, nu, ln D): the first force is about F(0), the last
    about F(inf), and g falls to one half near tau = 0.5."""
    G = start.get("shear_modulus", y[0] / (indenter.factor * h * a))
    ratio = max(y[0] / y[-1], 1.0 + 1e-3)
    nu = start.get("poisson", min(max(1.0 - ratio / 2.0, -0.9), 0.49))
    half = 0.5 * (y[0] + y[-1])
    t_half = t[int(np.argmax(y <= half))] if np.any(y <= half) else t[-1]
    D = start.get("diffusivity", 0.5 * a**2 / max(t_half, t[-1] * 1e-6, 1e-300))
    return np.array([math.log(G), float(nu), math.log(D)])

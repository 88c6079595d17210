"""Profile-likelihood intervals: each parameter held at values either side, the rest refitted.

The 95 % interval of parameter j is where the profile deviance
D_j(u_j) = min over the others of -2 ln L rises by the threshold above its minimum: the
chi-square quantile 3.84 for known noise; N ln(1 + t^2/(N - p)) with Student's quantile t
for noise estimated from the residuals (the same interval as the Fisher one for a linear
model). The profile is walked out in multiples of the Fisher standard error, and the
crossing found by interpolating sqrt(D_j - D*), which is linear in u_j near the optimum.
A profile that does not rise by the threshold within the bounds, or within
:data:`PROFILE_OFFSETS`, is flat: the data do not bound that side of the parameter.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["PROFILE_OFFSETS", "profile_intervals"]

#: The offsets of the profile's points from the optimum, in Fisher standard errors.
PROFILE_OFFSETS = (1.0, 2.0, 3.0, 5.0, 8.0, 13.0)
#: Evaluations of each refit of the other parameters, per parameter.
PROFILE_NFEV = 15


def _deviance(obj, u, estimated) -> float:
    """-2 ln L at u up to a constant: chi-square for known noise, n ln SSR for estimated."""
    ssr = obj.ssr(u)
    r = obj.residuals(u)
    total = 0.0
    for e, sl, est, s in zip(obj.experiments, obj.slices, estimated, ssr, strict=True):
        if not math.isfinite(s):
            return math.inf
        total += e.size * math.log(max(s, 1e-300)) if est else float(r[sl] @ r[sl])
    return total


def _refit(obj, u, j: int, value: float, estimated) -> tuple[np.ndarray, float]:
    """The others refitted with coordinate j held at ``value``: (coordinates, deviance)."""
    others = [i for i in range(u.size) if i != j]
    full = u.copy()
    full[j] = value
    if not others:
        return full, _deviance(obj, full, estimated)

    def insert(v):
        w = full.copy()
        w[others] = v
        return w

    lo = np.array([obj.params[i].fitted_bounds[0] for i in others])
    hi = np.array([obj.params[i].fitted_bounds[1] for i in others])
    if not obj.feasible(full):
        return full, math.inf
    from scipy.optimize import least_squares  # here, not at import: it is slow to import

    res = least_squares(
        lambda v: obj.residuals(insert(v)),
        np.clip(full[others], lo, hi),
        jac=lambda v: obj.jacobian(insert(v), columns=others),
        bounds=(lo, hi),
        method="trf",
        x_scale="jac",
        max_nfev=PROFILE_NFEV * len(others),
    )
    best = insert(res.x)
    return best, _deviance(obj, best, estimated)


def profile_intervals(obj, u, stderr, estimated) -> tuple[dict, list[str]]:
    """The profile-likelihood 95 % interval of each parameter (SI), and notes on flat ones."""
    from poromech.fitting.statistics import quantile

    u = np.asarray(u, dtype=float)
    n, p = obj.size, u.size
    q = quantile(n - p, any(estimated))
    threshold = n * math.log1p(q * q / (n - p)) if any(estimated) else q * q
    d0 = _deviance(obj, u, estimated)
    intervals, notes = {}, []
    for j, par in enumerate(obj.params):
        lo_b, hi_b = par.fitted_bounds
        step = stderr[j] if np.isfinite(stderr[j]) and stderr[j] > 0 else par.typical_step
        ends = []
        for sign, bound in ((-1.0, lo_b), (1.0, hi_b)):
            prev_off, prev_rise, start = 0.0, 0.0, u.copy()
            end = None
            for k in PROFILE_OFFSETS:
                off = k * step
                value = u[j] + sign * off
                hit = (value - bound) * sign >= 0
                if hit:
                    value, off = bound, abs(bound - u[j])
                    if not math.isfinite(off):
                        break
                start, dev = _refit(obj, start, j, value, estimated)
                rise = dev - d0
                if rise >= threshold:
                    a, b = (
                        math.sqrt(max(prev_rise, 0.0)),
                        math.sqrt(rise) if math.isfinite(rise) else math.inf,
                    )
                    frac = 1.0 if not math.isfinite(b) else (math.sqrt(threshold) - a) / (b - a)
                    end = u[j] + sign * (prev_off + frac * (off - prev_off))
                    break
                prev_off, prev_rise = off, rise
                if hit:
                    break
            if end is None:
                side = "lower" if sign < 0 else "upper"
                notes.append(
                    f"the profile of {par.name} is flat on its {side} side: the data do not "
                    "bound it there (its interval reaches the bound)"
                )
                end = bound
            ends.append(end)
        intervals[par.name] = tuple(float(par.from_fitted(e)) for e in ends)
    obj.outcomes(u)  # leave the objective at the best fit
    return intervals, notes

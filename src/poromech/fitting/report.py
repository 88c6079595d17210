"""The report of a fit, as text (in the manner of lmfit's ``fit_report``) or markdown."""

from __future__ import annotations

import math

import numpy as np

from poromech import units
from poromech.fitting.experiment import SI_UNITS

__all__ = ["format_value", "parameter_rows", "report", "statistics", "title", "unit_of"]

#: Correlations at least this large (in magnitude) are listed.
MIN_CORRELATION = 0.1


def unit_of(result, name: str) -> str:
    """The SI unit of a parameter as written in reports ('' for a dimensionless one)."""
    par = next(p for p in result.parameters if p.name == name)
    return "" if par.unit in ("", "dimensionless") else par.unit


def format_value(v: float, digits: int = 5) -> str:
    """A number with ``digits`` significant digits (``inf`` as such)."""
    return f"{v:.{digits}g}" if math.isfinite(v) else ("inf" if v > 0 else "-inf")


def format_interval(lo: float, value: float, hi: float, digits: int = 4) -> str:
    """An interval ``[lo, hi]`` around ``value``, each end with as many significant digits as
    it takes (from ``digits``, at most 15) to lie, as written, on the same side of the value
    as written by :func:`format_value` as it truly does: "[1.995e+04, 2e+04]" around
    2.0001e4 becomes "[1.995e+04, 2.0004e+04]", so that one reads whether a value is inside."""
    shown = float(format_value(value)) if math.isfinite(value) else value

    def end(v: float) -> str:
        if not (math.isfinite(v) and math.isfinite(shown)) or v == value:
            return format_value(v)
        for d in range(digits, 16):  # the end as written on the same side as the value is
            text = format_value(v, d)
            if (float(text) < shown) == (v < value) and float(text) != shown:
                return text
        return format_value(v, 15)

    return f"[{end(lo)}, {end(hi)}]"


def parameter_rows(result) -> list[tuple[str, str, str, str, str, str]]:
    """(name, value, stderr, relative error, 95 % interval, unit) of each free parameter."""
    rows = []
    for name in result.free:
        v, se = result.params[name], result.stderr[name]
        rel = f"{100 * se / abs(v):.2g}%" if math.isfinite(se) and v else "-"
        lo, hi = result.ci95[name]
        rows.append(
            (
                name,
                format_value(v),
                format_value(se, 3),
                rel,
                format_interval(lo, v, hi),
                unit_of(result, name),
            )
        )
    return rows


def _correlations(result) -> list[tuple[str, str, float]]:
    out = []
    p = len(result.free)
    for i in range(p):
        for j in range(i + 1, p):
            r = result.correlation[i, j]
            if np.isfinite(r) and abs(r) >= MIN_CORRELATION:
                out.append((result.free[i], result.free[j], float(r)))
    return sorted(out, key=lambda c: -abs(c[2]))


def _fixed(result) -> str:
    mat = result.material
    names = [n for n in ("phi0", "M", "poisson", "k0", "mu", "L") if n not in result.free]
    parts = []
    for n in names:
        v = mat.poisson_ratio if n == "poisson" else getattr(mat, n)
        symbol = units.UNIT_SYMBOLS.get(units.SI_UNITS[n], "")
        parts.append(f"{n} = {v:.4g}{' ' + symbol if symbol else ''}")
    return ", ".join(parts)


def _noise(result) -> list[str]:
    out = []
    for e, s, est in zip(result.experiments, result.sigma, result.sigma_estimated, strict=True):
        unit = units.UNIT_SYMBOLS[SI_UNITS[e.observed]]
        level = format_value(float(s[0]), 3) if np.all(s == s[0]) else "per point"
        how = "estimated from the residuals" if est else "given"
        out.append(f"{e.name}: {e.size} points of {e.observed}, sigma = {level} {unit} ({how})")
    return out


def statistics(result) -> list[tuple[str, str]]:
    """(name, value) of the fit's statistics: the work, the data, chi-square, AIC, BIC."""
    r = result
    return [
        (
            "forward solves",
            f"{r.nsolves} ({r.nfailed} failed), {r.solve_time:.3g} s of {r.time:.3g} s",
        ),
        ("evaluations", f"{r.nfev} of the residuals, {r.njev} of the Jacobian"),
        ("data points", str(r.ndata)),
        ("variables", str(r.nvarys)),
        ("chi-square", format_value(r.chisqr)),
        ("reduced chi-square", format_value(r.redchi)),
        ("Akaike info crit", format_value(r.aic)),
        ("Bayesian info crit", format_value(r.bic)),
        ("converged", f"{'yes' if r.success else 'no'}: {r.message}"),
    ]


def title(result) -> str:
    """``Fit of nonlinear-kKC to 1 experiment (40 points)``."""
    n, plural = len(result.experiments), "s" if len(result.experiments) > 1 else ""
    return f"Fit of {result.model.name} to {n} experiment{plural} ({result.ndata} points)"


def report(result, format: str = "text") -> str:
    """The fit's parameters, intervals, statistics, correlations and warnings."""
    if format not in ("text", "markdown"):
        raise ValueError(f"unknown format {format!r}; choose 'text' or 'markdown'")
    r = result
    stats = statistics(r)
    title_ = title(r)
    ci = f"95% interval ({r.ci_method})"
    if format == "markdown":
        return _markdown(r, title_, stats, ci)
    lines = [f"[[{title_}]]", f"    fixed: {_fixed(r)}", "[[Data]]"]
    lines += [f"    {line}" for line in _noise(r)]
    lines.append("[[Fit statistics]]")
    width = max(len(k) for k, _ in stats)
    lines += [f"    {k:<{width}} = {v}" for k, v in stats]
    lines.append(f"[[Parameters]] value +/- stderr (relative), {ci}")
    rows = parameter_rows(r)
    w = [max(len(row[i]) for row in rows) for i in range(5)]
    for name, v, se, rel, interval, unit in rows:
        lines.append(
            f"    {name:<{w[0]}} = {v:>{w[1]}} +/- {se:<{w[2]}} ({rel:>{w[3]}}) "
            f"{interval} {unit}".rstrip()
        )
    corr = _correlations(r)
    if corr:
        lines.append(f"[[Correlations]] (|r| >= {MIN_CORRELATION})")
        lines += [f"    C({a}, {b}) = {c:+.4f}" for a, b, c in corr]
    if r.warnings:
        lines.append("[[Warnings]]")
        lines += [f"    {w}" for w in r.warnings]
    return "\n".join(lines)


def _markdown(r, title, stats, ci) -> str:
    lines = [f"### {title}", "", f"Fixed: {_fixed(r)}.", ""]
    lines += [f"- {line}" for line in _noise(r)]
    lines += ["", f"| parameter | value | stderr | relative | {ci} | unit |"]
    lines.append("|---|---:|---:|---:|---|---|")
    lines += [f"| {' | '.join(row)} |" for row in parameter_rows(r)]
    lines += ["", "| statistic | value |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in stats]
    corr = _correlations(r)
    if corr:
        lines += ["", "Correlations: " + ", ".join(f"C({a}, {b}) = {c:+.3f}" for a, b, c in corr)]
    if r.warnings:
        lines += ["", "**Warnings**", ""] + [f"- {w}" for w in r.warnings]
    return "\n".join(lines)


def population_rows(fit) -> list[tuple[str, str, str, str, str, str]]:
    """(name, pooling, mean, its 95 % interval, spread of ln p, its interval) of each
    pooled parameter of a :class:`~poromech.fitting.population.PopulationFit`; then
    (name, "shift", factor=level, factor, its interval, "") for each covariate level."""
    pop = fit.population
    rows = []
    for name in pop.free:
        lo, hi = pop.mean_ci95[name]
        m = pop.mean[name]
        s = pop.spread[name]
        s_lo, s_hi = pop.spread_ci95[name]
        spread = "0 (shared)" if pop.pooling[name] == "shared" else format_value(s, 3)
        interval = "" if pop.pooling[name] == "shared" else format_interval(s_lo, s, s_hi)
        rows.append(
            (name, pop.pooling[name], format_value(m), format_interval(lo, m, hi), spread, interval)
        )
        for label, shift in pop.effects[name].items():
            a, b = pop.effects_ci95[name][label]
            rows.append((name, "shift", label, format_value(shift, 4),
                         format_interval(a, shift, b), ""))  # fmt: skip
    return rows


def sample_rows(fit) -> list[tuple[str, str, str, str, str, str]]:
    """(sample, name, independent value, its interval, pooled value, its interval)."""
    rows = []
    for sample, shrunk in fit.samples.items():
        alone = fit.independent[sample]
        for name in fit.free:
            v0, (a0, b0) = alone.params[name], alone.ci95[name]
            if name in shrunk.free:
                v1, (a1, b1) = shrunk.params[name], shrunk.ci95[name]
                pooled, interval = format_value(v1), format_interval(a1, v1, b1)
            else:  # held at the population's value
                pooled, interval = format_value(_held(shrunk, name)), "(shared)"
            rows.append(
                (sample, name, format_value(v0), format_interval(a0, v0, b0), pooled, interval)
            )
    return rows


def _held(result, name: str) -> float:
    from poromech.fitting.parameters import current, model_parameters

    return current(result.model, name, model_parameters(result.model)[name])


def population_report(fit, format: str = "text") -> str:
    """The population (means, spreads, shifts) and each sample's estimates."""
    if format not in ("text", "markdown"):
        raise ValueError(f"unknown format {format!r}; choose 'text' or 'markdown'")
    first = next(iter(fit.samples.values()))
    n = len(fit.samples)
    head = (
        f"Population fit of {first.model.name} to {n} samples "
        f"({sum(r.ndata for r in fit.samples.values())} points)"
    )
    work = f"{fit.nsolves} forward solves in {fit.time:.3g} s"
    pop_head = ("parameter", "pooling", "mean", "95% interval", "spread (SD of ln p or p)",
                "95% interval")  # fmt: skip
    sample_head = ("sample", "parameter", "independent", "95% interval", "pooled",
                   "95% interval")  # fmt: skip
    warnings = [f"{s}: {w}" for s, r in fit.samples.items() for w in r.warnings]
    if format == "markdown":
        lines = [f"### {head}", "", f"{work}; means are geometric for the log-normal "
                 "parameters, SI units.", ""]  # fmt: skip
        for header, rows in ((pop_head, population_rows(fit)), (sample_head, sample_rows(fit))):
            lines += [f"| {' | '.join(header)} |", "|" + "---|" * len(header)]
            lines += [f"| {' | '.join(row)} |" for row in rows] + [""]
        if warnings:
            lines += ["**Warnings**", ""] + [f"- {w}" for w in warnings]
        return "\n".join(lines).rstrip()
    lines = [f"[[{head}]]", f"    {work}; means geometric for log-normal parameters, SI"]
    for label, header, rows in (
        ("Population", pop_head, population_rows(fit)),
        ("Samples", sample_head, sample_rows(fit)),
    ):
        lines.append(f"[[{label}]]")
        table = [header, *rows]
        w = [max(len(r[i]) for r in table) for i in range(len(header))]
        lines += [
            "    " + "  ".join(c.ljust(w[i]) for i, c in enumerate(r)).rstrip() for r in table
        ]
    if warnings:
        lines.append("[[Warnings]]")
        lines += [f"    {w}" for w in warnings]
    return "\n".join(lines)

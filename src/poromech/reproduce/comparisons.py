"""The report's comparisons with the paper: headline numbers and time scales.

Each row compares one of the paper's statements with the computation: the
paper's value, the interval that its stated precision allows, ours, and
whether ours lies in that interval. The figures' qualitative statements and
the consistency checks are in :mod:`poromech.reproduce.claims`.
"""

from __future__ import annotations

import math
from dataclasses import asdict

from poromech.models import MODELS
from poromech.reproduce.claims import checks, claims, fig11_trends
from poromech.reproduce.compute import Reproduction, coord, steady_at
from poromech.reproduce.rows import half_unit, row
from poromech.reproduce.settings import PHI0, RUN_LEVEL, THREE

#: Relative tolerance of the linear model's tau against the paper's exact 1/pi^2.
TAU_LINEAR_RTOL = 1e-3
#: "Of size delta*/L": the ratio (relative error)/(delta*/L) within a factor sqrt(10).
SAME_ORDER = math.sqrt(10.0)


def numbers(rep: Reproduction) -> dict:
    """The report's tables: every comparison with the paper, and the data behind the trends.

    Returns
    -------
    dict
        ``rows`` (a list of dicts: group, figure, quantity, paper, paper_value,
        lo, hi, precision, ours, ours_text, agrees, note), ``trends`` (the
        Fig. 11 contradiction), ``sweeps`` (the time scales by model and load),
        ``settings`` and ``timings``.
    """
    rows = []
    # delta* at Delta p*/M = 0.5 (Fig. 10 caption, c.f. Fig. 8)
    for name, text in zip(THREE, ("0.25", "0.181", "0.127"), strict=True):
        value = float(text)
        half = half_unit(text)
        ours = float(steady_at("fluid-driven", name, RUN_LEVEL).delta)
        rows.append(
            row(
                "headline",
                10,
                f"delta*/L at Delta p*/M = 0.5, {name}",
                text,
                ours,
                value - half,
                value + half,
                f"{len(text.split('.')[1])} decimals: +/- {half:g}",
                value,
                f"{ours:.4f}",
            )
        )
    # relaxation-rate ratios to the linear model (Figs. 5 and 10 captions)
    ratio_claims = (
        ("consolidation", "nonlinear-k0", 5, "about 4 times faster", 3.5, 4.5, "nearest integer"),
        ("consolidation", "nonlinear-kKC", 5, "less than half the rate", 0.0, 0.5, "bound"),
        ("fluid-driven", "nonlinear-k0", 10, "more than twice the rate", 2.0, None, "bound"),
        ("fluid-driven", "nonlinear-kKC", 10, "about 80% of the rate", 0.75, 0.85, "nearest 10%"),
    )
    for kind, name, fig, text, lo, hi, precision in ratio_claims:
        ratio = rep.tau(kind, "linear", RUN_LEVEL) / rep.tau(kind, name, RUN_LEVEL)
        load = "sigma'*/M = -0.5" if kind == "consolidation" else "Delta p*/M = 0.5"
        rows.append(
            row(
                "headline",
                fig,
                f"relaxation rate / linear's, {kind}, {load}, {name}",
                text,
                ratio,
                lo,
                hi,
                precision,
                ours_text=f"{ratio:.3f}",
            )
        )
    # the linear model's relative error in delta*
    d_lin = float(steady_at("fluid-driven", "linear", RUN_LEVEL).delta)
    for name, text in (("nonlinear-k0", "0.181"), ("nonlinear-kKC", "0.127")):
        paper = float(text)
        half = half_unit(text)
        d = float(steady_at("fluid-driven", name, RUN_LEVEL).delta)
        err = (d_lin - d) / d
        rows.append(
            row(
                "headline",
                8,
                f"relative error of the linear delta*, Delta p*/M = 0.5, vs {name}",
                f"0.25/{text} - 1 = {0.25 / paper - 1:.3f}",
                err,
                0.25 / (paper + half) - 1.0,
                0.25 / (paper - half) - 1.0,
                f"from the paper's delta* (+/- {half:g})",
                0.25 / paper - 1.0,
                f"{err:.3f}",
            )
        )
    d_nl = float(steady_at("consolidation", "nonlinear-k0", RUN_LEVEL).delta)
    for name in ("linear", "intermediate-k0"):
        d = float(steady_at("consolidation", name, RUN_LEVEL).delta)
        err = (d - d_nl) / d_nl
        scaled = err / d_nl
        rows.append(
            row(
                "headline",
                3,
                f"relative error of the {name} delta* vs nonlinear, sigma'*/M = -0.5, "
                "over delta*/L",
                "of size delta*/L (ratio ~ 1)",
                scaled,
                1.0 / SAME_ORDER,
                SAME_ORDER,
                "same order: within a factor sqrt(10)",
                1.0,
                f"{scaled:.2f} (error {err:.3f}, delta*/L {d_nl:.3f})",
            )
        )
    # tau at each figure's load levels (Figs. 6 and 11; levels of Figs. 2, 4, 5, 7, 9, 10)
    pi2 = 1.0 / math.pi**2
    for kind, fig in (("consolidation", 6), ("fluid-driven", 11)):
        symbol = "|sigma'*|/M" if kind == "consolidation" else "Delta p*/M"
        for level in rep.levels(kind):
            t_lin = rep.tau(kind, "linear", level)
            for name in MODELS:
                tau = rep.tau(kind, name, level)
                where = f"tau/T_pe, {kind}, {symbol} = {level:g}, {name}"
                if name == "linear":
                    rows.append(
                        row(
                            "timescales",
                            fig,
                            where,
                            "1/pi^2 = 0.10132",
                            tau,
                            pi2 * (1 - TAU_LINEAR_RTOL),
                            pi2 * (1 + TAU_LINEAR_RTOL),
                            f"exact; numerical tolerance {TAU_LINEAR_RTOL:g} relative",
                            pi2,
                            f"{tau:.5f}",
                        )
                    )
                elif name.endswith("k0"):
                    rows.append(
                        row(
                            "timescales",
                            fig,
                            where,
                            "< tau_linear (relaxes faster)",
                            tau,
                            0.0,
                            t_lin,
                            "bound",
                            ours_text=f"{tau:.5f} ({tau / t_lin:.3f} tau_linear)",
                        )
                    )
                else:
                    rows.append(
                        row(
                            "timescales",
                            fig,
                            where,
                            "> tau_linear (relaxes more slowly)",
                            tau,
                            t_lin,
                            None,
                            "bound",
                            ours_text=f"{tau:.5f} ({tau / t_lin:.3f} tau_linear)",
                        )
                    )
    rows.extend(claims(rep))
    rows.extend(checks(rep))
    trends = fig11_trends(rep)
    return {
        "paper": 'MacMinn, Dufresne & Wettlaufer, "Large deformations of a soft porous material"',
        "phi0": PHI0,
        "settings": asdict(rep.settings),
        "rows": rows,
        "trends": trends,
        "sweeps": {
            kind: {
                "loads": [float(abs(v)) for v in rep.tau_sweeps[kind][coord(kind)].values],
                "tau": {
                    n: [float(v) for v in rep.tau_sweeps[kind]["tau"].sel(model=n).values]
                    for n in MODELS
                },
            }
            for kind in rep.tau_sweeps
        },
        "timings": dict(rep.timings),
    }

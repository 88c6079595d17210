"""The figures' qualitative statements and the consistency checks, each a row of the report."""

from __future__ import annotations

import numpy as np

from poromech.models import MODELS, model
from poromech.reproduce.compute import Reproduction, linear_series, steady_at
from poromech.reproduce.rows import row
from poromech.reproduce.settings import PHI0, RUN_LEVEL, THREE
from poromech.reproduce.timescales import consolidation_tau_closed_form, diffusivity, fit_tau
from poromech.steady import steady_state


def _fraction(mask) -> float:
    mask = np.asarray(mask, dtype=bool)
    return float(mask.mean()) if mask.size else float("nan")


def claims(rep: Reproduction) -> list[dict]:
    """The figures' qualitative statements, each checked over the computed loads."""
    rows = []
    c_k0, c_kc = rep.profiles["consolidation"][1], rep.profiles["consolidation"][2]
    diff = max(
        float(np.max(np.abs(getattr(c_k0.fields, f) - getattr(c_kc.fields, f))))
        for f in ("phi", "u_s", "sigma_xx", "p")
    )
    rows.append(
        row(
            "claims",
            2,
            "largest difference between the nonlinear-k0 and nonlinear-kKC steady profiles",
            "identical (flow plays no role)",
            diff,
            0.0,
            1e-12,
            "round-off",
            0.0,
            f"{diff:.1e}",
        )
    )
    ds = rep.steady_sweeps["consolidation"]
    load = ds["load"].values
    d = {n: ds["delta"].sel(model=n).values for n in MODELS}
    comp = load < 0
    stiffer = (d["nonlinear-k0"] < d["intermediate-k0"]) & (d["intermediate-k0"] < d["linear"])
    rows.append(
        row(
            "claims",
            3,
            "fraction of compressive loads with delta*_nonlinear < delta*_intermediate < "
            "delta*_linear",
            "always (nonlinear stiffest)",
            _fraction(stiffer[comp]),
            1.0,
            1.0,
            "all loads",
            1.0,
        )
    )
    tens = (load > 0) & np.isfinite(d["nonlinear-k0"])
    rows.append(
        row(
            "claims",
            3,
            "fraction of tensile loads with |delta*_nonlinear| > |delta*_linear|",
            "nonlinear deforms more in tension",
            _fraction(np.abs(d["nonlinear-k0"][tens]) > np.abs(d["linear"][tens])),
            1.0,
            1.0,
            "all loads",
            1.0,
        )
    )
    fd = {n: s for n, s in zip(THREE, rep.profiles["fluid-driven"], strict=True)}
    order = (fd["nonlinear-kKC"].delta < fd["nonlinear-k0"].delta) & (
        fd["nonlinear-k0"].delta < fd["linear"].delta
    )
    rows.append(
        row(
            "claims",
            7,
            "fraction of the levels 0.1-0.5 with delta*_kKC < delta*_k0 < delta*_linear",
            "in all cases",
            _fraction(order),
            1.0,
            1.0,
            "all levels",
            1.0,
        )
    )
    ds = rep.steady_sweeps["fluid-driven"]
    q = {n: ds["flux"].sel(model=n).values for n in MODELS}
    for name, higher in (
        ("nonlinear-k0", True),
        ("intermediate-k0", True),
        ("nonlinear-kKC", False),
        ("intermediate-kKC", False),
    ):
        ok = q[name] > q["linear"] if higher else q[name] < q["linear"]
        rows.append(
            row(
                "claims",
                8,
                f"fraction of pressure drops with q*_{name} {'>' if higher else '<'} q*_linear",
                "higher flux than linear" if higher else "much lower flux than linear",
                _fraction(ok[np.isfinite(q[name])]),
                1.0,
                1.0,
                "all loads",
                1.0,
            )
        )
    sw = rep.tau_sweeps["consolidation"]
    for name, sign in (
        ("nonlinear-k0", -1),
        ("intermediate-k0", -1),
        ("nonlinear-kKC", 1),
        ("intermediate-kKC", 1),
    ):
        tau = sw["tau"].sel(model=name).values
        steps = np.diff(tau)
        rows.append(
            row(
                "claims",
                6,
                f"fraction of steps in |sigma'*| where tau_{name} "
                f"{'decreases' if sign < 0 else 'increases'}",
                "decreases with |sigma'*|" if sign < 0 else "increases strongly with |sigma'*|",
                _fraction(sign * steps > 0),
                1.0,
                1.0,
                "all steps",
                1.0,
            )
        )
    return rows


def checks(rep: Reproduction) -> list[dict]:
    """Consistency checks of the computation (not statements of the paper)."""
    rows = []
    tol = 0.15 if rep.settings.fast else 0.05
    for kind, fig in (("consolidation", 5), ("fluid-driven", 10)):
        for run in rep.runs[kind]:
            d_star = float(steady_state(run.model, run.problem, points=2).delta)
            fitted = fit_tau(run, d_star, rep.settings.fit_window)
            tau = rep.tau(kind, run.model.name, RUN_LEVEL)
            rows.append(
                row(
                    "checks",
                    fig,
                    f"tau fitted to the run's late delta(t) / tau of the slowest mode, {kind}, "
                    f"{run.model.name}",
                    "relaxes exponentially",
                    fitted / tau,
                    1.0 - tol,
                    1.0 + tol,
                    f"fit over |delta - delta*|/delta* in {rep.settings.fit_window}",
                    1.0,
                    f"{fitted / tau:.4f}",
                )
            )
        lin = rep.runs[kind][0]
        series = linear_series(lin)
        err = float(np.max(np.abs(np.asarray(series.delta) - np.asarray(lin.delta[1:]))))
        rows.append(
            row(
                "checks",
                fig,
                f"largest |delta_run - delta_series| of the linear model, {kind}",
                "analytic series (Eqs. 55, 67)",
                err,
                0.0,
                1e-3,
                "plotting precision 1e-3 L",
                0.0,
                f"{err:.1e}",
            )
        )
    for name in MODELS:
        m = model(name, phi0=PHI0)
        closed = consolidation_tau_closed_form(m, RUN_LEVEL)
        tau = rep.tau("consolidation", name, RUN_LEVEL)
        rows.append(
            row(
                "checks",
                6,
                f"tau / (L - delta*)^2/(pi^2 D(phi*)), sigma'*/M = -0.5, {name}",
                "uniform steady state: linear diffusion",
                tau / closed,
                1.0 - 1e-9,
                1.0 + 1e-9,
                "1e-9 relative",
                1.0,
                f"{tau / closed:.10f}",
            )
        )
    return rows


def fig11_trends(rep: Reproduction) -> dict:
    """What tau does with Delta p in each model, against Fig. 11's two statements."""
    sw = rep.tau_sweeps["fluid-driven"]
    dp = sw["pressure_drop"].values
    out = {}
    for name in MODELS:
        tau = sw["tau"].sel(model=name).values
        ok = np.isfinite(tau)
        steps = np.diff(tau[ok])
        up, down = _fraction(steps > 0), _fraction(steps < 0)
        if name == "linear":
            trend = "constant"
        elif up == 1.0:
            trend = "increases"
        elif down == 1.0:
            trend = "decreases"
        else:
            trend = "not monotonic"
        first = second = None
        if name.endswith("k0"):
            first, second = "decreases", "increases"
        elif name.endswith("kKC"):
            first, second = "increases", "decreases"
        m = model(name, phi0=PHI0)
        wall = []
        for level in (float(dp[ok][0]), float(dp[ok][-1])):
            s = steady_at("fluid-driven", name, level)
            phi_wall = float(np.ravel(s.fields.phi)[-1])
            D = float(diffusivity(m, phi_wall)) if m.exact else 1.0
            wall.append(
                {
                    "pressure_drop": level,
                    "phi_wall": phi_wall,
                    "D_wall": D / (m.material.k0 * m.material.M / m.material.mu),
                    "length": 1.0 - float(s.delta) if m.exact else 1.0,
                }
            )
        peak = int(np.argmax(tau[ok])) if trend == "not monotonic" else None
        out[name] = {
            "trend": trend,
            "peak_pressure_drop": None if peak is None else float(dp[ok][peak]),
            "peak_tau": None if peak is None else float(tau[ok][peak]),
            "tau_first": float(tau[ok][0]),
            "tau_last": float(tau[ok][-1]),
            "pressure_drop_first": float(dp[ok][0]),
            "pressure_drop_last": float(dp[ok][-1]),
            "first_sentence": first,
            "second_sentence": second,
            "wall": wall,
        }
    return out

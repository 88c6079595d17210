"""The captions of the paper's figures: what each shows and what the computation found."""

from __future__ import annotations

from dataclasses import dataclass

from poromech.models import MODELS
from poromech.reproduce.compute import Reproduction, steady_at
from poromech.reproduce.settings import RUN_LEVEL, THREE


@dataclass(frozen=True)
class Facts:
    """The numbers the captions quote, computed once for all of them.

    Attributes
    ----------
    numbers : dict
        :func:`poromech.reproduce.numbers` of the reproduction.
    fluid_delta, consolidation_delta : dict
        delta*/L of the three models at Delta p*/M = 0.5 and sigma'*/M = -0.5.
    tau : dict
        tau/T_pe of the three models at those loads, by problem.
    """

    numbers: dict
    fluid_delta: dict
    consolidation_delta: dict
    tau: dict

    @classmethod
    def of(cls, rep: Reproduction, nums: dict) -> Facts:
        return cls(
            nums,
            {n: float(steady_at("fluid-driven", n, RUN_LEVEL).delta) for n in THREE},
            {n: float(steady_at("consolidation", n, RUN_LEVEL).delta) for n in THREE},
            {k: {n: rep.tau(k, n, RUN_LEVEL) for n in THREE} for k in rep.tau_sweeps},
        )

    def ours(self, quantity_start: str) -> str:
        """Our value, as the report writes it, of the first row whose quantity starts so."""
        for r in self.numbers["rows"]:
            if r["quantity"].startswith(quantity_start):
                return r["ours_text"]
        return "?"


def caption_1(_f: Facts) -> str:
    return (
        "The sample (grey, grains as dots) is laterally confined, attached to a rigid "
        "permeable wall at x = L (thick dashed black) and free at x = delta(t) (dashed "
        "orange). (a) Relaxed; (b) consolidation under an applied effective stress "
        "sigma'* < 0 (grey arrows), the fluid escaping at both edges (wiggly blue arrows); "
        "(c) fluid-driven deformation under a pressure drop Delta p* > 0, a net flow from "
        "left to right (straight blue arrows)."
    )


def caption_2(f: Facts) -> str:
    return (
        "Steady porosity, displacement, effective stress and pressure against the "
        "Lagrangian X in consolidation at sigma'*/M = -0.1 to -0.5 (light to dark), for the "
        "linear (blue), nonlinear-k0 (red) and nonlinear-kKC (green) models. The porosity, "
        "stress and pressure are uniform and the displacement linear; the two nonlinear "
        f"columns are identical (largest difference {f.ours('largest difference between')})."
    )


def caption_3(f: Facts) -> str:
    return (
        "Steady deflection delta*/L against sigma'*/M (left) and its ratio to the linear "
        "model's (right, logarithmic): linear (blue), nonlinear (solid red), intermediate "
        "(dashed red); the kKC variants have the same steady states. In compression the "
        "nonlinear model is the stiffest; at sigma'*/M = -0.5, delta*/L = "
        f"{f.consolidation_delta['linear']:.3f} (linear), "
        f"{f.consolidation_delta['nonlinear-k0']:.3f} (nonlinear)."
    )


def caption_4(_f: Facts) -> str:
    return (
        "Consolidation at sigma'*/M = -0.5: porosity, displacement, effective stress and "
        "pressure against X at t/T_pe = 0, 0.001, 0.003, 0.01, 0.03, 0.1, 1 (light to "
        "dark); the linear model in its Lagrangian interpretation."
    )


def caption_5(f: Facts) -> str:
    return (
        "delta(t)/L (left; dotted: delta*) and |delta* - delta|/delta* on a logarithmic "
        "axis (right; dotted black: exp(-t/tau) with tau from the slowest mode). "
        f"tau/T_pe = {f.tau['consolidation']['linear']:.4f} (linear), "
        f"{f.tau['consolidation']['nonlinear-k0']:.4f} (nonlinear-k0), "
        f"{f.tau['consolidation']['nonlinear-kKC']:.4f} (nonlinear-kKC)."
    )


def caption_6(_f: Facts) -> str:
    return (
        "Relaxation time tau/T_pe against |sigma'*/M| (left) and tau/tau_linear (right, "
        "logarithmic) for all five models (intermediate dashed). The linear model's is "
        "1/pi^2 at every load; the constant-permeability models relax faster, the "
        "Kozeny-Carman models more slowly, increasingly so with the load. Because the "
        "steady state is uniform, tau = (L - delta*)^2/(pi^2 D(phi*)) exactly, with "
        "D = (1 - phi) k dsigma'/dphi / mu the poroelastic diffusivity (checked below)."
    )


def caption_7(_f: Facts) -> str:
    return (
        "Steady profiles in fluid-driven deformation at Delta p*/M = 0.1 to 0.5 (light "
        "to dark): relaxed at the free edge, most compressed at the wall. The nonlinear "
        "models deform less than the linear one, nonlinear-kKC the least."
    )


def caption_8(f: Facts) -> str:
    return (
        "Steady deflection delta*/L (top) and flux q* (bottom) against Delta p*/M (left), "
        "and their ratios to the linear model's (right, logarithmic), all five models. "
        f"At Delta p*/M = 0.5, delta*/L = {f.fluid_delta['linear']:.3f}, "
        f"{f.fluid_delta['nonlinear-k0']:.3f}, "
        f"{f.fluid_delta['nonlinear-kKC']:.3f} (linear, nonlinear-k0, nonlinear-kKC)."
    )


def caption_9(_f: Facts) -> str:
    return (
        "Fluid-driven deformation at Delta p*/M = 0.5: profiles against X at t/T_pe = 0, "
        "0.001, 0.003, 0.01, 0.03, 0.1, 0.3 (light to dark)."
    )


def caption_10(f: Facts) -> str:
    return (
        "Relative difference (delta* - delta)/delta* on a linear (left) and a "
        "logarithmic axis (right; dotted black: exp(-t/tau)). "
        f"tau/T_pe = {f.tau['fluid-driven']['linear']:.4f} (linear), "
        f"{f.tau['fluid-driven']['nonlinear-k0']:.4f} (nonlinear-k0), "
        f"{f.tau['fluid-driven']['nonlinear-kKC']:.4f} (nonlinear-kKC)."
    )


def caption_11(_f: Facts) -> str:
    return (
        "Relaxation time tau/T_pe against Delta p*/M (left) and tau/tau_linear (right, "
        "logarithmic), all five models. See the section on Fig. 11 below for what the "
        "time scale does with the pressure drop."
    )


def contradiction(f: Facts) -> list[tuple[str, str]]:
    """Where the caption of Fig. 11 contradicts itself, and what the computation shows."""
    t = f.numbers["trends"]
    paras = [
        'The caption of Fig. 11 opens with "The deformation approaches steady state more '
        "quickly for larger Delta p* when the permeability is constant, and more slowly for "
        'larger Delta p* when the permeability is deformation dependent", and later says '
        '"The time scale ... increases with Delta p* for the two k0 models and decreases '
        'with Delta p* for the two kKC models". A larger time scale means a slower '
        "approach, so the two sentences say opposite things for both kinds of permeability."
    ]
    lines = []
    for name in MODELS:
        if name == "linear":
            continue
        r = t[name]
        verdict = (
            "the first sentence"
            if r["trend"] == r["first_sentence"]
            else "the second sentence"
            if r["trend"] == r["second_sentence"]
            else "neither sentence"
        )
        if r["trend"] == "not monotonic" and r["peak_pressure_drop"] is not None:
            lines.append(
                f"{name}: tau/T_pe increases from {r['tau_first']:.4f} at Delta p*/M = "
                f"{r['pressure_drop_first']:g} to {r['peak_tau']:.4f} at "
                f"{r['peak_pressure_drop']:g}, then falls slightly to {r['tau_last']:.4f} at "
                f"{r['pressure_drop_last']:g} (as the porosity at the wall approaches zero), "
                "so over most of the range as the first sentence says"
            )
            continue
        lines.append(
            f"{name}: tau/T_pe {r['trend']} from {r['tau_first']:.4f} at Delta p*/M = "
            f"{r['pressure_drop_first']:g} to {r['tau_last']:.4f} at "
            f"{r['pressure_drop_last']:g}, as {verdict} says"
        )
    paras.append("The computation: " + "; ".join(lines) + ".")
    k0, kc = t["nonlinear-k0"]["wall"], t["nonlinear-kKC"]["wall"]
    paras.append(
        "Why: the porosity obeys a nonlinear diffusion equation (Eq. 31a) with diffusivity "
        "D(phi) = (1 - phi) k(phi) dsigma'/dphi / mu, on a sample of deformed length "
        "L - delta*. A larger pressure drop compresses the sample more, most at the wall. "
        "With constant permeability the compressed material is stiffer and the sample "
        f"shorter: D at the wall rises from {k0[0]['D_wall']:.2f} to {k0[1]['D_wall']:.2f} "
        f"k0 M/mu (nonlinear-k0, Delta p*/M = {k0[0]['pressure_drop']:g} to "
        f"{k0[1]['pressure_drop']:g}) and the length falls from {k0[0]['length']:.3f} L to "
        f"{k0[1]['length']:.3f} L, so the relaxation speeds up. With Kozeny-Carman "
        "permeability the permeability of the compressed material falls faster than its "
        f"stiffness rises: D at the wall falls from {kc[0]['D_wall']:.2f} to "
        f"{kc[1]['D_wall']:.2f} k0 M/mu (nonlinear-kKC), and the relaxation slows down. "
        "The trends are those of consolidation (Fig. 6), weaker because only the material "
        "near the wall is strongly compressed, as the paper's text says. The caption's "
        "first sentence and the text are right; its second sentence has both trends "
        "reversed."
    )
    return [("h3", "Where the paper contradicts itself"), *(("p", p) for p in paras)]

"""Steady fluid-driven deformation of the five models (paper Sec. V.A, Figs. 7, 8, 10).

Shows: the steady deflection delta* and flux q* of the paper's five models as the
imposed pressure drop grows from 0.05 M to 0.5 M, at phi0 = 0.5, in the paper's
dimensionless units; checks the deflections at Delta p*/M = 0.5 against the values
quoted in the paper (Fig. 10: 0.25, 0.181 and 0.127 for the linear, nonlinear-k0 and
nonlinear-kKC models); and plots delta* and q* against Delta p* in the paper's colours.

Run: python examples/steady_states.py [OUTDIR]   (writes OUTDIR/steady_sweep.png,
default OUTDIR = out). Runtime: about a second.
"""

import sys
from pathlib import Path

import matplotlib
import numpy as np

import poromech as pm
from poromech import plot

matplotlib.use("Agg")  # only writes a file
import matplotlib.pyplot as plt  # noqa: E402

PAPER_DELTA = {"linear": 0.25, "nonlinear-k0": 0.181, "nonlinear-kKC": 0.127}


def main(outdir: Path) -> int:
    pressure_drops = np.linspace(0.05, 0.5, 10)
    states = {
        name: pm.steady_state(
            pm.model(name, phi0=0.5), pm.FluidDriven(pressure_drop=pressure_drops)
        )
        for name in pm.MODELS
    }

    print("Delta p*/M  " + "".join(f"{name:>18}" for name in states))
    for i, dp in enumerate(pressure_drops):
        cells = "".join(
            f"{float(s.delta[i]):>9.4f}{float(s.flux[i]):>9.4f}" for s in states.values()
        )
        print(f"{dp:<12.3f}{cells}")
    print("(each model: delta*/L, then q*)")

    print("\ndeflection at Delta p*/M = 0.5    poromech   paper (Fig. 10)")
    agree = True
    for name, paper in PAPER_DELTA.items():
        delta = float(states[name].delta[-1])
        agree &= abs(delta - paper) < 1e-3
        print(f"{name:<34}{delta:<11.4f}{paper}")

    fig, (ax_d, ax_q) = plt.subplots(1, 2, figsize=(8, 3.2), layout="constrained")
    for s in states.values():
        style = plot.model_style(s.model)
        ax_d.plot(pressure_drops, s.delta, **style)
        ax_q.plot(pressure_drops, s.flux, **style)
    ax_d.set(xlabel=r"$\Delta p^\star/\mathcal{M}$", ylabel=r"$\delta^\star/L$")
    ax_q.set(xlabel=r"$\Delta p^\star/\mathcal{M}$", ylabel=r"$\mu q^\star L/(k_0\mathcal{M})$")
    ax_d.legend(frameon=False, fontsize="small")
    outdir.mkdir(parents=True, exist_ok=True)
    fig.savefig(outdir / "steady_sweep.png", dpi=120)
    plt.close(fig)
    print(f"\nwrote {outdir / 'steady_sweep.png'}")
    if not agree:
        print("the deflections differ from the paper's", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out")))

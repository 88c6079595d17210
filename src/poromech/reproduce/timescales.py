"""Relaxation time scales from closed forms and from fits to the runs."""

from __future__ import annotations

import math

import numpy as np

from poromech.models import Model
from poromech.reproduce.compute import steady_at


def diffusivity(m: Model, phi) -> np.ndarray:
    r"""Poroelastic diffusivity D(phi) = (1 - phi) k(phi) dsigma'/dphi / mu [m^2/s] (Eq. 31a).

    Eq. 31a with Darcy's law and dp/dx = dsigma'/dx is a nonlinear diffusion
    equation for the porosity with this diffusivity; for the linear model
    D = k0 M / mu, so that T_pe = L^2/D.
    """
    phi = np.asarray(phi, dtype=float)
    return (1.0 - phi) * m.k(phi) * m.dstress(phi) / m.material.mu


def consolidation_tau_closed_form(m: Model, level: float) -> float:
    r"""tau/T_pe of consolidation from the uniform steady state: (L - delta*)^2 / (pi^2 D(phi*)).

    Linearised about its uniform steady state phi*, Eq. 31a is linear
    diffusion with diffusivity D(phi*) on the deformed length L - delta*, with
    the porosity fixed at both ends; its slowest mode decays at pi^2 D/(L - delta*)^2.
    For the linear model (fixed domain, D = k0 M/mu) this is T_pe/pi^2.
    """
    s = steady_at("consolidation", m.name, level)
    mat = m.material
    length = mat.L if not m.exact else mat.L - float(s.delta)
    phi = float(np.ravel(s.fields.phi)[0])
    D = mat.k0 * mat.M / mat.mu if not m.exact else float(diffusivity(m, phi))
    return length**2 / (math.pi**2 * D) / mat.T_pe


def fit_tau(run, d_star: float, window: tuple[float, float]) -> float:
    """tau/T_pe from a least-squares fit of ln|delta - delta*| over the window."""
    dev = np.abs(np.asarray(run.delta) - d_star) / abs(d_star)
    lo, hi = window
    use = (dev > lo) & (dev < hi)
    if use.sum() < 4:
        return float("nan")
    slope = np.polyfit(np.asarray(run.t)[use], np.log(dev[use]), 1)[0]
    return float(-1.0 / slope) / run.model.material.T_pe

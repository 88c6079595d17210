"""Steady states of the linear model (Eqs. 54, 62-66), on the Lagrangian X."""

from __future__ import annotations

import numpy as np

from poromech.fields import coordinates
from poromech.models import Model
from poromech.steady._checks import _first

# --- linear kinematics --------------------------------------------------------------------------


def _linear_constants(model: Model):
    """(M, k0, s_min, s_max) of the linear model: the law linearised at the relaxed state."""
    M = float(model.dstress_dJ(1.0))
    k0 = float(np.asarray(model.k(model.phi0)))
    phi0 = model.phi0
    return M, k0, -M * phi0 / (1.0 - phi0), M


def _linear_load(model: Model, load, s_min, s_max):
    bad = (load <= s_min) | (load >= s_max)
    if bad.any():
        (v,) = _first(bad, load)
        raise ValueError(
            f"load = {v:g} would drive the porosity of the linear model out of (0, 1) at the "
            f"free edge (phi0 = {model.phi0:g}; valid range: {s_min:g} < load < {s_max:g})"
        )


def _linear(model: Model, load, drive, imposed: str, s):
    """Steady states of the linear model (Eqs. 54, 62-66), on the Lagrangian X = s L."""
    mat = model.material
    L, mu, phi0 = mat.L, mat.mu, model.phi0
    M, k0, s_min, s_max = _linear_constants(model)
    _linear_load(model, load, s_min, s_max)
    dp_max, dp_min = load - s_min, load - s_max
    if imposed == "pressure_drop":
        dp = drive
        q = k0 * dp / (mu * L)  # Eq. 64
        name, value, scale = "pressure_drop", dp, 1.0
    else:
        q = drive
        dp = mu * q * L / k0
        name, value, scale = "flux", q, k0 / (mu * L)
    for bad, limit, word, op in (
        (dp >= dp_max, dp_max, "largest", "<"),
        (dp <= dp_min, dp_min, "most negative", ">"),
    ):
        if bad.any():
            v, m, ld = _first(bad, value, limit * scale, load)
            raise ValueError(
                f"{name} = {v:g} reaches the {word} steady {name.replace('_', ' ')} of the "
                f"linear model for load = {ld:g}, {m:g}, at which the porosity leaves (0, 1) at "
                f"the wall (valid range: {name} {op} {m:g})"
            )
    delta = L * (0.5 * dp - load) / M  # Eq. 66 with a load
    X = s * L
    sxx = load[:, None] - dp[:, None] * s  # Eq. 62
    phi = phi0 + (1.0 - phi0) * sxx / M  # Eq. 48
    u = -(load[:, None] * (L - X) - dp[:, None] * (L**2 - X**2) / (2.0 * L)) / M  # Eq. 65
    J = model.J_of_phi(phi)
    syy = model.lateral_stress(phi)
    p = dp[:, None] * (1.0 - s)  # Eq. 62
    X = np.broadcast_to(X, phi.shape)
    x, X = coordinates(model, X, u)
    return delta, q, dp, (x, X, phi, J, u, sxx, syy, p)

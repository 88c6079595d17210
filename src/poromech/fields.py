r"""The one owner of the coordinates x <-> X and of the fields reconstructed from a state.

Two coordinates describe the sample (paper Sec. II.A): the Eulerian position
:math:`x` and the Lagrangian (reference) position :math:`X = x - u_s`, with
the solid displacement :math:`u_s(L) = 0` at the wall. Under the exact
kinematics the sample occupies :math:`[\delta(t), L]` in :math:`x`, and the
computation lives on :math:`x`; the linear model is written on the fixed
domain :math:`[0, L]`, which the paper reads as the reference domain (its
Lagrangian interpretation, Sec. III.C): the computation lives on :math:`X`
and :math:`x = X + u_s`. In both, the strain of the linear elasticity law is

.. math:: \frac{\partial u_s}{\partial \zeta} = \frac{\phi_f - \phi_{f,0}}{1 - \phi_{f,0}}

in the coordinate :math:`\zeta` the computation lives on (:math:`x` for the
exact kinematics, Eq. 44 and :math:`1 - 1/J`; :math:`X` for the linear model,
Eq. 46). :func:`coordinates` is the only place that turns one coordinate into
the other; steady states, the linear model's series, the time integration and
the plots all go through it.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "coordinates",
    "grid_coordinate",
    "gauged",
    "node_fields",
    "uniform_displacement",
    "uniform_porosity",
]


def coordinates(model, zeta, u_s):
    """(x, X) from the coordinate ``zeta`` the model is computed on and the displacement.

    Parameters
    ----------
    model : Model
        Its kinematics decide what ``zeta`` is: the Eulerian x for exact
        kinematics, the Lagrangian X for linear kinematics.
    zeta, u_s : array_like
        Positions [m] and the solid displacement there [m].

    Returns
    -------
    (x, X) : tuple of ndarray
        x = X + u_s in both cases.
    """
    zeta = np.asarray(zeta, dtype=float)
    u_s = np.asarray(u_s, dtype=float)
    if model.exact:
        return zeta, zeta - u_s
    return zeta + u_s, zeta


def grid_coordinate(model, x, X):
    """The coordinate the model is computed on: x (exact kinematics) or X (linear)."""
    return x if model.exact else X


def node_fields(model, zeta, phi, u_s, darcy, q, below=0.0) -> dict:
    """Every field at a set of nodes, from the porosity, displacement and Darcy flux there.

    Parameters
    ----------
    model : Model
    zeta : ndarray
        Node positions in the computational coordinate (see :func:`coordinates`) [m].
    phi, u_s : ndarray
        Porosity [-] and solid displacement [m] at the nodes; the last node is the wall.
    darcy : ndarray
        Darcy flux w = phi (v_f - v_s) = -(k/mu) d sigma'/dx at the nodes [m/s] (Eq. 10).
    q : float or ndarray
        Total flux q = phi v_f + (1 - phi) v_s, uniform in space [m/s] (Eq. 31b);
        one per row of the fields.
    below : float or ndarray
        Under a body force, the force per unit area on the solid between each node and
        the wall [Pa] (:mod:`poromech.problems.body_force`): the pore pressure is then
        the excess over the hydrostatic, p = sigma' - sigma'(L) - below.

    Returns
    -------
    dict
        x, X, phi, J, u_s, sigma_xx, sigma_yy, p (with p(L) = 0, Eq. D7), v_s, v_f.
    """
    x, X = coordinates(model, zeta, u_s)
    sigma = model.stress(phi)
    q = np.asarray(q, dtype=float)[..., None] if np.ndim(q) else q
    return {
        "x": x,
        "X": X,
        "phi": phi,
        "J": model.J_of_phi(phi),
        "u_s": u_s,
        "sigma_xx": sigma,
        "sigma_yy": model.lateral_stress(phi),
        "p": sigma - sigma[..., -1:] - below,
        "v_s": q - darcy,
        "v_f": q + (1.0 - phi) * darcy / phi,
    }


def gauged(problem, row: dict) -> dict:
    """The fields of ``row`` with the pressure measured from where the fluid is ambient.

    :func:`node_fields` takes p(L) = 0 at the wall (Eq. D7, the paper's). A sample
    drained through the piston only has its ambient pressure at the piston instead,
    p(delta) = 0, and the pressure at the sealed wall is what a transducer in the base
    reads; the pressure drop p(delta) - p(L) is the same in both.
    """
    if getattr(problem, "drainage", "both") != "piston":
        return row
    p = np.asarray(row["p"])
    return {**row, "p": p - p[..., :1]}


def uniform_porosity(model, delta):
    r"""The porosity of the uniform state whose free edge has moved by ``delta`` [m].

    A uniform strain :math:`e = (\phi_f - \phi_{f,0})/(1 - \phi_{f,0})` over the
    computed domain moves the edge by :math:`\delta = -e\,(L - \delta)` under the exact
    kinematics (so that J = 1 - delta/L) and by :math:`\delta = -e L` for the linear model.
    """
    L, phi0 = model.material.L, model.phi0
    delta = np.asarray(delta, dtype=float)
    length = L - delta if model.exact else L
    return phi0 - (1.0 - phi0) * delta / length


def uniform_displacement(model, phi):
    """The edge displacement [m] of the uniform state of porosity ``phi``; the inverse of
    :func:`uniform_porosity`."""
    L, phi0 = model.material.L, model.phi0
    a = (phi0 - np.asarray(phi, dtype=float)) / (1.0 - phi0)
    return a * L / (1.0 + a) if model.exact else a * L

r"""A layer at rest under a body force: where a surcharge on a settled soil layer starts.

At rest there is no flow, the excess pore pressure vanishes, and equilibrium with a body
force (:mod:`~poromech.problems.body_force`) makes the effective stress grow linearly in
the material coordinate from the free edge,

.. math:: \sigma'_{xx}(X) = \sigma'^\star - \frac{\mathrm{d}W}{\mathrm{d}X}\,X,

for every law, so that the volume ratio is :math:`J(X) = J(\sigma'_{xx}(X))` (the law's
inverse) and the free edge sits at :math:`\delta = \int_0^L (1 - J)\,\mathrm{d}X` (Eqs. 27,
41). :func:`at_rest` gives the profile as cells whose faces are the Chebyshev nodes of the
material coordinate, each cell's porosity its exact average (Gauss-Legendre in X), which
the engine reads spectrally and the finite volumes remap conservatively.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["REST_CELLS", "Rest", "at_rest"]

#: The cells of the profile at rest (the Chebyshev intervals of X).
REST_CELLS = 64
#: The Gauss-Legendre points of each cell's average.
_POINTS = 12


@dataclass(frozen=True)
class Rest:
    """A layer's profile at rest, as cells.

    Attributes
    ----------
    X : ndarray
        The cells' faces in the material coordinate [m], 0 to L.
    x : ndarray
        Their positions [m], delta to L.
    phi : ndarray
        Each cell's mean porosity [-].
    delta : float
        The free edge's position [m].
    """

    X: np.ndarray
    x: np.ndarray
    phi: np.ndarray
    delta: float


def at_rest(model, body_force, load: float = 0.0, cells: int = REST_CELLS) -> Rest:
    """The profile at rest under ``body_force`` and the effective stress ``load`` [Pa] at the
    free edge (the paper's sign: compression negative), for either kinematics.

    Raises
    ------
    ValueError
        Where the stress at the base is past what the law can carry (the model's own
        message, naming the stress).
    """
    L = model.material.L
    j = np.arange(cells + 1)
    X = 0.5 * L * (1.0 - np.cos(np.pi * j / cells))
    X[0], X[-1] = 0.0, L
    per_length = 0.0 if body_force is None else float(body_force.per_length(model))
    nodes, weights = np.polynomial.legendre.leggauss(_POINTS)
    a, b = X[:-1, None], X[1:, None]
    points = a + 0.5 * (b - a) * (nodes + 1.0)  # (cells, points)
    phi = model.phi_of_stress(load - per_length * points, "the effective stress at rest")
    half = 0.5 * (b - a)[:, 0]
    phi0 = model.phi0
    if model.exact:  # each cell spans the integral of J over its material
        dx = half * np.sum(weights * model.J_of_phi(phi), axis=-1)
        cell_phi = 1.0 - (1.0 - phi0) * np.diff(X) / dx
        x = L - np.concatenate([np.cumsum(dx[::-1])[::-1], [0.0]])
        delta = float(x[0])
    else:  # the linear model: on X, its porosity's average; delta the integral of 1 - v
        cell_phi = half * np.sum(weights * phi, axis=-1) / np.diff(X)
        v = 1.0 + (cell_phi - phi0) / (1.0 - phi0)
        delta = float(np.sum((1.0 - v) * np.diff(X)))
        x = X.copy()  # (the linear model's states are on X)
    return Rest(X=X, x=x, phi=cell_phi, delta=delta)

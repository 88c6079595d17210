"""The results of the steady states (:func:`poromech.steady_state`, :func:`poromech.max_values`):
immutable containers of named fields (paper Secs. IV.A, V.A)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from poromech.results._frozen import _frozen_array, _frozen_number

__all__ = ["MaxValues", "SteadyFields", "SteadyState"]


@dataclass(frozen=True)
class SteadyFields:
    r"""The profiles of a steady state, each shaped ``load_shape + (npoints,)``.

    Attributes
    ----------
    x : ndarray
        Eulerian position [m], from the free edge :math:`x=\delta^\star` to the
        wall :math:`x=L` (for the linear model, :math:`x = X + u_s`).
    X : ndarray
        Lagrangian (reference) position :math:`X = x - u_s` [m], in [0, L].
    phi : ndarray
        Porosity :math:`\phi_f` [-].
    J : ndarray
        Jacobian determinant :math:`J=(1-\phi_{f,0})/(1-\phi_f)` [-] (Eq. 27).
    u_s : ndarray
        Solid displacement [m]; :math:`u_s(\delta^\star)=\delta^\star`, :math:`u_s(L)=0` (Eq. 34).
    sigma_xx : ndarray
        Axial effective stress :math:`\sigma'_{xx}` [Pa] (negative in compression).
    sigma_yy : ndarray
        Lateral effective stress :math:`\sigma'_{yy}=\sigma'_{zz}` on the confining walls [Pa].
    p : ndarray
        Fluid pressure [Pa], with :math:`p(L) = 0` (Eq. D7).
    """

    x: np.ndarray
    X: np.ndarray
    phi: np.ndarray
    J: np.ndarray
    u_s: np.ndarray
    sigma_xx: np.ndarray
    sigma_yy: np.ndarray
    p: np.ndarray

    def __post_init__(self):
        for f in fields(self):
            object.__setattr__(self, f.name, _frozen_array(getattr(self, f.name)))

    @property
    def names(self) -> tuple[str, ...]:
        """The names of the profiles, in order."""
        return tuple(f.name for f in fields(self))


@dataclass(frozen=True)
class SteadyState:
    r"""A steady state of a model under a problem (paper Secs. IV.A, V.A, App. D).

    Scalars are floats for scalar loads, and arrays shaped like the broadcast
    loads otherwise.

    Attributes
    ----------
    model : Model
        The model solved.
    problem : Consolidation or FluidDriven
        The problem solved.
    load : float or ndarray
        Effective stress :math:`\sigma'^\star` applied at the free edge [Pa].
    delta : float or ndarray
        Deflection of the free edge :math:`\delta^\star` [m] (positive towards the wall).
    flux : float or ndarray
        Total volume flux :math:`q^\star` [m/s].
    pressure_drop : float or ndarray
        :math:`\Delta p^\star = p(\delta^\star) - p(L)` [Pa].
    fields : SteadyFields
        The profiles.
    """

    model: Any
    problem: Any
    load: float | np.ndarray
    delta: float | np.ndarray
    flux: float | np.ndarray
    pressure_drop: float | np.ndarray
    fields: SteadyFields

    def __post_init__(self):
        for name in ("load", "delta", "flux", "pressure_drop"):
            object.__setattr__(self, name, _frozen_number(getattr(self, name)))

    def _repr_html_(self) -> str:
        """The steady state as an HTML table and figure, for Jupyter."""
        from poromech import display

        return display.steady_html(self)

    @property
    def shape(self) -> tuple[int, ...]:
        """The shape of the broadcast loads (``()`` for scalar loads)."""
        return np.shape(self.delta)


@dataclass(frozen=True)
class MaxValues:
    r"""The largest steady flux, pressure drop and deflection for a load (paper App. E).

    They occur together, when the porosity vanishes at the wall,
    :math:`\phi_f(L) = 0` (Eqs. E1-E3).

    Attributes
    ----------
    flux : float or ndarray
        :math:`q^\star_\mathrm{max}` [m/s] (Eq. E1).
    pressure_drop : float or ndarray
        :math:`\Delta p^\star_\mathrm{max}` [Pa] (Eq. E2).
    delta : float or ndarray
        :math:`\delta^\star_\mathrm{max}` [m] (Eq. E3).
    """

    flux: float | np.ndarray
    pressure_drop: float | np.ndarray
    delta: float | np.ndarray

    def __post_init__(self):
        for name in ("flux", "pressure_drop", "delta"):
            object.__setattr__(self, name, _frozen_number(getattr(self, name)))

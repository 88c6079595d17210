"""Result objects: immutable containers of named fields.

Every array a result holds is made read-only, so that a result cannot be
changed in place after it is returned; derived quantities are new arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np


def _frozen_array(value) -> np.ndarray:
    """A read-only float view of ``value`` (a copy only if it is not a float array)."""
    arr = np.asarray(value, dtype=float).view()
    arr.setflags(write=False)
    return arr


def _frozen_number(value) -> float | np.ndarray:
    """A float for a 0-d value, a read-only float array otherwise."""
    arr = np.asarray(value, dtype=float)
    return float(arr) if arr.ndim == 0 else _frozen_array(arr)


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


@dataclass(frozen=True, eq=False)
class Solution:
    """Result of :func:`poromech.solve`.

    Time series have shape (nt,); profiles have shape (nt, N + 2), on the
    nodes free edge, N cell centres, wall (cell values are cell averages).

    Attributes
    ----------
    model, problem
        What was solved.
    t : ndarray
        Output times [s].
    delta, flux, pressure_drop, load : ndarray
        Deflection delta(t) [m], total flux q(t) [m/s], pressure drop
        p(delta) - p(L) [Pa] and applied effective stress sigma'*(t) [Pa].
    x, X : ndarray
        Eulerian and Lagrangian coordinates of the nodes [m].
    phi, J, u_s, sigma_xx, sigma_yy, p, v_s, v_f : ndarray
        Porosity, Jacobian, solid displacement [m], axial and lateral effective
        stress [Pa], pore pressure [Pa], solid and fluid velocities [m/s].
    x_faces : ndarray
        Eulerian positions of the cell faces, shape (nt, N + 1).
    success, message, nfev, njev, nlu
        How the solve went: scipy-style diagnostics.
    """

    profile_names = ("x", "X", "phi", "J", "u_s", "sigma_xx", "sigma_yy", "p", "v_s", "v_f")
    series_names = ("delta", "flux", "pressure_drop", "load")

    model: object
    problem: object
    t: np.ndarray
    delta: np.ndarray
    flux: np.ndarray
    pressure_drop: np.ndarray
    load: np.ndarray
    x: np.ndarray
    X: np.ndarray
    phi: np.ndarray
    J: np.ndarray
    u_s: np.ndarray
    sigma_xx: np.ndarray
    sigma_yy: np.ndarray
    p: np.ndarray
    v_s: np.ndarray
    v_f: np.ndarray
    x_faces: np.ndarray
    success: bool = True
    message: str = ""
    nfev: int = 0
    njev: int = 0
    nlu: int = 0
    attrs: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in ("t", "x_faces", *self.profile_names, *self.series_names):
            object.__setattr__(self, name, _frozen_array(getattr(self, name)))

    @property
    def cells(self) -> int:
        return self.x_faces.shape[-1] - 1

    @property
    def final_state(self):
        """The last output state, to start another run from (``solve(initial=...)``)."""
        from poromech.solver import State

        xf = self.x_faces[-1]
        return State(
            phi=self.phi[-1, 1:-1].copy(),
            delta=float(self.delta[-1]),
            faces=(xf - xf[0]) / (xf[-1] - xf[0]),
            t=float(self.t[-1]),
        )

    def solid_volume(self) -> np.ndarray:
        """Solid volume per unit area, sum of (1 - phi_i) dx_i, at each output time (Eq. 41)."""
        dx = np.diff(self.x_faces, axis=-1)
        return np.sum((1.0 - self.phi[:, 1:-1]) * dx, axis=-1)

    def to_xarray(self):
        """The solution as an xarray Dataset.

        Dimensions ``t`` (output times), ``node`` (free edge, cell centres,
        wall) and ``face``; every variable carries its units and a long name;
        the model, the problem and the solver's diagnostics are attributes.
        """
        import xarray as xr

        data = {}
        for name in self.series_names:
            data[name] = ("t", np.asarray(self.delta if name == "delta" else getattr(self, name)))
        for name in self.profile_names:
            data[name] = (("t", "node"), np.asarray(getattr(self, name)))
        data["x_faces"] = (("t", "face"), np.asarray(self.x_faces))
        ds = xr.Dataset(data, coords={"t": np.asarray(self.t)})
        for name, (units, long_name) in _VARIABLES.items():
            ds[name].attrs.update(units=units, long_name=long_name)
        ds.attrs.update(_describe(self.model, self.problem))
        ds.attrs.update(
            success=int(self.success),
            message=self.message,
            nfev=self.nfev,
            njev=self.njev,
            nlu=self.nlu,
        )
        return ds

    def to_netcdf(self, path) -> None:
        """Write :meth:`to_xarray` to a NetCDF-4 file (read back with :func:`read_netcdf`)."""
        self.to_xarray().to_netcdf(path, engine="h5netcdf")


_VARIABLES = {
    "t": ("s", "time"),
    "delta": ("m", "deflection of the free edge"),
    "flux": ("m/s", "total volume flux q"),
    "pressure_drop": ("Pa", "pressure drop p(delta) - p(L)"),
    "load": ("Pa", "applied effective stress at the free edge"),
    "x": ("m", "Eulerian position"),
    "X": ("m", "Lagrangian position"),
    "phi": ("1", "porosity"),
    "J": ("1", "Jacobian determinant"),
    "u_s": ("m", "solid displacement"),
    "sigma_xx": ("Pa", "axial effective stress"),
    "sigma_yy": ("Pa", "lateral effective stress"),
    "p": ("Pa", "pore pressure"),
    "v_s": ("m/s", "solid velocity"),
    "v_f": ("m/s", "fluid velocity"),
    "x_faces": ("m", "Eulerian position of the cell faces"),
}


def _describe(model, problem) -> dict[str, Any]:
    """NetCDF-safe attributes describing a model and a problem."""
    mat = model.material
    attrs: dict[str, Any] = {
        "model": model.name,
        "kinematics": model.kinematics,
        "elasticity": repr(model.elasticity),
        "permeability": repr(model.permeability),
        "problem": type(problem).__name__,
        "imposed": problem.imposed,
    }
    for name in ("phi0", "M", "Lambda", "k0", "mu", "L"):
        attrs[f"material_{name}"] = float(getattr(mat, name))
    for name in ("load", "pressure_drop", "flux"):
        value = getattr(problem, name, None)
        if value is None:
            continue
        attrs[name] = repr(value) if callable(value) else float(value)
    return attrs


def read_netcdf(path):
    """Read a solution written by :meth:`Solution.to_netcdf` as an xarray Dataset."""
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()

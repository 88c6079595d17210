"""The steady state of a cylinder or sphere (:func:`poromech.steady_state` of a
:class:`~poromech.CavityInjection`): its profiles against the reference radius."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from poromech.results._frozen import _frozen_array

__all__ = ["RADIAL_FIELDS", "RadialSolution", "RadialSteadyState"]

#: The variables of :meth:`RadialSolution.to_xarray`: (dimensions, units, long name).
RADIAL_FIELDS = {
    "u": (("t", "R"), "m", "radial displacement"),
    "r": (("t", "R"), "m", "current radius"),
    "lambda_r": (("t", "R"), "1", "radial stretch"),
    "lambda_theta": (("t", "R"), "1", "hoop stretch"),
    "J": (("t", "R"), "1", "volume ratio"),
    "phi": (("t", "R"), "1", "porosity"),
    "sigma_r": (("t", "R"), "Pa", "radial effective stress"),
    "sigma_theta": (("t", "R"), "Pa", "hoop effective stress"),
    "sigma_z": (("t", "R"), "Pa", "third principal effective stress"),
    "p": (("t", "R"), "Pa", "pore pressure over the outer surface's"),
    "force": (("t",), "N", "a cylinder's axial force: the axial total stress over its section"),
    "outflow": (("t",), "m/s", "Darcy flux out through the outer surface"),
    "lambda_z": (("t",), "1", "axial stretch"),
}


@dataclass(frozen=True)
class RadialSteadyState:
    r"""A radial steady state: profiles at the reference radii ``R`` (from the cavity's
    wall to the outer surface) and its flux and pressure drop. Stresses are the paper's
    (negative in compression).

    Attributes
    ----------
    R : ndarray
        The reference radius [m].
    r : ndarray
        The current radius [m]; ``u = r - R`` the radial displacement.
    lambda_r, lambda_theta : ndarray
        The principal stretches dr/dR and r/R [-].
    J : ndarray
        The volume ratio :math:`\lambda_r\lambda_\theta^a` [-].
    phi : ndarray
        The porosity [-].
    sigma_r, sigma_theta : ndarray
        The radial and hoop effective stresses [Pa].
    p : ndarray
        The fluid's pressure over the outer surface's [Pa].
    pressure_drop : float
        p at the cavity [Pa].
    flux : float
        The volume through each shell per unit time per unit of the cavity wall's reference
        area [m/s]: :math:`r^a w = \text{flux}\,A^a`.
    geometry, outer : Cylinder or Sphere, str
        The body and its outer surface's condition.
    method : str
        How it was solved: ``"collocation"`` or ``"bvp"``.
    """

    R: np.ndarray
    r: np.ndarray
    lambda_r: np.ndarray
    lambda_theta: np.ndarray
    J: np.ndarray
    phi: np.ndarray
    sigma_r: np.ndarray
    sigma_theta: np.ndarray
    p: np.ndarray
    pressure_drop: float
    flux: float
    geometry: object
    outer: str
    method: str

    def __post_init__(self):
        for f in fields(self)[:9]:
            object.__setattr__(self, f.name, _frozen_array(getattr(self, f.name)))

    @property
    def u(self) -> np.ndarray:
        """The radial displacement r - R [m]."""
        return self.r - self.R

    def __repr__(self) -> str:
        return (
            f"<RadialSteadyState of a {self.geometry.name} ({self.outer} outside), "
            f"{self.method}: pressure drop {self.pressure_drop:.6g} Pa, flux "
            f"{self.flux:.6g} m/s, cavity radius {float(self.r[0]):.6g} m>"
        )


@dataclass(frozen=True)
class RadialSolution:
    r"""A radial body in time: its fields at the output times (rows) and the reference
    radii (columns, from the centre or the cavity's wall to the outer surface). Stresses
    are the paper's (negative in compression).

    Attributes
    ----------
    t : ndarray
        The output times [s], (nt,).
    R : ndarray
        The points' reference radii [m].
    u, r : ndarray
        The radial displacement and the current radius [m], (nt, npoints).
    lambda_r, lambda_theta, J, phi : ndarray
        The stretches, the volume ratio and the porosity [-].
    sigma_r, sigma_theta, sigma_z : ndarray
        The radial, hoop and third principal (a cylinder's axial) effective stresses [Pa].
    p : ndarray
        The fluid's pressure over the surface's [Pa].
    force : ndarray
        A cylinder's axial force, the axial total stress over its current section [N], (nt,)
        (a disc's platens'; a swelling rod's with the bath's pressure); NaN for a sphere.
    outflow : ndarray
        The Darcy flux out through the surface [m/s], (nt,): the sphere's volume falls at
        the rate 4 pi r_B^2 outflow.
    lambda_z : ndarray
        A cylinder's axial stretch, (nt,): a disc's 1 - delta/h (imposed, or under a load
        its creep); 1 for other bodies.
    geometry : Sphere or Cylinder
    message : str
    success : bool
    method : str
        ``"engine"`` (the collocation of :mod:`poromech.engine.radial`) or
        ``"finite-volume"`` (:mod:`poromech.finite_volume.radial`).
    """

    t: np.ndarray
    R: np.ndarray
    u: np.ndarray
    r: np.ndarray
    lambda_r: np.ndarray
    lambda_theta: np.ndarray
    J: np.ndarray
    phi: np.ndarray
    sigma_r: np.ndarray
    sigma_theta: np.ndarray
    sigma_z: np.ndarray
    p: np.ndarray
    force: np.ndarray
    outflow: np.ndarray
    lambda_z: np.ndarray
    geometry: object
    message: str
    success: bool
    method: str = "engine"

    NAMES = (
        "u", "r", "lambda_r", "lambda_theta", "J", "phi", "sigma_r", "sigma_theta", "sigma_z",
        "p",
    )  # fmt: skip

    def __post_init__(self):
        for name in ("t", "R", "outflow", "force", "lambda_z", *self.NAMES):
            object.__setattr__(self, name, _frozen_array(getattr(self, name)))

    @classmethod
    def of(
        cls, system, rows: list, message: str, success: bool, method: str = "engine"
    ) -> RadialSolution:
        """The solution of a run's recorded rows (each a dict of the fields at one time)."""
        n = np.asarray(system.R).size
        fields = {
            name: np.array([row[name] for row in rows]) if rows else np.zeros((0, n))
            for name in cls.NAMES
        }
        t = np.array([row["t"] for row in rows], dtype=float)
        series = {
            name: np.array([row[name] for row in rows], dtype=float)
            for name in ("outflow", "force", "lambda_z")
        }
        return cls(t=t, R=np.asarray(system.R), geometry=system.geometry, message=message,
                   success=success, method=method, **series, **fields)  # fmt: skip

    def to_xarray(self):
        """The solution as an xarray Dataset: dimensions ``t`` and ``R`` (the reference
        radius), the variables of :data:`RADIAL_FIELDS` with their units and long names,
        the body and how the run ended as attributes."""
        import xarray as xr

        data = {
            name: (dims, np.asarray(getattr(self, name)), {"units": unit, "long_name": long})
            for name, (dims, unit, long) in RADIAL_FIELDS.items()
        }
        geometry = self.geometry
        return xr.Dataset(
            data,
            coords={"t": ("t", np.asarray(self.t), {"units": "s"}),
                    "R": ("R", np.asarray(self.R), {"units": "m"})},
            attrs={"geometry": geometry.name, "inner": geometry.inner, "outer": geometry.outer,
                   "message": self.message, "success": int(self.success),
                   "method": self.method},
        )  # fmt: skip

    def to_netcdf(self, path) -> None:
        """Write :meth:`to_xarray` to a NetCDF-4 file (h5netcdf), replaced whole."""
        from poromech._files import replacing

        with replacing(path) as temp:
            self.to_xarray().to_netcdf(temp, engine="h5netcdf")

    @property
    def centre_pressure(self) -> np.ndarray:
        """p at the inner edge [Pa], (nt,): at a solid sphere's centre, Cryer's curve; at a
        cavity's wall, the injection's pressure."""
        return self.p[:, 0]

    @property
    def radius(self) -> np.ndarray:
        """The current outer radius [m], (nt,)."""
        return self.r[:, -1]

    def __repr__(self) -> str:
        return (
            f"<RadialSolution of a {self.geometry.name}: {self.t.size} times, "
            f"{self.R.size} points: {self.message}>"
        )

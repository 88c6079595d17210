"""Runs read from the xarray Dataset of a Solution (``Solution.to_xarray()``, NetCDF).

The one place :mod:`poromech.plot` reads a Dataset: its variables, the
material's scales from its attributes, and the model's style from the class
names of its laws, mapped back to the laws' registry names.
"""

from __future__ import annotations

import numpy as np

from poromech.laws import ELASTICITY, PERMEABILITY
from poromech.plot.labels import SERIES
from poromech.plot.style import _style

#: Registry name of each shipped law, by its class name (as a Dataset records it).
_LAW_OF_CLASS = {cls.__name__: name for name, cls in (*ELASTICITY.items(), *PERMEABILITY.items())}


def is_dataset(data) -> bool:
    """Whether ``data`` is an xarray Dataset (without importing xarray)."""
    return hasattr(data, "data_vars") and hasattr(data, "attrs")


def run_of(ds, name: str):
    """The :class:`~poromech.plot.run._Run` of a Dataset; ValueError if it is not a run's."""
    from poromech.plot.run import _Run

    required = ("t", "X", *SERIES)
    needed = ("model", "kinematics", "material_L", "material_M", "material_k0", "material_mu")
    missing = [v for v in required if v not in ds.variables]
    lacking = [a for a in needed if a not in ds.attrs]
    if missing or lacking:
        what = []
        if missing:
            what.append("the variables " + ", ".join(missing))
        if lacking:
            what.append("the attributes " + ", ".join(lacking))
        raise ValueError(
            f"{name} is not the Dataset of a poromech Solution: it lacks {' and '.join(what)}"
        )
    attrs = ds.attrs
    L, M = float(attrs["material_L"]), float(attrs["material_M"])
    k0, mu = float(attrs["material_k0"]), float(attrs["material_mu"])
    parts = (
        _law(attrs.get("elasticity")),
        _law(attrs.get("permeability")),
        str(attrs["kinematics"]),
    )
    return _Run(
        t=np.asarray(ds["t"].values, dtype=float),
        get=lambda key: np.asarray(ds[key].values, dtype=float),
        scales={"L": L, "M": M, "flux": k0 * M / (mu * L), "T_pe": mu * L**2 / (k0 * M)},
        style=_style(parts, str(attrs["model"])),
        name=str(attrs["model"]),
        consolidation=str(attrs.get("problem", "")) == "Consolidation",
        imposed=str(attrs.get("imposed", "")),
        loads={key: attrs.get(key) for key in ("load", "pressure_drop", "flux")},
    )


def _law(text) -> str | None:
    """The registry name of a law from its recorded repr ``ClassName(...)``, or None."""
    return _LAW_OF_CLASS.get(str(text or "").split("(", 1)[0])

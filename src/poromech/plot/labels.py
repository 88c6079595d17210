"""What the figures can show, with their axis labels and their scales.

Quantities are shown in the paper's dimensionless groups: lengths over L,
stresses and pressures over M, times over T_pe and fluxes over k0 M/(mu L)
(with the default material these are the values themselves). Each table maps
a field or series name to (axis label, name of its scale); the scale names are
``"L"``, ``"M"`` and ``"flux"`` (k0 M/(mu L)), None for a dimensionless field.
"""

from __future__ import annotations

#: The profiles of a SteadyState: field name -> (axis label, scale).
STEADY_FIELDS = {
    "phi": (r"porosity $\phi_f$", None),
    "J": (r"Jacobian $J$", None),
    "u_s": (r"displacement $u_s/L$", "L"),
    "sigma_xx": (r"effective stress $\sigma'_{xx}/\mathcal{M}$", "M"),
    "sigma_yy": (r"lateral effective stress $\sigma'_{yy}/\mathcal{M}$", "M"),
    "p": (r"pressure $p/\mathcal{M}$", "M"),
    "x": (r"position $x/L$", "L"),
}

#: The profiles of a Solution: field name -> (axis label, scale).
SOLUTION_FIELDS = {
    **STEADY_FIELDS,
    "v_s": (r"solid velocity $v_s\,\mu L/(k_0\mathcal{M})$", "flux"),
    "v_f": (r"fluid velocity $v_f\,\mu L/(k_0\mathcal{M})$", "flux"),
}

#: The profiles drawn by default: porosity, displacement, effective stress and pressure.
DEFAULT_FIELDS = ("phi", "u_s", "sigma_xx", "p")

#: The time series of a Solution: name -> (axis label, scale).
SERIES = {
    "delta": (r"deflection $\delta/L$", "L"),
    "flux": (r"flux $q\,\mu L/(k_0\mathcal{M})$", "flux"),
    "pressure_drop": (r"pressure drop $\Delta p/\mathcal{M}$", "M"),
    "load": (r"applied stress $\sigma'^\star/\mathcal{M}$", "M"),
}

#: The symbol of each series, for the labels of its approach to steady state.
SERIES_SYMBOLS = {"delta": r"\delta", "flux": "q", "pressure_drop": r"\Delta p", "load": r"\sigma'"}

#: Label of the load axis of the paper's sweeps, by problem (Figs. 6 and 11).
LOAD_LABELS = {
    "consolidation": r"$|\sigma'^\star/\mathcal{M}|$",
    "fluid-driven": r"$\Delta p^\star/\mathcal{M}$",
}

TIME_LABEL = r"time $t/T_\mathrm{pe}$"
LAGRANGIAN_LABEL = r"$X/L$"


def _check_fields(fields, table: dict) -> list[str]:
    """The field names as a list, each one of ``table``; ValueError otherwise."""
    fields = list(fields)
    unknown = [f for f in fields if f not in table]
    if unknown or not fields:
        raise ValueError(f"fields must be a non-empty list of {', '.join(table)}, got {fields!r}")
    return fields

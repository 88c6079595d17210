r"""What the figures can show: each quantity's name, symbol, scale and SI unit, and its labels.

Every axis says what it shows in words, then its symbol, in one of two unit
systems (``units=``):

- ``"paper"``: the paper's dimensionless groups, lengths over L, stresses and
  pressures over M, times over T_pe and velocities and fluxes over
  k0 M/(mu L): "effective stress $\sigma'_{xx}/\mathcal{M}$", "time $t/T_\mathrm{pe}$";
- ``"SI"``: the quantity itself with its unit: "effective stress
  $\sigma'_{xx}$ [Pa]", "time $t$ [s]";
- ``"auto"`` (the default of the plot functions): the paper's groups for
  the default material (M = L = k0 = mu = 1, where the groups are the values
  themselves), SI with units for any other.

Dimensionless quantities (the porosity phi_f, the Jacobian J) read the same
in both. :data:`QUANTITIES` is the one table; :func:`axis_label` and
:func:`value_label` write its labels. The tables :data:`STEADY_FIELDS`,
:data:`SOLUTION_FIELDS` and :data:`SERIES` map each name to its paper label
and the name of its scale (``"L"``, ``"M"``, ``"flux"``, or None).
"""

from __future__ import annotations

from dataclasses import dataclass

from poromech.units import FIELDS

__all__ = [
    "DEFAULT_FIELDS",
    "LAGRANGIAN_LABEL",
    "LOAD_LABELS",
    "QUANTITIES",
    "SERIES",
    "SERIES_SYMBOLS",
    "SOLUTION_FIELDS",
    "STEADY_FIELDS",
    "TIME_LABEL",
    "UNITS",
    "Quantity",
    "axis_label",
    "resolve_units",
    "value_label",
]

#: The unit systems of the figures' axes.
UNITS = ("auto", "paper", "SI")

#: How each scale makes a quantity's symbol a dimensionless group.
_GROUPS = {
    "L": "{}/L",
    "M": r"{}/\mathcal{{M}}",
    "T_pe": r"{}/T_\mathrm{{pe}}",
    "flux": r"{}\,\mu L/(k_0\mathcal{{M}})",
}


@dataclass(frozen=True)
class Quantity:
    r"""A quantity of the figures: its name in words, its symbol (mathtext), its scale and unit.

    ``scale`` names the :class:`~poromech.Material` scale it is divided by in
    the paper's groups (``"L"``, ``"M"``, ``"T_pe"``, ``"flux"`` for
    k0 M/(mu L)), None for a dimensionless quantity; ``unit`` is its SI unit.
    """

    name: str
    symbol: str
    scale: str | None = None
    unit: str = ""

    def symbol_in(self, units: str) -> str:
        """The symbol in a unit system: the group (paper) or the quantity itself (SI)."""
        if units == "paper" and self.scale is not None:
            return _GROUPS[self.scale].format(self.symbol)
        return self.symbol


def _quantity(field: str, name: str, symbol: str, scale: str | None = None) -> Quantity:
    """A quantity with the SI unit of its field (:data:`poromech.units.FIELDS`, the one
    table of the fields' units)."""
    unit = FIELDS[field][0]
    return Quantity(name, symbol, scale, "" if unit == "1" else unit)


#: The quantities by field or series name.
QUANTITIES = {
    "phi": _quantity("phi", "porosity", r"\phi_f"),
    "J": _quantity("J", "Jacobian", "J"),
    "u_s": _quantity("u_s", "displacement", "u_s", "L"),
    "sigma_xx": _quantity("sigma_xx", "effective stress", r"\sigma'_{xx}", "M"),
    "sigma_yy": _quantity("sigma_yy", "lateral effective stress", r"\sigma'_{yy}", "M"),
    "p": _quantity("p", "pressure", "p", "M"),
    "x": _quantity("x", "position", "x", "L"),
    "X": _quantity("X", "Lagrangian coordinate", "X", "L"),
    "v_s": _quantity("v_s", "solid velocity", "v_s", "flux"),
    "v_f": _quantity("v_f", "fluid velocity", "v_f", "flux"),
    "t": _quantity("t", "time", "t", "T_pe"),
    "delta": _quantity("delta", "deflection", r"\delta", "L"),
    "flux": _quantity("flux", "flux", "q", "flux"),
    "pressure_drop": _quantity("pressure_drop", "pressure drop", r"\Delta p", "M"),
    "load": _quantity("load", "applied stress", r"\sigma'^\star", "M"),
    "applied_pressure_drop": _quantity("pressure_drop", "pressure drop", r"\Delta p^\star", "M"),
    "applied_flux": _quantity("flux", "flux", r"q^\star", "flux"),
}


def resolve_units(units: str, material) -> str:
    """The unit system of a figure: "paper" or "SI" ("auto": paper for the default material).

    Raises
    ------
    ValueError
        For a name not in :data:`UNITS`.
    """
    if units not in UNITS:
        raise ValueError(f"units must be one of {', '.join(UNITS)}, got {units!r}")
    if units != "auto":
        return units
    default = all(float(getattr(material, name)) == 1.0 for name in ("M", "L", "k0", "mu"))
    return "paper" if default else "SI"


def axis_label(name: str, units: str = "paper") -> str:
    r"""The axis label of a quantity: its name, then its symbol (and its unit in SI).

    >>> axis_label("sigma_xx")
    "effective stress $\\sigma'_{xx}/\\mathcal{M}$"
    >>> axis_label("t", "SI")
    'time $t$ [s]'
    """
    q = QUANTITIES[name]
    label = f"{q.name} ${q.symbol_in(units)}$"
    if units == "SI" and q.unit:
        label += f" [{q.unit}]"
    return label


def value_label(name: str, value: float, units: str = "paper") -> str:
    r"""A value of a quantity for a legend: "$t/T_\mathrm{pe} = 0.01$" or "$t = 12$ s"."""
    q = QUANTITIES[name]
    text = f"${q.symbol_in(units)} = {value:.3g}$"
    if units == "SI" and q.unit:
        text += f" {q.unit}"
    return text


def _table(names) -> dict:
    return {name: (axis_label(name), QUANTITIES[name].scale) for name in names}


#: The profiles of a SteadyState: field name -> (axis label, scale), in the paper's groups.
STEADY_FIELDS = _table(("phi", "J", "u_s", "sigma_xx", "sigma_yy", "p", "x"))

#: The profiles of a Solution: field name -> (axis label, scale), in the paper's groups.
SOLUTION_FIELDS = {**STEADY_FIELDS, **_table(("v_s", "v_f"))}

#: The profiles drawn by default: porosity, displacement, effective stress and pressure.
DEFAULT_FIELDS = ("phi", "u_s", "sigma_xx", "p")

#: The time series of a Solution: name -> (axis label, scale), in the paper's groups.
SERIES = _table(("delta", "flux", "pressure_drop", "load"))

#: The symbol of each series, for the labels of its approach to steady state.
SERIES_SYMBOLS = {"delta": r"\delta", "flux": "q", "pressure_drop": r"\Delta p", "load": r"\sigma'"}

#: Label of the load axis of the paper's sweeps, by problem (Figs. 6 and 11).
LOAD_LABELS = {
    "consolidation": r"applied stress $|\sigma'^\star|/\mathcal{M}$",
    "fluid-driven": axis_label("applied_pressure_drop"),
}

TIME_LABEL = axis_label("t")
LAGRANGIAN_LABEL = axis_label("X")


def _check_fields(fields, table: dict) -> list[str]:
    """The field names as a list, each one of ``table``; ValueError otherwise."""
    fields = list(fields)
    unknown = [f for f in fields if f not in table]
    if unknown or not fields:
        raise ValueError(f"fields must be a non-empty list of {', '.join(table)}, got {fields!r}")
    return fields

"""The [problem] tables of the radial bodies in a run file: a loaded sphere, a disc between
platens, a swelling sphere or cylinder, the injection from a cavity at a flux.

::

    [problem]
    type = "sphere"                  # pm.SphereConsolidation (Cryer's problem)
    load = "-3 kPa"                  # the total radial stress at the surface
    radius = "5 mm"                  # optional: the material's L

    [problem]
    type = "unconfined"              # pm.UnconfinedCompression between platens
    displacement = "0.1 mm"          # a step, or {type = "ramp", ...}; or load (creep) [Pa]
    thickness = "1 mm"
    radius = "3 mm"                  # optional

    [problem]
    type = "swelling"                # pm.FreeSwelling of a solid body
    geometry = "sphere"              # or "cylinder"
    bath_pressure = "500 Pa"
    axial = "free"                   # a cylinder's: or "fixed"
    radius = "1 mm"                  # optional

    [problem]
    type = "cavity"                  # pm.CavityInjection at a flux, from rest
    geometry = "cylinder"            # or "sphere"
    inner = "1 mm"
    radius = "4 mm"                  # the outer radius; optional
    flux = "1e-7 m/s"
    outer = "free"                   # or "fixed"

Their [run] takes t_end, times, nodes, rtol and atol (the collocation of the radius), or
``method = "finite-volume"`` with cells, rtol and atol; the solution is a
:class:`~poromech.results.radial.RadialSolution`, written to NetCDF whole.
"""

from __future__ import annotations

from typing import Any

from poromech.problems.cavity import (
    OUTER_CONDITIONS,
    CavityInjection,
    SphereConsolidation,
    UnconfinedCompression,
)
from poromech.problems.geometry import Cylinder, Sphere
from poromech.problems.swelling import AXIAL_CONDITIONS, FreeSwelling

from .schema import MISSING, Checker, loading_value, with_unit

__all__ = ["RADIAL_RUN_KEYS", "RADIAL_TYPES", "radial_problem", "radial_table"]

#: The [problem] types of the radial bodies, and the keys each takes besides its type.
RADIAL_TYPES = {
    "sphere": ("load", "radius"),
    "unconfined": ("displacement", "load", "thickness", "radius"),
    "swelling": ("geometry", "bath_pressure", "axial", "radius"),
    "cavity": ("geometry", "inner", "radius", "flux", "pressure_drop", "outer"),
}
#: The [run] settings a radial body takes (besides t_end and times).
RADIAL_RUN_KEYS = ("method", "cells", "nodes", "rtol", "atol")
#: The bodies a geometry key names.
GEOMETRIES = {"sphere": Sphere, "cylinder": Cylinder}


def radial_problem(c: Checker, t: dict, kind: str, L: float | None):
    """The [problem] of a radial ``kind`` (:data:`RADIAL_TYPES`), or None after noting
    why; ``L`` the material's length (a body's radius by default)."""
    from .sections import read_loading

    keys = RADIAL_TYPES[kind]
    for key in t:
        if key not in ("type", *keys):
            c.add(f"problem.{key}", t[key], f"not a key of a {kind} ({', '.join(keys)})")
    before = len(c.issues)
    radius = c.number("problem.radius", t["radius"], "m") if "radius" in t else None

    def geometry(inner=0.0):
        name = c.choice("problem.geometry", t.get("geometry", MISSING), tuple(GEOMETRIES))
        outer = radius if radius is not None else L
        if name is None or outer is None:
            return None
        return GEOMETRIES[name](inner=inner, outer=outer)

    try:
        if kind == "sphere":
            if "load" not in t:
                c.add("problem.load", MISSING, "the total radial stress at the surface [Pa]")
                return None
            load = c.number("problem.load", t["load"], "Pa")
            if len(c.issues) > before:
                return None
            return SphereConsolidation(load=load, radius=radius)
        if kind == "unconfined":
            given = [k for k in ("displacement", "load") if k in t]
            if len(given) != 1:
                c.add("problem.displacement", t.get("displacement", MISSING),
                      "exactly one of problem.displacement [m] (stress relaxation) and "
                      "problem.load [Pa] (creep)")  # fmt: skip
                return None
            name = given[0]
            value = read_loading(c, f"problem.{name}", t[name], "m" if name == "displacement"
                                 else "Pa")  # fmt: skip
            if "thickness" not in t:
                c.add("problem.thickness", MISSING, "the disc's thickness [m]")
                return None
            h = c.number("problem.thickness", t["thickness"], "m")
            if len(c.issues) > before:
                return None
            return UnconfinedCompression(**{name: value}, thickness=h, radius=radius)
        if kind == "swelling":
            pressure = c.number("problem.bath_pressure", t.get("bath_pressure", MISSING), "Pa")
            axial = c.choice("problem.axial", t.get("axial", "free"), AXIAL_CONDITIONS)
            body = geometry()
            if len(c.issues) > before:
                return None
            return FreeSwelling(geometry=body, bath_pressure=pressure, axial=axial)
        # a cavity
        if "pressure_drop" in t:
            c.add("problem.pressure_drop", t["pressure_drop"],
                  "a cavity's pressure-controlled transient is not taken: give problem.flux "
                  "[m/s] (its steady state: poromech steady)")  # fmt: skip
            return None
        inner = c.number("problem.inner", t.get("inner", MISSING), "m")
        flux = c.number("problem.flux", t.get("flux", MISSING), "m/s")
        outer = c.choice("problem.outer", t.get("outer", "free"), OUTER_CONDITIONS)
        body = geometry(inner) if inner is not None else None
        if len(c.issues) > before:
            return None
        return CavityInjection(geometry=body, flux=flux, outer=outer)
    except (TypeError, ValueError) as exc:
        c.add("problem", t, f"a valid {kind}: {exc}")
        return None


def radial_table(problem) -> dict[str, Any]:
    """A radial problem as its [problem] table (SI, units named): what
    :func:`radial_problem` reads back."""
    if isinstance(problem, SphereConsolidation):
        out = {"type": "sphere", "load": with_unit(problem.load, "Pa")}
        radius = problem.radius
    elif isinstance(problem, UnconfinedCompression):
        name = problem.controlled
        unit = "m" if name == "displacement" else "Pa"
        out = {"type": "unconfined", name: loading_value(problem.imposed, unit),
               "thickness": with_unit(problem.thickness, "m")}  # fmt: skip
        radius = problem.radius
    elif isinstance(problem, FreeSwelling):
        out = {"type": "swelling", "geometry": problem.geometry.name,
               "bath_pressure": with_unit(problem.bath_pressure, "Pa"),
               "axial": problem.axial}  # fmt: skip
        radius = problem.geometry.outer
    else:
        if problem.imposed != "flux":
            raise ValueError(
                "a cavity at an imposed pressure drop has no transient to write to a run file "
                "(its steady state: poromech steady); give its flux"
            )
        g = problem.geometry
        out = {"type": "cavity", "geometry": g.name, "inner": with_unit(g.inner, "m"),
               "flux": with_unit(problem.flux, "m/s"), "outer": problem.outer}  # fmt: skip
        radius = g.outer
    if radius is not None:
        out["radius"] = with_unit(radius, "m")
    return out

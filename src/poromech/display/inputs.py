"""The displays of what a run is made of: a material, a model, a problem and its loads."""

from __future__ import annotations

import numpy as np

from poromech.display.table import (
    Html,
    escape,
    is_default_scale,
    number,
    quantity,
    table,
    unit,
    units_note,
    with_unit,
)

PHI = Html("<i>φ</i><sub>f</sub>")
PHI0 = Html("relaxed porosity <i>φ</i><sub>f,0</sub>")
STAR = "<sup>⋆</sup>"
SIGMA = Html("<i>σ</i>′<sub>xx</sub>")

#: Each load of a problem: attribute -> (label, kind of quantity).
LOADS = {
    "load": (Html(f"applied stress <i>σ</i>′{STAR}"), "stress"),
    "pressure_drop": (Html(f"pressure drop <i>Δp</i>{STAR}"), "stress"),
    "flux": (Html(f"flux <i>q</i>{STAR}"), "flux"),
    "displacement": (Html("imposed displacement <i>δ</i>"), "length"),
}


def material_html(material) -> str:
    """The HTML display of a :class:`~poromech.Material`: its parameters and scales, in SI."""
    m = material
    rows = [
        (PHI0, number(m.phi0)),
        (Html("oedometric modulus <i>M</i>"), with_unit(number(m.M), "Pa")),
        (Html("Lamé parameter <i>Λ</i>"), with_unit(number(m.Lambda), "Pa")),
        (Html("Poisson ratio <i>ν</i>"), number(m.poisson_ratio)),
        (Html("permeability <i>k</i><sub>0</sub>"), with_unit(number(m.k0), Html("m<sup>2</sup>"))),
        (Html("viscosity <i>μ</i>"), with_unit(number(m.mu), "Pa s")),
        (Html("length <i>L</i>"), with_unit(number(m.L), "m")),
        (
            Html("time scale <i>T</i><sub>pe</sub> = μL<sup>2</sup>/(k<sub>0</sub>M)"),
            with_unit(number(m.T_pe), "s"),
        ),
        (Html("flux scale k<sub>0</sub>M/(μL)"), with_unit(number(m.flux_scale), "m/s")),
    ]
    note = "the default material: results are the paper's dimensionless groups"
    return table("Material", rows, note=note if is_default_scale(m) else None)


def model_html(model) -> str:
    """The HTML display of a :class:`~poromech.Model`: its parts, porosity and limits.

    The limits cost one evaluation of the elasticity law and the model's cached
    ``tension_limit_J``; the steady maxima (:func:`~poromech.max_values`) are not
    computed.
    """
    spec = model.spec
    rows = [
        ("elasticity", law_text(model.elasticity)),
        ("permeability", law_text(model.permeability)),
        ("kinematics", kinematics_text(model)),
        ("paper's model", spec.name if spec is not None else "none (other parts)"),
        (PHI0, number(model.phi0)),
        *_limits(model),
        ("material", _material_text(model.material)),
    ]
    return table(f"Model {model.name}", rows, note=units_note(model.material))


def law_text(law) -> str:
    """A law's label, with its parameters when it has some, and whether it is the user's."""
    from poromech.laws import registered_name

    text = str(getattr(law, "label", None) or getattr(law, "name", None) or type(law).__name__)
    shown = repr(law)
    if shown != f"{type(law).__name__}()" and len(shown) <= 80:
        text += f" {shown}"
    if registered_name(law) is None:
        text += " (user-defined)"
    return text


def kinematics_text(model) -> str:
    return "exact (large deformations)" if model.exact else "linear (small deformations)"


def _limits(model) -> list[tuple]:
    """The effective stresses that close the pores and that end the stable branch in tension."""
    from poromech.laws.elasticity import JMAX_SEARCH

    mat = model.material
    try:
        with np.errstate(all="ignore"):
            s_min = float(model.stress_of_J(1.0 - model.phi0))  # at phi_f = 0
            J_max = float(model.tension_limit_J)
            s_max = float(model.stress_of_J(J_max))
    except (ArithmeticError, TypeError, ValueError):
        return []  # a user law that cannot say: the display goes without its limits
    rows = []
    if np.isfinite(s_min):
        rows.append(quantity(Html(f"pores close at {SIGMA}"), s_min, "stress", mat))
    if J_max >= JMAX_SEARCH:
        rows.append(("tension limit", f"none for J ≤ {number(JMAX_SEARCH)}"))
    elif np.isfinite(s_max):
        label = Html(f"stable in tension up to <i>J</i> = {escape(number(J_max))}, {SIGMA}")
        rows.append(quantity(label, s_max, "stress", mat))
    return rows


def _material_text(m) -> str:
    if is_default_scale(m):
        return "default (M = L = k0 = mu = 1)"
    return (
        f"M = {number(m.M)} Pa, k0 = {number(m.k0)} m², mu = {number(m.mu)} Pa s, "
        f"L = {number(m.L)} m"
    )


def problem_text(problem) -> str:
    """The kind of problem, in words."""
    from poromech.problems import Consolidation
    from poromech.problems.protocols import Protocol

    if problem is None:
        return "not known (loads that were functions of time, read from a file)"
    if isinstance(problem, Protocol):
        return f"a protocol of {len(problem.segments)} segments, drained {_drained(problem)}"
    if isinstance(problem, Consolidation):
        control = "a load" if problem.control == "load" else "an imposed displacement"
        return f"consolidation under {control}, drained {_drained(problem)}"
    what = "pressure drop" if problem.imposed == "pressure_drop" else "flux"
    return f"fluid-driven, imposed {what}"


def _drained(problem) -> str:
    return "through both faces" if problem.drainage == "both" else "through the piston only"


def load_rows(problem, material) -> list[tuple]:
    """The problem's kind and each of its loads: a constant's value, or a history in words
    (a protocol's segments: :func:`segment_rows`)."""
    from poromech.problems import Consolidation
    from poromech.problems.protocols import Protocol

    rows = [("problem", problem_text(problem))]
    if problem is None:
        return rows
    if isinstance(problem, Protocol):
        return rows + segment_rows(problem, material)
    if isinstance(problem, Consolidation):
        names = (problem.control,)
    else:
        names = ("load", problem.imposed)
    for name in names:
        label, kind = LOADS[name]
        value = getattr(problem, name)
        if callable(value):
            rows.append((label, _history(value, kind, material)))
        else:
            rows.append(quantity(label, value, kind, material))
    return rows


def segment_rows(protocol, material) -> list[tuple]:
    """One row per segment of a protocol, in words with units."""
    from poromech.problems.protocols import Hold, Oscillate, RampTo, Step

    tu = unit("time", material)
    rows = []
    for i, seg in enumerate(protocol.segments, start=1):
        if isinstance(seg, Hold):
            text = Html(f"hold for {with_unit(number(seg.duration), tu)}")
        else:
            u = unit("stress" if seg.control == "load" else "length", material)
            if isinstance(seg, Step):
                text = Html(f"step the load to {with_unit(number(seg.value), u)}")
            elif isinstance(seg, RampTo):
                text = Html(
                    f"ramp the {seg.control} to {with_unit(number(seg.value), u)} over "
                    f"{with_unit(number(seg.duration), tu)}"
                )
            elif isinstance(seg, Oscillate):
                text = Html(
                    f"oscillate the {seg.control} by {with_unit(number(seg.amplitude), u)} at "
                    f"ω = {number(seg.frequency)} rad/{tu}, {number(seg.cycles)} "
                    "cycles"
                )
            else:  # pragma: no cover - Protocol accepts only these
                text = repr(seg)
        rows.append((f"segment {i}", text))
    return rows


def protocol_html(protocol, material=None) -> str:
    """The HTML display of a :class:`~poromech.Protocol`: its segments, in order."""
    from poromech.material import Material

    material = Material() if material is None else material
    rows = [("drainage", _drained(protocol))]
    rows += segment_rows(protocol, material)
    rows.append(quantity("duration", protocol.duration, "time", material))
    return table("Protocol", rows, note=units_note(material))


def segment_html(segment) -> str:
    """The HTML display of one protocol segment (Step, RampTo, Hold, Oscillate)."""
    from poromech.material import Material
    from poromech.problems.protocols import Protocol

    rows = segment_rows(Protocol(segment), Material())
    return table(type(segment).__name__, [("segment", rows[0][1])])


def _history(value, kind: str, material) -> str:
    """A load that is a function of time, in words with units."""
    from poromech.problems import Ramp, RampHold, Table

    u, tu = unit(kind, material), unit("time", material)
    if isinstance(value, RampHold):
        return Html(
            f"ramp 0 → {with_unit(number(value.peak), u)} over "
            f"{with_unit(number(value.ramp_time), tu)}, then held"
        )
    if isinstance(value, Ramp):
        return Html(
            f"ramp {number(value.start)} → {with_unit(number(value.end), u)} over "
            f"{with_unit(number(value.duration), tu)}"
        )
    if isinstance(value, Table):
        return Html(
            f"table of {len(value.times)} points, {with_unit(number(value.values[-1]), u)} "
            f"from {with_unit(number(value.times[-1]), tu)}"
        )
    return f"a function of time: {getattr(value, '__name__', None) or repr(value)}"

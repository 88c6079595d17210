"""A surcharge on a soil layer, in geotechnical terms: a Consolidation from one effective
stress to another, compression positive."""

from __future__ import annotations

from dataclasses import dataclass, field

from poromech import _validate, units
from poromech.problems.slab import Consolidation

__all__ = ["Surcharge"]

#: Geotechnics' names of the drainage, by the names of :class:`Consolidation`.
DRAINAGE_NAMES = {"both": "both", "top": "piston"}


@dataclass(frozen=True, kw_only=True, repr=False)
class Surcharge(Consolidation):
    """A layer in equilibrium under the effective stress ``initial``, loaded to ``final``
    at t = 0+ and drained at both faces or at its top only.

    Surcharges are compressive effective stresses given positive, as geotechnics gives
    them; poromech's loads are negative in compression (Eq. 37), so this is the
    :class:`Consolidation` of load ``initial - final``. The model must be the layer's at
    ``initial`` (:func:`poromech.soil_model` with ``stress=initial``): it holds the state the
    layer starts from; only the change of the surcharge drives the run.

    Parameters
    ----------
    initial, final : float or Quantity
        The effective stresses before and after [Pa], > 0, compression positive.
    drainage : {"both", "top"}
        Two-way drainage (the top and the base drained), or one-way through the top (the
        base impermeable: Consolidation's ``"piston"``).
    body_force : BodyForce, optional
        As for :class:`Consolidation`.
    """

    initial: float = field(default=None)
    final: float = field(default=None)

    def __post_init__(self):
        initial = _validate.positive("initial", units.to_si("initial", self.initial, "Pa"))
        final = _validate.positive("final", units.to_si("final", self.final, "Pa"))
        object.__setattr__(self, "initial", initial)
        object.__setattr__(self, "final", final)
        if self.displacement is not None:
            raise ValueError(
                "a Surcharge imposes a stress: give initial and final, not a displacement"
            )
        load = initial - final
        if self.load is not None and self.load != load:  # (a copy by dataclasses.replace)
            raise ValueError(
                f"a Surcharge's load is initial - final = {load:g} Pa; give initial and final "
                f"only (got load={self.load!r})"
            )
        object.__setattr__(self, "load", load)
        drainage = DRAINAGE_NAMES.get(self.drainage, self.drainage)
        if drainage not in DRAINAGE_NAMES.values():
            raise ValueError(
                f"unknown drainage {self.drainage!r} for a Surcharge; valid values are: "
                f"{', '.join(DRAINAGE_NAMES)}"
            )
        object.__setattr__(self, "drainage", drainage)
        super().__post_init__()

    def __repr__(self) -> str:
        shown = "top" if self.drainage == "piston" else self.drainage
        force = "" if self.body_force is None else f", body_force={self.body_force!r}"
        return (
            f"Surcharge(initial={self.initial!r}, final={self.final!r}, drainage={shown!r}{force})"
        )

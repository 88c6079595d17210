"""The problems: what is imposed on the sample, and when (paper Secs. III-V).

:mod:`~poromech.problems.slab` holds the paper's uniaxial problems, consolidation under a
load or a displacement of the piston (:class:`Consolidation`) and fluid-driven
deformation under a pressure drop or a flux (:class:`FluidDriven`);
:mod:`~poromech.problems.histories` the loads' histories in time (:class:`Ramp`,
:class:`RampHold`, :class:`Sine`, :class:`Table`); :mod:`~poromech.problems.protocols`
the lab protocols that chain them (:class:`Protocol` of :class:`Step`, :class:`RampTo`,
:class:`Hold`, :class:`Oscillate`); :mod:`~poromech.problems.surcharge` a soil layer's
surcharge in geotechnical terms (:class:`Surcharge`); :mod:`~poromech.problems.filling` a
layer filled at a rate (:class:`Filling`); :mod:`~poromech.problems.geometry` the bodies
(the slab, :class:`Cylinder`, :class:`Sphere`) and :mod:`~poromech.problems.cavity` fluid
injected from a cavity (:class:`CavityInjection`).
"""

from poromech.problems.body_force import BodyForce, SelfWeight
from poromech.problems.cavity import CavityInjection, SphereConsolidation, UnconfinedCompression
from poromech.problems.filling import Filling
from poromech.problems.geometry import SLAB, Cylinder, Geometry, Slab, Sphere
from poromech.problems.histories import Linear, Ramp, RampHold, Sine, Table
from poromech.problems.protocols import Hold, Oscillate, Protocol, RampTo, Segment, Step
from poromech.problems.slab import (
    DRAINAGES,
    PROBLEMS,
    Consolidation,
    FluidDriven,
    History,
    Loads,
    Problem,
)
from poromech.problems.surcharge import Surcharge
from poromech.problems.swelling import FreeSwelling

#: The problems of radial bodies, solved on their own collocation of the radius
#: (:mod:`poromech.engine.radial`), not on the slab's methods.
RADIAL_PROBLEMS = (SphereConsolidation, CavityInjection, UnconfinedCompression, FreeSwelling)

__all__ = [
    "RADIAL_PROBLEMS",
    "check_problem",
    "DRAINAGES",
    "PROBLEMS",
    "SLAB",
    "BodyForce",
    "CavityInjection",
    "Cylinder",
    "Geometry",
    "SelfWeight",
    "Slab",
    "Sphere",
    "SphereConsolidation",
    "FreeSwelling",
    "Consolidation",
    "Filling",
    "FluidDriven",
    "History",
    "Hold",
    "Linear",
    "Loads",
    "Oscillate",
    "Problem",
    "Protocol",
    "Ramp",
    "RampHold",
    "RampTo",
    "Segment",
    "Sine",
    "Step",
    "Surcharge",
    "Table",
    "UnconfinedCompression",
]


def check_problem(value, name: str = "problem"):
    """``value`` if it is a problem (:class:`Consolidation`, :class:`FluidDriven` or a
    :class:`Protocol`); otherwise a ValueError naming the argument and what it got."""
    if isinstance(value, Consolidation | FluidDriven | Protocol):
        return value
    raise ValueError(
        f"{name} must be a poromech problem (Consolidation, FluidDriven or Protocol), got "
        f"{type(value).__name__}"
        + (
            ": give it as, e.g., poromech.Consolidation(load=-0.5)"
            if isinstance(value, dict)
            else ""
        )
    )

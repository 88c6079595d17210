"""poromech: large deformations of soft porous materials.

An implementation of MacMinn, Dufresne & Wettlaufer, "Large deformations of
a soft porous material": Eulerian large-deformation poroelasticity in
uniaxial confined deformation, with exact steady states, the linear model's
analytic solutions, and moving-boundary dynamics.
"""

from typing import TYPE_CHECKING

from poromech.analysis import relaxation_time
from poromech.finite_volume import semi_discretize
from poromech.histories import Ramp, RampHold, Sine, Table
from poromech.laws import (
    Constant,
    Elasticity,
    Hencky,
    KozenyCarman,
    LinearElastic,
    Permeability,
)
from poromech.material import Material
from poromech.models import MODELS, Model, model
from poromech.problems import Consolidation, FluidDriven
from poromech.protocols import Hold, Oscillate, Protocol, RampTo, Step
from poromech.results import MaxValues, Solution, SteadyFields, SteadyState, read_netcdf
from poromech.solver import SolverError, State, solve
from poromech.solving.accuracy import AccuracyWarning, ErrorEstimate
from poromech.steady import max_values, steady_state
from poromech.sweep import sweep
from poromech.units import with_units

if TYPE_CHECKING:
    from poromech.cyclic import dynamic_modulus
    from poromech.fitting import Experiment, FitResult, ModelComparison, compare_models, fit
    from poromech.linear import linear_solution

#: Public names imported on first use (PEP 562), by their modules: the fitting and the
#: linear model's series are not needed to solve, and importing them costs start-up time.
_LAZY = {
    "dynamic_modulus": "poromech.cyclic",
    "Experiment": "poromech.fitting",
    "FitResult": "poromech.fitting",
    "ModelComparison": "poromech.fitting",
    "compare_models": "poromech.fitting",
    "fit": "poromech.fitting",
    "linear_solution": "poromech.linear",
}
#: Submodules that ``import poromech`` no longer loads, still reachable as attributes.
_LAZY_MODULES = ("cyclic", "dynamic_test", "fitting", "linear")


def __getattr__(name: str):
    import importlib

    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    if name in _LAZY_MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | set(_LAZY_MODULES))


__version__ = "0.1.0"

__all__ = [
    "__version__",
    "AccuracyWarning",
    "Constant",
    "Consolidation",
    "Elasticity",
    "ErrorEstimate",
    "Experiment",
    "FitResult",
    "FluidDriven",
    "Hold",
    "Hencky",
    "KozenyCarman",
    "LinearElastic",
    "MODELS",
    "Material",
    "MaxValues",
    "Model",
    "ModelComparison",
    "Oscillate",
    "Permeability",
    "Protocol",
    "Ramp",
    "RampHold",
    "RampTo",
    "Sine",
    "Solution",
    "SolverError",
    "State",
    "Step",
    "SteadyFields",
    "SteadyState",
    "Table",
    "compare_models",
    "dynamic_modulus",
    "fit",
    "linear_solution",
    "max_values",
    "model",
    "read_netcdf",
    "relaxation_time",
    "semi_discretize",
    "solve",
    "steady_state",
    "sweep",
    "with_units",
]

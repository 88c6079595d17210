"""poromech: large deformations of soft porous materials.

An implementation of MacMinn, Dufresne & Wettlaufer, "Large deformations of
a soft porous material": Eulerian large-deformation poroelasticity in
uniaxial confined deformation, with exact steady states, the linear model's
analytic solutions, and moving-boundary dynamics.
"""

from poromech.accuracy import AccuracyWarning, ErrorEstimate
from poromech.analysis import relaxation_time
from poromech.cyclic import dynamic_modulus
from poromech.finite_volume import semi_discretize
from poromech.fitting import Experiment, FitResult, ModelComparison, compare_models, fit
from poromech.histories import Ramp, RampHold, Sine, Table
from poromech.laws import (
    Constant,
    Elasticity,
    Hencky,
    KozenyCarman,
    LinearElastic,
    Permeability,
)
from poromech.linear import linear_solution
from poromech.material import Material
from poromech.models import MODELS, Model, model
from poromech.problems import Consolidation, FluidDriven
from poromech.protocols import Hold, Oscillate, Protocol, RampTo, Step
from poromech.results import MaxValues, Solution, SteadyFields, SteadyState, read_netcdf
from poromech.solver import SolverError, State, solve
from poromech.steady import max_values, steady_state
from poromech.sweep import sweep
from poromech.units import with_units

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

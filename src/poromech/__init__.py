"""poromech: large deformations of soft porous materials.

An implementation of MacMinn, Dufresne & Wettlaufer, "Large deformations of
a soft porous material": Eulerian large-deformation poroelasticity in
uniaxial confined deformation, with exact steady states, the linear model's
analytic solutions, and moving-boundary dynamics.
"""

import importlib
import importlib.abc
import importlib.util
import sys
import warnings
from typing import TYPE_CHECKING

from poromech.analysis import degree_of_consolidation, relaxation_time
from poromech.batch import BatchSolution, solve_batch
from poromech.finite_volume import semi_discretize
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
from poromech.problems import (
    CavityInjection,
    Consolidation,
    Cylinder,
    Filling,
    FluidDriven,
    FreeSwelling,
    SelfWeight,
    Sphere,
    SphereConsolidation,
    Surcharge,
    UnconfinedCompression,
)
from poromech.problems.histories import Ramp, RampHold, Sine, Table
from poromech.problems.oedometer import oedometer_test
from poromech.problems.protocols import Hold, Oscillate, Protocol, RampTo, Step
from poromech.results import MaxValues, Solution, SteadyFields, SteadyState, read_netcdf
from poromech.soil import (
    LogCompression,
    LogConductivity,
    PowerCompression,
    PowerConductivity,
    soil_model,
)
from poromech.solver import SolverError, State, solve
from poromech.solving.accuracy import AccuracyWarning, ErrorEstimate
from poromech.steady import max_values, steady_state
from poromech.sweep import sweep
from poromech.units import with_units

if TYPE_CHECKING:
    from poromech.analysis.cyclic import dynamic_modulus
    from poromech.analysis.disc_cycles import disc_modulus
    from poromech.analysis.indentation import (
        ConicalIndenter,
        FlatPunch,
        SphericalIndenter,
        indentation_force,
    )
    from poromech.fitting import (
        Experiment,
        FitResult,
        ModelComparison,
        PopulationFit,
        compare_models,
        fit,
        fit_population,
    )
    from poromech.fitting.indentation import IndentationTest, fit_indentation
    from poromech.fitting.oedometer import OedometerFit, fit_oedometer
    from poromech.fitting.posterior import LogNormal, Normal, Posterior, Uniform, sample_posterior
    from poromech.linear import linear_solution

#: Public names imported on first use (PEP 562), by their modules: the fitting and the
#: linear model's series are not needed to solve, and importing them costs start-up time.
_LAZY = {
    "dynamic_modulus": "poromech.analysis.cyclic",
    "disc_modulus": "poromech.analysis.disc_cycles",
    "SphericalIndenter": "poromech.analysis.indentation",
    "ConicalIndenter": "poromech.analysis.indentation",
    "FlatPunch": "poromech.analysis.indentation",
    "indentation_force": "poromech.analysis.indentation",
    "fit_indentation": "poromech.fitting.indentation",
    "fit_oedometer": "poromech.fitting.oedometer",
    "OedometerFit": "poromech.fitting.oedometer",
    "IndentationTest": "poromech.fitting.indentation",
    "Experiment": "poromech.fitting",
    "FitResult": "poromech.fitting",
    "ModelComparison": "poromech.fitting",
    "compare_models": "poromech.fitting",
    "fit": "poromech.fitting",
    "fit_population": "poromech.fitting",
    "sample_posterior": "poromech.fitting.posterior",
    "Posterior": "poromech.fitting.posterior",
    "LogNormal": "poromech.fitting.posterior",
    "Normal": "poromech.fitting.posterior",
    "Uniform": "poromech.fitting.posterior",
    "PopulationFit": "poromech.fitting",
    "linear_solution": "poromech.linear",
}
#: Submodules that ``import poromech`` no longer loads, still reachable as attributes.
_LAZY_MODULES = ("fitting", "linear")
#: Modules that moved into packages, by their former names: still imported by those names
#: (the module itself, under its new name), with a DeprecationWarning.
MOVED = {
    "poromech.accuracy": "poromech.solving.accuracy",
    "poromech.checks": "poromech.solving.checks",
    "poromech.stepping": "poromech.solving.stepping",
    "poromech.histories": "poromech.problems.histories",
    "poromech.protocols": "poromech.problems.protocols",
    "poromech.cyclic": "poromech.analysis.cyclic",
    "poromech.dynamic_test": "poromech.analysis.lab_cycles",
}


def _moved(old: str):
    new = MOVED[old]
    warnings.warn(f"{old} has moved to {new}", DeprecationWarning, stacklevel=3)
    return importlib.import_module(new)


class _MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports a moved module by its former name: ``import poromech.cyclic`` binds
    :mod:`poromech.analysis.cyclic` (the same module object) and warns."""

    def find_spec(self, name, path=None, target=None):
        return importlib.util.spec_from_loader(name, self) if name in MOVED else None

    def create_module(self, spec):
        return _moved(spec.name)

    def exec_module(self, module):
        pass  # (executed under its new name)


if not any(isinstance(f, _MovedModules) for f in sys.meta_path):
    sys.meta_path.append(_MovedModules())


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    if name in _LAZY_MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if f"{__name__}.{name}" in MOVED:
        module = globals()[name] = _moved(f"{__name__}.{name}")  # (warned once)
        return module
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | set(_LAZY_MODULES))


__version__ = "0.1.0"

__all__ = [
    "__version__",
    "AccuracyWarning",
    "BatchSolution",
    "ConicalIndenter",
    "FlatPunch",
    "SphericalIndenter",
    "fit_indentation",
    "fit_oedometer",
    "OedometerFit",
    "IndentationTest",
    "indentation_force",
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
    "LogCompression",
    "LogConductivity",
    "MODELS",
    "Material",
    "MaxValues",
    "Model",
    "ModelComparison",
    "Oscillate",
    "Permeability",
    "PowerCompression",
    "PowerConductivity",
    "Protocol",
    "Ramp",
    "RampHold",
    "RampTo",
    "SelfWeight",
    "Sine",
    "Solution",
    "SolverError",
    "State",
    "Step",
    "Surcharge",
    "Filling",
    "CavityInjection",
    "Cylinder",
    "Sphere",
    "SphereConsolidation",
    "FreeSwelling",
    "UnconfinedCompression",
    "SteadyFields",
    "SteadyState",
    "Table",
    "compare_models",
    "degree_of_consolidation",
    "dynamic_modulus",
    "disc_modulus",
    "fit",
    "fit_population",
    "sample_posterior",
    "Posterior",
    "LogNormal",
    "Normal",
    "Uniform",
    "PopulationFit",
    "linear_solution",
    "max_values",
    "model",
    "oedometer_test",
    "read_netcdf",
    "relaxation_time",
    "semi_discretize",
    "solve",
    "soil_model",
    "solve_batch",
    "steady_state",
    "sweep",
    "with_units",
]

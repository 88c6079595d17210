"""poromech: large deformations of soft porous materials.

An implementation of MacMinn, Dufresne & Wettlaufer, "Large deformations of
a soft porous material": Eulerian large-deformation poroelasticity in
uniaxial confined deformation, with exact steady states, the linear model's
analytic solutions, and moving-boundary dynamics.
"""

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

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "Constant",
    "Consolidation",
    "Elasticity",
    "FluidDriven",
    "Hencky",
    "KozenyCarman",
    "LinearElastic",
    "MODELS",
    "Material",
    "Model",
    "Permeability",
    "model",
]

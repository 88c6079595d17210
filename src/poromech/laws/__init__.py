"""Constitutive laws: elasticity of the skeleton and permeability of the pore space."""

from poromech.laws.elasticity import Elasticity, Hencky, LinearElastic, invert_stress
from poromech.laws.permeability import Constant, KozenyCarman, Permeability

__all__ = [
    "Elasticity",
    "Hencky",
    "LinearElastic",
    "invert_stress",
    "Permeability",
    "Constant",
    "KozenyCarman",
]

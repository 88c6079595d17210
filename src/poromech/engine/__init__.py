"""The engine: the problem in the material coordinate and its discretisation.

:mod:`~poromech.engine.formulation` writes every model's problem as one nonlinear
diffusion equation on the fixed reference domain X in [0, L];
:mod:`~poromech.engine.chebyshev` holds the collocation operators on it.
"""

from poromech.engine.formulation import Edges, Lagrangian

__all__ = ["Edges", "Lagrangian"]

"""The engine: the problem in the material coordinate and its discretisation.

:mod:`~poromech.engine.formulation` writes every model's problem as one nonlinear
diffusion equation on the fixed reference domain X in [0, L];
:mod:`~poromech.engine.chebyshev` holds the collocation operators on it and
:mod:`~poromech.engine.collocation` the collocated residual and Jacobian;
:mod:`~poromech.engine.similarity` and :mod:`~poromech.engine.flux_layer` give the
early boundary layers of a step load; :mod:`~poromech.engine.driver` integrates in
time (``poromech.solve(..., method="engine")``).
"""

from poromech.engine.formulation import Edges, Lagrangian

__all__ = ["Edges", "Lagrangian"]

"""The paper's moving-grid finite-volume method (Appendix C).

:mod:`~poromech.finite_volume.grid` places the cells, :mod:`~poromech.finite_volume.scheme`
holds the fluxes, the residual and the analytic Jacobian as functions of plain
arrays, :mod:`~poromech.finite_volume.edges` solves for the edge porosities the loads do
not give, and :mod:`~poromech.finite_volume.system` turns a model and a problem into
the semi-discrete system a driver integrates (:func:`semi_discretize`).
"""

from poromech.finite_volume.grid import (
    DEFAULT_CELLS,
    DEFAULT_GRADING,
    DEFAULT_RELAX,
    DEFAULT_RELAX_DRIVEN,
    MAX_CELLS,
    Grid,
)
from poromech.finite_volume.scheme import Boundary, FiniteVolume
from poromech.finite_volume.system import (
    BoundaryData,
    LoadLimitError,
    State,
    System,
    default_grid,
    semi_discretize,
)

__all__ = [
    "DEFAULT_CELLS",
    "DEFAULT_GRADING",
    "DEFAULT_RELAX",
    "DEFAULT_RELAX_DRIVEN",
    "MAX_CELLS",
    "Boundary",
    "BoundaryData",
    "FiniteVolume",
    "Grid",
    "LoadLimitError",
    "State",
    "System",
    "default_grid",
    "semi_discretize",
]

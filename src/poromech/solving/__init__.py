"""The solve layer shared by every method: the option rules and the one default method
(:mod:`~poromech.solving.options`), the methods' contract (:mod:`~poromech.solving.contract`),
the driver that runs them (:mod:`~poromech.solving.driver`), the state, checks and errors.

It sits above the physics (laws, material, models, problems) and below the methods
(:mod:`poromech.engine`, :mod:`poromech.finite_volume`), which import it and never each
other; :func:`poromech.solve` (:mod:`poromech.solver`) dispatches to them.
"""

from poromech.solving.options import DEFAULT_METHOD, METHODS, SolveOptions, resolve

__all__ = ["DEFAULT_METHOD", "METHODS", "SolveOptions", "resolve"]

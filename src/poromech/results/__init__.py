"""Result objects: immutable containers of named fields.

:class:`Solution` (a time-dependent run, :mod:`~poromech.results.solution`), the steady
states' :class:`SteadyState`, :class:`SteadyFields` and :class:`MaxValues`
(:mod:`~poromech.results.steady`), and a solution's :class:`ErrorEstimate`
(:mod:`~poromech.results.estimate`).
"""

from poromech.results.estimate import ErrorEstimate
from poromech.results.solution import Solution, read_netcdf, register
from poromech.results.steady import MaxValues, SteadyFields, SteadyState

__all__ = [
    "ErrorEstimate",
    "MaxValues",
    "Solution",
    "SteadyFields",
    "SteadyState",
    "read_netcdf",
    "register",
]

"""The analysis built on solves: the degree of consolidation
(:mod:`~poromech.analysis.consolidation`) and an oedometer stage's c_v
(:mod:`~poromech.analysis.oedometer`), relaxation times (:mod:`~poromech.analysis.relaxation`),
the dynamic modulus of cyclic tests (:mod:`~poromech.analysis.cyclic`) and the lab's
cyclic test, its harmonics and its simulation (:mod:`~poromech.analysis.lab_cycles`).
"""

from poromech.analysis.consolidation import degree_of_consolidation
from poromech.analysis.oedometer import casagrande, run_oedometer, stage_curves, taylor
from poromech.analysis.relaxation import METHODS, Method, relaxation_time

__all__ = [
    "METHODS",
    "Method",
    "casagrande",
    "degree_of_consolidation",
    "relaxation_time",
    "run_oedometer",
    "stage_curves",
    "taylor",
]

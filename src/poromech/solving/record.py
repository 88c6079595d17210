"""A :class:`~poromech.Solution` from a method's recorded outputs: the one place where a
run's rows become a result (both methods' recorders end here, so that neither method
imports the results)."""

from __future__ import annotations

import numpy as np

from poromech.results import Solution

__all__ = ["FACE_NAMES", "FIELD_NAMES", "make_solution"]

#: The profiles and series a solution holds at each output time (its faces aside), and
#: the positions of a solution's cell faces.
FIELD_NAMES = Solution.profile_names + Solution.series_names
FACE_NAMES = Solution.face_names


def make_solution(
    model,
    problem,
    times,
    data: dict | None,
    *,
    nodes: int,
    faces: int,
    success: bool,
    message: str,
    nfev: int,
    njev: int,
    nlu: int,
    method: str,
) -> Solution:
    """The solution of recorded outputs.

    ``data`` maps each field to its values stacked over the output ``times`` (None or
    empty: no output was recorded); ``nodes`` and ``faces`` are the number of nodes of a
    profile and of cell faces (0: the method has no cells), which shape the empty arrays.
    """
    nt = len(times)
    data = dict(data or {})
    if not data:
        data = {k: np.empty((0, nodes)) for k in Solution.profile_names}
        data.update({k: np.empty(0) for k in Solution.series_names})
    for k in Solution.face_names:
        data.setdefault(k, np.empty((nt, faces)))
    return Solution(
        model=model,
        problem=problem,
        t=np.array(times, dtype=float),
        **data,
        success=success,
        message=message,
        nfev=nfev,
        njev=njev,
        nlu=nlu,
        method=method,
    )

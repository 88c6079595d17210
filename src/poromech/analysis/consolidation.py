r"""The average degree of consolidation of a run, as geotechnics measures it.

Two measures, equal in Terzaghi's small-strain theory and not at large strain:

- by settlement, :math:`U_s(t) = s(t)/s_\infty`, the settlement over the final one: that of
  the layer at rest under the final load (:func:`poromech.problems.rest.at_rest`: the
  steady state of a consolidation, with or without a body force);
- by excess pore pressure, :math:`U_p(t) = 1 - \int_0^L u_e\,\mathrm{d}X \big/ \int_0^L
  u_e(0^+)\,\mathrm{d}X`, where :math:`u_e(0^+) = -\Delta\sigma'^\star`, the surcharge the
  fluid carries at the instant of loading (the load's change, as the paper's sign has it;
  the integral over the material coordinate, the solids, as Gibson's reduced coordinate),
  plus, in a freshly placed layer under its own weight (a :class:`~poromech.Consolidation`
  with a body force, from the uniform state), the weight of the solids above,
  :math:`(\mathrm{d}W/\mathrm{d}X)\,X`.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from poromech.engine.chebyshev import Chebyshev
from poromech.engine.restart import is_engine_solution
from poromech.problems import Consolidation
from poromech.problems.rest import at_rest

__all__ = ["degree_of_consolidation"]

By = Literal["settlement", "pressure"]


def degree_of_consolidation(solution, by: By = "settlement") -> np.ndarray:
    """U(t) of a consolidation run at its output times [-], 0 at the loading, 1 at rest.

    Parameters
    ----------
    solution : Solution
        A run of a :class:`~poromech.Consolidation` (or :class:`~poromech.Surcharge`) under
        a constant load, from rest.
    by : {"settlement", "pressure"}
        The measure (see the module's docstring).

    Raises
    ------
    ValueError
        For another problem, a load that varies in time, a load that does not change, or
        an unknown measure.
    """
    problem = solution.problem
    if by not in ("settlement", "pressure"):
        raise ValueError(f"by must be 'settlement' or 'pressure', got {by!r}")
    if not isinstance(problem, Consolidation) or problem.control != "load":
        raise ValueError(
            "the degree of consolidation is that of a Consolidation under an applied load; "
            f"got {type(problem).__name__}"
            + ("" if not isinstance(problem, Consolidation) else " under displacement control")
        )
    if not problem.is_constant:
        raise ValueError("the degree of consolidation needs a constant load (a step at t = 0+)")
    force = problem.body_force
    settled = getattr(problem, "at_rest", False)  # (a Surcharge starts at rest under it)
    weighs = force is not None and not settled  # (a fresh layer: its weight drives it too)
    start = at_rest(solution.model, force).delta if settled else 0.0
    change = float(problem.load)  # (from rest at the reference: the load is the change)
    if change == 0.0 and not weighs:
        raise ValueError("the load does not change: there is nothing to consolidate")
    if by == "settlement":
        final = at_rest(solution.model, force, change).delta - start
        return (solution.delta - start) / final
    # the excess pore pressure over the material, against what the fluid carried at 0+: the
    # surcharge, and in a fresh layer the weight of the solids above, (dW/dX) X
    L = solution.model.material.L
    if is_engine_solution(solution):  # its Chebyshev nodes: Clenshaw-Curtis
        carried = solution.p @ Chebyshev(solution.X.shape[-1] - 1, L).weights
    else:
        carried = np.trapezoid(solution.p, np.asarray(solution.X, dtype=float), axis=-1)
    weight = 0.5 * float(force.per_length(solution.model)) * L**2 if weighs else 0.0
    return 1.0 - carried / (-change * L + weight)

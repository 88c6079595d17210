r"""The moving grid of the finite-volume method (paper Appendix C).

The sample occupies :math:`\delta(t) \le x \le L`. Cell faces are placed in
the mapped coordinate :math:`\xi = (x-\delta)/(L-\delta) \in [0, 1]`, so a face
at :math:`\xi_f(t)` sits at :math:`x_f = \delta + (L-\delta)\,\xi_f` and moves
with velocity :math:`\dot x_f = (1-\xi_f)\,\dot\delta + (L-\delta)\,\dot\xi_f`
(Eq. C1 for fixed :math:`\xi_f`).

The paper's cells are equal and fixed in :math:`\xi`. Here the faces are
clustered toward both edges at the start, where the jump of the boundary
values at :math:`t = 0^+` opens :math:`\sqrt{t}` boundary layers, and relax
smoothly toward equal cells as the layers spread:

.. math:: \xi_f(t) = (1-\theta)\,s_f + \theta\,\xi_b(s_f), \qquad
          \theta(t) = (1 + t/t_r)^{-1/2},

with :math:`s_f` equally spaced and :math:`\xi_b(s) = \tfrac12[1 +
\tanh(b(s-\tfrac12))/\tanh(b/2)]` a tanh clustering of strength :math:`b`.
The map is smooth in space and time, so the centred scheme stays second
order, and the cell volumes change only through the face motion, so the
scheme stays conservative.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import NamedTuple

import numpy as np

from poromech import _validate

# The default cells and grading b of the initial tanh clustering toward both edges, and the
# most cells a grid may have (checked before anything is allocated): the option rules'.
from poromech.solving.options import DEFAULT_CELLS, DEFAULT_GRADING, MAX_CELLS

#: Default relaxation time t_r of the clustering, in units of the drainage time (T_pe):
#: a step load's edge layers are strongest at the start, and spread.
DEFAULT_RELAX = 0.01
#: The same under displacement control: a driven piston's layer starts at nothing and
#: sharpens while the piston moves, so the cells stay clustered longer (measured on
#: ramp-and-hold runs, benchmarks/bench_protocols.py).
DEFAULT_RELAX_DRIVEN = 0.1
#: The edges the cells may cluster toward (Grid.sides).
SIDES = ("both", "piston")


class Geometry(NamedTuple):
    """The grid at one instant, in the mapped coordinate xi."""

    faces: np.ndarray  # (N + 1,)
    rates: np.ndarray  # d xi_f / dt at the interior faces, (N - 1,)
    widths: np.ndarray  # h_i
    centers: np.ndarray  # xi_i
    weights: np.ndarray  # weight of the left cell at each interior face
    spacing: np.ndarray  # distance between neighbouring centres
    left: tuple[float, float]  # edge-gradient stencil at xi = 0
    right: tuple[float, float]  # edge-gradient stencil at xi = 1


@dataclass(frozen=True)
class Grid:
    """N cells on [0, 1] in xi, clustered toward both edges early on.

    Parameters
    ----------
    cells : int
        Number of cells N >= 3.
    grading : float
        Strength b >= 0 of the initial clustering; 0 gives equal cells at all times.
    relax : float
        Relaxation time t_r > 0 of the clustering [s]; ``inf`` keeps it fixed.
    sides : {"both", "piston"}
        The edges the cells cluster toward: both, or the free edge (the piston) alone,
        for a sample drained through the piston only, whose impermeable wall opens no
        layer. The one-sided map is the lower half of the two-sided one stretched over
        the sample: the grid of the mirror image of the sample, twice as long and
        drained through both faces.
    """

    cells: int = DEFAULT_CELLS
    grading: float = DEFAULT_GRADING
    relax: float = np.inf
    sides: str = "both"

    def __post_init__(self):
        c = self.cells
        if isinstance(c, bool) or not isinstance(c, int | np.integer) or c < 3:
            raise ValueError(f"cells must be an integer >= 3, got {c!r}")
        if c > MAX_CELLS:
            raise ValueError(
                f"cells must be at most {MAX_CELLS} (valid range: [3, {MAX_CELLS}]), got {c}"
            )
        b = _validate.finite("grading", self.grading)
        if b < 0:
            raise ValueError(f"grading must be >= 0, got {self.grading!r}")
        if not (self.relax > 0):
            raise ValueError(f"relax must be > 0 (or inf), got {self.relax!r}")
        if self.sides not in SIDES:
            raise ValueError(f"sides must be one of {', '.join(SIDES)}, got {self.sides!r}")

    @cached_property
    def _s(self) -> np.ndarray:
        return np.linspace(0.0, 1.0, int(self.cells) + 1)

    @cached_property
    def _clustered(self) -> np.ndarray:
        s, b = self._s, float(self.grading)
        if b == 0:
            return s
        if self.sides == "piston":  # the two-sided map's lower half, over the whole sample
            xi = 1.0 + np.tanh(0.5 * b * (s - 1.0)) / np.tanh(0.5 * b)
        else:
            xi = 0.5 * (1.0 + np.tanh(b * (s - 0.5)) / np.tanh(0.5 * b))
        xi[0], xi[-1] = 0.0, 1.0
        return xi

    def blend(self, t: float) -> tuple[float, float]:
        """theta(t) and d theta/dt."""
        if np.isinf(self.relax):
            return 1.0, 0.0
        r = 1.0 + t / self.relax
        return r**-0.5, -0.5 * r**-1.5 / self.relax

    def faces(self, t: float = 0.0) -> np.ndarray:
        """Face positions xi_f(t)."""
        theta, _ = self.blend(t)
        return (1.0 - theta) * self._s + theta * self._clustered

    @lru_cache(maxsize=8)  # noqa: B019 - grids are immutable; the integrator revisits times
    def geometry(self, t: float) -> Geometry:
        """Faces, face rates and the stencil coefficients at time t (read-only arrays)."""
        theta, dtheta = self.blend(t)
        faces = (1.0 - theta) * self._s + theta * self._clustered
        rates = dtheta * (self._clustered - self._s)[1:-1]
        h = np.diff(faces)
        centers = 0.5 * (faces[:-1] + faces[1:])
        arrays = [faces, rates, h, centers, h[1:] / (h[:-1] + h[1:]), np.diff(centers)]
        for a in arrays:
            a.setflags(write=False)
        return Geometry(*arrays, _edge_stencil(h[0], h[1]), _edge_stencil(h[-1], h[-2]))


def _edge_stencil(h1: float, h2: float) -> tuple[float, float]:
    """(a1, a2) with d phi/dz at the edge ~ a1 (A1 - phi_b) + a2 (A2 - phi_b).

    z is the distance from the edge, A1 and A2 the averages over the first two
    cells (widths h1, h2), phi_b the boundary value: the derivative of the
    quadratic with these three data, second order.
    """
    # averages of b + a z + c z^2 over [0, h1] and [h1, h1 + h2], minus b
    m11, m12 = h1 / 2.0, h1**2 / 3.0
    m21, m22 = (2.0 * h1 + h2) / 2.0, ((h1 + h2) ** 3 - h1**3) / (3.0 * h2)
    det = m11 * m22 - m12 * m21
    return m22 / det, -m12 / det

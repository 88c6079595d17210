r"""Forward sensitivities of the engine's solution to the model's parameters.

For a parameter p of the model (a material constant or a law's shape parameter), the
interior values' sensitivity :math:`s = \partial v_\mathrm{int}/\partial p` obeys the
linear equations got by differentiating the collocated problem
(:mod:`~poromech.engine.collocation`),

.. math:: \dot s = K\,(\mathcal{D}(v)\,s) + \partial_p\big(K\,G(v; p) + K_c\,c(t; p)\big),

integrated with the state by the same Radau IIA method and its steps (the error control
weighs the state alone: the sensitivities, linear in themselves, follow its steps), with
the Jacobian of the augmented system, block
lower triangular: :math:`K\,\mathrm{diag}(\mathcal{D})` on the diagonal and
:math:`K\,\mathrm{diag}(\mathcal{D}'(v)\,s) + \partial_p(K\,\mathrm{diag}(\mathcal{D}))`
below it. The explicit parameter derivatives, of the laws at a fixed state, are central
differences between the model's two neighbours at :math:`p \pm h` (``Variants``): exact
to O(h^2) and rounding, and no time integration is differenced. So is everything else
that depends on p at a fixed state: the start (the early layers of each neighbour, at the
same time) and the edge values an applied stress fixes. The series read at the outputs
are linearised about each state (``Augmented.slopes``).

The result: :func:`poromech.engine.driver.solve_lagrangian` with ``variants`` gives, with
the solution, the derivatives of its series (delta, load, flux, pressure_drop) at the
output times, one row per parameter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from poromech import fields
from poromech.engine.collocation import Collocation
from poromech.engine.formulation import Lagrangian

__all__ = ["SERIES", "Augmented", "Variants"]

#: The series whose derivatives are recorded.
SERIES = ("delta", "load", "flux", "pressure_drop")
#: Where a neighbour's diffusivity is compared with the model's to find a pure scale (as
#: fractions of the way from v = 1 to each end of the stable branch), and how constant
#: their ratio must be.
SCALE_SAMPLES = np.array([0.05, 0.2, 0.4, 0.6, 0.8, 0.95])
SCALE_TOL = 1e-12


@dataclass(frozen=True)
class Variants:
    """The model's neighbours in each of p parameters, at +step and -step of its coordinate.

    Parameters
    ----------
    plus, minus : tuple of Model
        One each per parameter; only laws and material constants may differ from the
        model's, not its length L or its kinematics.
    step : float
        h: the derivatives are with respect to the coordinate in which the neighbours lie
        at +h and -h (e.g. ln M).
    """

    plus: tuple
    minus: tuple
    step: float

    def __post_init__(self):
        if len(self.plus) != len(self.minus) or not self.plus:
            raise ValueError("give one neighbour each way per parameter")
        if not self.step > 0:
            raise ValueError(f"step must be > 0, got {self.step!r}")

    @property
    def size(self) -> int:
        return len(self.plus)


class Augmented:
    """The sensitivity equations alongside the engine's integration (see the module)."""

    def __init__(self, variants: Variants, model, problem, col: Collocation, loads):
        length = model.material.L
        for m in (*variants.plus, *variants.minus):
            if m.material.L != length or m.exact != model.exact:
                raise ValueError("the neighbours must share the model's length and kinematics")
        self.h = variants.step
        self.p = variants.size
        self.col, self.problem = col, problem
        self.m = col.size
        pairs = []
        for plus, minus in zip(variants.plus, variants.minus, strict=True):
            pair = []
            for neighbour in (plus, minus):
                f = Lagrangian(neighbour)
                pair.append((Collocation(f, col.n, col.kind, col.points), type(loads)(f, problem)))
            pairs.append(pair)
        self.pairs = pairs  # [(plus (col, loads), minus (col, loads)) per parameter]
        #: d ln D/dp per parameter where the neighbours' diffusivities are the model's times
        #: a constant (k0, mu; M for laws proportional to it), else None: then
        #: dG/dp = (d ln D/dp) G at no cost.
        self.scales = [self._scale(col.f, pair[0][0].f, pair[1][0].f) for pair in pairs]
        self.early: dict[float, list] = {}  # each neighbour's early layers, per output time

    def _scale(self, f, plus, minus) -> float | None:
        lo, hi = f.v_bounds()
        v = np.concatenate(
            [lo + (1.0 - lo) * SCALE_SAMPLES, 1.0 + (min(hi, 4.0) - 1.0) * SCALE_SAMPLES]
        )
        with np.errstate(all="ignore"):
            d, dp, dm = f.diffusivity(v), plus.diffusivity(v), minus.diffusivity(v)
        ratios = [dp / d, dm / d]
        if not all(np.all(np.isfinite(r)) and np.ptp(r) <= SCALE_TOL * r[0] for r in ratios):
            return None
        return float((np.log(ratios[0][0]) - np.log(ratios[1][0])) / (2.0 * self.h))

    # --- the start ---------------------------------------------------------------------
    def rest(self, u: np.ndarray) -> np.ndarray:
        """The augmented state from rest: no sensitivity yet."""
        return np.concatenate([u, np.zeros(self.p * self.m)])

    def start(self, u, t_s: float, times, make_start, wall_layers) -> np.ndarray:
        """The augmented state at t_s from the neighbours' early layers, and those layers at
        the early output ``times`` (for the outputs' derivatives)."""
        X = self.col.cheb.X
        rows = [u]
        for pair in self.pairs:
            starts = []
            for col, loads in pair:
                start = make_start(col.f, loads(0.0))
                walls = wall_layers(start, [*times, t_s])
                starts.append((start, walls))
                for t_out, wall in zip(times, walls, strict=False):
                    self.early.setdefault(t_out, []).append((start, wall))
            (sp, wp), (sm, wm) = starts
            up = sp.excess(t_s, X, wp[-1])[0][1:-1]
            um = sm.excess(t_s, X, wm[-1])[0][1:-1]
            rows.append((up - um) / (2.0 * self.h))
        return np.concatenate(rows)

    def system(self, base, t_a: float, t_b: float):
        """The augmented system of one smooth piece of the loads, around ``base``'s."""
        pieces = [[(c, ld.restrict(t_a, t_b)) for c, ld in pair] for pair in self.pairs]
        return _AugmentedSystem(base, pieces, self.scales, self.h, self.m)

    # --- the outputs ---------------------------------------------------------------------
    def slopes(self, times, Y, loads, span) -> np.ndarray:
        """d(series)/dp at the outputs: (len(SERIES), p, len(times)), from the augmented
        states Y (rows) and the base ``loads``; ``span`` is the piece of the loads the times
        lie in (None: they are constant).

        Linearised about each state: the interior values change by s, the potentials by
        D s + dG/dp (at the fixed state), the fluxes and the edge values through the
        elimination (an edge under a flux by the derivative of G^-1), and the series with
        them. (Reading each neighbour's fields at v +- h s instead would carry O(h^2) errors
        that the flux, a derivative at the edge, amplifies.)
        """
        col, f, h, m = self.col, self.col.f, self.h, self.m
        U = Y[:, :m]
        edges = [loads(t) for t in times]
        V, _ = col.states(U, edges)
        D = f.diffusivity(U)
        out = np.zeros((len(SERIES), self.p, len(times)))
        for i, ((cp, lp), (cm, lm)) in enumerate(self.pairs):
            if span is not None:
                lp, lm = lp.restrict(*span), lm.restrict(*span)
            ep, em = [lp(t) for t in times], [lm(t) for t in times]
            S = Y[:, m * (i + 1) : m * (i + 2)]

            def explicit(v, cp=cp, cm=cm, a=self.scales[i]):  # dG/dp at fixed v
                if a is not None:
                    return a * col.potential(v)
                return (cp.potential(v) - cm.potential(v)) / (2.0 * h)

            dc = (np.array([cp.data(e) for e in ep]) - np.array([cm.data(e) for e in em])) / (
                2.0 * h
            )
            dG = D * S + explicit(U)
            dW = dG @ col.W.T + dc @ col.Wc.T
            dV = np.zeros_like(V)
            dV[:, 1:-1] = S
            dg = dG @ col.P.T + dc @ col.R.T  # the edges' potentials
            for side, edge in ((0, "v_left"), (-1, "v_right")):
                if getattr(edges[0], edge) is not None:  # imposed: its own derivative
                    dV[:, side] = (
                        np.array([getattr(e, edge) for e in ep])
                        - np.array([getattr(e, edge) for e in em])
                    ) / (2.0 * h)
                else:  # under a flux: v = G^-1(g)
                    v = V[:, side]
                    dV[:, side] = (dg[:, side] - explicit(v)) / f.diffusivity(v)
            if edges[0].flux is not None:
                dW[:, -1] = (np.array([e.flux for e in ep]) - np.array([e.flux for e in em])) / (
                    2.0 * h
                )
            load = self._stress_slope(cp, cm, V[:, 0], dV[:, 0])
            applied = edges[0].v_left is not None
            out[0, i] = -(dV @ col.Q.T)[:, 0]
            out[1, i] = 0.0 if applied else load
            out[2, i] = dW[:, -1]
            if edges[0].v_right is None:  # (an imposed pressure drop does not change)
                out[3, i] = out[1, i] - self._stress_slope(cp, cm, V[:, -1], dV[:, -1])
        return out

    def _stress_slope(self, cp, cm, v, dv) -> np.ndarray:
        """d sigma'/dp at edge values v that change by dv: the laws' own change at fixed v
        (the neighbours) and the slope in v (a centred difference, exact to rounding)."""

        def stress(col, v):
            return col.f.model.stress(col.f.phi_of_v(v))

        eps = 1e-6 * np.maximum(np.abs(v), 1.0)
        slope = (stress(self.col, v + eps) - stress(self.col, v - eps)) / (2.0 * eps)
        return (stress(cp, v) - stress(cm, v)) / (2.0 * self.h) + slope * dv

    def early_slopes(self, t: float) -> np.ndarray:
        """d(series)/dp at an early output, from the neighbours' layers: (len(SERIES), p, 1)."""
        X = self.col.cheb.X
        out = np.empty((len(SERIES), self.p, 1))
        layers = self.early[t]
        for i, pair in enumerate(self.pairs):
            rows = []
            for (col, loads), (start, wall) in zip(pair, layers[2 * i : 2 * i + 2], strict=True):
                dv, g, tail = start.excess(t, X, wall)
                v = 1.0 + dv
                w = -col.f.diffusivity(v) * g
                e = loads(t)
                if e.flux is not None:
                    w[-1] = e.flux
                rows.append(self._series(col, loads, [t], v[None], w[None], -tail[None]))
            out[:, i] = (rows[0] - rows[1]) / (2.0 * self.h)
        return out

    def initial_slopes(self) -> np.ndarray:
        """d(series)/dp at t = 0 (the edge values applied, no flow yet)."""
        out = np.empty((len(SERIES), self.p, 1))
        for i, pair in enumerate(self.pairs):
            rows = []
            for col, loads in pair:
                e = loads(0.0)
                v = np.ones(col.n + 1)
                v[0] = 1.0 if e.v_left is None else e.v_left
                v[-1] = 1.0 if e.v_right is None else e.v_right
                w = np.zeros_like(v)
                rows.append(self._series(col, loads, [0.0], v[None], w[None], 0.0 * v[None]))
            out[:, i] = (rows[0] - rows[1]) / (2.0 * self.h)
        return out

    def _series(self, col, loads, times, V, W, U_s=None) -> np.ndarray:
        applied = [loads.load(t) for t in times]
        applied = None if applied[0] is None else applied
        batch = fields.gauged(self.problem, col.fields(V, W, applied, U_s))
        return np.array([batch[k] for k in SERIES])


class _AugmentedSystem:
    """The state and its sensitivities as one system, for :func:`poromech.solving.stepping.step`.

    The explicit derivative of the residual in each parameter, at the fixed state: a
    central difference of the neighbours' residuals, or, for a pure scale a of the
    diffusivity, a K G(v) plus the boundary data's change (no law evaluated again)."""

    def __init__(self, base, pieces, scales, h: float, m: int):
        self.base, self.pieces, self.scales, self.h, self.m = base, pieces, scales, h, m
        self.boundaries = base.boundaries

    def _split(self, y):
        return y[: self.m], y[self.m :].reshape(-1, self.m)

    def _data_slope(self, cp, lp, cm, lm, times) -> np.ndarray:
        """d c/dp at the times (rows): the boundary data's own change."""
        plus = np.array([cp.data(lp(t)) for t in times])
        minus = np.array([cm.data(lm(t)) for t in times])
        return (plus - minus) / (2.0 * self.h)

    def stages(self, ts, Y):
        k = Y.shape[0]
        U = Y[:, : self.m]
        S = Y[:, self.m :].reshape(k, -1, self.m)
        col = self.base.col
        G, D = col.potential(U), col.f.diffusivity(U)
        KG = G @ col.K.T
        C = np.array([col.data(self.boundaries(t)) for t in ts])
        out = [KG + C @ col.Kc.T]
        for i, ((cp, lp), (cm, lm)) in enumerate(self.pieces):
            a = self.scales[i]
            if a is None:
                explicit = (
                    cp.rhs_stages(U, [lp(t) for t in ts]) - cm.rhs_stages(U, [lm(t) for t in ts])
                ) / (2.0 * self.h)
            else:
                explicit = a * KG + self._data_slope(cp, lp, cm, lm, ts) @ col.Kc.T
            out.append((D * S[:, i]) @ col.K.T + explicit)
        return np.concatenate(out, axis=1)

    def fun(self, t, y):
        return self.stages([t], y[None])[0]

    def jac(self, t, y):
        u, S = self._split(y)
        col = self.base.col
        A = self.base.jac(t, u)
        n = self.m * (len(S) + 1)
        J = np.zeros((n, n))
        J[: self.m, : self.m] = A
        dd = col.f.ddiffusivity(u)
        for i, (s, ((cp, lp), (cm, lm))) in enumerate(zip(S, self.pieces, strict=True)):
            rows = slice(self.m * (i + 1), self.m * (i + 2))
            a = self.scales[i]
            if a is None:
                explicit = (cp.jacobian(u, lp(t)) - cm.jacobian(u, lm(t))) / (2.0 * self.h)
            else:
                explicit = a * A
            J[rows, : self.m] = col.K * (dd * s)[None, :] + explicit
            J[rows, rows] = A
        return np.nan_to_num(J, nan=0.0)

    # the checks after a step, on the state alone
    def porosity(self, t, y):
        return self.base.porosity(t, y[: self.m])

    def wall_open(self, t, y) -> bool:
        return self.base.wall_open(t, y[: self.m])

    def piston_open(self, t, y) -> bool:
        return self.base.piston_open(t, y[: self.m])

    def explain(self, t, y):
        return self.base.explain(t, y[: self.m])

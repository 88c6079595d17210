r"""The early layer at a wall under a step of the imposed flux, in similarity variables.

Near the wall, with :math:`\xi = L - X` and until the free edge feels it, the
half-space problem :math:`v_t = (\mathcal{D}(v) v_\xi)_\xi`,
:math:`\mathcal{D}(v) v_\xi = q` at :math:`\xi = 0`, :math:`v \to 1` far away, has
a layer of thickness :math:`\sqrt{t}` and amplitude :math:`q\sqrt{t}`. With
:math:`\tau = \sqrt{t}`, :math:`s = \xi/\tau` and :math:`v = 1 + \tau H(s, \tau)`,

.. math:: \frac{\partial H}{\partial \ln\tau} = 2\,(\mathcal{D}(1 + \tau H)\,H_s)_s + s H_s - H,
          \qquad \mathcal{D}(1 + \tau H)\,H_s\big|_{s=0} = q, \quad H(\infty) = 0,

a problem that is smooth in :math:`\ln\tau` and tends, as :math:`\tau \to 0`, to
the linear layer :math:`H_0 = -(2q/\sqrt{\mathcal{D}_1})\,\mathrm{ierfc}(s/2\sqrt{\mathcal{D}_1})`,
:math:`\mathcal{D}_1 = \mathcal{D}(1)` (no layer is ever under-resolved: its width
in s is fixed). It is collocated on Chebyshev nodes in s and integrated in
:math:`\ln\tau` from a small :math:`\tau_0` where its first order,
:math:`H = H_0 + \tau H_1` (:meth:`FluxLayer.first_order`, a linear problem), holds to
``START_TOL`` rtol; perturbations of the start decay like :math:`\tau^{-1}` or faster.

The wall's flux condition is kept as an algebraic equation beside the collocated PDE, an
index-1 DAE that the engine's Radau IIA integrates with a singular mass matrix
(:class:`~poromech.engine.radau.RadauIIA`, ``mass``): the three stages are evaluated in
one call, and no wall value is solved for inside the residual.
"""

from __future__ import annotations

from functools import cached_property, lru_cache

import numpy as np
from numpy.polynomial.chebyshev import chebder, chebint, chebvander
from scipy.special import erfc, erfcinv

from poromech.engine.chebyshev import Chebyshev, coefficients
from poromech.engine.radau import RadauIIA

__all__ = ["FluxLayer"]

#: Chebyshev intervals in s.
FLUX_LAYER_NODES = 40
#: The range of s, where the linear layer has fallen to this fraction of its wall value.
FLUX_LAYER_TAIL = 1e-16
#: The earliest start, as a fraction of sqrt(T) with T = L^2 / D(1).
START_FRACTION = 1e-8
#: The first-order start's error, relative to rtol (see ``FluxLayer.start``).
START_TOL = 1e-3
#: A step that would end this close short of an output (a fraction of the step) is
#: stretched onto it: the next would be a stub.
STRETCH = 1.1


class FluxLayer:
    """The wall layer H(s, tau) of a step of the imposed flux q.

    Parameters
    ----------
    formulation : Lagrangian
    q : float
        The imposed flux [m/s].
    """

    def __init__(self, formulation, q: float):
        self.f, self.q = formulation, float(q)
        d1 = float(formulation.diffusivity(1.0))
        self.d1 = d1
        self.width = 2.0 * np.sqrt(d1) * float(erfcinv(FLUX_LAYER_TAIL)) * 1.2
        self.cheb = Chebyshev(FLUX_LAYER_NODES, self.width)
        self.tau0 = START_FRACTION * formulation.length / np.sqrt(d1)

    def linear(self) -> np.ndarray:
        """H_0 at the nodes: the limit tau -> 0 (the linear layer)."""
        x = self.cheb.X / (2.0 * np.sqrt(self.d1))
        ierfc = np.exp(-(x**2)) / np.sqrt(np.pi) - x * erfc(x)
        return -(2.0 * self.q / np.sqrt(self.d1)) * ierfc

    # --- the system in sigma = ln tau: an index-1 DAE ----------------------------------
    # The unknowns are H at the nodes but the last (H = 0 far away). The wall's row is the
    # flux condition D(1 + tau H_0) (D_1 H)_0 = q, an algebraic equation (mass 0), so no
    # wall value is solved for inside the residual; the others are the PDE's.
    def _full(self, Y: np.ndarray) -> np.ndarray:
        H = np.zeros((*Y.shape[:-1], self.cheb.n + 1))
        H[..., :-1] = Y
        return H

    def _stages(self, sigma: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """The residuals at the times sigma (k,) and states Y (k, N)."""
        tau = np.exp(sigma)[:, None]
        H = self._full(Y)
        D1, s = self.cheb.D1, self.cheb.X
        g = H @ D1.T
        p = self.f.diffusivity(1.0 + tau * H) * g
        wall = p[:, 0] - self.q
        p[:, 0] = self.q
        F = 2.0 * (p @ D1.T) + s * g - H
        F[:, 0] = wall
        return F[:, :-1]

    def _rhs(self, sigma: float, y: np.ndarray) -> np.ndarray:
        return self._stages(np.array([sigma]), y[None])[0]

    def _jac(self, sigma: float, y: np.ndarray) -> np.ndarray:
        tau = np.exp(sigma)
        H = self._full(y)
        D1, s = self.cheb.D1, self.cheb.X
        g = D1 @ H
        v = 1.0 + tau * H
        inner = self.f.diffusivity(v)[:, None] * D1  # d(D g)/dH
        inner[np.diag_indices_from(inner)] += tau * self.f.ddiffusivity(v) * g
        wall = inner[0].copy()
        inner[0] = 0.0  # the wall flux is imposed
        A = 2.0 * (D1 @ inner) + s[:, None] * D1
        A[np.diag_indices_from(A)] -= 1.0
        A[0] = wall
        return A[:-1, :-1]

    @cached_property
    def first_order(self) -> np.ndarray:
        r"""H_1 at the nodes, with H = H_0 + tau H_1 + O(tau^2): the linear problem
        :math:`2\mathcal{D}_1 H_1'' + s H_1' - 2 H_1 = -2\mathcal{D}'_1 (H_0 H_0')'`,
        :math:`\mathcal{D}_1 H_1'(0) = -\mathcal{D}'_1 H_0(0) H_0'(0)`, :math:`H_1(\infty) = 0`
        (the terms of order tau of the system above)."""
        D1, D2, s = self.cheb.D1, self.cheb.D2, self.cheb.X
        H0 = self.linear()
        dd1 = float(self.f.ddiffusivity(1.0))
        A = 2.0 * self.d1 * D2 + s[:, None] * D1
        A[np.diag_indices_from(A)] -= 2.0
        b = -2.0 * dd1 * (D1 @ (H0 * (D1 @ H0)))
        A[0], b[0] = self.d1 * D1[0], -dd1 * H0[0] * (D1 @ H0)[0]
        A[-1], b[-1] = 0.0, 0.0
        A[-1, -1] = 1.0
        return np.linalg.solve(A, b)

    def start(self, tau_first: float, rtol: float) -> float:
        """The start tau_0 of the march: where the first-order start H_0 + tau H_1 is off
        by about (tau |H_1| / |H_0|)^2 = ``START_TOL`` rtol (relative; the error then
        decays like 1/tau), between ``START_FRACTION`` sqrt(T) and a tenth of the first
        output's tau."""
        H0, H1 = self.linear(), self.first_order
        ratio = np.max(np.abs(H1)) / max(np.max(np.abs(H0)), 1e-300)
        lo, hi = self.tau0, 0.1 * tau_first
        if ratio == 0.0:
            return max(lo, hi)
        return float(np.clip(np.sqrt(START_TOL * rtol) / ratio, lo, max(lo, hi)))

    def _consistent(self, tau: float) -> np.ndarray:
        """H at the start, H_0 + tau H_1 inside, the wall's value satisfying its condition."""
        H = self.linear() + tau * self.first_order
        row, f = self.cheb.D1[0], self.f
        a, b = float(row[1:] @ H[1:]), float(row[0])
        x = float(H[0])
        for _ in range(50):  # Newton on D(1 + tau x) (a + b x) = q, from the linear value
            d = float(f.diffusivity(1.0 + tau * x))
            step = (d * (a + b * x) - self.q) / (
                tau * float(f.ddiffusivity(1.0 + tau * x)) * (a + b * x) + d * b
            )
            x -= step
            if not np.isfinite(x) or abs(step) <= 1e-15 * max(abs(x), abs(self.q), 1e-300):
                break  # (a NaN start is refused by the march)
        H[0] = x
        return H[:-1]

    def march(self, times: np.ndarray, rtol: float, atol: float) -> list[np.ndarray]:
        """H at the nodes at each of the (increasing, positive) times [s]."""
        times = np.asarray(times, dtype=float)
        if times.size == 0 or not (times[0] > 0 and np.all(np.diff(times) > 0)):
            raise ValueError(f"the times must be positive and increasing, got {times!r}")
        sigma = np.log(np.sqrt(times))
        tau0 = self.start(float(np.exp(sigma[0])), rtol)
        sigma0 = float(np.log(tau0))
        y0 = self._consistent(tau0)
        if not np.all(np.isfinite(y0)):
            raise RuntimeError("the wall's flux layer has no consistent start")
        mass = np.ones(y0.size)
        mass[0] = 0.0
        radau = RadauIIA(
            self._rhs,
            sigma0,
            y0,
            float(sigma[-1]),
            jac=self._jac,
            stages=self._stages,
            rtol=rtol,
            atol=atol,
            mass=mass,
        )
        out = []
        for target in sigma:
            radau.retarget(float(target))
            while radau.status == "running":
                rest = target - radau.t
                if radau.h_abs < rest <= STRETCH * radau.h_abs:  # land, rather than leave a stub
                    radau.h_abs = rest
                message = radau.step()
                if radau.status == "failed" or not np.all(np.isfinite(radau.y)):
                    raise RuntimeError(
                        f"the wall's flux layer could not be integrated past "
                        f"t = {np.exp(2 * radau.t):.3g} s: {message or 'non-finite values'}"
                    )
            out.append(self._full(radau.y.copy()))
        self.nfev, self.njev, self.nlu = radau.nfev, radau.njev, radau.nlu
        return out

    # --- the layer in X ------------------------------------------------------------------
    def excess(self, walls, times, X: np.ndarray, length: float):
        """(v - 1, dv/dX, int_X^L (v - 1) dX') at the positions X, arrays (times, positions),
        from H at each time (``walls``, as :meth:`march` gives them)."""
        n = self.cheb.n
        tau = np.sqrt(np.asarray(times, dtype=float))[:, None]
        s = (length - np.asarray(X, dtype=float)) / tau
        inside = s < self.width
        basis = chebvander(1.0 - 2.0 * np.minimum(s, self.width) / self.width, n + 1)
        c = coefficients(np.asarray(walls, dtype=float))  # (times, n + 1)
        dc = c @ _derivative(n).T * (-2.0 / self.width)
        ic = c @ _integral(n).T * (-self.width / 2.0)
        dv = np.where(inside, tau * np.einsum("tpk,tk->tp", basis[..., : n + 1], c), 0.0)
        g = -np.where(inside, np.einsum("tpk,tk->tp", basis[..., :n], dc), 0.0)  # -H_s
        tail = tau**2 * np.einsum("tpk,tk->tp", basis, ic)
        return dv, g, tail


@lru_cache(maxsize=4)
def _derivative(n: int) -> np.ndarray:
    """The Chebyshev coefficients of the derivative from those of a degree-n series."""
    return chebder(np.eye(n + 1))


@lru_cache(maxsize=4)
def _integral(n: int) -> np.ndarray:
    """The coefficients of the antiderivative vanishing at 1, from those of a degree-n series."""
    return chebint(np.eye(n + 1), lbnd=1.0)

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
:math:`\ln\tau` from a tiny :math:`\tau` where :math:`H = H_0`; perturbations of the
start decay like :math:`\tau^{-1}` or faster.
"""

from __future__ import annotations

import numpy as np
from scipy.special import erfc, erfcinv

from poromech.engine.chebyshev import Chebyshev, coefficients

__all__ = ["FluxLayer"]

#: Chebyshev intervals in s.
FLUX_LAYER_NODES = 40
#: The range of s, where the linear layer has fallen to this fraction of its wall value.
FLUX_LAYER_TAIL = 1e-16
#: The start, as a fraction of sqrt(T) with T = L^2 / D(1).
START_FRACTION = 1e-8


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
        self._guess = None

    def linear(self) -> np.ndarray:
        """H_0 at the nodes: the limit tau -> 0 (the linear layer)."""
        x = self.cheb.X / (2.0 * np.sqrt(self.d1))
        ierfc = np.exp(-(x**2)) / np.sqrt(np.pi) - x * erfc(x)
        return -(2.0 * self.q / np.sqrt(self.d1)) * ierfc

    # --- the system in sigma = ln tau ---------------------------------------------------
    def _full(self, u: np.ndarray, tau: float) -> np.ndarray:
        H = np.empty(self.cheb.n + 1)
        H[1:-1] = u
        H[-1] = 0.0
        H[0] = self._wall(H, tau)
        return H

    def _wall(self, H: np.ndarray, tau: float) -> float:
        """H_0 with D(1 + tau H_0) (D_1 H)_0 = q (Newton)."""
        row = self.cheb.D1[0]
        a, b = float(row[1:] @ H[1:]), float(row[0])
        x = self._guess if self._guess is not None else float(H[1])
        f = self.f
        for _ in range(30):
            g = a + b * x
            d = float(f.diffusivity(1.0 + tau * x))
            step = (d * g - self.q) / (tau * float(f.ddiffusivity(1.0 + tau * x)) * g + d * b)
            x -= step
            if not np.isfinite(x):
                return float("nan")
            if abs(step) < 1e-15 * max(abs(x), abs(self.q), 1e-300):
                break
        self._guess = x
        return x

    def _rhs(self, sigma: float, u: np.ndarray) -> np.ndarray:
        tau = np.exp(sigma)
        H = self._full(u, tau)
        D1, s = self.cheb.D1, self.cheb.X
        g = D1 @ H
        p = self.f.diffusivity(1.0 + tau * H) * g
        p[0] = self.q
        return (2.0 * (D1 @ p) + s * g - H)[1:-1]

    def _jac(self, sigma: float, u: np.ndarray) -> np.ndarray:
        tau = np.exp(sigma)
        H = self._full(u, tau)
        D1, s = self.cheb.D1, self.cheb.X
        g = D1 @ H
        d = self.f.diffusivity(1.0 + tau * H)
        dd = tau * self.f.ddiffusivity(1.0 + tau * H)
        inner = d[:, None] * D1
        inner[np.diag_indices_from(inner)] += dd * g
        inner[0] = 0.0  # the wall flux is imposed
        A = 2.0 * (D1[1:-1] @ inner) + s[1:-1, None] * D1[1:-1]
        A[:, 1:-1] -= np.eye(self.cheb.n - 1)
        dwall = -d[0] * D1[0, 1:-1] / (dd[0] * g[0] + d[0] * D1[0, 0])
        return A[:, 1:-1] + np.outer(A[:, 0], dwall)

    def march(self, times: np.ndarray, rtol: float, atol: float) -> list[np.ndarray]:
        """H at the nodes at each of the (increasing, positive) times [s]."""
        from scipy.integrate import solve_ivp  # only here: scipy.integrate is slow to import

        taus = np.sqrt(np.asarray(times, dtype=float))
        sigma = np.log(taus)
        H0 = self.linear()
        sol = solve_ivp(
            self._rhs,
            (np.log(self.tau0), sigma[-1]),
            H0[1:-1],
            method="Radau",
            t_eval=sigma,
            rtol=rtol,
            atol=atol,
            jac=self._jac,
        )
        if not sol.success:
            raise RuntimeError(f"the wall's flux layer could not be integrated: {sol.message}")
        self.nfev, self.njev, self.nlu = sol.nfev, sol.njev, sol.nlu
        return [self._full(sol.y[:, i], tau) for i, tau in enumerate(taus)]

    # --- the layer in X ------------------------------------------------------------------
    def excess(self, H: np.ndarray, t: float, X: np.ndarray, length: float):
        """(v - 1, dv/dX, int_X^L (v - 1) dX') at the positions X, from H at time t."""
        tau = np.sqrt(t)
        s = (length - np.asarray(X, dtype=float)) / tau
        inside = s < self.width
        r = 1.0 - 2.0 * np.minimum(s, self.width) / self.width
        c = coefficients(H)
        dc = np.polynomial.chebyshev.chebder(c) * (-2.0 / self.width)
        ic = np.polynomial.chebyshev.chebint(c, lbnd=1.0) * (-self.width / 2.0)
        cheb = np.polynomial.chebyshev.chebval
        dv = np.where(inside, tau * cheb(r, c), 0.0)
        g = -np.where(inside, cheb(r, dc), 0.0)  # dv/dX = -dv/dxi = -H_s
        tail = tau**2 * cheb(r, ic)
        return dv, g, tail

"""The dynamic test as a lab runs it: the harmonics of sampled signals, and the test simulated.

:func:`harmonic` takes the complex amplitude of one harmonic of a periodic signal
sampled over whole periods; :func:`modulus_from_history` the dynamic modulus
E* = -L sigma_1/delta_1 from a piston's displacement and reaction; :func:`simulate`
runs the full nonlinear problem (:func:`poromech.solve` on a protocol) to its periodic
steady state at each frequency, for ``dynamic_modulus(..., method="simulation")``
(:mod:`poromech.analysis.cyclic`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["PERIOD_RTOL", "harmonic", "modulus_from_history", "simulate"]

#: Largest deviation from a whole number of periods that :func:`harmonic` accepts.
PERIOD_RTOL = 1e-6
#: The simulated dynamic test: output samples per cycle, cycles after the transient, and the
#: integration tolerances.
SIMULATION_SAMPLES = 64
SIMULATION_CYCLES = 3
SIMULATION_RTOL = 1e-9


def simulate(model, state, omega, a: float, drainage: str):
    """E*, the mean shift and the second harmonic from time integrations of the full problem.

    ``state`` is the prestrained :class:`~poromech.analysis.cyclic.UniformState`, ``omega`` the
    angular frequencies (an array), ``a`` the stroke [m]; one run per frequency: a ramp to
    the prestrain and a hold while it relaxes, then cycles until the transient has died,
    the harmonics taken over the last one.
    """
    from poromech.problems.protocols import Hold, Oscillate, Protocol, RampTo
    from poromech.solver import solve

    if not a > 0:
        raise ValueError('method="simulation" needs an amplitude > 0 [m]: the stroke it applies')
    L = model.material.L
    ell = L if drainage == "piston" else 0.5 * L
    t_diff = ell**2 / state.diffusivity  # the slowest mode decays like exp(-pi^2 t / t_diff)
    lead = []
    if state.prestrain != 0.0:
        lead = [RampTo(displacement=state.prestrain, over=t_diff), Hold(4.0 * t_diff)]
    out = np.empty((3, omega.size), dtype=complex)
    for i, w in enumerate(omega.ravel()):
        period = 2.0 * np.pi / w
        cycles = SIMULATION_CYCLES + int(np.ceil(2.0 * t_diff / period))
        p = Protocol(
            *lead, Oscillate(displacement=a, frequency=w, cycles=cycles), drainage=drainage
        )
        t = p.duration - period + np.arange(SIMULATION_SAMPLES) * (period / SIMULATION_SAMPLES)
        run = solve(
            model, p, p.duration, t_eval=t, rtol=SIMULATION_RTOL, atol=1e-3 * SIMULATION_RTOL
        )
        stroke = harmonic(t, run.delta, w)
        # the phase of the stroke sets the reference: delta = prestrain + Re(a e^{i w t'})
        turn = a / stroke
        out[0, i] = -L * harmonic(t, run.load, w) / stroke
        out[1, i] = harmonic(t, run.load, w, order=0) - state.stress
        out[2, i] = harmonic(t, run.load, w, order=2) * turn**2
    shape = omega.shape
    return (out[0].reshape(shape), out[1].real.reshape(shape), out[2].reshape(shape))


def harmonic(t, y, frequency: float, order: int = 1):
    """The complex amplitude of order ``order`` of a periodic signal sampled over whole periods.

    With y(t) = c_0 + sum_k Re(c_k e^{i k omega t}), returns c_k (the mean c_0 for
    ``order=0``), by the trapezoidal rule, exact for the harmonics the samples resolve.

    Parameters
    ----------
    t : array
        Uniformly spaced times [s], spanning whole periods: t[0] + N dt = t[0] + n 2 pi/omega
        with the endpoint left out.
    y : array
        The samples, time along the first axis.
    frequency : float
        omega [rad/s].
    order : int
        k >= 0, below N/2.

    Raises
    ------
    ValueError
        For samples that are not uniform, do not span whole periods, or are too few.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y)
    n = t.size
    if t.ndim != 1 or n < 3 or y.shape[:1] != (n,):
        raise ValueError(f"t must be 1-d with at least 3 samples and y must have {n} rows")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-9, atol=0.0) or dt[0] <= 0:
        raise ValueError("t must be uniformly spaced and increasing")
    periods = n * dt[0] * frequency / (2.0 * math.pi)
    if round(periods) < 1 or abs(periods - round(periods)) > PERIOD_RTOL * periods:
        raise ValueError(
            f"the samples span {periods:.8g} periods: they must span a whole number of periods "
            "(leave out the endpoint: t = t0 + arange(N) T_total/N)"
        )
    if not 0 <= order < n / 2:
        raise ValueError(f"order must lie in [0, {n / 2:g}), got {order!r}")
    weights = np.exp(-1j * order * frequency * t) / n
    c = np.tensordot(weights, y, axes=(0, 0))
    return np.real(c) if order == 0 else 2.0 * c


def modulus_from_history(t, delta, stress, frequency: float, length: float) -> complex:
    """E* = -L sigma_1/delta_1 from a piston's displacement and reaction-stress histories.

    Parameters
    ----------
    t, delta, stress : arrays
        Times [s], piston displacement [m] and reaction effective stress [Pa], sampled
        as :func:`harmonic` needs, after the transient has died out.
    frequency : float
        omega [rad/s].
    length : float
        The relaxed length L [m].
    """
    return complex(-length * harmonic(t, stress, frequency) / harmonic(t, delta, frequency))

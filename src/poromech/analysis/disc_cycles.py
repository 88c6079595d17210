r"""The dynamic modulus of a disc in unconfined compression: the platens driven to
:math:`\delta(t) = a h\,\mathrm{Re}\,e^{i\omega t}` about the reference, the force over the
disc's section the response (:class:`~poromech.UnconfinedCompression`; the dynamic
mechanical analysis of cartilage and gels between platens).

.. math:: E^*(\omega) = -\frac{\mathrm{d}(F/\pi b^2)}{\mathrm{d}(\delta/h)},

so that both the storage :math:`E' = \mathrm{Re}\,E^*` and the loss
:math:`E'' = \mathrm{Im}\,E^*` are positive; the frequency is angular [rad/s].

The closed form is the linear theory's (Armstrong, Lai & Mow 1984), about the reference
state with the law's slopes there (M, Lambda; G = (M - Lambda)/2) and k0: with the
dilatation e, :math:`M\,\partial e/\partial r = \partial p/\partial r` and
:math:`\partial e/\partial t = c\,\nabla^2 e` (:math:`c = k_0 M/\mu`); a free, drained
side gives, in Laplace space (x = b sqrt(s/c)),

.. math:: E(s) = G\left[2 + \frac{M I_0(x) - 4G I_1(x)/x}{M I_0(x) - 2G I_1(x)/x}\right],

3 G at once (undrained) and Young's E drained; :math:`E^*(\omega) = E(i\omega)`
(:func:`disc_modulus`, derived step by step in tests/problems/test_unconfined.py, where its
inverse transform is the creep). ``method="simulation"`` measures it instead as a dynamic
test does, from the periodic steady state of the full problem at exact kinematics
(:func:`poromech.solve`, the first harmonic over the last whole period,
:func:`~poromech.analysis.lab_cycles.modulus_from_history`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.special import ive

from poromech import _validate, units
from poromech.analysis.lab_cycles import modulus_from_history
from poromech.models import Model

__all__ = ["DiscModulus", "disc_modulus"]

#: The methods of :func:`disc_modulus`.
METHODS = ("closed-form", "simulation")
#: A simulation's samples over its last period, and its periods at least.
POINTS, PERIODS = 64, 4
#: A simulation runs at least this many of the disc's relaxation times, so that the start's
#: transient has died out (to e^-12) before the period measured.
SETTLE = 12.0


@dataclass(frozen=True)
class DiscModulus:
    """A disc's dynamic modulus in unconfined compression (:func:`disc_modulus`).

    Attributes
    ----------
    frequency : ndarray
        omega [rad/s].
    modulus : ndarray of complex
        E* [Pa].
    radius : float
        The disc's radius b [m].
    method : str
    """

    frequency: np.ndarray
    modulus: np.ndarray
    radius: float
    method: str
    model: Model = field(repr=False)

    @property
    def storage(self) -> np.ndarray:
        """E' = Re E* [Pa]."""
        return self.modulus.real

    @property
    def loss(self) -> np.ndarray:
        """E'' = Im E* [Pa]."""
        return self.modulus.imag

    @property
    def phase(self) -> np.ndarray:
        """The loss angle arg E* [rad]."""
        return np.angle(self.modulus)


def _closed_form(material, omega: np.ndarray, b: float) -> np.ndarray:
    M, G = material.M, 0.5 * (material.M - material.Lambda)
    c = material.k0 * M / material.mu
    x = b * np.sqrt(1j * omega / c)
    ratio = ive(1, x) / ive(0, x) / x  # I1(x)/(x I0(x)), scaled: no overflow
    return G * (2.0 + (M - 4.0 * G * ratio) / (M - 2.0 * G * ratio))


def _simulated(model, omega: float, b: float, amplitude: float) -> complex:
    from poromech.analysis.relaxation import relaxation_time
    from poromech.problems.cavity import UnconfinedCompression
    from poromech.problems.histories import Sine
    from poromech.solver import solve

    h = b  # (E* depends on the stroke's strain only: frictionless platens)
    period = 2.0 * math.pi / omega
    tau = relaxation_time(model, UnconfinedCompression(displacement=amplitude * h,
                                                       thickness=h, radius=b))  # fmt: skip
    periods = max(PERIODS, math.ceil(SETTLE * tau / period) + 1)
    disc = UnconfinedCompression(displacement=Sine(0.0, amplitude * h, omega), thickness=h,
                                 radius=b)  # fmt: skip
    t_end = periods * period
    t = t_end - period + period * np.arange(POINTS) / POINTS
    run = solve(model, disc, t_end, np.append(t, t_end))
    delta = disc.measured(run, "delta")[:-1]
    stress = disc.measured(run, "load")[:-1]
    return modulus_from_history(t, delta, stress, omega, h)


def disc_modulus(
    model: Model, frequency, *, radius=None, amplitude: float = 1e-4, method="closed-form"
) -> DiscModulus:
    """The dynamic modulus E*(omega) of a disc between frictionless platens.

    Parameters
    ----------
    model : Model
        With exact kinematics for ``"simulation"``; any for the closed form (its
        material's M, Lambda, k0 and mu).
    frequency : float, array or Quantity
        omega [rad/s], > 0 (Hz is taken as omega = 2 pi f).
    radius : float or Quantity, optional
        b [m]; by default the material's L.
    amplitude : float
        The stroke's strain a = delta/h of a simulation, in (0, 0.5) (1e-4: the linear
        response); the closed form is its limit a -> 0.
    method : {"closed-form", "simulation"}

    Raises
    ------
    ValueError
        For a frequency that is not finite and positive, an amplitude outside (0, 0.5),
        an unknown method.
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; valid values are: {', '.join(METHODS)}")
    omega = np.atleast_1d(np.asarray(units.angular_frequency(frequency), dtype=float))
    if omega.ndim != 1 or not np.all(np.isfinite(omega) & (omega > 0)):
        raise ValueError(f"frequency must be finite and > 0 [rad/s], got {frequency!r}")
    b = model.material.L if radius is None else _validate.positive(
        "radius", units.to_si("radius", radius, "m"))  # fmt: skip
    if not 0.0 < amplitude < 0.5:
        raise ValueError(f"amplitude must lie in (0, 0.5) (a strain), got {amplitude!r}")
    if method == "closed-form":
        modulus = _closed_form(model.material, omega, b)
    else:
        modulus = np.array([_simulated(model, w, b, amplitude) for w in omega])
    return DiscModulus(frequency=omega, modulus=modulus, radius=float(b), method=method,
                       model=model)  # fmt: skip

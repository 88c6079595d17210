r"""Cyclic loading: the dynamic modulus of a confined sample under a sinusoidal piston.

A sample of relaxed length L sits in a confining chamber against the wall at
x = L; the piston (its free edge) is driven to ``delta(t) = delta0 + a e^{i omega t}``
(the real part is meant), about a static prestrain ``delta0``. The reaction is the
effective stress at the piston, which equals the total stress there since the piston
is drained (p = 0). The *dynamic modulus* is the ratio of the complex amplitudes,

.. math:: E^*(\omega) = -\frac{\mathrm{d}\sigma'_\mathrm{piston}}{\mathrm{d}(\delta/L)},

so that compressing (delta up) raises the compressive reaction, and the storage
:math:`E' = \mathrm{Re}\,E^*` and loss :math:`E'' = \mathrm{Im}\,E^*` are both
positive for a stable material. The frequency is angular [rad/s] (rad per T_pe with
the default material); E* is in Pa (E*/M with the default material).

The problem in the material coordinate
--------------------------------------
In the Lagrangian coordinate :math:`X \in [0, L]` (X = 0 the piston, X = L the wall)
the uniaxial deformation gradient is :math:`J = \partial x/\partial X`, with
:math:`J = 1 + \Phi_f - \Phi_{f,0}` (Eq. A3; Eq. 27 in the porosity). The nominal
fluid flux (Eq. A5) with :math:`\mathbf{F} = \mathrm{diag}(J, 1, 1)` (Eq. 28) is
:math:`W = -(k/\mu J)\,\partial p/\partial X = -(k/\mu)\,\partial p/\partial x`, the
true Darcy flux :math:`\phi_f(v_f - v_s)` (Eq. 10): the cross-section does not change.
Equilibrium (Eqs. A9b, 31d) makes :math:`\sigma' - p` uniform, so
:math:`\partial p/\partial X = f'(J)\,\partial J/\partial X` with
:math:`f(J) = \sigma'_{xx}(J)` the law, and continuity (Eq. A4) gives

.. math:: \frac{\partial J}{\partial t} = \frac{\partial}{\partial X}
          \left(D(J)\,\frac{\partial J}{\partial X}\right), \qquad
          D(J) = \frac{k(\phi_f)\,f'(J)}{\mu J}, \qquad W = -D(J)\,J_X

(:class:`poromech.engine.Lagrangian`). The piston sits at
:math:`x(0, t) = \delta(t) = L - \int_0^L J\,\mathrm{d}X` (the solid volume, Eq. 41),
so it moves with :math:`\dot\delta = W(L) - W(0)` (Eqs. 31c, 35). Under linear
kinematics (Eqs. 42-49 read in X) J is replaced by its linearisation
:math:`1 + (\phi_f - \phi_{f,0})/(1 - \phi_{f,0})`, with :math:`D = k_0 f'/\mu`; the
same relations hold.

Displacement control: :math:`\int_0^L J\,\mathrm{d}X = L - \delta(t)` is imposed, and
:math:`J(0, t)` is free. ``drainage="both"``: p = 0 at the piston and at the wall, so
the effective stress, hence J, is the same at both edges, :math:`J(0, t) = J(L, t)`
(Eqs. 36-37 with no pressure drop). ``drainage="piston"``: the wall is impermeable,
:math:`W(L, t) = 0`, so :math:`J_X(L, t) = 0`.

Linearisation about the prestrain
---------------------------------
A static prestrain leaves the sample uniform: :math:`J_0 = 1 - \delta_0/L`, stress
:math:`f(J_0)` everywhere. With :math:`J = J_0 + \hat{\jmath}(X)e^{i\omega t}` and
:math:`\delta = \delta_0 + a e^{i\omega t}`, to first order in a,

.. math:: i\omega\,\hat{\jmath} = D_0\,\hat{\jmath}'', \qquad
          \int_0^L \hat{\jmath}\,\mathrm{d}X = -a, \qquad D_0 = D(J_0),

with :math:`\hat{\jmath}'(L) = 0` (piston) or :math:`\hat{\jmath}(0) = \hat{\jmath}(L)`
(both). With :math:`\lambda = \ell\sqrt{i\omega/D_0}` (principal root) and
:math:`\ell = L` (piston) or :math:`\ell = L/2` (both; the problem is symmetric about
X = L/2, where no fluid crosses), :math:`\hat{\jmath} = \hat{\jmath}_0\cosh
(\lambda(1 - X/\ell))/\cosh\lambda` on :math:`[0, \ell]` and the constraint gives
:math:`\hat{\jmath}_0 = -(a/L)\,\lambda\coth\lambda`. The reaction is
:math:`f'(J_0)\,\hat{\jmath}_0`, so

.. math:: E^*(\omega) = f'(J_0)\,\lambda\coth\lambda
          = f'(J_0)\Big[1 + \sum_{n\ge1}\frac{2\,i\omega\tau_n}{1 + i\omega\tau_n}\Big],
          \qquad \tau_n = \frac{\ell^2}{n^2\pi^2 D_0},

the second form by the partial fractions of coth (a spring :math:`f'` in parallel
with Maxwell elements :math:`2f'`, :math:`\tau_n`). Each term has positive real and
imaginary parts, so for a stable state (:math:`f' > 0`, :math:`D_0 > 0`) the storage
exceeds :math:`f'(J_0)` and the loss is positive at every frequency.

Limits. As :math:`\omega \to 0`, :math:`E^* \to f'(J_0)(1 + i\omega\ell^2/3D_0)`: the
drained tangent modulus. Since :math:`J = 1 - \delta/L` exactly in a uniform state,
:math:`f'(J_0) = \mathrm{d}\sigma'/\mathrm{d}J = -\mathrm{d}\sigma'/\mathrm{d}(\delta/L)`,
the modulus per unit *nominal* strain (per relaxed length L); per unit true strain
:math:`\mathrm{d}\delta/(L - \delta_0)` it is :math:`J_0 f'(J_0)`. For Hencky
:math:`f' = \mathcal{M}(1 - \ln J_0)/J_0^2`. As :math:`\omega \to \infty`,
:math:`E^* \to f'(J_0)\,\ell\sqrt{i\omega/D_0}`: storage and loss grow like
:math:`\sqrt\omega`, the loss angle tends to :math:`\pi/4` (an incompressible,
undrained sample cannot be squeezed; only a layer of thickness
:math:`\sqrt{D_0/\omega}` at the drained faces deforms).

The amplitude
-------------
The modulus above does not depend on the amplitude a. ``amplitude`` (default 0, the
infinitesimal limit) is the stroke of a real test, ``delta0 + a cos(omega t)``, and is
used for what the amplitude changes:

* it is checked: the linear swing of J at the piston, :math:`a|\lambda\coth\lambda|/L`,
  which exceeds the nominal strain a/L and grows like :math:`\sqrt\omega`, must stay
  inside the model's range (pores open, the stable branch in tension);
* the second-order response is given in closed form: the shift of the mean reaction
  stress and its second harmonic, from :math:`J_t = \Phi(J)_{XX}` with the Kirchhoff
  potential :math:`\Phi(J_0 + j) = D_0 j + \tfrac12 D'_0 j^2 + \ldots` and
  :math:`f(J_0 + j) = f + f' j + \tfrac12 f'' j^2 + \ldots`. With
  :math:`A = \hat{\jmath}_0` the piston's first-order amplitude,

  .. math:: \bar\sigma_2 = |A|^2\Big[\frac{f' D'_0}{4D_0}(R - 1) + \frac{f''}{4}\Big],
            \qquad
            \hat\sigma_2 = A^2\Big[\frac{f' D'_0}{4D_0}H + \frac{f''}{4}\Big],

  :math:`R = \frac{\sinh r + \sin r}{r(\cosh r + \cos r)}`, :math:`r = \sqrt2|\lambda|`,
  :math:`H = \sqrt2\tanh\lambda\coth(\sqrt2\lambda) - 2/(1 + \mathrm{sech}\,2\lambda)`;
  the reaction is
  :math:`\sigma'(t) = f(J_0) + \bar\sigma_2 + \mathrm{Re}(\hat\sigma_1e^{i\omega t} +
  \hat\sigma_2e^{2i\omega t}) + O(a^3)` with :math:`\hat\sigma_1 = -E^*a/L`. The
  fundamental itself changes only at relative order :math:`a^2`. The linear model
  (constant D, linear law) has no second-order terms at all: its E* is exact at any
  amplitude.

:func:`~poromech.analysis.lab_cycles.harmonic` and
:func:`~poromech.analysis.lab_cycles.modulus_from_history` take the same quantities from a
computed time series (uniform samples over whole periods), to compare a simulation of
the full problem with the closed forms; :func:`uniform_state` gives the prestrained
state and the coefficients there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, NamedTuple

import numpy as np
from scipy.special import bernoulli

from poromech import _validate, units
from poromech.analysis.lab_cycles import harmonic, modulus_from_history, simulate
from poromech.engine.formulation import Lagrangian
from poromech.models import Model
from poromech.problems import DRAINAGES
from poromech.units import angular_frequency

__all__ = [
    "DRAINAGES",
    "DynamicModulus",
    "UniformState",
    "dynamic_modulus",
    "harmonic",
    "modulus_factor",
    "modulus_from_history",
    "uniform_state",
]

Drainage = Literal["both", "piston"]

#: Below this |lambda| the factor lambda coth(lambda) comes from its Taylor series, so
#: that the loss (of order omega) keeps full relative precision at low frequency.
SERIES_RADIUS = 1.0
#: Terms of that series: the ratio of successive terms is at most (SERIES_RADIUS/pi)^2.
SERIES_TERMS = 20
#: Relative step of the centred difference for f''(J0) (the laws give f', not f'').
CURVATURE_STEP = 1e-5

# lambda coth(lambda) = sum_n c_n lambda^(2n), c_n = 2^(2n) B_(2n) / (2n)!
_BERNOULLI = bernoulli(2 * SERIES_TERMS)
_SERIES = np.array(
    [4.0**n * _BERNOULLI[2 * n] / math.factorial(2 * n) for n in range(SERIES_TERMS)]
)


class UniformState(NamedTuple):
    """The uniform equilibrium at a prestrain and the coefficients of the problem there.

    Attributes
    ----------
    prestrain : float
        delta0 [m], the piston's static displacement (positive in compression).
    J : float
        J0 = 1 - delta0/L [-] (the linearised J under linear kinematics).
    phi : float
        The porosity [-].
    stress : float
        sigma'(J0) [Pa], the prestress.
    stiffness : float
        f'(J0) = d sigma'/dJ [Pa], the drained tangent modulus per nominal strain.
    curvature : float
        f''(J0) [Pa].
    diffusivity : float
        D(J0) = k f'/(mu J0) [m^2/s] (k f'/mu under linear kinematics).
    ddiffusivity : float
        dD/dJ at J0 [m^2/s].
    """

    prestrain: float
    J: float
    phi: float
    stress: float
    stiffness: float
    curvature: float
    diffusivity: float
    ddiffusivity: float


def _stress(model: Model, form: Lagrangian, v):
    return model.stress(form.phi_of_v(v))


def _stiffness(model: Model, form: Lagrangian, v):
    """d sigma'/dv: f'(J) for exact kinematics, (d sigma'/d phi)(1 - phi0) for linear."""
    if model.exact:
        return model.dstress_dJ(v)
    return model.dstress(form.phi_of_v(v)) * (1.0 - model.phi0)


def _range_of_v(model: Model, form: Lagrangian) -> tuple[float, float]:
    """(v where the pores close, v at the end of the law's stable branch in tension)."""
    v_closed = float(form.v_of_phi(0.0))
    v_tension = float(form.v_of_phi(model.phi_of_J(model.tension_limit_J)))
    return v_closed, v_tension


def uniform_state(model: Model, prestrain=0.0) -> UniformState:
    """The uniform state of ``model`` under a static piston displacement ``prestrain``.

    Parameters
    ----------
    model : Model
    prestrain : float, str or pint Quantity
        delta0 [m] (positive compresses); ``"0.5 mm"`` is converted.

    Raises
    ------
    ValueError
        If the prestrain closes the pores, passes the end of the stable branch of the
        elasticity law in tension (``Model.tension_limit_J``), or leaves a state whose
        stiffness or diffusivity is not positive; the message gives the valid range.
    """
    L = model.material.L
    delta0 = units.to_si("prestrain", prestrain, "m")
    delta0 = _validate.finite("prestrain", delta0)
    if np.ndim(delta0) != 0:
        raise ValueError(
            f"prestrain must be a single number, got an array of shape {np.shape(delta0)}"
        )
    form = Lagrangian(model)
    v_closed, v_tension = _range_of_v(model, form)
    lo, hi = L * (1.0 - v_tension), L * (1.0 - v_closed)
    v0 = 1.0 - delta0 / L
    valid = f"valid range: {lo:.6g} m < prestrain < {hi:.6g} m"
    where = f"model {model.name!r} with phi0 = {model.phi0:g} and L = {L:g} m"
    if not v0 > v_closed:
        bad, limit = _validate.distinct(delta0, hi)
        raise ValueError(
            f"prestrain = {bad} m closes the pores of the sample (the porosity vanishes at "
            f"prestrain = {limit} m) in {where} ({valid})"
        )
    if not v0 < v_tension:
        bad, limit = _validate.distinct(delta0, lo)
        s_max = float(np.asarray(_stress(model, form, v_tension)))
        raise ValueError(
            f"prestrain = {bad} m stretches the sample past the end of the stable branch of "
            f"its elasticity law (prestrain = {limit} m, J = {model.tension_limit_J:.6g}, "
            f"stress {s_max:.6g} Pa) in {where} ({valid})"
        )
    with np.errstate(all="ignore"):
        stiffness = float(np.asarray(_stiffness(model, form, v0)))
        h = CURVATURE_STEP * max(abs(v0), 1.0)
        h = min(h, 0.5 * (v0 - v_closed), 0.5 * (v_tension - v0))
        curvature = float(
            np.asarray(_stiffness(model, form, v0 + h) - _stiffness(model, form, v0 - h))
        ) / (2.0 * h)
        diffusivity = float(np.asarray(form.diffusivity(v0)))
        ddiffusivity = float(np.asarray(form.ddiffusivity(v0)))
    if not (
        np.isfinite(stiffness) and stiffness > 0 and np.isfinite(diffusivity) and diffusivity > 0
    ):
        raise ValueError(
            f"prestrain = {delta0:g} m gives a state that is not stable in {where}: "
            f"d sigma'/dJ = {stiffness:.6g} Pa and D = {diffusivity:.6g} m^2/s must be "
            "positive and finite"
        )
    return UniformState(
        prestrain=float(delta0),
        J=float(v0),
        phi=float(form.phi_of_v(v0)),
        stress=float(np.asarray(_stress(model, form, v0))),
        stiffness=stiffness,
        curvature=curvature,
        diffusivity=diffusivity,
        ddiffusivity=ddiffusivity,
    )


# --- the closed forms: functions of lambda = ell sqrt(i omega / D0) -------------------------


def _lam(omega, ell: float, D: float) -> np.ndarray:
    return ell * np.sqrt(np.asarray(omega, dtype=float) / D) * np.exp(0.25j * np.pi)


def modulus_factor(lam) -> np.ndarray:
    """lambda coth(lambda), elementwise, for Re(lambda) > 0: E*/f'(J0).

    By its Taylor series in lambda^2 = i omega ell^2/D0 below |lambda| = SERIES_RADIUS
    (real and imaginary parts then separately exact), else from exp(-2 lambda), which
    never overflows.
    """
    lam = np.asarray(lam, dtype=complex)
    small = np.abs(lam) < SERIES_RADIUS
    out = np.empty_like(lam)
    z = lam[small] ** 2
    out[small] = np.polynomial.polynomial.polyval(z, _SERIES)
    big = lam[~small]
    e = np.exp(-2.0 * big)
    out[~small] = big * (1.0 + e) / (-np.expm1(-2.0 * big))
    return out


def _mean_ratio(lam) -> np.ndarray:
    """R = <|j|^2>/|j(0)|^2 over the sample, for the first-order profile."""
    r = np.sqrt(2.0) * np.abs(lam)
    e1, e2 = np.exp(-r), np.exp(-2.0 * r)
    tanh = -np.expm1(-2.0 * r) / (1.0 + e2)
    sech = 2.0 * e1 / (1.0 + e2)
    return (tanh + np.sin(r) * sech) / (r * (1.0 + np.cos(r) * sech))


def _harmonic_factor(lam) -> np.ndarray:
    """H = sqrt(2) tanh(lambda) coth(sqrt(2) lambda) - 2/(1 + sech(2 lambda))."""
    lam = np.asarray(lam, dtype=complex)
    e2, e4 = np.exp(-2.0 * lam), np.exp(-4.0 * lam)
    tanh = -np.expm1(-2.0 * lam) / (1.0 + e2)
    s2 = np.sqrt(2.0) * lam
    coth_s2 = (1.0 + np.exp(-2.0 * s2)) / (-np.expm1(-2.0 * s2))
    sech2 = 2.0 * e2 / (1.0 + e4)
    return np.sqrt(2.0) * tanh * coth_s2 - 2.0 / (1.0 + sech2)


# --- the result -----------------------------------------------------------------------------


def _value(arr):
    """A 0-d array as a numpy scalar, any other array unchanged."""
    arr = np.asarray(arr)
    return arr[()] if arr.ndim == 0 else arr


@dataclass(frozen=True, eq=False)
class DynamicModulus:
    """The complex modulus E*(omega) about a prestrain, with what the amplitude changes.

    Arrays have the shape of the frequency given (scalars for a scalar frequency).

    Attributes
    ----------
    frequency : ndarray
        omega [rad/s] (rad per T_pe with the default material).
    modulus : ndarray of complex
        E* = -d sigma'/d(delta/L) [Pa] (E*/M with the default material).
    prestrain : float
        delta0 [m].
    drainage : {"both", "piston"}
    amplitude : float
        The stroke a [m] of ``delta0 + a cos(omega t)``; 0 for the infinitesimal limit.
    state : UniformState
        The prestrained state and the coefficients of the linearised problem.
    mean_shift : ndarray
        The second-order shift of the mean reaction stress [Pa].
    second_harmonic : ndarray of complex
        The complex amplitude of the reaction stress at 2 omega [Pa] (second order).
    piston_strain : ndarray
        The amplitude of the swing of J at the piston, a |E*|/(f'(J0) L) [-].
    model : Model
    """

    frequency: np.ndarray
    modulus: np.ndarray
    prestrain: float
    drainage: str
    amplitude: float
    state: UniformState
    mean_shift: np.ndarray
    second_harmonic: np.ndarray
    piston_strain: np.ndarray
    model: Model = field(repr=False)

    @property
    def storage(self):
        """E' = Re E* [Pa], positive."""
        return _value(np.real(self.modulus))

    @property
    def loss(self):
        """E'' = Im E* [Pa], positive."""
        return _value(np.imag(self.modulus))

    @property
    def phase(self):
        """The loss angle arg E* = atan(E''/E') [rad], in (0, pi/2): stress leads strain.

        It rises from 0, peaks at 0.8133 (46.6 degrees) at omega ell^2/D0 = 7.71 and
        tends to pi/4 at high frequency.
        """
        return _value(np.angle(self.modulus))

    @property
    def tangent_modulus(self) -> float:
        """f'(J0) [Pa], the drained limit of E* (omega -> 0)."""
        return self.state.stiffness

    @property
    def drained_length(self) -> float:
        """ell [m]: the distance the fluid travels, L (piston) or L/2 (both)."""
        L = self.model.material.L
        return L if self.drainage == "piston" else 0.5 * L

    @property
    def relaxation_time(self) -> float:
        """tau_1 = ell^2/(pi^2 D0) [s], the slowest Maxwell element of E*."""
        return self.drained_length**2 / (math.pi**2 * self.state.diffusivity)

    @property
    def stress_amplitude(self):
        """|sigma_1| = |E*| a/L [Pa], the amplitude of the reaction stress."""
        return _value(np.abs(self.modulus) * self.amplitude / self.model.material.L)

    @property
    def distortion(self):
        """|sigma_2|/|sigma_1|, the relative size of the second harmonic (0 at a = 0)."""
        strain = self.amplitude / self.model.material.L
        if strain == 0.0:
            return _value(np.zeros(np.shape(self.modulus)))
        return _value(np.abs(self.second_harmonic) / (np.abs(self.modulus) * strain))

    def displacement(self, t):
        """delta(t) = delta0 + a cos(omega t) [m]; shape t.shape + frequency.shape."""
        phase = np.multiply.outer(np.asarray(t, dtype=float), self.frequency)
        return self.prestrain + self.amplitude * np.cos(phase)

    def reaction_stress(self, t, order: int = 2):
        """The reaction effective stress at the piston [Pa], to first or second order in a.

        sigma'(t) = f(J0) + Re(sigma_1 e^{i omega t}) with sigma_1 = -E* a/L, plus, at
        ``order=2``, the mean shift and Re(sigma_2 e^{2 i omega t}).
        """
        if order not in (1, 2):
            raise ValueError(f"order must be 1 or 2, got {order!r}")
        phase = np.multiply.outer(np.asarray(t, dtype=float), self.frequency)
        s1 = -self.modulus * self.amplitude / self.model.material.L
        out = self.state.stress + np.real(s1 * np.exp(1j * phase))
        if order == 2:
            out = out + self.mean_shift + np.real(self.second_harmonic * np.exp(2j * phase))
        return out


def dynamic_modulus(
    model: Model,
    frequency,
    *,
    prestrain=0.0,
    amplitude=0.0,
    drainage: Drainage = "both",
    method: str = "closed-form",
) -> DynamicModulus:
    r"""The dynamic modulus E*(omega) = -d sigma'/d(delta/L) of a confined sample.

    The piston is driven to delta(t) = prestrain + amplitude e^{i omega t} and the
    reaction effective stress there is measured; E* is the closed form of the problem
    linearised about the uniform prestrained state (see the module docstring):
    :math:`E^* = f'(J_0)\,\lambda\coth\lambda`, :math:`\lambda = \ell\sqrt{i\omega/D(J_0)}`,
    with :math:`\ell = L` for ``drainage="piston"`` and L/2 for ``"both"``.

    Parameters
    ----------
    model : Model
        Any model, user laws included.
    frequency : float, array, str or pint Quantity
        Angular frequency omega [rad/s] (rad per T_pe with the default material), > 0;
        an array gives E* at each. A quantity in Hz is cycles per second, f, taken as
        omega = 2 pi f (:func:`poromech.units.angular_frequency`).
    prestrain : float, str or pint Quantity
        The static piston displacement delta0 [m] (positive compresses).
    amplitude : float, str or pint Quantity
        The stroke a >= 0 [m]. E* does not depend on it; it is checked against the
        model's limits at the piston, where the strain swing is |E*|/f'(J0) times a/L,
        and it scales the second-order response (``mean_shift``, ``second_harmonic``,
        ``distortion``). 0 (the default) is the infinitesimal limit.
    drainage : {"both", "piston"}
        Fluid leaves through the piston and the wall (the paper's geometry), or through
        the piston only (an impermeable wall).
    method : {"closed-form", "simulation"}
        "closed-form": the linearised problem's E* (and second-order response).
        "simulation": what a dynamic test measures, from the periodic steady state of
        the full nonlinear problem (:func:`poromech.solve` on a protocol: a ramp to the
        prestrain, a hold while it relaxes, then cycles of the stroke ``amplitude``,
        which must be > 0); E*, the mean shift and the second harmonic are the
        harmonics of the reaction over the last cycle (:func:`harmonic`). Slower:
        one time integration per frequency.

    Returns
    -------
    DynamicModulus
        ``modulus`` (complex), ``storage``, ``loss``, ``phase`` (the loss angle) and the
        rest, in Pa (E*/M with the default material).

    Raises
    ------
    ValueError
        For a frequency that is not finite and positive, or in Hz; a prestrain past the
        model's limits (see :func:`uniform_state`); a negative amplitude, or one whose
        swing at the piston would close the pores or pass the tension limit at some
        frequency; an unknown drainage (the message lists the valid ones).

    Examples
    --------
    >>> import poromech as pm
    >>> e = pm.dynamic_modulus(pm.model("linear"), 1e-6)
    >>> round(float(e.storage), 6), e.loss > 0
    (1.0, True)
    """
    if drainage not in DRAINAGES:
        valid = ", ".join(repr(d) for d in DRAINAGES)
        raise ValueError(f"unknown drainage {drainage!r}; valid drainages are: {valid}")
    omega = angular_frequency(frequency)
    state = uniform_state(model, prestrain)
    a = _validate.finite("amplitude", units.to_si("amplitude", amplitude, "m"))
    if np.ndim(a) != 0 or a < 0:
        raise ValueError(f"amplitude must be a single number >= 0 [m], got {amplitude!r}")
    L = model.material.L
    ell = L if drainage == "piston" else 0.5 * L
    lam = _lam(omega, ell, state.diffusivity)
    factor = modulus_factor(lam)
    swing = a / L * np.abs(factor)
    _check_swing(model, state, omega, swing, np.abs(factor), a)
    piston = -(a / L) * factor  # complex amplitude of J at the piston
    coupling = state.stiffness * state.ddiffusivity / (4.0 * state.diffusivity)
    mean = np.abs(piston) ** 2 * (coupling * (_mean_ratio(lam) - 1.0) + 0.25 * state.curvature)
    second = piston**2 * (coupling * _harmonic_factor(lam) + 0.25 * state.curvature)
    modulus = state.stiffness * factor
    if method == "simulation":
        modulus, mean, second = simulate(model, state, omega, a, drainage)
    elif method != "closed-form":
        raise ValueError(
            f"unknown method {method!r}; valid methods are: 'closed-form', 'simulation'"
        )
    return DynamicModulus(
        frequency=_value(omega),
        modulus=_value(modulus),
        prestrain=state.prestrain,
        drainage=drainage,
        amplitude=float(a),
        state=state,
        mean_shift=_value(mean),
        second_harmonic=_value(second),
        piston_strain=_value(swing),
        model=model,
    )


def _check_swing(model, state, omega, swing, gain, a) -> None:
    form = Lagrangian(model)
    v_closed, v_tension = _range_of_v(model, form)
    room = min(state.J - v_closed, v_tension - state.J)
    over = swing >= room
    if over.any():
        i = int(np.argmax(over.ravel()))
        w, g = float(omega.ravel()[i]), float(gain.ravel()[i])
        a_max = model.material.L * room / g
        side = (
            "close the pores"
            if state.J - v_closed <= v_tension - state.J
            else ("pass the end of the stable branch of the elasticity law in tension")
        )
        raise ValueError(
            f"amplitude = {a:g} m would {side} at the piston at frequency {w:g} rad/s: "
            f"the strain there swings {g:.4g} times the nominal a/L, by "
            f"{float(swing.ravel()[i]):.4g} about J0 = {state.J:.6g} (valid range at this "
            f"frequency: amplitude < {a_max:.6g} m)"
        )

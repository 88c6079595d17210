"""The dynamic modulus under cyclic piston displacement (poromech.analysis.cyclic).

The closed form E* = f'(J0) lambda coth(lambda) is checked against what does not
use it: a Chebyshev solution of the linearised boundary-value problem in the
frequency domain, the partial-fraction (Maxwell) series, and method-of-lines
simulations in time of the linearised and of the full nonlinear problem in the
material coordinate, written here. The laws' own closed forms give the limits.
"""

import math
from dataclasses import dataclass

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.integrate import solve_ivp
from scipy.special import polygamma

import poromech as pm
from poromech.analysis import cyclic
from poromech.engine import Lagrangian

PHI0 = 0.5
FREQS = np.geomspace(1e-3, 1e3, 7)


def hencky_stiffness(J, M=1.0):
    return M * (1.0 - np.log(J)) / J**2


def hencky_curvature(J, M=1.0):
    return M * (2.0 * np.log(J) - 3.0) / J**3


def kozeny_carman(phi, phi0=PHI0, k0=1.0):
    return k0 * (1 - phi0) ** 2 / phi0**3 * phi**3 / (1 - phi) ** 2


def kkc_diffusivity(J, phi0=PHI0):
    """D = k f'/(mu J) of nonlinear-kKC with the default material, from the closed forms."""
    phi = 1 - (1 - phi0) / J
    return kozeny_carman(phi, phi0) * hencky_stiffness(J) / J


# --- (a) the closed form against independent frequency-domain solutions ----------------------


def chebyshev(n):
    """Differentiation matrix and nodes x_k = cos(pi k/n) (Trefethen, Spectral Methods, cheb)."""
    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    return D - np.diag(D.sum(axis=1)), x


def clenshaw_curtis(n):
    """Weights of the Clenshaw-Curtis rule on the nodes cos(pi k/n) of [-1, 1] (n even)."""
    theta = np.pi * np.arange(n + 1) / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    for k in range(1, n // 2):
        v -= 2.0 * np.cos(2 * k * theta[1:-1]) / (4 * k * k - 1)
    v -= np.cos(n * theta[1:-1]) / (n * n - 1)
    w[1:-1] = 2.0 * v / n
    w[0] = w[-1] = 1.0 / (n * n - 1)
    return w


def collocated_modulus(stiffness, D, L, omega, drainage, n=96):
    """E* from i omega j = D j'' on [0, L] with the constraint int j = -a (a = 1)."""
    Dx, x = chebyshev(n)
    X = L * (1 - x) / 2  # x = 1 is the piston X = 0
    d1 = -(2 / L) * Dx
    A = np.zeros((n + 1, n + 1), dtype=complex)
    rhs = np.zeros(n + 1, dtype=complex)
    A[1:-1] = D * (d1 @ d1)[1:-1] - 1j * omega * np.eye(n + 1)[1:-1]
    if drainage == "both":
        A[0, 0], A[0, -1] = 1.0, -1.0  # j(0) = j(L)
    else:
        A[0] = d1[-1]  # j'(L) = 0
    A[-1] = clenshaw_curtis(n) * L / 2
    rhs[-1] = -1.0
    j = np.linalg.solve(A, rhs)
    assert X[0] == 0.0
    return -stiffness * j[0] * L


@pytest.mark.parametrize("drainage", ["both", "piston"])
@pytest.mark.parametrize("name, prestrain", [("nonlinear-kKC", 0.2), ("linear", -0.1)])
def test_closed_form_matches_a_chebyshev_solution_of_the_linearised_problem(
    name, prestrain, drainage
):
    m = pm.model(name, phi0=PHI0)
    e = pm.dynamic_modulus(m, FREQS, prestrain=prestrain, drainage=drainage)
    if name == "linear":
        f1, D = 1.0, 1.0  # M and k0 M/mu
    else:
        J0 = 1 - prestrain
        f1, D = hencky_stiffness(J0), kkc_diffusivity(J0)
    assert e.tangent_modulus == pytest.approx(f1, rel=1e-12)
    assert e.state.diffusivity == pytest.approx(D, rel=1e-12)
    expected = np.array([collocated_modulus(f1, D, 1.0, w, drainage) for w in FREQS])
    assert np.max(np.abs(e.modulus / expected - 1)) < 1e-8


@pytest.mark.parametrize("drainage", ["both", "piston"])
def test_closed_form_is_the_maxwell_series(drainage):
    """E* = f'[1 + sum_n 2 i w tau_n/(1 + i w tau_n)], tau_n = ell^2/(n pi)^2 D0."""
    m = pm.model("nonlinear-k0", phi0=PHI0)
    e = pm.dynamic_modulus(m, FREQS, prestrain=0.3, drainage=drainage)
    ell = 1.0 if drainage == "piston" else 0.5
    assert e.drained_length == ell
    tau1 = ell**2 / (math.pi**2 * e.state.diffusivity)
    assert e.relaxation_time == pytest.approx(tau1, rel=1e-14)
    N = 200_000
    n = np.arange(1, N + 1)[:, None]
    iwt = 1j * FREQS[None, :] * tau1 / n**2
    total = 1 + np.sum(2 * iwt / (1 + iwt), axis=0)
    total += 2j * FREQS * tau1 * polygamma(1, N + 1)  # the tail, terms ~ 2 i w tau1/n^2
    assert np.max(np.abs(e.modulus / (e.tangent_modulus * total) - 1)) < 1e-10


def test_the_loss_angle_peaks_above_its_high_frequency_limit():
    e = pm.dynamic_modulus(pm.model("linear"), np.geomspace(1, 100, 20001), drainage="piston")
    i = int(np.argmax(e.phase))
    assert e.frequency[i] == pytest.approx(7.71, rel=1e-3)
    assert e.phase[i] == pytest.approx(0.81327, abs=1e-5)
    assert e.phase[-1] == pytest.approx(math.pi / 4, abs=1e-5)


def test_the_factor_is_accurate_on_both_sides_of_its_series_radius():
    s = np.sqrt(np.geomspace(1e-12, 1e6, 400))
    lam = s * np.exp(0.25j * np.pi)
    g = cyclic.modulus_factor(lam)
    omega = s**2  # lambda^2 = i omega with ell = D = 1
    # the low-frequency loss to full relative precision: Im = omega/3 - 2 omega^3/945 + ...
    low = s < 1e-2
    assert np.allclose(g.imag[low], omega[low] / 3 - 2 * omega[low] ** 3 / 945, rtol=1e-14)
    with np.errstate(all="ignore"):
        direct = lam / np.tanh(lam)
    mid = (s > 0.1) & (s < 20)
    assert np.allclose(g[mid], direct[mid], rtol=1e-13)
    assert np.allclose(g[s > 40], lam[s > 40], rtol=1e-15)  # coth = 1 to double precision


# --- (b) against simulations in time ---------------------------------------------------------


def simulate(D, stress, J0, drainage, delta0, a, omega, nodes, periods=2, samples=64):
    """The reaction stress under delta = delta0 + a sin(omega t), by the method of lines.

    J_t = (D(J) J_X)_X on X in [0, 1] on vertex-centred finite volumes; the piston's
    flux is W(0) = W(L) - delta'(t) (the solid volume fixes delta), and the wall has
    W(L) = 0 (piston drainage) or, for both faces drained, J(L) = J(0): the two half
    volumes at the ends are one unknown. Starts from the uniform J0 and drops the
    transient (40 relaxation times); returns times over whole periods, delta and stress.
    """
    h = 1.0 / nodes
    both = drainage == "both"
    n = nodes if both else nodes + 1

    def rhs(t, y):
        J = np.append(y, y[0]) if both else y
        W = -D(0.5 * (J[1:] + J[:-1])) * np.diff(J) / h
        piston_flux = -a * omega * np.cos(omega * t)
        out = np.empty(n)
        if both:
            out[0] = (piston_flux - W[0] + W[-1]) / h
            out[1:] = (W[:-1] - W[1:]) / h
        else:
            out[0] = (piston_flux - W[0]) / (0.5 * h)
            out[1:-1] = (W[:-1] - W[1:]) / h
            out[-1] = W[-1] / (0.5 * h)
        return out

    pattern = sp.diags([np.ones(n - 1), np.ones(n), np.ones(n - 1)], [-1, 0, 1]).tolil()
    if both:
        pattern[0, n - 1] = pattern[n - 1, 0] = 1
    ell = 0.5 if both else 1.0
    tau = ell**2 / (math.pi**2 * D(np.array([J0]))[0])
    T = 2 * math.pi / omega
    t = T * math.ceil(40 * tau / T) + np.arange(periods * samples) * T / samples
    sol = solve_ivp(
        rhs,
        (0.0, t[-1]),
        np.full(n, J0),
        method="BDF",
        t_eval=t,
        rtol=1e-10,
        atol=1e-13,
        jac_sparsity=pattern.tocsc(),
    )
    assert sol.success, sol.message
    return t, delta0 + a * np.sin(omega * t), stress(sol.y[0])


@pytest.mark.parametrize("drainage", ["both", "piston"])
@pytest.mark.parametrize("omega", [3.0, 30.0])
def test_closed_form_matches_a_linearised_simulation_in_time(drainage, omega):
    m = pm.model("nonlinear-kKC", phi0=PHI0)
    e = pm.dynamic_modulus(m, omega, prestrain=0.1, drainage=drainage)
    s = e.state
    D = lambda J: np.full_like(J, s.diffusivity)  # noqa: E731
    stress = lambda J: s.stress + s.stiffness * (J - s.J)  # noqa: E731
    measured = {}
    for nodes in (200, 400):
        t, delta, sigma = simulate(D, stress, s.J, drainage, 0.1, 1e-3, omega, nodes)
        measured[nodes] = cyclic.modulus_from_history(t, delta, sigma, omega, 1.0)
        # the projection written out: the e^{i w t} parts of stress and displacement
        phase = np.exp(-1j * omega * t)
        by_hand = -np.mean(sigma * phase) / np.mean(delta * phase)
        assert by_hand == pytest.approx(measured[nodes], rel=1e-12)
    err = {k: abs(v / e.modulus - 1) for k, v in measured.items()}
    assert 3.0 < err[200] / err[400] < 5.0  # the scheme's second order: the comparison is real
    extrapolated = (4 * measured[400] - measured[200]) / 3
    assert abs(extrapolated / e.modulus - 1) < 1e-4


@pytest.mark.parametrize("drainage", ["piston", "both"])
def test_second_order_response_matches_a_nonlinear_simulation(drainage):
    """The full nonlinear problem: mean shift and second harmonic as the closed forms say,
    and the fundamental departs from E* only at order a^2."""
    m = pm.model("nonlinear-kKC", phi0=PHI0)
    form = Lagrangian(m)
    omega, prestrain = 10.0, 0.1
    s = pm.dynamic_modulus(m, omega, prestrain=prestrain).state

    def measure(a):
        out = {}
        for nodes in (200, 400):
            t, delta, sigma = simulate(
                form.diffusivity, m.stress_of_J, s.J, drainage, prestrain, a, omega, nodes
            )
            d1 = cyclic.harmonic(t, delta, omega)  # -i a: a sine drive
            out[nodes] = np.array(
                [
                    -cyclic.harmonic(t, sigma, omega) / d1,
                    cyclic.harmonic(t, sigma, omega, order=2) * (a / d1) ** 2,  # cosine drive
                    cyclic.harmonic(t, sigma, omega, order=0) - s.stress,
                ]
            )
        return (4 * out[400] - out[200]) / 3

    errors = []
    for a in (0.004, 0.002):
        e = pm.dynamic_modulus(m, omega, prestrain=prestrain, amplitude=a, drainage=drainage)
        modulus, second, mean = measure(a)
        assert abs(second / e.second_harmonic - 1) < 3e-3
        assert abs(mean.real / e.mean_shift - 1) < 3e-3
        assert abs(second) / (abs(modulus) * a) == pytest.approx(e.distortion, rel=3e-3)
        errors.append(abs(modulus / e.modulus - 1))
    assert errors[0] < 2e-3
    assert 3.0 < errors[0] / errors[1] < 5.0  # O(a^2)


def test_the_linear_model_has_no_second_order_response():
    m = pm.model("linear", phi0=PHI0)
    e = pm.dynamic_modulus(m, FREQS, prestrain=0.2, amplitude=0.02, drainage="piston")
    scale = e.stress_amplitude
    assert np.all(np.abs(e.second_harmonic) < 1e-8 * scale)
    assert np.all(np.abs(e.mean_shift) < 1e-8 * scale)
    assert np.all(e.distortion < 1e-8)


# --- (c) the limits ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name, stiffness",
    [
        ("nonlinear-k0", hencky_stiffness),
        ("nonlinear-kKC", hencky_stiffness),
        ("intermediate-k0", lambda J: 1 / J**2),
        ("intermediate-kKC", lambda J: 1 / J**2),
        ("linear", lambda J: np.ones_like(J)),
    ],
)
@pytest.mark.parametrize("prestrain", [-0.3, 0.0, 0.25])
def test_low_frequency_limit_is_the_drained_tangent_modulus(name, stiffness, prestrain):
    m = pm.model(name, phi0=PHI0)
    J0 = 1 - prestrain
    e = pm.dynamic_modulus(m, [1e-9, 1e-7], prestrain=prestrain, drainage="both")
    assert e.state.J == J0
    assert e.tangent_modulus == pytest.approx(stiffness(J0), rel=1e-12)
    assert np.allclose(e.storage, stiffness(J0), rtol=1e-12)
    # the loss starts as f' omega ell^2/(3 D0)
    slope = stiffness(J0) * 0.25 / (3 * e.state.diffusivity)
    assert np.allclose(e.loss / e.frequency, slope, rtol=1e-10)
    assert np.all(e.phase < 1e-6)


def test_the_modulus_is_per_nominal_strain():
    """E*(0) = -d sigma'/d(delta/L) of the uniform drained states, by finite differences."""
    m = pm.model("nonlinear-k0", phi0=PHI0)
    d, h = 0.2, 1e-5
    sigma = [float(m.stress_of_J(1 - (d + s * h))) for s in (-1, 1)]
    secant = -(sigma[1] - sigma[0]) / (2 * h)
    e = pm.dynamic_modulus(m, 1e-10, prestrain=d)
    assert float(e.storage) == pytest.approx(secant, rel=1e-8)
    assert e.state.stress == pytest.approx(math.log(0.8) / 0.8, rel=1e-14)


@pytest.mark.parametrize("drainage, ell", [("piston", 1.0), ("both", 0.5)])
def test_high_frequency_modulus_grows_like_the_square_root_of_frequency(drainage, ell):
    m = pm.model("nonlinear-kKC", phi0=PHI0)
    omega = np.array([1e6, 1e8])
    e = pm.dynamic_modulus(m, omega, prestrain=0.2, drainage=drainage)
    J0 = 0.8
    asymptote = hencky_stiffness(J0) * ell * np.sqrt(1j * omega / kkc_diffusivity(J0))
    assert np.allclose(e.modulus, asymptote, rtol=1e-12)
    slope = np.diff(np.log(np.abs(e.modulus))) / np.diff(np.log(omega))
    assert slope[0] == pytest.approx(0.5, abs=1e-9)
    assert np.allclose(e.phase, math.pi / 4, atol=1e-12)
    assert np.allclose(e.storage, e.loss, rtol=1e-9)


# --- (d) storage and loss are positive ---------------------------------------------------------


@pytest.mark.parametrize("name", list(pm.MODELS))
@pytest.mark.parametrize("prestrain", [-0.4, 0.0, 0.2, 0.45])
@pytest.mark.parametrize("drainage", cyclic.DRAINAGES)
def test_storage_and_loss_are_positive_for_every_model(name, prestrain, drainage):
    m = pm.model(name, phi0=PHI0)
    omega = np.geomspace(1e-6, 1e8, 57)
    e = pm.dynamic_modulus(m, omega, prestrain=prestrain, drainage=drainage)
    assert e.modulus.shape == omega.shape and np.array_equal(e.frequency, omega)
    assert np.all(e.loss > 0)
    assert np.all(e.storage >= e.tangent_modulus * (1 - 1e-14)) and e.tangent_modulus > 0
    assert np.all(np.diff(e.storage) >= -1e-12 * e.storage[1:])  # stiffens with frequency
    assert np.all((e.phase > 0) & (e.phase < 0.8133))
    assert e.prestrain == prestrain and e.drainage == drainage


def test_a_user_law_works():
    @dataclass(frozen=True)
    class NeoHookean:
        def stress(self, J, material):
            return 0.5 * material.M * (J - 1 / J)

        def lateral_stress(self, J, material):
            return 0.0 * J

        def dstress(self, J, material):
            return 0.5 * material.M * (1 + 1 / J**2)

    m = pm.Model(pm.Material(phi0=PHI0), NeoHookean(), pm.Constant())
    e = pm.dynamic_modulus(m, [1e-8, 1.0], prestrain=0.2, drainage="piston")
    assert e.tangent_modulus == pytest.approx(0.5 * (1 + 1 / 0.64), rel=1e-12)
    assert e.state.curvature == pytest.approx(-1 / 0.8**3, rel=1e-8)
    assert np.all(e.loss > 0)


# --- units, scalars, the amplitude ---------------------------------------------------------------


def test_scalar_frequency_gives_scalars():
    e = pm.dynamic_modulus(pm.model("linear"), 2.0)
    assert np.ndim(e.modulus) == 0 and np.ndim(e.storage) == 0 and np.ndim(e.phase) == 0
    assert isinstance(complex(e.modulus), complex)
    assert "DynamicModulus(" in repr(e) and "model=" not in repr(e)


def test_si_units_scale_with_the_material():
    gel = pm.Material(phi0=0.3, M="10 kPa", k0="1e-12 m^2", mu="1 mPa s", L="5 mm")
    m = pm.model("nonlinear-kKC", material=gel)
    scaled = pm.model("nonlinear-kKC", phi0=0.3)
    omega = np.array([0.01, 1.0, 30.0])  # rad/s
    e = pm.dynamic_modulus(m, omega, prestrain="0.5 mm", amplitude="10 um", drainage="piston")
    d = pm.dynamic_modulus(
        scaled, omega * gel.T_pe, prestrain=0.1, amplitude=2e-3, drainage="piston"
    )
    assert e.prestrain == pytest.approx(5e-4, rel=1e-14)
    assert e.amplitude == pytest.approx(1e-5, rel=1e-14)
    assert np.allclose(e.modulus, 1e4 * d.modulus, rtol=1e-12)  # Pa
    assert np.allclose(e.second_harmonic, 1e4 * d.second_harmonic, rtol=1e-8)
    assert e.relaxation_time == pytest.approx(d.relaxation_time * gel.T_pe, rel=1e-12)
    q = pm.dynamic_modulus(
        m, ["0.01 rad/s", "1 s^-1", "1800 rad/min"], prestrain=5e-4, drainage="piston"
    )
    assert np.allclose(q.frequency, omega, rtol=1e-14)
    assert np.allclose(q.modulus, e.modulus, rtol=1e-14)


def test_amplitude_leaves_the_modulus_and_scales_the_response():
    m = pm.model("nonlinear-k0", phi0=PHI0)
    zero = pm.dynamic_modulus(m, FREQS, prestrain=0.1)
    e = pm.dynamic_modulus(m, FREQS, prestrain=0.1, amplitude=0.01)
    assert np.array_equal(e.modulus, zero.modulus)
    assert np.all(zero.stress_amplitude == 0) and np.all(zero.distortion == 0)
    assert np.allclose(e.stress_amplitude, np.abs(e.modulus) * 0.01, rtol=1e-14)
    assert np.allclose(e.piston_strain, 0.01 * np.abs(e.modulus) / e.tangent_modulus, rtol=1e-14)
    half = pm.dynamic_modulus(m, FREQS, prestrain=0.1, amplitude=0.005)
    assert np.allclose(e.second_harmonic, 4 * half.second_harmonic, rtol=1e-12)
    assert np.allclose(e.distortion, 2 * half.distortion, rtol=1e-12)


def test_slow_cycles_follow_the_drained_stress_curve():
    """At omega -> 0 the stress is f(J0 - (a/L) cos): mean and second harmonic f''(a/L)^2/4."""
    m = pm.model("nonlinear-k0", phi0=PHI0)
    a, J0 = 0.01, 0.85
    e = pm.dynamic_modulus(m, 1e-8, prestrain=1 - J0, amplitude=a)
    quarter = hencky_curvature(J0) * a**2 / 4
    assert e.state.curvature == pytest.approx(hencky_curvature(J0), rel=1e-8)
    assert float(e.mean_shift) == pytest.approx(quarter, rel=1e-7)
    assert complex(e.second_harmonic) == pytest.approx(quarter, rel=1e-7)
    t = np.linspace(0, 2 * math.pi / 1e-8, 9)
    drained = m.stress_of_J(1 - e.displacement(t))
    third = (11 - 6 * math.log(J0)) / J0**4  # the third derivative of Hencky's stress
    second_order = np.abs(e.reaction_stress(t) - drained)
    assert np.all(second_order < 1.1 * third * a**3 / 6)  # the Taylor remainder
    assert np.max(np.abs(e.reaction_stress(t, order=1) - drained)) > 50 * np.max(second_order)


def test_reaction_stress_broadcasts_over_times_and_frequencies():
    e = pm.dynamic_modulus(pm.model("linear"), [1.0, 10.0, 100.0], amplitude=0.01)
    t = np.linspace(0.0, 1.0, 5)
    s = e.reaction_stress(t)
    assert s.shape == (5, 3) and e.displacement(t).shape == (5, 3)
    assert np.allclose(s[0], -0.01 * e.storage)  # delta = a at t = 0
    with pytest.raises(ValueError, match="order must be 1 or 2"):
        e.reaction_stress(t, order=3)


def test_harmonic_extracts_fourier_coefficients():
    w = 2.5
    t = 0.3 + np.arange(96) * (3 * 2 * math.pi / w) / 96
    y = 1.5 + np.real((0.2 - 0.7j) * np.exp(1j * w * t)) + np.real(0.05j * np.exp(2j * w * t))
    assert cyclic.harmonic(t, y, w, order=0) == pytest.approx(1.5, abs=1e-14)
    assert cyclic.harmonic(t, y, w) == pytest.approx(0.2 - 0.7j, abs=1e-14)
    assert cyclic.harmonic(t, y, w, order=2) == pytest.approx(0.05j, abs=1e-14)
    both = cyclic.harmonic(t, np.stack([y, 2 * y], axis=1), w)
    assert np.allclose(both, [0.2 - 0.7j, 0.4 - 1.4j], atol=1e-14)
    with pytest.raises(ValueError, match="whole number of periods"):
        cyclic.harmonic(t[:-5], y[:-5], w)
    with pytest.raises(ValueError, match="uniformly spaced"):
        cyclic.harmonic(t**2, y, w)
    with pytest.raises(ValueError, match="order must lie"):
        cyclic.harmonic(t, y, w, order=48)


# --- (e) input errors --------------------------------------------------------------------------


def test_frequencies_in_hz_are_cycles_per_second():
    m = pm.model("linear")
    by_hz = pm.dynamic_modulus(m, ["1 Hz", "2 kHz", "50 mHz"])
    by_omega = pm.dynamic_modulus(m, 2 * np.pi * np.array([1.0, 2000.0, 0.05]))
    np.testing.assert_array_equal(by_hz.frequency, by_omega.frequency)
    np.testing.assert_array_equal(by_hz.modulus, by_omega.modulus)


@pytest.mark.parametrize(
    "frequency, message",
    [
        (0.0, r"must be positive \[rad/s\], got 0 "),
        ([1.0, -1.0], r"must be positive \[rad/s\], got -1 "),
        ([1.0, np.nan], "frequency must be finite"),
        (np.inf, "frequency must be finite"),
        ([], "empty"),
        ("fast", "neither a number nor a quantity"),
        ("-1 Hz", r"must be positive \[rad/s\], got -6.28319 "),
        ("1 m", "wrong units"),
        (1 + 2j, "must be real"),
    ],
)
def test_bad_frequencies_are_refused(frequency, message):
    with pytest.raises(ValueError, match=message):
        pm.dynamic_modulus(pm.model("linear"), frequency)


def test_prestrain_past_the_limits_is_refused_with_the_valid_range():
    m = pm.model("nonlinear-k0", phi0=PHI0)
    with pytest.raises(
        ValueError, match=r"closes the pores.*valid range: -1\.71828 m < prestrain < 0\.5 m"
    ):
        pm.dynamic_modulus(m, 1.0, prestrain=0.5)
    with pytest.raises(ValueError, match=r"stable branch.*J = 2\.71828.*stress 0\.367879 Pa"):
        pm.dynamic_modulus(m, 1.0, prestrain=-1.8)
    lin = pm.model("linear", phi0=0.2)  # pores close at v = 1 - phi0/(1 - phi0)
    with pytest.raises(ValueError, match=r"prestrain < 0\.25 m"):
        pm.dynamic_modulus(lin, 1.0, prestrain=0.3)
    assert pm.dynamic_modulus(lin, 1.0, prestrain=0.24).storage > 0
    with pytest.raises(ValueError, match="prestrain .* has the wrong units"):
        pm.dynamic_modulus(m, 1.0, prestrain="1 kPa")
    with pytest.raises(ValueError, match="single number"):
        pm.dynamic_modulus(m, 1.0, prestrain=[0.1, 0.2])
    with pytest.raises(ValueError, match="prestrain must be finite"):
        pm.dynamic_modulus(m, 1.0, prestrain=np.nan)


def test_unknown_drainage_lists_the_valid_ones():
    with pytest.raises(ValueError, match=r"unknown drainage 'wall'.*'both', 'piston'"):
        pm.dynamic_modulus(pm.model("linear"), 1.0, drainage="wall")


def test_bad_amplitudes_are_refused():
    m = pm.model("nonlinear-kKC", phi0=PHI0)
    with pytest.raises(ValueError, match="amplitude must be a single number >= 0"):
        pm.dynamic_modulus(m, 1.0, amplitude=-0.01)
    with pytest.raises(ValueError, match="wrong units"):
        pm.dynamic_modulus(m, 1.0, amplitude="1 s")
    # slow cycles take 0.035 about prestrain 0.45 (pores close at 0.5); fast ones do not,
    # since the strain at the piston is |E*|/f' times larger
    ok = pm.dynamic_modulus(m, 1e-3, prestrain=0.45, amplitude=0.035)
    assert float(ok.piston_strain) < 0.05
    with pytest.raises(ValueError, match=r"close the pores at the piston at frequency 100 rad/s"):
        pm.dynamic_modulus(m, [1e-3, 100.0, 1e4], prestrain=0.45, amplitude=0.035)
    tension = pm.model("nonlinear-k0", phi0=PHI0)
    with pytest.raises(ValueError, match="stable branch of the elasticity law in tension"):
        pm.dynamic_modulus(tension, 1.0, prestrain=-1.7, amplitude=0.05)


def test_the_message_gives_the_largest_amplitude_that_works():
    m = pm.model("nonlinear-kKC", phi0=PHI0)
    with pytest.raises(ValueError, match=r"amplitude < ([0-9.e-]+) m") as info:
        pm.dynamic_modulus(m, 100.0, prestrain=0.45, amplitude=0.035)
    a_max = float(info.value.args[0].rsplit("amplitude < ", 1)[1].split(" m")[0])
    assert pm.dynamic_modulus(m, 100.0, prestrain=0.45, amplitude=0.99 * a_max).storage > 0
    with pytest.raises(ValueError):
        pm.dynamic_modulus(m, 100.0, prestrain=0.45, amplitude=1.01 * a_max)

"""The closed forms of Appendix F (Eqs. F3-F6): the integrals I1, I2 of Eq. D1 in y = ln J.

For the four shipped pairs of laws under exact kinematics, normalised by k0 M of the
material, as functions of y = ln J and the relaxed porosity phi0.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from poromech.laws.elasticity import Hencky, LinearElastic
from poromech.laws.permeability import Constant, KozenyCarman
from poromech.models import Model

# --- closed forms of Appendix F, in y = ln J --------------------------------------------------
# Each returns the dimensionless I(phi) of Eq. D1; phi = 1 - (1 - phi0) e^{-y}, ln J = y.


def _i1_intermediate_k0(y, phi0):
    return -np.expm1(-y)


def _i2_intermediate_k0(y, phi0):
    return 0.5 * np.expm1(-y) ** 2


def _i1_intermediate_kc(y, phi0):
    # Eq. F4a in r = 1 - phi and y = ln J (ln(1 - phi) = ln(1 - phi0) - y), up to a constant.
    r = (1.0 - phi0) * np.exp(-y)
    return (1.0 - phi0) / phi0**3 * (r * (0.5 * r - 3.0) + 1.0 / r - 3.0 * y)


def _i2_intermediate_kc(y, phi0):
    e = np.exp(-y)
    r = (1.0 - phi0) * e  # 1 - phi
    log1m = math.log1p(-phi0) - y
    poly = r * (r * (0.5 * (4.0 - phi0) - r / 3.0) - 3.0 * (2.0 - phi0))
    return (poly + (1.0 - phi0) / r + (4.0 - 3.0 * phi0) * log1m) / phi0**3


def _i1_nonlinear_k0(y, phi0):
    return y * np.exp(-y)


def _i2_nonlinear_k0(y, phi0):
    e = np.exp(-y)
    e2 = e * e
    return 0.25 * e2 + (e - 0.5 * e2) * y


def _i1_nonlinear_kc(y, phi0):
    # Eq. F6a in r = 1 - phi and y = ln J, up to a constant.
    r = (1.0 - phi0) * np.exp(-y)
    ir = 1.0 / r
    return (
        (1.0 - phi0)
        / (4.0 * phi0**3)
        * (r * r + 8.0 * ir + 2.0 * y * (3.0 * y + r * (6.0 - r) - 6.0 - 2.0 * ir))
    )


def _di1_intermediate_kc(y, phi0):
    r = (1.0 - phi0) * np.exp(-y)
    phi = 1.0 - r
    return phi * phi * phi * ((1.0 - phi0) / phi0**3) / r


def _di1_nonlinear_kc(y, phi0):
    return _di1_intermediate_kc(y, phi0) * (1.0 - y)


def _i2_nonlinear_kc(y, phi0):
    e = np.exp(-y)
    phi = 1.0 - (1.0 - phi0) * e
    inv = 1.0 / ((1.0 - phi0) * e)
    log1m = math.log1p(-phi0) - y
    a = 4.0 - 3.0 * phi0
    # 2 phi^4 + a (3 + phi) phi^2 - 6 (3 - 2 phi0) phi - 6 (1 - phi0), in Horner form
    poly = phi * (phi * (phi * (2.0 * phi + a) + 3.0 * a) - 6.0 * (3.0 - 2.0 * phi0))
    poly -= 6.0 * (1.0 - phi0)
    return (
        phi * (phi * (8.0 * phi + 3.0 * a) - 6.0 * (8.0 - 3.0 * phi0))
        - 6.0 * (2.0 + 3.0 * phi0) * log1m
        + (6.0 * poly * y + 72.0 * (1.0 - phi0)) * inv
        + 18.0 * a * y * y
    ) / (36.0 * phi0**3)


@dataclass(frozen=True)
class ClosedForm:
    """The integrals I1, I2 of Eq. D1 in closed form for one pair of law types (App. F).

    ``I1(y, phi0)`` and ``I2(y, phi0)`` are the dimensionless integrals as
    functions of ``y = ln J``, normalised by ``k0 * M`` of the material, and
    ``dI1(y, phi0)`` is dI1/dy = k(phi) (d sigma'/dJ) J / (k0 M). ``I1_inverse``,
    where given, is the inverse of ``I1`` in y.
    """

    I1: Callable
    I2: Callable
    dI1: Callable
    equation: str
    I1_inverse: Callable | None = None


#: Closed forms of Appendix F, keyed on (elasticity type, permeability type).
CLOSED_FORMS: dict[tuple[type, type], ClosedForm] = {
    (LinearElastic, Constant): ClosedForm(
        _i1_intermediate_k0,
        _i2_intermediate_k0,
        lambda y, phi0: np.exp(-y),
        "F3",
        I1_inverse=lambda i1, phi0: -np.log1p(-i1),
    ),
    (LinearElastic, KozenyCarman): ClosedForm(
        _i1_intermediate_kc,
        _i2_intermediate_kc,
        _di1_intermediate_kc,
        "F4",
    ),
    (Hencky, Constant): ClosedForm(
        _i1_nonlinear_k0, _i2_nonlinear_k0, lambda y, phi0: (1.0 - y) * np.exp(-y), "F5"
    ),
    (Hencky, KozenyCarman): ClosedForm(
        _i1_nonlinear_kc,
        _i2_nonlinear_kc,
        _di1_nonlinear_kc,
        "F6",
    ),
}


def closed_form(model: Model) -> ClosedForm | None:
    """The closed form of Appendix F that applies to ``model``, or None.

    A closed form applies to the exact kinematics with exactly the law types of
    a registry key.
    """
    if not model.exact:
        return None
    form = CLOSED_FORMS.get((type(model.elasticity), type(model.permeability)))
    if form is None:
        return None
    return form

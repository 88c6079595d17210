"""Input checks shared by the public constructors.

Every check raises ``ValueError`` naming the parameter, the value it got and
the range it accepts, so that bad input fails early and readably instead of
ending in a NaN or a traceback from deep inside scipy.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np


def finite(name: str, value) -> np.ndarray | float:
    """Return ``value`` as a float (or float array) after checking it is finite."""
    if type(value) is float and math.isfinite(value):  # the common case, at once
        return value
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return float(arr) if arr.ndim == 0 else arr


def positive(name: str, value) -> float:
    """A finite scalar > 0."""
    v = finite(name, value)
    if np.ndim(v) != 0 or not v > 0:
        raise ValueError(f"{name} must be a positive number, got {value!r} (valid range: (0, inf))")
    return v


def in_open_interval(name: str, value, lo: float, hi: float) -> float:
    """A finite scalar in the open interval (lo, hi)."""
    v = finite(name, value)
    if np.ndim(v) != 0 or not lo < v < hi:
        raise ValueError(f"{name} must lie in ({lo:g}, {hi:g}), got {value!r}")
    return v


def loading(name: str, value):
    """A load: a finite number, an array of finite numbers, or a function of time."""
    if callable(value):
        return value
    return finite(name, value)


def evaluate(name: str, f: float | Callable[[float], float], t: float) -> float:
    """Evaluate a constant-or-callable load at time t, checking the result."""
    if not callable(f):
        return f
    v = f(t)
    try:
        ok = np.ndim(v) == 0 and math.isfinite(float(v))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{name}(t) must return a finite number, got {v!r} at t = {t:g}")
    return float(v)


def distinct(a: float, b: float, digits: int = 6) -> tuple[str, str]:
    """``a`` and ``b`` printed with the fewest digits (at least ``digits``) that tell them apart.

    For messages that compare a value with a limit: "1 beyond the limit 1" contradicts
    itself; "1.0000001 beyond the limit 1" does not.
    """
    a, b = float(a), float(b)
    for n in range(digits, 18):
        sa, sb = f"{a:.{n}g}", f"{b:.{n}g}"
        if sa != sb or a == b:
            return sa, sb
    return repr(a), repr(b)

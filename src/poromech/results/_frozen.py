"""Read-only arrays for the result objects: a result cannot be changed in place."""

from __future__ import annotations

import numpy as np

__all__ = ["_frozen_array", "_frozen_number"]


def _frozen_array(value) -> np.ndarray:
    """A read-only float view of ``value`` (a copy only if it is not a float array)."""
    arr = np.asarray(value, dtype=float).view()
    arr.setflags(write=False)
    return arr


def _frozen_number(value) -> float | np.ndarray:
    """A float for a 0-d value, a read-only float array otherwise."""
    arr = np.asarray(value, dtype=float)
    return float(arr) if arr.ndim == 0 else _frozen_array(arr)

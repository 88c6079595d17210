"""A row of the report's tables: the paper's value, the interval it allows, ours, the verdict."""

from __future__ import annotations

import numpy as np


def row(
    group: str,
    figure: int,
    quantity: str,
    paper: str,
    ours: float,
    lo: float | None,
    hi: float | None,
    precision: str,
    paper_value: float | None = None,
    ours_text: str | None = None,
    note: str = "",
) -> dict:
    """One comparison: ``agrees`` when ours is finite and within [lo, hi] (None: unbounded)."""
    ok = bool(np.isfinite(ours)) and (lo is None or ours >= lo) and (hi is None or ours <= hi)
    return {
        "group": group,
        "figure": figure,
        "quantity": quantity,
        "paper": paper,
        "paper_value": paper_value,
        "lo": lo,
        "hi": hi,
        "precision": precision,
        "ours": float(ours),
        "ours_text": ours_text if ours_text is not None else f"{ours:.4g}",
        "agrees": ok,
        "note": note,
    }


def half_unit(text: str) -> float:
    """Half a unit of the last decimal a number is written with."""
    decimals = len(text.split(".", 1)[1]) if "." in text else 0
    return 0.5 * 10.0**-decimals

"""An incremental oedometer test: a thin sample loaded (and unloaded) in stages, each held.

A stage steps the effective stress on the sample to its value and holds it for its
duration; stresses are compression positive, as geotechnics gives them (the paper's
loads are their negatives, from the sample's initial stress). The test is a
:class:`~poromech.Protocol` of :class:`~poromech.Step` segments, so that every solver,
protocol tool and plot takes it; :func:`stage_times` gives output times that resolve each
stage on a logarithmic clock (for the Casagrande and Taylor constructions,
:mod:`poromech.analysis.oedometer`).
"""

from __future__ import annotations

import numpy as np

from poromech import _validate, units
from poromech.problems.protocols import Protocol, Step
from poromech.problems.surcharge import DRAINAGE_NAMES

__all__ = ["oedometer_test", "stage_times"]


def oedometer_test(initial, stages, drainage: str = "both") -> Protocol:
    """The protocol of an incremental oedometer test.

    Parameters
    ----------
    initial : float or Quantity
        The effective stress the sample is in equilibrium under [Pa], > 0: the stress of
        the model (:func:`poromech.soil_model` with ``stress=initial``).
    stages : sequence of (stress, duration)
        Each stage's effective stress [Pa], > 0, compression positive (a lower one
        unloads), and how long it is held [s], > 0.
    drainage : {"both", "top"}
        Drained at both faces (porous stones above and below) or at the top only.

    Returns
    -------
    Protocol
        Of one :class:`~poromech.Step` per stage, its load ``initial - stress``.

    Raises
    ------
    ValueError
        For no stages, a stress <= 0 or a duration <= 0, naming the stage.
    """
    s0 = _validate.positive("initial", units.to_si("initial", initial, "Pa"))
    stages = list(stages)
    if not stages:
        raise ValueError("an oedometer test needs at least one stage (stress, duration)")
    if drainage not in DRAINAGE_NAMES:
        raise ValueError(
            f"unknown drainage {drainage!r}; valid values are: {', '.join(DRAINAGE_NAMES)}"
        )
    segments = []
    for i, stage in enumerate(stages):
        try:
            stress, duration = stage
        except (TypeError, ValueError):
            raise ValueError(
                f"stage {i} must be a (stress, duration) pair, got {stage!r}"
            ) from None
        stress = _validate.positive(f"stage {i}'s stress", units.to_si("stress", stress, "Pa"))
        duration = _validate.positive(
            f"stage {i}'s duration", units.to_si("duration", duration, "s")
        )
        segments.append(Step(load=s0 - stress, duration=duration))
    return Protocol(*segments, drainage=DRAINAGE_NAMES[drainage])


def stage_times(protocol: Protocol, points: int = 40, first: float = 1e-4) -> np.ndarray:
    """Output times for each stage: its start, then ``points`` times from ``first`` of its
    duration to its end, evenly in log time."""
    if not (isinstance(points, int) and points >= 2):
        raise ValueError(f"points must be an integer >= 2, got {points!r}")
    if not 0 < first < 1:
        raise ValueError(f"first must lie in (0, 1) (a fraction of a stage), got {first!r}")
    out = []
    for start, segment in zip(protocol.starts, protocol.segments, strict=True):
        d = segment.duration
        out.append(start + np.concatenate([[0.0], np.geomspace(first * d, d, points)]))
    t = np.unique(np.concatenate(out))
    return t

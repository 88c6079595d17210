"""Laboratory protocols: sequences of segments under load or displacement control.

A confined-compression test is rarely one step. A :class:`Protocol` is a
sequence of segments, each starting where the previous one ended:

- :class:`Step` -- the load jumps to a value (load control only: a saturated
  sample cannot be displaced instantly);
- :class:`RampTo` -- the load or the displacement goes linearly to a value
  over a duration;
- :class:`Hold` -- whatever the previous segment imposed is held;
- :class:`Oscillate` -- the load or the displacement oscillates about its
  value at the segment's start, for a number of cycles.

Examples: creep then recovery, ``Protocol(Step(load=-5e3), Hold(600), Step(load=0),
Hold(600))``; stress relaxation then unloading, ``Protocol(RampTo(displacement=1e-4,
over=100), Hold(2000), RampTo(load=0, over=100))``; a staircase of strain steps,
``Protocol(*[RampTo(displacement=d, over=30) ... Hold(600)])``.

A protocol is a problem for :func:`poromech.solve` (consolidation, drained
through both faces or the piston only). The driver restarts its integrator at
every break between segments, never stepping over one, and asks each
segment for its loading with the state reached: :meth:`Protocol.segment`.
Switching control hands over at the state: a load segment after a displacement
segment starts from the reaction load, a displacement segment after a load
segment from the edge position.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import accumulate
from typing import ClassVar, Literal

from poromech import _validate, units
from poromech.problems.histories import Linear, Sine
from poromech.problems.slab import DRAINAGES, Consolidation

__all__ = ["Hold", "Oscillate", "Protocol", "RampTo", "Segment", "Step"]

Control = Literal["load", "displacement"]


def _target(cls: str, load, displacement) -> tuple[Control, float]:
    if (load is None) == (displacement is None):
        raise ValueError(
            f"{cls} takes exactly one of load and displacement, got load={load!r}, "
            f"displacement={displacement!r}"
        )
    name = "load" if load is not None else "displacement"
    value = units.to_si(name, load if load is not None else displacement)
    return name, float(_validate.finite(name, value))


@dataclass(frozen=True, init=False)
class Step:
    """The load jumps to ``load`` [Pa] at the segment's start, and is held for ``duration``
    [s] (0 by default: follow it with a :class:`Hold`)."""

    control: Control
    value: float
    duration: float = 0.0

    def __init__(self, *, load=None, displacement=None, duration=0.0):
        if displacement is not None:
            raise ValueError(
                "a displacement cannot step: a saturated sample of incompressible "
                "constituents cannot be displaced instantly; use "
                "RampTo(displacement=..., over=...)"
            )
        control, value = _target("Step", load, None)
        object.__setattr__(self, "control", control)
        object.__setattr__(self, "value", value)
        duration = units.to_si("duration", duration)
        object.__setattr__(self, "duration", float(_validate.finite("duration", duration)))
        if not self.duration >= 0:
            raise ValueError(f"duration must be >= 0, got {duration!r} (valid range: [0, inf))")

    def history(self, t0: float, start: float):
        return self.value

    def end(self, start: float) -> float:
        return self.value

    def _repr_html_(self) -> str:
        """The segment as an HTML table, for Jupyter."""
        from poromech import display

        return display.segment_html(self)


@dataclass(frozen=True, init=False)
class RampTo:
    """The load [Pa] or the displacement [m] goes linearly from its value at the segment's
    start to ``load`` or ``displacement`` over ``over`` [s]."""

    control: Control
    value: float
    duration: float

    def __init__(self, *, load=None, displacement=None, over):
        control, value = _target("RampTo", load, displacement)
        object.__setattr__(self, "control", control)
        object.__setattr__(self, "value", value)
        object.__setattr__(
            self, "duration", _validate.positive("over", units.to_si("duration", over))
        )

    def history(self, t0: float, start: float) -> Linear:
        return Linear(t0, start, (self.value - start) / self.duration)

    def end(self, start: float) -> float:
        return self.value

    def _repr_html_(self) -> str:
        """The segment as an HTML table, for Jupyter."""
        from poromech import display

        return display.segment_html(self)


@dataclass(frozen=True, init=False)
class Hold:
    """Whatever the previous segment imposed (the load at rest before any) is held for
    ``duration`` [s]."""

    control: None
    duration: float

    def __init__(self, duration):
        object.__setattr__(self, "control", None)
        object.__setattr__(
            self, "duration", _validate.positive("duration", units.to_si("duration", duration))
        )

    def history(self, t0: float, start: float):
        return start

    def end(self, start: float) -> float:
        return start

    def _repr_html_(self) -> str:
        """The segment as an HTML table, for Jupyter."""
        from poromech import display

        return display.segment_html(self)


@dataclass(frozen=True, init=False)
class Oscillate:
    """``value(t) = start + amplitude sin(frequency (t - t0))`` for ``cycles`` cycles, about
    the value at the segment's start; the amplitude a load [Pa] or a displacement [m], the
    angular frequency in rad/s."""

    control: Control
    amplitude: float
    frequency: float
    cycles: float
    duration: float

    def __init__(self, *, load=None, displacement=None, frequency, cycles):
        control, amplitude = _target("Oscillate", load, displacement)
        object.__setattr__(self, "control", control)
        object.__setattr__(self, "amplitude", amplitude)
        omega = _validate.positive("frequency", units.angular_frequency(frequency))  # (Hz: 2 pi f)
        object.__setattr__(self, "frequency", omega)
        object.__setattr__(self, "cycles", _validate.positive("cycles", cycles))
        object.__setattr__(self, "duration", 2.0 * math.pi * self.cycles / omega)

    def history(self, t0: float, start: float) -> Sine:
        return Sine(start, self.amplitude, self.frequency, t0)

    def end(self, start: float) -> float:
        return start + self.amplitude * math.sin(2.0 * math.pi * self.cycles)

    def _repr_html_(self) -> str:
        """The segment as an HTML table, for Jupyter."""
        from poromech import display

        return display.segment_html(self)


Segment = Step | RampTo | Hold | Oscillate


@dataclass(frozen=True, init=False)
class Protocol:
    """A sequence of segments under load or displacement control, in a confining chamber.

    Parameters
    ----------
    *segments : Step, RampTo, Hold or Oscillate
        In order; each starts from the state the previous one reached. After
        the last one its control and value are held.
    drainage : {"both", "piston"}
        As for :class:`~poromech.Consolidation`.
    """

    segments: tuple[Segment, ...]
    drainage: str
    name: ClassVar[str] = "protocol"

    def __init__(self, *segments: Segment, drainage: str = "both"):
        if not segments:
            raise ValueError("a Protocol needs at least one segment")
        for i, s in enumerate(segments):
            if not isinstance(s, Step | RampTo | Hold | Oscillate):
                raise ValueError(
                    f"segment {i} is {s!r}; a protocol's segments are Step, RampTo, Hold "
                    "or Oscillate"
                )
        if drainage not in DRAINAGES:
            raise ValueError(
                f"unknown drainage {drainage!r}; valid values are: {', '.join(DRAINAGES)}"
            )
        object.__setattr__(self, "segments", tuple(segments))
        object.__setattr__(self, "drainage", drainage)

    @property
    def starts(self) -> tuple[float, ...]:
        """The start time of each segment [s]."""
        return (0.0, *accumulate(s.duration for s in self.segments[:-1]))

    @property
    def duration(self) -> float:
        """The total duration of the segments [s]."""
        return float(sum(s.duration for s in self.segments))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """The breaks between segments [s]: the driver restarts there."""
        return tuple(sorted(set(accumulate(s.duration for s in self.segments))))

    @property
    def controls(self) -> tuple[Control, ...]:
        """The control of each segment (a hold keeps its predecessor's; load at first)."""
        out, current = [], "load"
        for s in self.segments:
            current = s.control or current
            out.append(current)
        return tuple(out)

    @property
    def control(self) -> Control:
        """The first segment's control (what :func:`poromech.solve` checks at t = 0)."""
        return self.controls[0]

    @property
    def imposed(self) -> Literal["pressure_drop", "flux"]:
        return "pressure_drop" if self.drainage == "both" else "flux"

    @property
    def is_constant(self) -> bool:
        return False

    def index(self, t0: float, t1: float) -> int:
        """The segment of positive duration that [t0, t1] lies in (the last one past the end)."""
        mid = 0.5 * (t0 + t1)
        ends = list(accumulate(s.duration for s in self.segments))
        return next((i for i, end in enumerate(ends) if mid < end), len(ends) - 1)

    def _repr_html_(self) -> str:
        """The protocol as an HTML table of its segments, for Jupyter."""
        from poromech import display

        return display.protocol_html(self)

    def plan(self) -> Plan:
        """A fresh plan: the segments' loadings, resolved in order as the run reaches them."""
        return Plan(self)


class Plan:
    """The loading of each span of a run through a protocol, from the state reached.

    A segment starts from the previous one's end value when both have the same
    control, and from the state (the reaction load, or the edge position) where
    the control switches; zero-length steps are passed through on the way.
    """

    def __init__(self, protocol: Protocol):
        self.protocol = protocol
        self.i = -1
        self.history = None
        self.end = 0.0

    def problem(self, t0: float, t1: float, load: float, delta: float) -> Consolidation:
        """The consolidation problem on [t0, t1] (inside one segment, or past the end), from
        the applied or reaction ``load`` [Pa] and the edge position ``delta`` [m] at t0."""
        p = self.protocol
        target = p.index(t0, t1)
        while self.i < target:
            self.i += 1
            control = p.controls[self.i]
            switched = self.i == 0 or control != p.controls[self.i - 1]
            start = (load if control == "load" else delta) if switched else self.end
            seg, begin = p.segments[self.i], p.starts[self.i]
            self.history = seg.history(begin, start)
            self.end = seg.end(start)
        history = self.end if t0 >= p.duration else self.history
        control = p.controls[self.i]
        return Consolidation(**{control: history}, drainage=p.drainage)


# --- protocols as text (the command line) -------------------------------------------------------

#: How the segments of a protocol are written, for messages and --help.
GRAMMAR = (
    "segments separated by commas: 'step [load] VALUE', 'ramp [load|displacement] [to] VALUE "
    "over DURATION', 'hold DURATION', 'sine [load|displacement] AMPLITUDE at FREQUENCY for N "
    "cycles'; values with units, e.g. 'ramp 0.1 mm over 100 s, hold 2000 s, ramp load 0 Pa "
    "over 100 s'"
)
#: The longest protocol text read (a bound on the work of parsing untrusted input).
MAX_TEXT = 10_000


def parse(text: str, control: Control, drainage: str = "both") -> Protocol:
    """A protocol from text such as ``"ramp 0.1 mm over 100 s, hold 2000 s"``.

    ``control`` ("load" or "displacement") is the control of segments that do
    not name one; a segment that names one switches to it for the segments that
    follow. Values take units (:func:`poromech.units.to_si`); plain numbers are SI.

    Raises
    ------
    ValueError
        Naming the segment that cannot be read, and :data:`GRAMMAR`.
    """
    if not isinstance(text, str) or len(text) > MAX_TEXT:
        raise ValueError(f"a protocol is a text of at most {MAX_TEXT} characters; {GRAMMAR}")
    segments = []
    for i, part in enumerate(p.strip() for p in text.split(",")):
        try:
            segment, control = _segment(part, control)
        except ValueError as exc:
            raise ValueError(f"segment {i + 1} {part!r}: {exc}; {GRAMMAR}") from None
        segments.append(segment)
    return Protocol(*segments, drainage=drainage)


def _segment(part: str, control: Control) -> tuple[Segment, Control]:
    words = part.split()
    if not words:
        raise ValueError("empty segment")
    kind, rest = words[0].lower(), words[1:]
    if kind == "hold":
        return Hold(" ".join(rest)), control
    if rest and rest[0].lower() in ("load", "displacement"):
        control, rest = rest[0].lower(), rest[1:]
    if kind == "step":
        return Step(**{control: " ".join(rest)}), control
    if kind == "ramp":
        if rest and rest[0].lower() == "to":
            rest = rest[1:]
        value, duration = _split(rest, "over")
        return RampTo(**{control: value}, over=duration), control
    if kind == "sine":
        amplitude, tail = _split(rest, "at")
        frequency, cycles = _split(tail.split(), "for")
        count = cycles.split()
        if len(count) != 2 or count[1].lower() not in ("cycle", "cycles"):
            raise ValueError("expected 'for N cycles'")
        return Oscillate(
            **{control: amplitude}, frequency=frequency, cycles=float(count[0])
        ), control
    raise ValueError(f"unknown segment {kind!r} (step, ramp, hold or sine)")


def _split(words: list[str], keyword: str) -> tuple[str, str]:
    lowered = [w.lower() for w in words]
    if keyword not in lowered:
        raise ValueError(f"expected '... {keyword} ...'")
    i = lowered.index(keyword)
    return " ".join(words[:i]), " ".join(words[i + 1 :])

"""The fit reports' numbers: an interval's ends are written with the digits that show
whether the value lies inside (finding 4 of the lab-data issue)."""

import math

import pytest

from poromech.fitting.report import format_interval, format_value


@pytest.mark.parametrize(
    "lo, value, hi, written",
    [
        (1.995e4, 2.0001e4, 2.0004e4, "[1.995e+04, 20004]"),  # was "[1.995e+04, 2e+04]"
        (0.99999, 1.00001, 1.00003, "[0.99999, 1.00003]"),
        (1.0, 1.0016, 1.003, "[1, 1.003]"),
        (0.5, 1.0, 2.0, "[0.5, 2]"),
        (-math.inf, 1.0, math.inf, "[-inf, inf]"),
    ],
)
def test_an_interval_s_ends_lie_as_written_on_their_side_of_the_value(lo, value, hi, written):
    text = format_interval(lo, value, hi)
    assert text == written
    shown = float(format_value(value))
    ends = [float(x) for x in text.strip("[]").split(", ")]
    assert ends[0] < shown < ends[1]


def test_an_end_at_the_value_is_written_as_the_value():
    assert format_interval(1.0, 1.0, 2.0) == "[1, 2]"

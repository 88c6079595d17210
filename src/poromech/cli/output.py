"""What the commands print: the parser's one-line errors, help layout, descriptions in words."""

from __future__ import annotations

import argparse
import sys
import textwrap

from poromech.models import Model
from poromech.problems import Consolidation, Problem, Ramp, RampHold, Table
from poromech.problems.protocols import Protocol

PROG = "poromech"


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr, with exit status 2."""

    def error(self, message: str):
        error_line(self.prog, message)
        self.exit(2)


class Formatter(argparse.RawDescriptionHelpFormatter):
    """Keep the descriptions' line breaks; show the defaults that are values."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (
            "%(default)" not in text
            and not any(action.default is v for v in (None, False, argparse.SUPPRESS))
            and (action.option_strings or action.nargs in ("?", "*"))
        ):
            text += " (default: %(default)s)"
        return text


def wrap(text: str) -> str:
    """A paragraph filled to 78 columns."""
    return textwrap.fill(" ".join(text.split()), width=78)


SIGNS_NOTE = (
    "Signs follow the paper: a compressive effective stress is negative, and a positive "
    "pressure drop or flux drives fluid from the free edge x = delta toward the permeable "
    "wall at x = L, compressing the sample against it."
)

UNITS_NOTE = wrap(
    "Units: plain numbers are SI units (Pa, m, m^2, Pa s, m/s, s); a value may also carry its "
    "units, as in --load '-5 kPa', --k0 '1e-12 m^2', --mu '1 mPa s', --L '5 mm', "
    "--t-end '2 min'. With the default material "
    "(M = L = k0 = mu = 1) every number is the paper's dimensionless group: lengths over L, "
    "stresses and pressures over M, fluxes over k0 M/(mu L). " + SIGNS_NOTE
)


def error_line(prog: str, message: str) -> None:
    """Print ``prog: error: message`` on one line of stderr, in argparse's style."""
    message = " ".join(str(message).split())
    print(f"{prog}: error: {message} (see '{prog} --help')", file=sys.stderr)


def num(value: float) -> str:
    """A number with 6 significant digits."""
    return f"{float(value):.6g}"


def describe_model(m: Model) -> str:
    """A short description of a model's parts."""
    kin = "large-deformation kinematics" if m.exact else "linearised kinematics"
    elasticity, permeability = (_law_label(law) for law in (m.elasticity, m.permeability))
    return f"{elasticity} elasticity, {permeability} permeability, {kin}"


def _law_label(law) -> str:
    """A law's label, with its shape parameters: ``Holmes-Mow (beta = 0.5)``."""
    from poromech.laws import law_parameters

    label = getattr(law, "label", type(law).__name__)
    parameters = ", ".join(f"{k} = {v:g}" for k, v in law_parameters(law).items())
    return f"{label} ({parameters})" if parameters else label


def _drained(problem) -> str:
    if problem.drainage == "both":
        return "ambient pressure at both edges"
    return "drained through the piston only, over an impermeable wall"


def describe_problem(problem: Problem) -> str:
    """The kind of problem, in words."""
    if isinstance(problem, Protocol):
        return f"a protocol of {len(problem.segments)} segments ({_drained(problem)})"
    if isinstance(problem, Consolidation):
        how = (
            "an applied effective stress"
            if problem.control == "load"
            else ("an imposed displacement")
        )
        return f"consolidation under {how} ({_drained(problem)})"
    what = "pressure drop" if problem.imposed == "pressure_drop" else "flux"
    return f"fluid-driven deformation, imposed {what}"


def _load_text(symbol: str, value, unit: str) -> str:
    """A constant load as ``symbol = value unit``; a history in words."""
    if isinstance(value, Ramp):
        return (
            f"{symbol} ramped from {num(value.start)} to {num(value.end)} {unit} over "
            f"{num(value.duration)} s"
        )
    if isinstance(value, RampHold):
        return f"{symbol} ramped to {num(value.peak)} {unit} over {num(value.ramp_time)} s, held"
    if isinstance(value, Table):
        return (
            f"{symbol} following a table of {len(value.times)} points to "
            f"{num(value.values[-1])} {unit} at t = {num(value.times[-1])} s"
        )
    if callable(value):
        return f"{symbol} a function of time"
    return f"{symbol} = {num(value)} {unit}"


def describe_loading(problem: Problem) -> str:
    """The loads of a problem, in words with units."""
    if isinstance(problem, Protocol):
        return f"{describe_problem(problem)}, {num(problem.duration)} s long"
    if isinstance(problem, Consolidation):
        if problem.control == "displacement":
            moved = _load_text("delta", problem.displacement, "m")
            return f"consolidation under an imposed displacement {moved} ({_drained(problem)})"
        load = _load_text("sigma'*", problem.load, "Pa")
        if problem.drainage == "piston":
            return f"consolidation under an applied effective stress {load} ({_drained(problem)})"
        return f"consolidation under an applied effective stress {load}"
    load = _load_text("sigma'*", problem.load, "Pa")
    if problem.imposed == "flux":
        drive = f"an imposed flux {_load_text('q*', problem.flux, 'm/s')}"
    else:
        drive = f"an imposed pressure drop {_load_text('Delta p*', problem.pressure_drop, 'Pa')}"
    extra = f" and an applied effective stress {load}" if problem.load != 0 else ""
    return f"fluid-driven deformation under {drive}{extra}"

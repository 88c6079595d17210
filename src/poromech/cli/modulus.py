"""``poromech modulus``: the dynamic modulus of a confined sample driven at frequencies."""

from __future__ import annotations

import argparse
import json

import numpy as np

from poromech.analysis.cyclic import dynamic_modulus
from poromech.problems import DRAINAGES

from .options import add_material_options, add_model_options, model_from_args, quantity
from .output import UNITS_NOTE, num

_DESCRIPTION = """\
Print the dynamic modulus E*(omega) = -d sigma'/d(delta/L) of a sample in
confined compression whose piston is driven sinusoidally about a prestrain:
the storage modulus E' = Re E*, the loss modulus E'' = Im E*, |E*| and the
phase angle, at each frequency (the problem linearised about the prestrained
state: poromech.dynamic_modulus). Frequencies are angular, in rad/s, or in Hz
(cycles per second, taken as 2 pi f).

examples:
  poromech modulus --model nonlinear-kKC --M "0.5 MPa" --k0 "1e-15 m^2" --mu "1 mPa s" \\
      --L "1 mm" --frequency "0.01 Hz" "0.1 Hz" "1 Hz" --prestrain "0.05 mm"
  poromech modulus --model linear --frequency 1 10 100 --json
"""

#: What ``poromech --help`` says of the command.
HELP = "print the dynamic modulus E*(omega) of a confined sample (storage, loss, phase)"
DESCRIPTION = _DESCRIPTION
EPILOG = UNITS_NOTE


def _frequency(text: str):
    """A frequency as given: a number (rad/s) or a quantity in rad/s or Hz, kept as text
    for :func:`poromech.units.angular_frequency` to read."""
    text = text.strip()
    try:
        return float(text)
    except ValueError:
        return text


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    add_model_options(p)
    add_material_options(p)
    group = p.add_argument_group("the test")
    group.add_argument(
        "--frequency",
        nargs="+",
        type=_frequency,
        required=True,
        metavar="OMEGA",
        help="angular frequencies [rad/s], or with units: '2 rad/s', '0.1 Hz' (2 pi f)",
    )
    group.add_argument(
        "--prestrain",
        type=quantity("m"),
        default=0.0,
        metavar="DELTA0",
        help="the static piston displacement the oscillation is about [m], positive "
        "compresses (default 0)",
    )
    group.add_argument(
        "--drainage",
        choices=DRAINAGES,
        default="both",
        help="fluid leaves through the piston and the wall (default) or the piston only",
    )
    group.add_argument("--json", action="store_true", help="print JSON instead of a table")


def run(args: argparse.Namespace) -> int:
    m = model_from_args(args)
    result = dynamic_modulus(m, args.frequency, prestrain=args.prestrain, drainage=args.drainage)
    e = np.asarray(result.modulus, dtype=complex)
    rows = [
        {
            "omega_rad_s": float(w),
            "storage_Pa": float(z.real),
            "loss_Pa": float(z.imag),
            "magnitude_Pa": float(abs(z)),
            "phase_deg": float(np.degrees(np.angle(z))),
        }
        for w, z in zip(result.frequency, e, strict=True)
    ]
    if args.json:
        print(json.dumps({"model": m.name, "prestrain_m": float(args.prestrain),
                          "drainage": args.drainage, "rows": rows}, indent=1))  # fmt: skip
        return 0
    print(
        f"Dynamic modulus of the {m.name} model, prestrain {num(float(args.prestrain))} m, "
        f"drained through {'the piston and the wall' if args.drainage == 'both' else 'the piston'}:"
    )
    print(
        f"{'omega [rad/s]':>14} {'E′ [Pa]':>12} {'E″ [Pa]':>12} {'|E*| [Pa]':>12} {'phase [°]':>10}"
    )
    for r in rows:
        print(
            f"{r['omega_rad_s']:>14.6g} {r['storage_Pa']:>12.6g} {r['loss_Pa']:>12.6g} "
            f"{r['magnitude_Pa']:>12.6g} {r['phase_deg']:>10.4g}"
        )
    return 0

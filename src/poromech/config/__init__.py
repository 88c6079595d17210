"""Run files: a study described in TOML, checked whole, run, and recorded.

One format for ``poromech run``, ``poromech sweep`` and ``poromech fit``. A run file names the
material (values with units as strings, ``"10 kPa"``), the model (one of the
paper's five by name, or its parts), the problem and its loading history, the
run settings, the output files and, optionally, a parameter sweep around that
case. :func:`template` returns a commented example of every section (the text
that ``poromech init`` writes). :func:`load` reads and checks a file once and
returns a :class:`Study`; every mistake in it is reported at once, by its
dotted key, in one :class:`RunFileError`. :func:`execute` runs the study's
case and writes the solution (NetCDF) and a copy of the resolved inputs,
every default filled in and every unit explicit, beside it, so that each
result says how it was made; ``study.sweep.run()`` runs its sweep
(:class:`Sweep`, :func:`poromech.sweep.sweep`).

The file's sections and keys::

    title = "..."                       optional
    [material]  phi0, M, Lambda | poisson, k0, mu, L
    [model]     name | elasticity, permeability, kinematics (and a name label),
                the laws' shape parameters beta, kappa, m_k
    [problem]   type = "consolidation" | "fluid-driven", load,
                pressure_drop | flux; a [soil]'s "surcharge" | "filling" | "oedometer"
                (:mod:`poromech.config.soils`); a radial body's "sphere" | "unconfined" |
                "swelling" | "cavity" (:mod:`poromech.config.radial`)
    [run]       t_end, times, method = "finite-volume" (cells, rtol, atol) |
                "engine" (tol | rtol, atol, nodes)
    [output]    netcdf, inputs
    [sweep]     task, options, axes, fixed, executor, scheduler, workers, store
    [fit]       data, free, bounds, profile, compare, criterion, search, seed,
                method, cells, rtol, observed, report

[model] and [problem] are required unless the file has a [sweep]; the
material, model and constant loads of the file are the defaults of the
sweep's points (see :mod:`poromech.config.sweeps`).
A load is a constant (a number in SI units or a string with units), a ramp
``{type = "ramp", start, end, duration}`` or a piecewise-linear table
``{type = "table", points = [[t0, v0], [t1, v1], ...]}`` starting at t = 0
(:class:`~poromech.problems.Ramp`, :class:`~poromech.problems.Table`);
both are held at their last value afterwards.
"""

from .fit_run import FitRun, execute_fit, fit_outputs
from .fits import DataFile, Fit, read_experiment
from .schema import Issue, RunFileError
from .sections import OutputTimes
from .study import (
    Study,
    dumps,
    execute,
    from_dict,
    load,
    loads,
    partial_path,
    to_dict,
)
from .sweeps import Sweep
from .template import template

__all__ = [
    "DataFile",
    "Fit",
    "FitRun",
    "Issue",
    "OutputTimes",
    "RunFileError",
    "Study",
    "Sweep",
    "dumps",
    "execute",
    "execute_fit",
    "fit_outputs",
    "from_dict",
    "load",
    "loads",
    "partial_path",
    "read_experiment",
    "template",
    "to_dict",
]

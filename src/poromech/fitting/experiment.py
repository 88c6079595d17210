"""Measured data: one test of a sample, its loading and what was measured.

An :class:`Experiment` pairs a problem (the loading of the test: a creep test
``Consolidation(load=...)``, a relaxation test ``Consolidation(displacement=RampHold(...))``,
a :class:`~poromech.Protocol`, a throughflow ``FluidDriven(...)``) with the measured
response: the deflection ``delta`` [m], the reaction ``load`` [Pa], the ``flux`` [m/s] or
the ``pressure_drop`` [Pa],

* at times ``t`` [s] (a transient test, simulated by :func:`poromech.solve`), or
* at rest, without ``t`` (a steady test, given by :func:`poromech.steady_state`): the
  problem's loads are arrays with one value per point, e.g. a permeation test
  ``FluidDriven(pressure_drop=[...])`` measuring the flux, or an equilibrium stress-strain
  test ``Consolidation(displacement=[...])`` measuring the load.

Values are SI numbers, pint quantities, or come from a CSV file whose headers carry units
(``t [s]``, ``delta [mm]``; :meth:`Experiment.from_csv`) or an xarray Dataset whose
variables carry a ``units`` attribute (:meth:`Experiment.from_xarray`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from poromech import units
from poromech.fitting.tables import NO_UNIT, in_si
from poromech.problems import Consolidation, FluidDriven
from poromech.problems.cavity import UnconfinedCompression
from poromech.problems.protocols import Protocol
from poromech.problems.surcharge import Surcharge

__all__ = ["OBSERVABLES", "SI_UNITS", "Experiment", "default_observed", "inputs"]

#: What a test can measure: the response series of a Solution and the scalars of a SteadyState.
OBSERVABLES = ("delta", "load", "flux", "pressure_drop")
#: The SI unit of each measured quantity and load (pint expressions).
SI_UNITS = {name: units.SI_UNITS[name] for name in ("t", "load", "flux", "pressure_drop")}
SI_UNITS.update(delta=units.FIELDS["delta"][0], displacement=units.SI_UNITS["displacement"])
#: The names a column of a data file may have.
COLUMNS = ("t", *OBSERVABLES, "displacement", "sigma")


def inputs(problem) -> dict[str, object]:
    """The loads a problem imposes, by name (a protocol's are its segments: none here).

    Consolidation: its control (``load`` or ``displacement``); FluidDriven: the imposed
    ``pressure_drop`` or ``flux``, and ``load``.
    """
    if isinstance(problem, Consolidation):
        return {problem.control: getattr(problem, problem.control)}
    if isinstance(problem, FluidDriven):
        return {problem.imposed: getattr(problem, problem.imposed), "load": problem.load}
    if isinstance(problem, UnconfinedCompression):
        return {problem.controlled: problem.imposed}
    return {}


def imposed(problem) -> tuple[str, ...]:
    """The observables a problem imposes (which a test of it therefore cannot measure)."""
    names = set(inputs(problem)) & set(OBSERVABLES)
    if isinstance(problem, Consolidation) and problem.control == "displacement":
        names.add("delta")
    if isinstance(problem, UnconfinedCompression) and problem.controlled == "displacement":
        names.add("delta")
    if isinstance(problem, Consolidation | Protocol):
        names.add(problem.imposed)  # the wall's pressure drop (0) or its flux (0)
    return tuple(n for n in OBSERVABLES if n in names)


def default_observed(problem) -> str:
    """What a test of ``problem`` measures by default: the deflection under load control, the
    reaction load under displacement control, the response to an imposed flow."""
    if isinstance(problem, FluidDriven):
        return "flux" if problem.imposed == "pressure_drop" else "pressure_drop"
    if isinstance(problem, Consolidation) and problem.control == "displacement":
        return "load"
    if isinstance(problem, UnconfinedCompression) and problem.controlled == "displacement":
        return "load"
    return "delta"


def _array(name: str, value, unit: str | None = None) -> np.ndarray:
    """``value`` in SI (``unit``, default that of ``name``) as a 1-D float array, every
    entry finite; ValueError naming ``name``."""
    value = units.to_si(name, value, unit or SI_UNITS[name])
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers, got {value!r}") from None
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D (one value per point), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{name} must be finite: {name}[{i}] = {float(arr[i])!r} ({bad.size} NaN or inf "
            f"value{'s' if bad.size > 1 else ''} of {arr.size})"
        )
    return arr


@dataclass(frozen=True, init=False, eq=False)
class Experiment:
    """One test of a sample: its loading and the response measured.

    Parameters
    ----------
    problem : Consolidation, FluidDriven, Protocol or UnconfinedCompression
        The loading of the test. A steady test (no ``t``) needs constant loads, the
        varying one an array with a value per point. A disc's test
        (:class:`~poromech.UnconfinedCompression`) is transient: it measures the platens'
        displacement ``delta`` [m] under a load (creep), or their force over the disc's
        reference section ``load`` [Pa] under a displacement (stress relaxation; a force
        in N is read from a CSV file with ``area`` = pi b^2).
    t : array_like, optional
        Times of the measurements [s] (a pint quantity is converted), >= 0 and strictly
        increasing. Without ``t`` the test is steady.
    delta, load, flux, pressure_drop : array_like
        Exactly one: the measured deflection [m], reaction or applied load [Pa], flux
        [m/s] or pressure drop [Pa], one value per point; one the problem does not impose.
    sigma : float or array_like, optional
        The noise level (standard deviation) of the measurements, in their units: one
        value, or one per point, > 0. When None it is estimated from the fit's residuals.
    name : str, optional
        A label for reports; default ``"<problem> <observed>"``.

    Attributes
    ----------
    problem, t, name
        As given (``t`` in s, or None for a steady test).
    observed : str
        What was measured: one of :data:`OBSERVABLES`.
    data : ndarray
        The measurements, SI.
    sigma : ndarray or None
        The noise level of each point, SI, or None (to be estimated).

    Raises
    ------
    ValueError
        Naming the argument: none or several of the observables, NaN or inf values,
        times negative or not increasing, lengths that differ, units of the wrong
        dimension (:class:`poromech.units.UnitsError`), a sigma that is not positive,
        an observable the problem imposes, or loads that do not fit a steady test.
    """

    problem: Consolidation | FluidDriven | Protocol | UnconfinedCompression
    t: np.ndarray | None
    observed: str
    data: np.ndarray
    sigma: np.ndarray | None
    name: str

    def __init__(
        self,
        problem,
        t=None,
        *,
        delta=None,
        load=None,
        flux=None,
        pressure_drop=None,
        sigma=None,
        name: str | None = None,
    ):
        if not isinstance(problem, Consolidation | FluidDriven | Protocol | UnconfinedCompression):
            raise ValueError(
                "problem must be a Consolidation, FluidDriven, Protocol or "
                f"UnconfinedCompression, got {problem!r}"
            )
        given = {
            k: v
            for k, v in zip(OBSERVABLES, (delta, load, flux, pressure_drop), strict=True)
            if v is not None
        }
        if len(given) != 1:
            raise ValueError(
                f"give exactly one measured quantity of {', '.join(OBSERVABLES)}, got "
                f"{', '.join(given) or 'none'}"
            )
        ((observed, values),) = given.items()
        if observed in imposed(problem):
            free = [n for n in OBSERVABLES if n not in imposed(problem)]
            raise ValueError(
                f"{observed} is imposed by the problem {problem!r}, not measured; a test of "
                f"it measures {' or '.join(free)}"
            )
        data = _array(observed, values)
        if t is not None:
            t = _times(t, data.size, observed)
        else:
            _check_steady(problem, data.size, observed)
        if sigma is not None:
            sigma = _sigma(sigma, observed, data.size)
        for attr, value in (
            ("problem", problem),
            ("t", t),
            ("observed", observed),
            ("data", data),
            ("sigma", sigma),
            ("name", f"{problem.name} {observed}" if name is None else str(name)),
        ):
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, attr, value)

    def __repr__(self) -> str:
        kind = "steady" if self.steady else f"t = {self.t[0]:g} ... {self.t[-1]:g} s"
        return f"Experiment({self.name!r}: {self.size} points of {self.observed}, {kind})"

    @property
    def steady(self) -> bool:
        """True for a test at rest (no times), simulated by :func:`poromech.steady_state`."""
        return self.t is None

    @property
    def size(self) -> int:
        """The number of points."""
        return int(self.data.size)

    @property
    def abscissa(self) -> tuple[str, np.ndarray]:
        """What the data are plotted against: ``("t", t)``, or a steady test's varying load."""
        if not self.steady:
            return "t", self.t
        for name, value in inputs(self.problem).items():
            if np.size(value) > 1:
                return name, np.broadcast_to(np.asarray(value, dtype=float), self.data.shape)
        name, value = next(iter(inputs(self.problem).items()))
        return name, np.broadcast_to(np.asarray(value, dtype=float), self.data.shape)

    def with_sigma(self, sigma) -> Experiment:
        """A copy with another noise level (None: to be estimated)."""
        return Experiment(
            self.problem, self.t, **{self.observed: self.data}, sigma=sigma, name=self.name
        )

    # --- from files and datasets --------------------------------------------------------
    @classmethod
    def from_csv(
        cls,
        path,
        problem,
        *,
        observed: str | None = None,
        sigma=None,
        name: str | None = None,
        delimiter: str | None = None,
        area=None,
    ) -> Experiment:
        """A test from a CSV file with a header line whose names carry units.

        The headers are read as labs write them (:mod:`poromech.fitting.tables`): ``t [s]``,
        ``time (min)``, ``t_s``, ``delta [mm]``, ``stress (kPa)``, ``force [N]``, with a
        comma, semicolon or tab between columns, a byte-order mark or not. The columns read
        are the time ``t``, the observables ``delta``, ``load``, ``flux``,
        ``pressure_drop``, an imposed ``displacement`` and ``sigma`` (the noise of each
        point, in the units of its column), each with its unit (none: SI); other columns are
        skipped. A force or a volume flow rate needs the sample's ``area``. A file with a
        ``t`` column is a transient test; one without is steady, and the column named after
        one of the problem's loads (``pressure_drop`` of ``FluidDriven(pressure_drop=0)``)
        replaces that load with one value per row. Where the problem imposes no
        displacement and the file has no ``delta``, a ``displacement`` column is the
        measured deflection (a creep test's displacement).

        Parameters
        ----------
        path : str or path-like
        problem : Consolidation, FluidDriven or Protocol
        observed : str, optional
            The measured column, where the file has several observables.
        sigma : float or array_like, optional
            As for :class:`Experiment`; the file's ``sigma`` column otherwise.
        name : str, optional
            Default: the file's stem.
        delimiter : str, optional
            Default: found from the header line.
        area : float, optional
            The sample's cross-section [m^2], to read forces and flow rates.

        Raises
        ------
        ValueError
            Naming the file and the column, for a file that cannot be read as text, a
            cell that is not a number, a unit of the wrong dimension, a force without an
            area, or what :class:`Experiment` refuses; the columns found are listed where
            the one measured is missing.
        """
        from poromech.fitting.tables import read_table

        path = Path(path)
        table = read_table(path, delimiter=delimiter, area=area)
        columns = dict(table.columns)
        if "delta" not in columns and "displacement" in columns:
            if "displacement" not in inputs(problem):  # a creep test's measured displacement
                columns["delta"] = columns.pop("displacement")
        return _from_columns(
            columns,
            problem,
            observed,
            sigma,
            path.stem if name is None else name,
            str(path),
            found=table.describe(),
        )

    @classmethod
    def from_xarray(
        cls,
        dataset,
        problem,
        *,
        observed: str | None = None,
        sigma=None,
        name: str | None = None,
    ) -> Experiment:
        """A test from an xarray Dataset, its variables' units in their ``units`` attribute.

        The 1-D variables (and coordinates) named as the columns of :meth:`from_csv` are
        read, in the units of their ``units`` attribute (SI without one): a
        :meth:`poromech.Solution.to_xarray` Dataset with ``observed="delta"``, or a
        Dataset of measured data. A Dataset with a ``t`` is a transient test.

        Raises
        ------
        ValueError
            As :meth:`from_csv`.
        """
        columns = {}
        for key in COLUMNS:
            if key in dataset.variables and dataset[key].ndim == 1:
                unit = dataset[key].attrs.get("units")
                columns[key] = (np.asarray(dataset[key].values, dtype=float), unit)
        return _from_columns(
            columns, problem, observed, sigma, name, dataset.attrs.get("title", "dataset")
        )


def _times(t, n: int, observed: str) -> np.ndarray:
    from poromech.solver import MAX_OUTPUT_TIMES

    t = _array("t", t)
    if t.size != n:
        raise ValueError(
            f"t and {observed} have different lengths ({t.size} and {n}): one time per point"
        )
    if t.size > MAX_OUTPUT_TIMES:
        raise ValueError(
            f"t holds {t.size} points, more than a run records ({MAX_OUTPUT_TIMES}): thin the "
            f"data (one point in {-(-t.size // MAX_OUTPUT_TIMES)}, or averages over windows; "
            "a few thousand points suffice for a fit)"
        )
    if t[0] < 0:
        raise ValueError(f"t must not be negative: t[0] = {float(t[0])!r} s")
    steps = np.flatnonzero(np.diff(t) <= 0)
    if steps.size:
        i = int(steps[0])
        raise ValueError(
            f"t must increase strictly: t[{i + 1}] = {float(t[i + 1])!r} s follows "
            f"t[{i}] = {float(t[i])!r} s"
        )
    if t[-1] <= 0:
        raise ValueError("t must reach beyond 0: a transient test needs a time after the start")
    return t


def _check_steady(problem, n: int, observed: str) -> None:
    """A steady test: constant loads, whose shapes broadcast to one value per point."""
    if isinstance(problem, UnconfinedCompression):
        raise ValueError(
            "an unconfined compression test is transient: give its times t (its rest is "
            "poromech.steady.radial.disc_rest)"
        )
    if isinstance(problem, Protocol) or not problem.is_constant:
        raise ValueError(
            f"without t the test is steady, and its problem needs constant loads (numbers or "
            f"arrays), got {problem!r}; give t for a transient test"
        )
    for load, value in inputs(problem).items():
        size = np.size(value)
        if np.ndim(value) > 1 or size not in (1, n):
            raise ValueError(
                f"the problem's {load} has {size} values and {observed} {n}: a steady test "
                f"takes one value of the load per point (or one for all)"
            )


def _sigma(sigma, observed: str, n: int) -> np.ndarray:
    arr = _array("sigma", sigma, SI_UNITS[observed])
    if arr.size not in (1, n):
        raise ValueError(
            f"sigma has {arr.size} values and {observed} {n}: give one value, or one per point"
        )
    bad = np.flatnonzero(arr <= 0)
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"sigma must be positive (a standard deviation): sigma[{i}] = {float(arr[i])!r} "
            "(valid range: (0, inf))"
        )
    return np.broadcast_to(arr, (n,)).copy()


def _from_columns(
    columns: Mapping, problem, observed, sigma, name, source: str, found: str | None = None
) -> Experiment:
    """An Experiment from named columns ``name -> (values, unit or None)``; ``found``
    describes the source's columns for the messages (default: the names read)."""
    si = {}
    for key, (values, unit) in columns.items():
        target = observed if key == "sigma" else key
        si_unit = SI_UNITS.get(target or "", None)
        if si_unit is None and not (unit is None or str(unit).strip() in NO_UNIT):
            si[key] = (values, unit)  # a sigma column before the observed one is known
            continue
        si[key] = in_si(values, unit, si_unit, f"{key} (in {source})")
    columns_found = found or (", ".join(si) if si else "none it reads")
    measured = [k for k in OBSERVABLES if k in si and k not in inputs(problem)]
    measured = [k for k in measured if k not in imposed(problem)]
    if observed is None:
        if len(measured) != 1:
            raise ValueError(
                f"{source}: {'several' if measured else 'no'} measured quantities "
                f"({', '.join(measured) or 'none of ' + ', '.join(OBSERVABLES)}); "
                f"pass observed=NAME (its columns: {columns_found})"
            )
        observed = measured[0]
    if observed not in si:
        raise ValueError(f"{source} has no column {observed!r} (its columns: {columns_found})")
    if isinstance(si.get("sigma"), tuple):  # its unit is that of the observed column
        values, unit = si["sigma"]
        si["sigma"] = in_si(values, unit, SI_UNITS[observed], f"sigma (in {source})")
    if sigma is None:
        sigma = si.get("sigma")
    if "t" not in si:
        loads = {k: si[k] for k in inputs(problem) if k in si}
        if loads and isinstance(problem, Surcharge):
            raise ValueError(
                f"{source}: a table of steady states at several loads (no t column) takes a "
                "Consolidation; a Surcharge's load is its final stress: fit each stage's "
                "settlement against time (poromech.fit_oedometer)"
            )
        if loads:
            problem = dataclasses.replace(problem, **loads)
    return Experiment(problem, si.get("t"), **{observed: si[observed]}, sigma=sigma, name=name)

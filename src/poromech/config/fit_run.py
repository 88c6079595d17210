"""Running a study's [fit]: the fit, its reports and the fitted run file, written together.

:func:`execute_fit` fits the [fit] of a :class:`~poromech.config.study.Study` (one sample,
a ranking of models, or a population), samples its posterior where asked, and writes every
output only once all are made (:func:`fit_outputs` names them).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from poromech import __version__
from poromech._files import replacing_all
from poromech.solving.options import ENGINE

from .fits import fit_table, relative_names
from .schema import contained
from .sections import OutputTimes
from .study import Study, dumps

__all__ = ["FitRun", "execute_fit", "fit_outputs", "fitted_text"]


@dataclass(frozen=True)
class FitRun:
    """What :func:`execute_fit` did.

    Attributes
    ----------
    result : FitResult or PopulationFit
        The fit (with ``comparison``, the preferred model's; with samples, the population's).
    comparison : ModelComparison or None
        The ranking, when the [fit] compares models.
    files : dict
        ``"markdown"``, ``"html"``, ``"fitted"`` (or ``"population"``, ``"population_html"``),
        and with a posterior ``"posterior"``, ``"posterior_nc"`` -> the Path written.
    posterior : Posterior or None
        With ``fit.posterior``: the posterior sampled from the fit.
    """

    result: Any
    comparison: Any
    files: dict
    posterior: Any = None


def fit_outputs(study: Study, out_dir: str | Path) -> dict[str, Path]:
    """The files :func:`execute_fit` writes in ``out_dir``, REPORT being the [fit]'s
    ``report``: ``REPORT.fit.md``, ``REPORT.fit.html`` and ``REPORT.fitted.toml``, or for a
    population ``REPORT.population.md`` and ``.html``; with a posterior also
    ``REPORT.posterior.md`` and ``REPORT.posterior.nc``."""
    stem, out_dir = study.fit.report, Path(out_dir)
    if study.fit.samples:
        names = {"population": ".population.md", "population_html": ".population.html"}
    else:
        names = {"markdown": ".fit.md", "html": ".fit.html", "fitted": ".fitted.toml"}
    if study.fit.posterior is not None:
        names.update(posterior=".posterior.md", posterior_nc=".posterior.nc")
    return {k: contained(out_dir, f"{stem}{v}", "fit.report") for k, v in names.items()}


def execute_fit(study: Study, out_dir: str | Path, *, force: bool = False) -> FitRun:
    """Run a study's [fit] and write its report and the fitted run file into ``out_dir``.

    The model of [model] (and, with ``compare``, the others, ranked) is fitted to the
    data by :func:`poromech.fit` (:func:`poromech.compare_models`), from the values of
    [material] and [model]. After the fit, and only then, three files are written (see
    :func:`fit_outputs`): the report as markdown and as a self-contained HTML page with
    the figure (:mod:`poromech.display.fit_documents`), and the resolved inputs at the fitted
    values, a run file of the preferred model that ``poromech run`` runs at the data's
    times and whose [fit] fits again from there (left out when the data lie outside
    ``out_dir``, where a run file cannot name them).

    Parameters
    ----------
    study : Study
        From :func:`load` with a [fit] (``need="fit"``), or built with a
        :class:`~poromech.config.fits.Fit`.
    out_dir : str or Path
        Folder for the files (created if missing).
    force : bool
        Overwrite outputs that exist already; the run file and the data never are.

    Returns
    -------
    FitRun

    Raises
    ------
    ValueError
        For a study without a [fit], an output that exists already (without
        ``force``) or that is the run file or a data file, before anything is fitted;
        as :func:`poromech.fit` raises.
    OSError
        If the folder or the files cannot be written.
    KeyboardInterrupt
        On Ctrl-C, with a note that nothing was written.
    """
    spec = study.fit
    if spec is None:
        raise ValueError(f"the study {study.source!r} has no [fit]")
    out_dir = Path(out_dir)
    files = fit_outputs(study, out_dir)
    every = (*spec.data, *(d for sample in spec.samples for d in sample.data))
    kept = {Path(d.path).resolve(): "a data file" for d in every if d.path is not None}
    if study.source:
        kept[Path(study.source).resolve()] = "the run file"
    for path in files.values():
        what = kept.get(path.resolve())
        if what is not None:
            raise ValueError(f"{str(path)!r} is {what}: choose another [fit] report name")
    for path in files.values():
        if path.exists() and not force:
            raise ValueError(f"{str(path)!r} exists already; give --force to overwrite it")
    made = [p for p in (out_dir, *out_dir.parents) if not p.exists()]  # the leaf first
    out_dir.mkdir(parents=True, exist_ok=True)  # (an unwritable folder fails before the fit)
    posterior = None
    try:  # (the documents are made inside too: an interrupt there leaves nothing either)
        result, ranking = spec.run(study.model, study.material)
        if spec.posterior is not None:
            from poromech.fitting.posterior import sample_posterior

            posterior = sample_posterior(
                result.model, result.experiments, result.free, start=result,
                solver=spec.solver, **spec.posterior,
            )  # fmt: skip
        documents = _documents(study, spec, result, ranking, posterior, files, out_dir)
    except BaseException as exc:
        for folder in made:  # nothing was written: no folder is left behind either
            folder.rmdir()
        if isinstance(exc, KeyboardInterrupt):
            exc.add_note("the fit stopped before it ended; nothing was written")
        raise
    # all together: none is renamed onto its name before all are whole
    with replacing_all([files[k] for k in documents]) as temps:
        for temp, document in zip(temps, documents.values(), strict=True):
            if isinstance(document, str):
                temp.write_text(document, encoding="utf-8")
            else:  # the posterior's draws, as ArviZ writes them (NetCDF)
                document.to_arviz().to_netcdf(str(temp), engine="h5netcdf")
    return FitRun(result, ranking, files, posterior)


def _documents(study, spec, result, ranking, posterior, files, out_dir) -> dict:
    """What :func:`execute_fit` writes, by the keys of :func:`fit_outputs`: the texts, and the
    posterior itself for its NetCDF file."""
    from poromech.display.fit_documents import (
        html_document,
        markdown_document,
        population_html,
        population_markdown,
    )

    data = spec.data or [d for sample in spec.samples for d in sample.data]
    notes = [f"data: {', '.join(d.file for d in data)}"]
    if study.source:
        notes.insert(0, f"run file: {study.source}")
    if spec.samples:
        documents = {
            "population": population_markdown(result, notes=notes),
            "population_html": population_html(result, notes=notes),
        }
    else:
        text = fitted_text(study, result, out_dir)
        notes.append(f"the fitted run file: {files['fitted'].name}")
        documents = {
            "markdown": markdown_document(result, ranking, notes=notes),
            "html": html_document(result, ranking, notes=notes),
            "fitted": text,
        }
    if posterior is not None:
        documents["posterior"] = posterior.report() + "\n"
        documents["posterior_nc"] = posterior
    return documents


def fitted_text(study: Study, result, out_dir: str | Path) -> str:
    """The resolved inputs at a fit's values, as a run file written into ``out_dir``.

    The material and the model are the fit's (the preferred model's), [run] runs to the
    data's last time at their times (a file of steady tests keeps the study's), and the
    [fit], its data named from ``out_dir``, fits again from the fitted values.
    """
    from poromech.fitting.report import format_interval, format_value, unit_of
    from poromech.solver import MAX_OUTPUT_TIMES

    spec = study.fit
    stem = spec.report
    changes: dict[str, Any] = {
        "material": result.material,
        "model": result.model,
        "sweep": None,
        "fit": None,
        "netcdf": f"{stem}.fitted.nc",
        "inputs": f"{stem}.fitted.inputs.toml",
    }
    # the method and the settings the fit's forward runs used (engine: its nodes chosen to
    # rtol; finite volumes: their cells), so that a run of the file is what the fit saw
    solver = getattr(result, "solver", None) or {}
    if "method" in solver:
        own = ("rtol", "atol", "nodes") if solver["method"] == ENGINE else ("cells", "rtol", "atol")
        changes["method"] = solver["method"]
        changes["tol"] = None
        changes.update(
            {k: solver.get(k) if k in own else None for k in ("cells", "rtol", "atol", "nodes")}
        )
    times = [e.t for e in spec.experiments if e.t is not None]
    if times:
        t = np.unique(np.concatenate(times))
        changes["t_end"] = float(t[-1])
        if t.size <= MAX_OUTPUT_TIMES:
            changes["times"] = OutputTimes("list", t.size, None, tuple(float(v) for v in t))
        else:
            changes["times"] = OutputTimes()
    fitted = study.replace(**changes)
    names = relative_names(spec, out_dir)

    def value(name, v):
        unit = unit_of(result, name)
        return f"{name} = {format_value(v)}{' ' + unit if unit else ''}"

    fitted_values = "; ".join(
        f"{value(n, result.params[n])} in "
        f"{format_interval(result.ci95[n][0], result.params[n], result.ci95[n][1])}"
        for n in result.free
    )
    header = [
        f"Fitted inputs of poromech {__version__}: the {result.model.name} model at the "
        "fitted values, every default",
        "filled in, every unit explicit (SI)"
        + (f"; fitted to the data of {study.source}." if study.source else "."),
        f"Fitted, with 95% intervals ({result.ci_method}): {fitted_values}.",
        "Started from: " + ", ".join(value(n, v) for n, v in result.init.items()) + ".",
    ]
    header += [f"Warning: {w}" for w in result.warnings]
    header.append("`poromech run` on this file runs the fitted model at the data's times;")
    if names is None:
        header.append("the data lie outside this folder, so there is no [fit] to fit again.")
        return dumps(fitted, header=header)
    header.append("`poromech fit` on it fits again, from the fitted values.")
    again = spec.replace(report=f"{stem}.fitted")
    return dumps(fitted, header=header, fit=fit_table(again, names))

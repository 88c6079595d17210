"""The checks every recorded state passes before a result is returned: no silent wrong answer.

Each output time of :func:`poromech.solve` (both methods) goes through
:func:`check_state` as it is recorded. A state that fails stops the run with
a :class:`~poromech.stepping.SolverError` naming the check, the time and the
values, and the outputs before it are kept (``.partial``). The checks are
cheap (a few vector operations per output time) and always on:

- every field is finite;
- the porosity lies in (0, 1) at every node;
- the state lies on the stable branch of the stress law (J at most the
  model's tension limit, where the stress stops increasing);
- the solid volume, the integral of (1 - phi) dx (Eq. 41), is the material's
  (1 - phi0) L, to ``SOLID_TOL`` relative (exact kinematics, with cells; to
  100 rtol under displacement control, where it holds to the integration
  tolerance);
- the boundary values match the loads: the load and an imposed flux are the
  problem's, the effective stress at the free edge is the load, and under an
  imposed pressure the one at the wall is load - Delta p (Eq. 37).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "check_continuous",
    "SOLID_TOL",
    "STRESS_TOL",
    "check_state",
    "first_failure",
    "pressure_drop_limit",
    "vanishing_diffusivity",
]

#: Relative tolerance of the solid-volume check under load control, where the finite volumes
#: conserve it to round-off (a linear invariant of the scheme). Under displacement control it
#: is conserved to the integration tolerance, and the driver passes a looser ``solid_tol``.
SOLID_TOL = 1e-9
#: Relative tolerance of the boundary-stress checks, in units of max(|load|, M).
STRESS_TOL = 1e-7


class StateCheckError(Exception):
    """A recorded state failed a check: ``cause`` in words, ``kind`` as SolverError's."""

    def __init__(self, cause: str, kind: str):
        super().__init__(cause)
        self.cause, self.kind = cause, kind


def check_state(model, problem, row: dict, t: float, solid_tol: float = SOLID_TOL) -> None:
    """Check the fields ``row`` of one recorded state at time ``t`` (see the module docstring);
    ``solid_tol`` is the solid-volume tolerance, relative to L.

    Raises
    ------
    StateCheckError
        Naming the failed check and the values.
    """
    finite = np.isfinite(np.concatenate([np.ravel(v) for v in row.values()])).all()
    bad = [] if finite else [k for k, v in row.items() if not np.all(np.isfinite(v))]
    if bad:
        if "phi" in bad and not np.isfinite(np.asarray(row["phi"])[-1]):
            raise StateCheckError(
                "the porosity at the wall has no value on the stable branch of the stress "
                "law: the wall has closed (a flux above the largest steady flux?)",
                "porosity",
            )
        raise StateCheckError(f"the fields {', '.join(bad)} are not finite", "integration")
    phi = np.asarray(row["phi"], dtype=float)
    if not (np.all(phi > 0.0) and np.all(phi < 1.0)):
        raise StateCheckError(
            f"the porosity left (0, 1): min {phi.min():.6g}, max {phi.max():.6g}", "porosity"
        )
    if model.exact:
        J = np.asarray(row["J"], dtype=float)
        limit = model.tension_limit_J
        if np.any(J > limit * (1.0 + 1e-12)):
            raise StateCheckError(
                f"the state left the stable branch of the stress law: J = {J.max():.9g} "
                f"beyond the tension limit {limit:.9g}, where the stress stops increasing",
                "porosity",
            )
        _check_solid(model, row, solid_tol)
    _check_edges(model, problem, row, t)


def first_failure(
    model, problem, batch: dict, times, solid_tol: float = SOLID_TOL
) -> tuple[int, StateCheckError] | None:
    """The first of several recorded states that fails :func:`check_state`, or None.

    ``batch`` holds the fields of the states stacked along a first axis, one per time of
    ``times``. They are checked together (the same conditions, vectorised); only where
    some fail is :func:`check_state` run on them, in order, to name the first failure:
    (its index, the error).
    """
    times = np.asarray(times, dtype=float)
    ok = _rows_pass(model, problem, batch, times, solid_tol)
    for i in np.flatnonzero(~ok):
        try:
            check_state(model, problem, {k: v[i] for k, v in batch.items()}, times[i], solid_tol)
        except StateCheckError as exc:
            return int(i), exc
    return None


def _rows_pass(model, problem, batch: dict, times: np.ndarray, tol: float) -> np.ndarray:
    """Whether each state of ``batch`` passes :func:`check_state`'s conditions (vectorised)."""
    k = times.size
    ok = np.ones(k, dtype=bool)
    for v in batch.values():
        ok &= np.isfinite(np.asarray(v, dtype=float).reshape(k, -1)).all(axis=1)
    phi = np.asarray(batch["phi"], dtype=float)
    ok &= ((phi > 0.0) & (phi < 1.0)).all(axis=1)
    material = model.material
    if model.exact:
        J = np.asarray(batch["J"], dtype=float)
        ok &= ~(J > model.tension_limit_J * (1.0 + 1e-12)).any(axis=1)
        faces = np.asarray(batch.get("x_faces", np.empty((k, 0))), dtype=float)
        if faces.shape[-1] >= 2:
            solid = np.sum((1.0 - phi[:, 1:-1]) * np.diff(faces, axis=-1), axis=-1)
            ok &= np.abs(solid - (1.0 - model.phi0) * material.L) <= tol * material.L
    sigma = np.asarray(batch["sigma_xx"], dtype=float)
    load = np.asarray(batch["load"], dtype=float)
    scale = STRESS_TOL * np.maximum(np.abs(load), material.M)
    loads = [problem.at(t) for t in times]
    imposed = np.array([np.nan if ld.load is None else ld.load for ld in loads])
    ok &= np.isnan(imposed) | (np.abs(load - imposed) <= scale)
    flux = np.array([np.nan if ld.flux is None else ld.flux for ld in loads])
    q = np.asarray(batch["flux"], dtype=float)
    ok &= np.isnan(flux) | (
        np.abs(q - flux) <= STRESS_TOL * np.maximum(np.abs(flux), material.flux_scale)
    )
    ok &= np.abs(sigma[:, 0] - load) <= scale
    if getattr(problem, "imposed", None) == "pressure_drop":
        wall = load - np.asarray(batch["pressure_drop"], dtype=float)
        ok &= np.abs(sigma[:, -1] - wall) <= scale
    return ok


def _check_solid(model, row: dict, tol: float) -> None:
    faces = np.asarray(row.get("x_faces", ()), dtype=float)
    if faces.size < 2:
        return
    L, phi0 = model.material.L, model.phi0
    cells = np.asarray(row["phi"], dtype=float)[1:-1]
    solid = float(np.sum((1.0 - cells) * np.diff(faces)))
    expected = (1.0 - phi0) * L
    if not abs(solid - expected) <= tol * L:
        raise StateCheckError(
            f"the solid volume {solid:.12g} m is not the material's (1 - phi0) L = "
            f"{expected:.12g} m (off by {abs(solid - expected) / L:.2g} L, more than "
            f"{tol:g} L)",
            "integration",
        )


def _check_edges(model, problem, row: dict, t: float) -> None:
    sigma = np.asarray(row["sigma_xx"], dtype=float)
    load = float(row["load"])
    scale = STRESS_TOL * max(abs(load), model.material.M)
    loads = problem.at(t)
    if loads.load is not None and not abs(load - loads.load) <= scale:
        raise StateCheckError(
            f"the load {load:.12g} Pa is not the imposed {loads.load:.12g} Pa", "integration"
        )
    if loads.flux is not None:
        q = float(row["flux"])
        if not abs(q - loads.flux) <= STRESS_TOL * max(abs(loads.flux), model.material.flux_scale):
            raise StateCheckError(
                f"the flux {q:.12g} m/s is not the imposed {loads.flux:.12g} m/s", "integration"
            )
    if not abs(sigma[0] - load) <= scale:
        raise StateCheckError(
            f"the effective stress at the free edge, {sigma[0]:.12g} Pa, is not the load "
            f"{load:.12g} Pa",
            "integration",
        )
    if getattr(problem, "imposed", None) == "pressure_drop":
        wall = load - float(row["pressure_drop"])
        if not abs(sigma[-1] - wall) <= scale:
            raise StateCheckError(
                f"the effective stress at the wall, {sigma[-1]:.12g} Pa, is not load - "
                f"pressure_drop = {wall:.12g} Pa",
                "integration",
            )


def vanishing_diffusivity(model, edge: str, phi: float, d: float) -> str | None:
    """Why an edge held at porosity ``phi`` by the loads cannot drive the flow, or None.

    ``d`` is the diffusivity k (d sigma'/d phi) / mu there. Where it vanishes (the
    tensile limit of the stress law, M/e for Hencky, where the stiffness is zero; or a
    permeability that is zero) the edge value is never reached: both methods refuse
    such loads rather than return a sample that does not move.
    """
    if not d <= 0:  # positive, or not a number: another check's
        return None
    with np.errstate(all="ignore"):
        k = float(model.k(phi))
    max_stress = model.max_stress
    if not k > 0:
        why = "the permeability is zero there"
        limit = ""
    else:
        why = "the stiffness d sigma'/d phi is zero there: the end of the stable branch in tension"
        limit = ""
        if max_stress is not None:
            law = type(model.elasticity).__name__
            why += f", the largest tensile stress {max_stress:.17g} Pa of {law} elasticity"
            limit = f" (valid range: effective stress < {max_stress:.17g} Pa)"
    return (
        f"the loads put the {edge} at porosity {phi:.6g}, where the diffusivity "
        f"k (d sigma'/d phi) / mu = {d:.3g} of model {model.name!r} vanishes ({why}), so the "
        f"edge cannot drive the flow; keep the loads strictly inside the limits{limit}"
    )


def pressure_drop_limit(model, load: float, pressure_drop: float) -> str | None:
    """Why an imposed pressure drop closes the pores at the wall, or None.

    The wall carries the effective stress load - Delta p (Eq. 37); the porosity
    vanishes there when Delta p reaches the largest steady pressure drop
    dp_max = load - sigma'(phi = 0) (Eq. E2), as in :func:`poromech.max_values`.
    """
    from poromech._validate import distinct

    with np.errstate(all="ignore"):
        dp_max = float(load) - float(model.stress(0.0))
    if not pressure_drop >= dp_max:
        return None
    shown, limit = distinct(pressure_drop, dp_max)
    return (
        f"pressure_drop = {shown} Pa reaches the largest pressure drop of model "
        f"{model.name!r} for load = {float(load):g} Pa, dp_max = {limit} Pa, at which the "
        f"porosity vanishes at the wall (valid range: pressure_drop < {limit} Pa; Eq. E2)"
    )


def check_continuous(model, problem, delta: float, t: float) -> None:
    """An imposed displacement must start where the sample is: it enters through its rate."""
    start = problem.at(t).displacement
    L = model.material.L
    if not abs(start - delta) <= 1e-12 * L:
        raise ValueError(
            f"the displacement is {start:.6g} m at the start (t = {t:g} s) but the free edge is "
            f"at {delta:.6g} m: a saturated sample of incompressible constituents cannot be "
            "displaced instantly (the fluid cannot leave in no time); start the history from "
            "the edge's position, e.g. displacement=poromech.RampHold(peak, ramp_time=...)"
        )

"""The checks every recorded state passes before a result is returned: no silent wrong answer.

Each output time of :func:`poromech.solve` (both methods) goes through
:func:`check_state` as it is recorded. A state that fails stops the run with
a :class:`~poromech.solving.stepping.SolverError` naming the check, the time and the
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

#: A failed integration is put down to an edge's pores closing when the diffusivity there has
#: fallen below this fraction of the relaxed one (the methods' ``explain``).
CLOSING_RATIO = 0.05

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
    batch = {k: np.asarray(v)[None] for k, v in row.items()}
    failed = first_failure(model, problem, batch, [t], solid_tol)
    if failed is not None:
        raise failed[1]


def first_failure(
    model, problem, batch: dict, times, solid_tol: float = SOLID_TOL
) -> tuple[int, StateCheckError] | None:
    """The first of several recorded states that fails a check, or None.

    ``batch`` holds the fields of the states stacked along a first axis, one per time of
    ``times``. Each check runs on all of them at once; the first state that fails one is
    named by the first check it fails, in the order of the module docstring: (its index,
    the error).
    """
    times = np.asarray(times, dtype=float)
    k = times.size
    fails = []  # (failed states, the message of one of them, the kind), in order
    arrays = {n: np.asarray(v, dtype=float) for n, v in batch.items()}
    for check in (_finite, _porosity, _stable, _solid, _edges):
        fails += check(model, problem, arrays, times, k, solid_tol)
    bad = np.zeros(k, dtype=bool)
    for mask, _, _ in fails:
        bad |= mask
    if not bad.any():
        return None
    i = int(np.argmax(bad))
    mask, message, kind = next(f for f in fails if f[0][i])
    return i, StateCheckError(message(i), kind)


def _finite(model, problem, batch, times, k, tol):
    bad = ~np.isfinite(np.concatenate([v.reshape(k, -1) for v in batch.values()], axis=1)).all(
        axis=1
    )
    wall_closed = ~np.isfinite(batch["phi"].reshape(k, -1)[:, -1])
    closed = (
        bad & wall_closed,
        lambda i: (
            "the porosity at the wall has no value on the stable branch of the stress "
            "law: the wall has closed (a flux above the largest steady flux?)"
        ),
        "porosity",
    )

    def fields(i):
        names = ", ".join(n for n, v in batch.items() if not np.isfinite(v.reshape(k, -1)[i]).all())
        return f"the fields {names} are not finite"

    return [closed, (bad & ~wall_closed, fields, "integration")]


def _porosity(model, problem, batch, times, k, tol):
    phi = batch["phi"].reshape(k, -1)
    bad = ~((phi > 0.0) & (phi < 1.0)).all(axis=1)
    return [
        (
            bad,
            lambda i: f"the porosity left (0, 1): min {phi[i].min():.6g}, max {phi[i].max():.6g}",
            "porosity",
        )
    ]


def _stable(model, problem, batch, times, k, tol):
    if not model.exact:
        return []
    J, limit = batch["J"].reshape(k, -1), model.tension_limit_J
    bad = (J > limit * (1.0 + 1e-12)).any(axis=1)
    return [
        (
            bad,
            lambda i: (
                f"the state left the stable branch of the stress law: J = "
                f"{J[i].max():.9g} beyond the tension limit {limit:.9g}, where the stress stops "
                "increasing"
            ),
            "porosity",
        )
    ]


def _solid(model, problem, batch, times, k, tol):
    faces = batch.get("x_faces", np.empty((k, 0))).reshape(k, -1)
    if not model.exact or faces.shape[-1] < 2:
        return []
    L, phi0 = model.material.L, model.phi0
    cells = batch["phi"].reshape(k, -1)[:, 1:-1]
    solid = np.sum((1.0 - cells) * np.diff(faces, axis=-1), axis=-1)
    expected = (1.0 - phi0) * L
    bad = ~(np.abs(solid - expected) <= tol * L)
    return [
        (
            bad,
            lambda i: (
                f"the solid volume {solid[i]:.12g} m is not the material's (1 - phi0) L "
                f"= {expected:.12g} m (off by {abs(solid[i] - expected) / L:.2g} L, more than "
                f"{tol:g} L)"
            ),
            "integration",
        )
    ]


def _edges(model, problem, batch, times, k, tol):
    M = model.material.M
    sigma = batch["sigma_xx"].reshape(k, -1)
    load = batch["load"].reshape(k)
    scale = STRESS_TOL * np.maximum(np.abs(load), M)
    if getattr(problem, "is_constant", False):  # the same loads at every time
        loads = [problem.at(times[0])] * k
    else:
        loads = [problem.at(t) for t in times]
    imposed = np.array([np.nan if ld.load is None else ld.load for ld in loads])
    flux = np.array([np.nan if ld.flux is None else ld.flux for ld in loads])
    q = batch["flux"].reshape(k)
    flux_scale = STRESS_TOL * np.maximum(np.abs(flux), model.material.flux_scale)
    out = [
        (
            ~np.isnan(imposed) & ~(np.abs(load - imposed) <= scale),
            lambda i: f"the load {load[i]:.12g} Pa is not the imposed {imposed[i]:.12g} Pa",
            "integration",
        ),
        (
            ~np.isnan(flux) & ~(np.abs(q - flux) <= flux_scale),
            lambda i: f"the flux {q[i]:.12g} m/s is not the imposed {flux[i]:.12g} m/s",
            "integration",
        ),
        (
            ~(np.abs(sigma[:, 0] - load) <= scale),
            lambda i: (
                f"the effective stress at the free edge, {sigma[i, 0]:.12g} Pa, is not "
                f"the load {load[i]:.12g} Pa"
            ),
            "integration",
        ),
    ]
    if getattr(problem, "imposed", None) == "pressure_drop":
        force = getattr(problem, "body_force", None)
        weight = 0.0 if force is None else float(force.weight(model))
        wall = load - batch["pressure_drop"].reshape(k) - weight
        what = "load - pressure_drop" + (" - the layer's weight" if weight else "")
        out.append(
            (
                ~(np.abs(sigma[:, -1] - wall) <= scale),
                lambda i: (
                    f"the effective stress at the wall, {sigma[i, -1]:.12g} Pa, is not "
                    f"{what} = {wall[i]:.12g} Pa"
                ),
                "integration",
            )
        )
    return out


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

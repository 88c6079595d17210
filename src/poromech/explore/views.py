"""The arrays each view of the explorer draws, from a run: no browser, no drawing.

:func:`frames` reads a :class:`~poromech.Solution` once into the paper's
groups (t/T_pe, lengths over L, stresses over M); the other functions give
the columns of one view at one output time, as the page's data sources take
them (dicts of 1-D arrays or lists), and :func:`columns` all of them at every
output time, which the page sends to the browser once per run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from poromech.results import Solution

__all__ = [
    "AXES", "MATERIAL_LINES", "RADIAL_AXES", "Frames", "axis", "columns", "frames", "profile",
    "readout", "sample",
]  # fmt: skip

#: Material lines drawn in the sample, equally spaced in X.
MATERIAL_LINES = 21

#: Axis labels of the views (plain text: the page has no math renderer).
AXES = {
    "t": "time t/T_pe",
    "delta": "deflection δ/L",
    "load": "effective stress at the piston σ′/M",
    "pressure_drop": "pressure drop Δp/M",
    "X": "Lagrangian coordinate X/L",
    "x": "position x/L",
    "phi": "porosity φ_f",
    "sigma": "effective stress σ′_xx/M",
    "p": "pressure p/M",
}
#: A radial body's labels where they differ: (disc, sphere).
RADIAL_AXES = {
    "delta": ("platen displacement δ/h", "shrinkage 1 − r_B/b"),
    "load": ("platen force over the section F/(πb²M)", "surface stress σ*/M"),
    "X": ("reference radius R/b", "reference radius R/b"),
    "x": ("radius r/b", "radius r/b"),
    "sigma": ("radial effective stress σ′_r/M", "radial effective stress σ′_r/M"),
}


def axis(name: str, body: str = "slab") -> str:
    """The label of a view's axis for a body ("slab", "disc" or "sphere")."""
    if body == "slab" or name not in RADIAL_AXES:
        return AXES[name]
    return RADIAL_AXES[name][0 if body == "disc" else 1]


@dataclass(frozen=True)
class Frames:
    """A run in the paper's groups: series of shape (nt,), profiles (nt, n).

    ``load`` is the series the loading is told by (``series``: the effective
    stress at the piston, or the pressure drop), over M. A radial body's (``body``
    "disc" or "sphere") are along its radius from the centre: X = R/b, x = r/b, sigma
    the radial effective stress; delta the platens' strain 1 - lambda_z (a disc) or the
    shrinkage 1 - r_B/b (a sphere), load the platens' force over the section (a disc)
    or the surface's stress (a sphere), over M.
    """

    tau: np.ndarray
    delta: np.ndarray
    load: np.ndarray
    series: str
    X: np.ndarray
    x: np.ndarray
    phi: np.ndarray
    sigma: np.ndarray
    p: np.ndarray
    body: str = "slab"

    @property
    def size(self) -> int:
        """The number of output times."""
        return int(self.tau.size)

    def clip(self, k: int) -> int:
        """An output time's index, clipped to the run (a failed run is shorter)."""
        return int(min(max(k, 0), self.size - 1))


def frames(solution: Solution, series: str = "load") -> Frames:
    """The run's arrays in the paper's groups.

    Parameters
    ----------
    solution : Solution
    series : {"load", "pressure_drop"}
        The series drawn as the loading.
    """
    if hasattr(solution, "geometry"):  # a radial body's RadialSolution
        return _radial_frames(solution)
    mat = solution.model.material

    def arr(name, scale=1.0):
        return np.asarray(getattr(solution, name), dtype=float) / scale

    return Frames(
        tau=arr("t", mat.T_pe),
        delta=arr("delta", mat.L),
        load=arr(series, mat.M),
        series=series,
        X=arr("X", mat.L),
        x=arr("x", mat.L),
        phi=arr("phi"),
        sigma=arr("sigma_xx", mat.M),
        p=arr("p", mat.M),
    )


def _radial_frames(solution) -> Frames:
    """A radial body's frames: lengths over its radius b; times and stresses as they are,
    the explorer's material being the paper's groups (M = L = k0 = mu = 1)."""
    b, M = float(solution.geometry.outer), 1.0
    disc = solution.geometry.metric == 1
    r_B = np.asarray(solution.radius, dtype=float)
    return Frames(
        tau=np.asarray(solution.t, dtype=float),
        delta=1.0 - np.asarray(solution.lambda_z) if disc else 1.0 - r_B / b,
        load=(
            np.asarray(solution.force) / (np.pi * b**2)
            if disc
            else np.asarray(solution.sigma_r[:, -1])
        )
        / M,  # fmt: skip
        series="load",
        X=np.asarray(solution.R / b)[None, :].repeat(solution.t.size, axis=0),
        x=np.asarray(solution.r) / b,
        phi=np.asarray(solution.phi, dtype=float),
        sigma=np.asarray(solution.sigma_r) / M,
        p=np.asarray(solution.p) / M,
        body="disc" if disc else "sphere",
    )


def profile(f: Frames, k: int) -> dict:
    """The profiles at output time k against X: phi, sigma, p."""
    k = f.clip(k)
    return {"X": f.X[k], "phi": f.phi[k], "sigma": f.sigma[k], "p": f.p[k]}


def sample(f: Frames, k: int, lines: int = MATERIAL_LINES) -> tuple[dict, dict]:
    """The deformed sample at output time k: its cells and its material lines.

    Returns
    -------
    cells : dict
        ``left``, ``right`` (x/L) and ``phi`` of one strip around each point of
        the profile, the strips meeting halfway between points.
    material : dict
        ``x``: where the material lines equally spaced in X (0, 1/(lines-1),
        ..., 1) are at time k, x/L.
    """
    k = f.clip(k)
    x = f.x[k]
    mid = 0.5 * (x[:-1] + x[1:])
    edges = np.concatenate([[x[0]], mid, [x[-1]]])
    cells = {"left": edges[:-1], "right": edges[1:], "phi": f.phi[k]}
    marks = np.linspace(0.0, 1.0, lines)
    material = {"x": np.interp(marks, f.X[k], x)}
    return cells, material


def readout(f: Frames, k: int) -> str:
    """One line of the values at output time k."""
    k = f.clip(k)
    if f.body != "slab":
        strain, load = ("δ/h", "F/(πb²M)") if f.body == "disc" else ("1 − r_B/b", "σ*/M")
        return (
            f"t/T_pe = {f.tau[k]:.4g} · {strain} = {f.delta[k]:.4f} · {load} = {f.load[k]:.4f}"
            f" · φ_f at the surface = {f.phi[k][-1]:.4f} · at the centre = {f.phi[k][0]:.4f}"
        )
    name = "σ′/M" if f.series == "load" else "Δp/M"
    return (
        f"t/T_pe = {f.tau[k]:.4g} · δ/L = {f.delta[k]:.4f} · {name} = {f.load[k]:.4f}"
        f" · φ_f at the piston = {f.phi[k][0]:.4f}"
    )


def columns(f: Frames) -> dict:
    """Every output time's views at once: the page's frames.

    Series of shape (nt,): ``t``, ``delta``, ``load``, ``edge`` (x/L of the
    free edge) and ``readout`` (:func:`readout`); arrays of shape (nt, n):
    ``X``, ``phi``, ``sigma``, ``p`` (:func:`profile`), ``left``, ``right``
    (the strips of :func:`sample`); ``material`` of shape (nt, lines). Row k
    is output time k: the page picks a row to show a time, in the browser,
    with no call back to the server.
    """
    cells, material = zip(*(sample(f, k) for k in range(f.size)), strict=True)
    return {
        "t": f.tau,
        "delta": f.delta,
        "load": f.load,
        "edge": (f.x[:, 0] if f.body == "slab" else f.x[:, -1]).copy(),
        "readout": [readout(f, k) for k in range(f.size)],
        "X": f.X,
        "phi": f.phi,
        "sigma": f.sigma,
        "p": f.p,
        "left": np.array([c["left"] for c in cells]),
        "right": np.array([c["right"] for c in cells]),
        "material": np.array([m["x"] for m in material]),
    }

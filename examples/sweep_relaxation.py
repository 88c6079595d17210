"""Relaxation times of consolidation over models x loads, as a resumable parameter sweep (Fig. 6).

Shows: poromech.sweep.sweep running the built-in "relaxation" task over three of the
paper's models and three applied effective stresses (phi0 = 0.5, dimensionless units)
on local worker processes, writing each finished point to a store directory; the
result is an xarray Dataset with dimensions (model, load). Checks the paper's findings
(Sec. IV.B, Fig. 6): tau = T_pe/pi^2 for the linear model whatever the load, faster
relaxation for nonlinear-k0 and slower for nonlinear-kKC, increasingly so with the
load. Then reruns the same sweep on the same store: every point is taken from the
store and nothing is computed again.

Run: python examples/sweep_relaxation.py [OUTDIR]   (writes OUTDIR/relaxation-store/ and
OUTDIR/relaxation.nc, default OUTDIR = out). Runtime: about 10 s on two cores.
"""

import sys
import time
from pathlib import Path

import numpy as np

from poromech.sweep import sweep

MODELS = ["linear", "nonlinear-k0", "nonlinear-kKC"]
LOADS = [-0.1, -0.3, -0.5]


def main(outdir: Path) -> int:
    outdir.mkdir(parents=True, exist_ok=True)
    store = outdir / "relaxation-store"
    start = time.perf_counter()
    ds = sweep("relaxation", store=store, model=MODELS, load=LOADS, phi0=0.5)
    elapsed = time.perf_counter() - start
    ds.to_netcdf(outdir / "relaxation.nc", engine="h5netcdf")

    tau = ds.tau  # tau / T_pe with the default material
    ratio = tau / tau.sel(model="linear")
    print(f"relaxation time tau/T_pe (phi0 = 0.5), {ds.sizes['model'] * ds.sizes['load']} points")
    print(f"{'load':>6}" + "".join(f"{m:>16}" for m in MODELS) + "   tau/tau_linear (k0, kKC)")
    for load in LOADS:
        row = tau.sel(load=load)
        r = ratio.sel(load=load)
        r_k0, r_kc = r.sel(model="nonlinear-k0").item(), r.sel(model="nonlinear-kKC").item()
        print(
            f"{load:6.2f}"
            + "".join(f"{row.sel(model=m).item():16.5f}" for m in MODELS)
            + f"   {r_k0:6.3f} {r_kc:6.3f}"
        )
    print(f"computed in {elapsed:.1f} s; errors: {int((ds.error != '').sum())}")

    # the paper's findings
    assert np.all(ds.error == ""), ds.error.values
    np.testing.assert_allclose(tau.sel(model="linear"), 1 / np.pi**2, rtol=1e-4)
    k0, kc = ratio.sel(model="nonlinear-k0"), ratio.sel(model="nonlinear-kKC")
    assert np.all(k0 < 1) and np.all(kc > 1)
    assert np.all(np.diff(k0) < 0) and np.all(np.diff(kc) > 0)  # stronger with |load|

    start = time.perf_counter()
    again = sweep("relaxation", store=store, model=MODELS, load=LOADS, phi0=0.5, progress=False)
    print(f"rerun on the same store: {time.perf_counter() - start:.2f} s, nothing recomputed")
    assert again.identical(ds)
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out")))

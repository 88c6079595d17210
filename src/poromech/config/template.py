"""The commented example run file that ``poromech init`` writes."""

_TEMPLATE = """\
# A poromech run file: one time-dependent run of one model under one loading
# history (MacMinn, Dufresne & Wettlaufer, "Large deformations of a soft porous
# material"). Run it with
#
#     poromech run study.toml
#
# which checks the whole file first (every mistake is reported at once), then
# writes beside it the solution as NetCDF (read it with poromech.read_netcdf or
# xarray, draw it with `poromech plot`) and a copy of these inputs with every
# default filled in and every unit made explicit.
#
# Values with units are strings: "10 kPa", "1e-12 m^2", "1 mPa s", "5 mm",
# "30 s", "2 um/s". Plain numbers are SI units (with the default material,
# M = k0 = mu = L = 1, they are the paper's dimensionless groups). Signs follow
# the paper: a compressive effective stress is negative; a positive pressure
# drop or flux drives fluid from the free edge toward the permeable wall at
# x = L and compresses the sample against it. Keys left out take the default
# shown in their comment.

title = "Consolidation of a soft gel under a load applied over two seconds"

[material]
phi0 = 0.5              # relaxed porosity [-], in (1e-6, 1 - 1e-6) (default 0.5)
M = "10 kPa"            # drained oedometric (p-wave) modulus, > 0 (default 1 Pa)
poisson = 0.25          # drained Poisson ratio, in (-1, 1/2) (default 0.25);
                        # or give the Lame parameter instead: Lambda = "2.5 kPa"
k0 = "1e-12 m^2"        # relaxed permeability, > 0 (default 1 m^2)
mu = "1 mPa s"          # pore-fluid viscosity, > 0 (default 1 Pa s)
L = "5 mm"              # relaxed sample length, > 0 (default 1 m)
# area = "1 cm^2"       # the piston's area, > 0: results then give the force on the
                        # piston and the volume expelled (default: per unit area)

[model]
# One of the paper's five models (Sec. III.A): linear, nonlinear-k0,
# nonlinear-kKC, intermediate-k0, intermediate-kKC. Or give its parts:
#   elasticity = "hencky"      # the paper's "linear" or "hencky", or the laws labs
#                              # fit: "neo-hookean", "holmes-mow"
#   permeability = "kozeny-carman"   # the paper's "constant" or "kozeny-carman",
#                              # or "exponential" (Lai-Mow), "holmes-mow"
#   kinematics = "exact"       # or "linear" (linear poroelasticity)
# The lab laws' shape parameters [-], >= 0, are keys here too (default: the
# illustrative values shown, to be fitted or given):
#   beta = 0.25    # elasticity = "holmes-mow": exponential stiffening
#   kappa = 2.0    # permeability = "holmes-mow": power-law exponent
#   m_k = 1.5      # permeability = "holmes-mow" or "exponential": strain dependence
# and the soils' void-ratio laws' (in the material's state; [soil] below makes
# them from a soil's curves): elasticity = "log-void-ratio" (Cc = 0.5, the
# compression index), "power-void-ratio" (B = -0.2, < 0) or
# "recompression-void-ratio" (Cc = 0.5, Cr = 0.05, ratio = 2.0: the past maximum
# stress over the present one); permeability = "log-conductivity" (Ck = 0.5) or
# "power-conductivity" (D = 4.0).
name = "nonlinear-kKC"

[problem]
# "consolidation": the effective stress `load` at the free edge, ambient
#     pressure at both edges (paper Sec. IV);
# "fluid-driven": a throughflow driven by exactly one of `pressure_drop`
#     (p(delta) - p(L)) and `flux` (the volume flux q), with an optional
#     `load` at the free edge (default 0) (Sec. V), e.g.
#       type = "fluid-driven"
#       pressure_drop = "3 kPa"       # or: flux = "2 um/s"
type = "consolidation"
# A load is a constant ("-5 kPa", applied as a step at t = 0+), a ramp from
# `start` (default 0) to `end` over `duration`, or a table of [time, value]
# points from t = 0, joined by straight lines; the last value is held, e.g.
#   load = { type = "table", points = [["0 s", 0], ["5 s", "-5 kPa"], ["20 s", "-2 kPa"]] }
load = { type = "ramp", start = "0 kPa", end = "-5 kPa", duration = "2 s" }
# Stress relaxation: instead of `load`, impose the free edge's displacement (a
# ramp or a table from 0: a saturated sample cannot be displaced instantly);
# the load is then the reaction at the piston, e.g.
#   displacement = { type = "ramp", end = "0.1 mm", duration = "100 s" }
# Where the fluid leaves a consolidating sample: "both" faces (the paper's) or
# the "piston" only, over an impermeable wall.
drainage = "both"
# A laboratory protocol instead of one load: [[protocol]] segments in order,
# each from the state the previous one reached (step, ramp, hold, sine; a
# segment names its control, `load` or `displacement`), with [problem] then
# holding only the drainage, e.g. relaxation then unloading:
#   [[protocol]]
#   type = "ramp"
#   displacement = "0.1 mm"
#   over = "100 s"
#   [[protocol]]
#   type = "hold"
#   duration = "2000 s"
#   [[protocol]]
#   type = "ramp"
#   load = "0 Pa"
#   over = "100 s"
#   # also: type = "step" with `load`; type = "sine" with `load` or
#   # `displacement` (the amplitude), `frequency` [rad/s] and `cycles`
# A soil layer in geotechnical terms: a [soil] section instead of [material]
# and [model] (stresses compression positive, as geotechnics gives them), and a
# surcharge from its stress to `final`, drained at "both" faces or the "top":
#   [soil]
#   stress = "40 kPa"           # the layer's initial effective stress
#   height = "10 m"
#   specific_gravity = 2.78     # optional: under its own weight
#   unit_weight_water = "9.81 kN/m^3"   # (the default; viscosity = "1 mPa s")
#   compression = { law = "log", Cc = 1.0, e_ref = 2.70, sigma_ref = "40 kPa" }
#   # (with its recompression: Cr = 0.1, and preconsolidation = "80 kPa")
#   conductivity = { law = "log", K_ref = "2e-8 m/s", e_ref = 4.30, Ck = 1.30 }
#   # or { law = "power", A = 2.0, B = -0.2, Z = "1 kPa" } and
#   # { law = "power", C = "1e-9 m/s", D = 4.0 }
#   [problem]
#   type = "surcharge"
#   initial = "40 kPa"          # optional: the [soil]'s stress
#   final = "440 kPa"
#   drainage = "both"           # or "top"
# or the [soil]'s material filled at a rate (its stress the deposit's, its height
# the thickness filled, no specific_gravity there; it runs on its own nodes):
#   [problem]
#   type = "filling"
#   rate = "5 m/year"
#   specific_gravity = 2.65     # the grains', > 1: the weight
#   drainage = "top"            # the base impermeable, or "both"
# or an oedometer test of the [soil] as a sample, stage by stage from rest (with its
# recompression; no t_end or times then: each stage has `points` outputs in log time):
#   [problem]
#   type = "oedometer"
#   stages = [["50 kPa", "1 day"], ["100 kPa", "1 day"], ["50 kPa", "1 day"]]
#   drainage = "both"           # or "top"
#   points = 40                 # optional; and first = 1e-4 of each stage's duration
# A cylinder or a sphere of the [material] (poromech.config.radial; its run takes nodes,
# rtol and atol, or method = "finite-volume" with cells): Cryer's sphere,
#   [problem]
#   type = "sphere"
#   load = "-3 kPa"             # the total radial stress at the drained surface
#   radius = "5 mm"             # optional: the material's L
# a disc between frictionless platens (a displacement, or a load: creep),
#   type = "unconfined"
#   displacement = { type = "ramp", end = "0.1 mm", duration = "2 s" }
#   thickness = "1 mm"
# a solid sphere or cylinder swelling after a step of its bath's pressure,
#   type = "swelling"
#   geometry = "cylinder"       # or "sphere"
#   bath_pressure = "500 Pa"    # positive swells, negative dries
#   axial = "free"              # a cylinder free to lengthen, or "fixed"
# or the injection from a cavity at a flux, from rest,
#   type = "cavity"
#   geometry = "sphere"
#   inner = "1 mm"              # the cavity's radius (radius: the outer one)
#   flux = "1e-7 m/s"
#   outer = "free"              # the outer surface free, or "fixed"

[run]
t_end = "20 s"          # final time, > 0 (default: the poroelastic time
                        # T_pe = mu L^2/(k0 M), here 2.5 s)
# Output times: a list of times within [0, t_end], such as ["0 s", "1 s", "10 s"],
# or t = 0 and `count` times spaced "log" from `first` to t_end, or `count`
# times spaced "linear" from 0 to t_end
# (default: spacing = "log", count = 200, first = 1e-4 t_end).
times = { spacing = "log", count = 100, first = "10 ms" }
method = "engine"       # the engine (the default, as for every entry point):
                        # Chebyshev collocation, to an accuracy `tol`
tol = 1e-6              # the accuracy asked of delta, q, the pressure drop and the
                        # load, relative, in [1e-10, 1e-2] (default 1e-6); the engine
                        # chooses its settings and writes its error estimate
# or, for experts and without an estimate, rtol and atol (atol in units of J) and
#   nodes = 64          # the Chebyshev intervals, in [2, 512] (default: the engine's)
# With method = "finite-volume" (the paper's moving grid), instead of tol:
#   cells = 200         # finite-volume cells, >= 3 (default 500)
#   rtol = 1e-6         # relative tolerance of the time integration, > 0 (default 1e-6)
#   atol = 1e-8         # absolute tolerance, in porosity (and L for delta), > 0
#                       # (default 1e-8)

[output]
# File names relative to the folder of this file (default: named after it).
netcdf = "study.nc"             # the solution
inputs = "study.inputs.toml"    # the resolved inputs

# A [sweep] table turns the file into a parameter sweep, run by
#
#     poromech sweep study.toml
#
# (`poromech run` still runs the single case above). Each point is the case
# above with the swept parameters changed: the material, the model and the
# constant loads above are the defaults of every point. A list is swept, a
# single value is held fixed; values may carry units, e.g.
#   [sweep]
#   task = "steady"             # "steady", "relaxation" or "dynamics"
#   executor = "auto"           # "auto" (default: here while cheap, else a pool),
#                               # "serial", "processes" or "dask"
#   workers = 2                 # with "processes" or "auto" (default: the usable cores)
#   # scheduler = "tcp://host:8786"   (with executor = "dask"; used with --allow-network)
#   store = "study-sweep"       # optional: the folder of finished points
#   [sweep.options]             # the task's options, e.g. for "dynamics":
#   #   times = [0.01, 0.1, 1.0]
#   [sweep.axes]
#   model = ["linear", "nonlinear-k0", "nonlinear-kKC"]
#   load = ["-1 kPa", "-2 kPa", "-5 kPa"]
#   [sweep.fixed]               # optional: parameters held fixed
#   phi0 = 0.3

# A [fit] table fits the parameters of the [model] above to measured data, run by
#
#     poromech fit study.toml
#
# (`poromech run` still runs the single case above). [material] and [model] give
# the starting values of the free parameters and the values of the others, and
# [problem] the loading of the tests. Each data file is one test, a CSV file in
# this file's folder whose header names the columns with their units in brackets:
# "t [s]" and one of "delta [mm]", "load [kPa]", "flux [um/s]",
# "pressure_drop [kPa]" (optionally "sigma [mm]", each point's noise; a file
# without t is a steady test). After the fit, the report (study.fit.md, and
# study.fit.html with the figure) and a run file at the fitted values
# (study.fitted.toml) are written beside this file, e.g.
#   [fit]
#   data = ["creep.csv"]        # or a test with its own loading, the keys of
#                               # [problem]: { file = "creep-2.csv", load = "-10 kPa" }
#   free = ["M", "k0"]          # or phi0, mu, L, poisson, and beta, kappa, m_k
#   bounds = { k0 = ["1e-14 m^2", "1e-10 m^2"] }   # optional; inf = no bound
#   profile = false             # true: 95% intervals from the profile likelihood
#   compare = ["linear", "nonlinear-k0"]   # optional: rank these too ("all": five)
#   criterion = "aic"           # the ranking's criterion, or "bic"
#   search = "multistart"       # optional global first stage, or "differential-evolution"
#   seed = 1                    # of the global stage
#   method = "engine"       # the forward runs' method (or "finite-volume")
#   cells = 60                  # their cells on the finite volumes (alone: that method)
#   rtol = 1e-5                 # and their tolerance (default 1e-5)
#   observed = "delta"          # the measured column, if a file has several
#   report = "study"            # the outputs' names (default: this file's)
#   posterior = { walkers = 32, steps = 2000, seed = 0 }   # optional: sample the
#                               # posterior after the fit (study.posterior.md, .nc);
#                               # not with samples
# A population fit (pm.fit_population): instead of data, a table per sample, with
# its data, its own L, phi0 or area, and its levels of the covariates (no compare,
# search, seed, profile or posterior beside it); written to study.population.md and
# study.population.html:
#   covariates = ["bath"]       # optional: sample keys that shift the population
#   pooling = { M = "partial", k0 = "shared" }   # or "per-sample"; default partial
#   samples = { plug1 = { data = ["plug1.csv"], L = "1.1 mm", bath = "0.15 M" } }
#                               # or a table [fit.samples.plug1] for each sample, or
#                               # "samples.csv": a row per sample, columns sample,
#                               # data (files split by ;), "L [mm]", phi0, area, bath
"""


def template() -> str:
    """A commented example run file, showing every section and key (``poromech init``)."""
    return _TEMPLATE

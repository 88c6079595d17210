"""Hostile-but-fair calls that once gave a wrong number, a bare traceback or no answer
(the findings of the lab-data issue, by number): each now gives a clear error or the
right answer."""

import warnings
from dataclasses import dataclass

import numpy as np
import pytest

import poromech as pm
from poromech import config
from poromech.config import RunFileError

MODEL = pm.model("nonlinear-kKC")
CREEP = pm.Consolidation(-0.5)


# --- 9: the relaxed porosity within 1e-6 of 0 or 1 ------------------------------------------


@pytest.mark.parametrize("phi0", [5e-324, 1e-7, 1 - 1e-12, 1 - 1e-15])
def test_9_a_porosity_too_close_to_0_or_1_is_refused_naming_the_range(phi0):
    with pytest.raises(ValueError, match=r"phi0 must lie in \(1e-06, 1 - 1e-06\)"):
        pm.model("nonlinear-kKC", phi0=phi0)


def test_9_the_range_s_ends_are_computed():
    for phi0 in (2e-6, 1 - 2e-6):
        load = -0.5 * min(phi0, 0.5)  # within the compressive limit, ln(1 - phi0) M
        steady = pm.steady_state(pm.model("nonlinear-kKC", phi0=phi0), pm.Consolidation(load))
        assert np.isfinite(steady.delta) and 0 < steady.delta < 1
        assert np.all((steady.fields.phi > 0) & (steady.fields.phi < 1))


# --- 12: unbounded or unchecked arguments ----------------------------------------------------


@pytest.mark.parametrize("method", ["engine", "finite-volume"])
@pytest.mark.parametrize("atol", [1e300, 1.0, 0.011])
def test_12_an_absolute_tolerance_as_large_as_the_solution_is_refused(method, atol):
    with pytest.raises(ValueError, match=r"atol must be > 0 and at most 0.01 .* got"):
        pm.solve(MODEL, CREEP, 1.0, [1.0], atol=atol, method=method)


def test_12_the_largest_absolute_tolerance_runs():
    assert pm.solve(MODEL, CREEP, 1.0, [1.0], atol=1e-2, rtol=1e-3).success


@pytest.mark.parametrize("nodes", [513, 2000, 10**6])
def test_12_more_nodes_than_the_engine_takes_are_refused_before_any_work(nodes):
    with pytest.raises(ValueError, match=rf"nodes must be an integer in \[2, 512\], got {nodes}"):
        pm.solve(MODEL, CREEP, 1.0, nodes=nodes)


@pytest.mark.parametrize(
    "call",
    [
        lambda: pm.solve("nonlinear-kKC", CREEP, 1.0),
        lambda: pm.steady_state("nonlinear-kKC", CREEP),
        lambda: pm.relaxation_time("nonlinear-kKC", CREEP),
    ],
)
def test_12_a_model_s_name_for_a_model_says_how_to_make_one(call):
    with pytest.raises(ValueError, match=r"got the string 'nonlinear-kKC': make it with"):
        call()


def test_12_an_unknown_name_for_a_model_lists_the_names():
    with pytest.raises(ValueError, match=r"the models by name are linear, "):
        pm.solve("gel", CREEP, 1.0)


@pytest.mark.parametrize("problem", [{"load": -0.5}, -0.5, None])
def test_12_a_problem_that_is_not_one_is_named(problem):
    with pytest.raises(ValueError, match=r"problem must be a poromech problem .* got "):
        pm.solve(MODEL, problem, 1.0)


@pytest.mark.parametrize(
    "text",
    [
        "a = " + "[" * 100_000 + "]" * 100_000,
        "[material]\nphi0 = " + "{x = " * 5000 + "1" + "}" * 5000,
        "[material]\nphi0 = " + "[" * 900 + "1" + "]" * 900,
    ],
    ids=["arrays in the parser", "tables in the parser", "arrays in the checks"],
)
def test_12_deeply_nested_toml_is_a_run_file_error(text):
    with pytest.raises(RunFileError, match=r"nest at most a few hundred deep"):
        config.loads(text, source="deep.toml")


# --- 8: a horizon shorter than the methods resolve --------------------------------------------


@pytest.mark.parametrize("method", ["engine", "finite-volume"])
@pytest.mark.parametrize("t_end", [1e-300, 1e-12, 5e-9])
def test_8_a_run_shorter_than_1e_8_t_pe_is_refused(method, t_end):
    """At 1e-9 T_pe both methods' deflections were 8-17 % off, at 1e-300 T_pe nonsense,
    marked success."""
    with pytest.raises(ValueError, match=r"t_end = .* is below 1e-08 T_pe"):
        pm.solve(MODEL, CREEP, t_end, method=method)


@pytest.mark.parametrize("method", ["engine", "finite-volume"])
def test_8_early_runs_above_it_follow_the_similarity_solution(method):
    from poromech.engine import Lagrangian
    from poromech.engine.similarity import EdgeLayer

    m = pm.model("linear")
    layer = EdgeLayer(Lagrangian(m), float(Lagrangian(m).v_of_stress(-0.5)))
    t = 1e-6 * m.material.T_pe
    run = pm.solve(m, pm.Consolidation(-0.5), t, [t], method=method)
    similarity = 2 * layer.integral * np.sqrt(t)  # delta = 2 (1 - v_e) sqrt(t / pi) here
    assert run.delta[-1] == pytest.approx(similarity, rel=1e-3)


# --- 12: a user's law whose derivative is not its derivative --------------------------------


def test_12_a_law_whose_dstress_is_not_its_derivative_is_refused():
    """A user's law with dstress 10x its true derivative was accepted (the methods then
    differed by 12 %)."""
    from poromech.laws import Hencky, KozenyCarman
    from poromech.models import Model

    class TenfoldStiffness(Hencky):
        def dstress(self, J, material):
            return 10.0 * super().dstress(J, material)

    class SlackPermeability(KozenyCarman):
        def dk(self, phi, material):
            return 0.5 * super().dk(phi, material)

    mat = pm.Material(phi0=0.5)
    with pytest.raises(
        ValueError, match=r"elasticity law .* gives dstress = .* \(central differences\)"
    ):
        Model(mat, TenfoldStiffness(), KozenyCarman())
    with pytest.raises(
        ValueError, match=r"permeability law .* gives dk = .* \(central differences\)"
    ):
        Model(mat, Hencky(), SlackPermeability())
    for name in pm.MODELS:  # the shipped laws pass, at the porosities' ends too
        for phi0 in (2e-6, 0.5, 1 - 2e-6):
            pm.model(name, phi0=phi0)


def test_12_a_load_table_of_more_corners_than_a_run_takes_is_refused_at_once():
    """A 200,001-point load table ran for minutes; now refused before any integration."""
    from poromech.solver import MAX_CORNERS

    n = 2 * MAX_CORNERS + 1
    t = np.linspace(0.0, 1.0, n)
    problem = pm.Consolidation(pm.Table(tuple(t), tuple(-0.3 * np.minimum(t / 0.1, 1.0))))
    with pytest.raises(ValueError, match=r"corners before t_end .* more than a run takes"):
        pm.solve(pm.model("linear"), problem, 1.0)
    short = pm.Consolidation(pm.Table((0.0, 0.1, 1.0), (0.0, -0.3, -0.3)))
    assert pm.solve(pm.model("linear"), short, 1.0, [1.0]).success


@pytest.mark.parametrize("phi0", [2e-6, 0.3, 0.8, 1 - 2e-6])
def test_12_every_shipped_law_passes_the_derivative_check_it_is_spared(phi0, monkeypatch):
    """The models skip the check for the shipped laws (its cost in every fit's models); here
    it runs on each, so that sparing them stays true."""
    from poromech import models
    from poromech.laws import ELASTICITY, PERMEABILITY

    monkeypatch.setattr(models, "_SHIPPED", frozenset())
    mat = pm.Material(phi0=phi0, M=3.0, k0=2.0)
    for elasticity in ELASTICITY.values():
        for permeability in PERMEABILITY.values():
            models.Model(mat, elasticity(), permeability())  # raises where one is not


def test_8_the_finite_volumes_default_tolerances_scale_with_the_solid_fraction():
    """At phi0 = 0.999 the unscaled rtol = 1e-6 left the steady state 2e-4 off (100 cells)."""
    from poromech.solving.options import DEFAULT_RTOL, finite_volume_tolerances

    model = pm.model("nonlinear-kKC", phi0=0.999)
    problem = pm.FluidDriven(pressure_drop=0.5)
    run = pm.solve(model, problem, 5.0, t_eval=[5.0], method="finite-volume", cells=100)
    exact = pm.steady_state(model, problem).delta
    assert abs(run.delta[-1] - exact) < 2e-5 * exact
    assert finite_volume_tolerances(0.999, None, None)[0] == pytest.approx(DEFAULT_RTOL / 100)
    assert finite_volume_tolerances(0.5, None, None)[0] == DEFAULT_RTOL
    assert finite_volume_tolerances(0.999, 1e-3, 1e-4) == (1e-3, 1e-4)  # given: as given


@pytest.mark.parametrize("cells", [100, 200])
def test_8_near_a_limit_the_finite_volumes_estimate_their_error(cells):
    """At 0.999 dp_max they are first order, and said nothing; now they warn with an
    estimate within a factor of two of the true error (the exact steady state)."""
    model = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.FluidDriven(pressure_drop=0.999 * pm.max_values(model).pressure_drop)
    with pytest.warns(pm.AccuracyWarning, match="first order") as caught:
        run = pm.solve(model, problem, 20.0, t_eval=[20.0], method="finite-volume", cells=cells)
    exact = pm.steady_state(model, problem).delta
    true = abs(run.delta[-1] - exact) / exact
    message = str(caught[0].message)
    estimate = float(message.split(f"estimated error of delta on {cells} cells is ")[1].split()[0])
    assert 0.5 * true < estimate < 2 * true, (estimate, true)
    assert f"a run on {cells // 2})" in message and "method='engine'" in message


def test_8_away_from_the_limits_the_finite_volumes_do_not_warn():
    model = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.FluidDriven(pressure_drop=0.5 * pm.max_values(model).pressure_drop)
    with warnings.catch_warnings():
        warnings.simplefilter("error", pm.AccuracyWarning)
        pm.solve(model, problem, 2.0, t_eval=[2.0], method="finite-volume", cells=50)


@dataclass(frozen=True)
class Softening:
    """sigma' = M e exp(-e^2 / (2 w^2)), e = J - 1: its stress peaks at e = -w and e = w."""

    w: float = 0.3

    def stress(self, J, material):
        e = np.asarray(J, dtype=float) - 1.0
        return material.M * e * np.exp(-(e**2) / (2 * self.w**2))

    def lateral_stress(self, J, material):
        return 0.0 * np.asarray(J, dtype=float)

    def dstress(self, J, material):
        e = np.asarray(J, dtype=float) - 1.0
        return material.M * (1 - e**2 / self.w**2) * np.exp(-(e**2) / (2 * self.w**2))


def test_12_a_law_that_softens_in_compression_is_refused_saying_where():
    """It was taken, and a compression past its peak was said to close the pores at -0.125,
    a stress the law passes on its way (its peak is -0.18)."""
    with pytest.raises(ValueError, match=r"not monotone in compression.*at J = 0\.5") as info:
        pm.Model(pm.Material(phi0=0.5), Softening(), pm.laws.KozenyCarman())
    assert "(0.5, 1]" in str(info.value)
    # softening only where the pores are closed is no softening the model meets
    pm.Model(pm.Material(phi0=0.2), Softening(w=0.5), pm.laws.KozenyCarman())


def test_12_a_law_that_peaks_in_tension_names_its_largest_stress():
    """The message said "largest stress found = 0" for a law whose stress peaks at 0.18 M."""
    law = Softening(w=0.3)
    model = pm.Model(pm.Material(phi0=0.2), law, pm.laws.KozenyCarman())
    peak = 0.3 * np.exp(-0.5)  # at e = w
    with pytest.raises(ValueError, match="largest stress ") as info:
        pm.steady_state(model, pm.Consolidation(load=0.25))
    said = float(str(info.value).split("largest stress ")[1].split()[0])
    assert said == pytest.approx(peak, rel=1e-5)  # (printed to 6 digits)
    assert pm.steady_state(model, pm.Consolidation(load=0.9 * peak)).delta < 0


SWEEP_SCRIPT = """
import os
import poromech as pm


def where(x):
    return {{"pid": os.getpid()}}


{indent_guard}print("TOP LEVEL", os.getpid(), flush=True)
{indent_guard}ds = pm.sweep(where, x=[1, 2, 3, 4], executor="processes", workers=2, progress=False)
{indent_guard}print("POINTS", int((ds["error"] == "").sum()), flush=True)
{indent_guard}print("PIDS", *sorted({{int(p) for p in ds["pid"].values}}), flush=True)
"""


def pids(out: str) -> tuple[int, set[int]]:
    """The script's own process id and those its points ran in, from what it printed."""
    lines = out.splitlines()
    top = int(next(line for line in lines if line.startswith("TOP LEVEL")).split()[-1])
    ran = {int(p) for p in next(line for line in lines if line.startswith("PIDS")).split()[1:]}
    return top, ran


def run_script(tmp_path, guarded: bool):
    import os
    import subprocess
    import sys
    from pathlib import Path

    body = SWEEP_SCRIPT.format(indent_guard="    " if guarded else "")
    if guarded:
        body = body.replace('\n    print("TOP', '\nif __name__ == "__main__":\n    print("TOP', 1)
    script = tmp_path / ("guarded.py" if guarded else "unguarded.py")
    script.write_text(body)
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[2] / "src")
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    return subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, env=env, timeout=300
    )


@pytest.mark.slow
def test_6_an_unguarded_script_s_sweep_runs_in_its_process_and_says_why(tmp_path):
    """Its top-level code ran again in the process pool's server and workers, with a
    traceback from each; now the points run once, here, with a warning naming the line."""
    done = run_script(tmp_path, guarded=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("TOP LEVEL") == 1, done.stdout
    assert "POINTS 4" in done.stdout
    assert "unguarded.py:11 calls the sweep outside" in done.stderr
    assert "Traceback" not in done.stderr
    top, ran = pids(done.stdout)
    assert ran == {top}  # in the script's own process


@pytest.mark.slow
def test_6_a_guarded_script_s_sweep_runs_on_the_workers(tmp_path):
    done = run_script(tmp_path, guarded=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("TOP LEVEL") == 1 and "POINTS 4" in done.stdout
    assert "calls the sweep outside" not in done.stderr and "Traceback" not in done.stderr
    top, ran = pids(done.stdout)
    assert ran and top not in ran  # on the worker processes


def test_8_a_relaxation_time_too_near_a_limit_for_the_mode_names_the_methods_that_work():
    """At 0.999 q_max the spectral mode does not converge: its RuntimeError came from deep
    inside the engine's modes; it now names relaxation_time and the methods that converge."""
    model = pm.model("nonlinear-kKC", phi0=0.5)
    problem = pm.FluidDriven(flux=0.999 * pm.max_values(model).flux)
    with pytest.raises(RuntimeError, match=r"relaxation_time \(method='spectral'\).*'eigenvalue'"):
        pm.relaxation_time(model, problem)
    tau = pm.relaxation_time(model, problem, method="eigenvalue")
    below = pm.relaxation_time(model, pm.FluidDriven(flux=0.99 * pm.max_values(model).flux))
    assert tau > below > 0  # slower still, nearer the limit

"""Rich display in Jupyter: each object's ``_repr_html_`` and the tutorial notebook.

The HTML must be well formed (every tag closed in order, the figure valid SVG),
show the numbers the object holds with their units (the expected text is
computed here from the object, with the display's number of digits), escape
what the user wrote, and never run the solver.
"""

import dataclasses
import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

import poromech as pm
from poromech import display
from poromech.display.table import DIGITS, MAX_FIGURE_POINTS, thin
from poromech.laws import Hencky
from poromech.problems import Ramp, Table

ROOT = Path(__file__).resolve().parents[2]
TUTORIAL = ROOT / "examples" / "tutorial.md"
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "wbr"}
EVIL = "<script>alert('x')</script>"


def num(value) -> str:
    return f"{float(value):.{DIGITS}g}"


def in_si(value, si: str, scale: float, group: str) -> list[str]:
    """The cells of a value of an SI material: in SI units, and over its scale."""
    return [f"{num(value)} {si}", f"{num(value / scale)} {group}"]


class Page(HTMLParser):
    """Checks that tags balance and collects the table: caption and rows of cell texts."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.tags, self.rows, self.caption = [], [], [], ""
        self._cell = None

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag in VOID:
            return
        self.stack.append(tag)
        if tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th", "caption"):
            self._cell = []

    def handle_startendtag(self, tag, attrs):
        self.tags.append(tag)

    def handle_endtag(self, tag):
        assert self.stack, f"</{tag}> closes nothing"
        assert self.stack[-1] == tag, f"</{tag}> closes <{self.stack[-1]}>"
        self.stack.pop()
        if tag in ("td", "th"):
            self.rows[-1].append(" ".join("".join(self._cell).split()))
            self._cell = None
        elif tag == "caption":
            self.caption = " ".join("".join(self._cell).split())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def parse(text: str) -> Page:
    """The parsed display; fails unless every tag is closed in order."""
    page = Page()
    page.feed(text)
    page.close()
    assert page.stack == [], f"unclosed tags {page.stack}"
    svg = re.findall(r"<svg\b.*?</svg>", text, re.S)
    for part in svg:
        root = ET.fromstring(part)  # valid XML
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
    page.svg = svg
    return page


def cells(page: Page, label: str) -> list[str]:
    """The cells after the label of the row whose label starts with ``label``."""
    found = [row[1:] for row in page.rows if row and row[0].startswith(label)]
    assert len(found) == 1, f"{len(found)} rows labelled {label!r} in {page.rows}"
    return found[0]


# --- the objects shown -----------------------------------------------------------------------

SI = pm.Material(phi0=0.3, M="10 kPa", k0="1e-12 m^2", mu="1 mPa s", L="5 mm")


@pytest.fixture(scope="module")
def model():
    return pm.model("nonlinear-k0")


@pytest.fixture(scope="module")
def steady(model):
    return pm.steady_state(model, pm.FluidDriven(pressure_drop=0.5))


@pytest.fixture(scope="module")
def vector(model):
    return pm.steady_state(model, pm.FluidDriven(pressure_drop=np.linspace(0.1, 0.5, 5)))


@pytest.fixture(scope="module")
def si_steady():
    return pm.steady_state(pm.model("nonlinear-kKC", material=SI), pm.FluidDriven("2 kPa"))


@pytest.fixture(scope="module")
def run(model):
    return pm.solve(model, pm.Consolidation(-0.5), 0.1, np.linspace(0, 0.1, 11), cells=20)


@pytest.fixture(scope="module")
def si_run():
    m = pm.model("linear", material=SI)
    return pm.linear_solution(m, pm.Consolidation("-1 kPa"), np.linspace(0, 5, 21))


@dataclasses.dataclass(frozen=True)
class EvilLaw(Hencky):
    """Hencky's law under a name and a label that are markup."""

    name = EVIL
    label = "<b>bold</b> & co"


@pytest.fixture(scope="module")
def evil():
    return pm.Model(pm.Material(), EvilLaw(), pm.Constant(), name=EVIL)


def all_objects(request):
    names = ("model", "steady", "vector", "si_steady", "run", "si_run", "evil")
    objects = {n: request.getfixturevalue(n) for n in names}
    objects["material"] = pm.Material()
    objects["si_material"] = SI
    return objects


# --- well-formed, with the numbers ---------------------------------------------------------


@pytest.mark.parametrize(
    "name", ["material", "si_material", "model", "evil", "steady", "vector", "si_steady", "run"]
)
def test_each_display_is_balanced_html_with_a_table(request, name):
    obj = all_objects(request)[name]
    page = parse(obj._repr_html_())
    assert page.caption
    assert len(page.rows) >= 5
    assert all(len(row) >= 2 for row in page.rows)


def test_material_shows_its_parameters_and_scales_in_si():
    page = parse(SI._repr_html_())
    assert page.caption == "Material"
    assert cells(page, "relaxed porosity") == [num(SI.phi0)]
    assert cells(page, "oedometric modulus") == [f"{num(SI.M)} Pa"]
    assert cells(page, "Lamé parameter") == [f"{num(SI.Lambda)} Pa"]
    assert cells(page, "Poisson ratio") == [num(SI.poisson_ratio)]
    assert cells(page, "permeability") == [f"{num(SI.k0)} m2"]
    assert cells(page, "viscosity") == [f"{num(SI.mu)} Pa s"]
    assert cells(page, "length") == [f"{num(SI.L)} m"]
    assert cells(page, "time scale") == [f"{num(SI.T_pe)} s"]
    assert "dimensionless" not in SI._repr_html_()
    assert "dimensionless groups" in pm.Material()._repr_html_()


def test_model_shows_its_parts_and_limits(model):
    page = parse(model._repr_html_())
    assert page.caption == f"Model {model.name}"
    assert cells(page, "elasticity") == [model.elasticity.label]
    assert cells(page, "permeability") == [model.permeability.label]
    assert cells(page, "kinematics")[0].startswith(model.kinematics)
    assert cells(page, "paper's model") == [model.spec.name]
    assert cells(page, "relaxed porosity") == [num(model.phi0)]
    with np.errstate(divide="ignore"):
        closing = float(model.stress(0.0))
    assert cells(page, "pores close") == [f"{num(closing)} M"]
    tension = cells(page, "stable in tension")
    assert tension == [f"{num(model.max_stress)} M"]
    assert num(model.tension_limit_J) in [r[0] for r in page.rows if r[0].startswith("stable")][0]


def test_model_of_si_material_shows_si_and_the_papers_groups():
    m = pm.model("nonlinear-kKC", material=SI)
    page = parse(m._repr_html_())
    closing = float(m.stress(0.0))
    assert cells(page, "pores close") == in_si(closing, "Pa", SI.M, "M")
    assert cells(page, "material")[0].startswith(f"M = {num(SI.M)} Pa")


def test_steady_state_shows_its_numbers_in_the_papers_units(steady):
    page = parse(steady._repr_html_())
    assert page.caption == f"Steady state of {steady.model.name}"
    assert cells(page, "model") == [steady.model.name]
    assert cells(page, "problem") == ["fluid-driven, imposed pressure drop"]
    assert cells(page, "deflection") == [f"{num(steady.delta)} L"]
    assert cells(page, "flux") == [f"{num(steady.flux)} k0M/(μL)"]
    assert cells(page, "pressure drop") == [f"{num(steady.pressure_drop)} M"]
    assert cells(page, "applied stress") == [f"{num(steady.load)} M"]
    assert cells(page, "porosity at the free edge") == [num(steady.fields.phi[0])]
    assert cells(page, "porosity at the wall") == [num(steady.fields.phi[-1])]
    assert cells(page, "points") == [str(steady.fields.phi.size)]
    assert len(page.svg) == 1  # the porosity profile


def test_steady_state_of_si_material_shows_si_and_the_papers_groups(si_steady):
    s, mat = si_steady, si_steady.model.material
    page = parse(s._repr_html_())
    assert cells(page, "deflection") == in_si(s.delta, "m", mat.L, "L")
    assert cells(page, "pressure drop") == in_si(s.pressure_drop, "Pa", mat.M, "M")
    assert cells(page, "flux") == in_si(s.flux, "m/s", mat.flux_scale, "k0M/(μL)")
    assert "SI units" in s._repr_html_()


def test_vectorised_steady_state_shows_the_first_and_last_values(vector):
    page = parse(vector._repr_html_())
    assert cells(page, "loads") == [str(vector.delta.size)]
    shown = cells(page, "deflection")[0]
    d = vector.delta
    assert shown == f"{num(d[0])}, {num(d[1])}, {num(d[2])}, …, {num(d[-1])} ({d.size} values) L"
    assert cells(page, "applied stress") == [f"{num(0.0)} (all {d.size} values) M"]
    assert len(page.svg) == 1


def test_solution_shows_the_run_and_its_end(run):
    page = parse(run._repr_html_())
    assert page.caption == f"Solution of {run.model.name}"
    assert cells(page, "status") == ["success"]
    assert not any(row[0] == "message" for row in page.rows)
    assert cells(page, "method") == [f"finite volume, {run.cells} cells"]
    assert cells(page, "output times") == [str(run.t.size)]
    assert cells(page, "time") == [f"{num(run.t[0])} … {num(run.t[-1])} Tpe"]
    assert cells(page, "final deflection") == [f"{num(run.delta[-1])} L"]
    assert cells(page, "final flux") == [f"{num(run.flux[-1])} k0M/(μL)"]
    assert cells(page, "final pressure drop") == [f"{num(run.pressure_drop[-1])} M"]
    assert cells(page, "applied stress") == [f"{num(run.problem.load)} M"]
    assert cells(page, "work") == [f"{run.nfev} evaluations, {run.njev} Jacobians, {run.nlu} LU"]
    assert len(page.svg) == 1  # delta(t)
    assert "<path" in page.svg[0]


def test_analytic_solution_in_si_units(si_run):
    s, mat = si_run, si_run.model.material
    page = parse(s._repr_html_())
    assert cells(page, "method") == [f"analytic series, {s.x.shape[-1]} points"]
    assert cells(page, "time") == [
        f"{num(s.t[0])} … {num(s.t[-1])} s",
        f"{num(s.t[0] / mat.T_pe)} … {num(s.t[-1] / mat.T_pe)} Tpe",
    ]
    assert cells(page, "final deflection") == in_si(s.delta[-1], "m", mat.L, "L")
    assert cells(page, "final flux") == in_si(s.flux[-1], "m/s", mat.flux_scale, "k0M/(μL)")
    assert not any(row[0] == "work" for row in page.rows)  # no evaluations to report


def test_failed_solution_shows_its_message_escaped(run):
    failed = dataclasses.replace(run, success=False, message="step size <b>too small</b> & more")
    text = failed._repr_html_()
    page = parse(text)
    assert cells(page, "status") == ["failed"]
    assert cells(page, "message") == [failed.message]
    assert "<b>" not in text


def test_loads_that_vary_in_time_are_described():
    ramp = pm.FluidDriven(pressure_drop=Ramp(0.0, 0.3, 0.1), load=-0.1)
    page = parse(display.table("loads", display.load_rows(ramp, pm.Material())))
    r = ramp.pressure_drop
    assert cells(page, "pressure drop") == [
        f"ramp {num(r.start)} → {num(r.end)} M over {num(r.duration)} Tpe"
    ]
    assert cells(page, "applied stress") == [f"{num(ramp.load)} M"]
    table = pm.Consolidation(Table((0.0, 1.0, 2.0), (0.0, -0.2, -0.4)))
    page = parse(display.table("loads", display.load_rows(table, SI)))
    assert cells(page, "applied stress") == [f"table of 3 points, {num(-0.4)} Pa from {num(2.0)} s"]

    def squeeze(t):
        return -0.1 * t

    page = parse(display.table("loads", display.load_rows(pm.Consolidation(squeeze), SI)))
    assert cells(page, "applied stress") == ["a function of time: squeeze"]
    assert cells(parse(display.table("x", display.load_rows(None, SI))), "problem")[0].startswith(
        "not known"
    )


# --- escaping ------------------------------------------------------------------------------


def test_user_text_is_escaped_everywhere(evil):
    state = pm.steady_state(evil, pm.Consolidation(-0.2))
    run = pm.solve(evil, pm.Consolidation(-0.2), 0.01, np.linspace(0, 0.01, 3), cells=10)
    for obj in (evil, state, run):
        text = obj._repr_html_()
        page = parse(text)
        assert "<script" not in text.lower() and "<b>" not in text
        assert "&lt;script&gt;" in text
        assert EVIL in page.caption
    page = parse(evil._repr_html_())
    assert cells(page, "elasticity") == [f"{EvilLaw.label} (user-defined)"]
    assert cells(page, "paper's model") == ["none (other parts)"]


@dataclasses.dataclass(frozen=True)
class PowerLaw:
    """A user permeability law with a parameter of its own."""

    n: float = 3.0
    label = "power law"

    def k(self, phi, material):
        return material.k0 * (np.asarray(phi) / material.phi0) ** self.n

    def dk(self, phi, material):
        return self.n * material.k0 * np.asarray(phi) ** (self.n - 1) / material.phi0**self.n


def test_a_user_law_shows_its_parameters():
    m = pm.Model(pm.Material(), Hencky(), PowerLaw(n=2.5))
    page = parse(m._repr_html_())
    assert cells(page, "permeability") == [f"power law {PowerLaw(n=2.5)!r} (user-defined)"]
    assert cells(page, "elasticity") == [Hencky.label]
    assert page.caption == f"Model {m.name}"


def test_table_escapes_cells_and_keeps_html_markup():
    text = display.table("<t>", [("<a>", "1 < 2"), (display.Html("<i>x</i>"), "&")], note="<n>")
    page = parse(text)
    assert page.caption == "<t>"
    assert page.rows == [["<a>", "1 < 2"], ["x", "&"]]
    assert "<i>x</i>" in text and "&lt;n&gt;" in text


# --- cheap: no solve, no matplotlib where no figure -----------------------------------------


def test_display_never_solves(request, monkeypatch):
    objects = all_objects(request)
    fresh = pm.model("nonlinear-kKC", phi0=0.3)  # its tension limit not computed yet

    def refuse(*args, **kwargs):
        raise AssertionError("display ran a solver")

    for target in (
        "poromech.solve",
        "poromech.solver.solve",
        "poromech.steady_state",
        "poromech.steady.steady_state",
        "poromech.steady.state.steady_state",
        "poromech.max_values",
        "poromech.steady.max_values",
        "poromech.steady.state.max_values",
        "poromech.linear_solution",
        "poromech.linear.linear_solution",
    ):
        monkeypatch.setattr(target, refuse)
    for obj in [*objects.values(), fresh]:
        parse(obj._repr_html_())


def test_without_matplotlib_the_table_is_shown_alone(steady, run, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    for obj in (steady, run):
        page = parse(obj._repr_html_())
        assert page.svg == [] and "svg" not in page.tags
        assert cells(page, "model")[0].startswith(obj.model.name)


IMPORT_PROBE = """
import json, sys
import numpy as np
import poromech as pm
after_import = "poromech.display" in sys.modules
m = pm.model("nonlinear-k0")
m._repr_html_(), m.material._repr_html_()
tables_only = "matplotlib" in sys.modules
pm.steady_state(m, pm.Consolidation(-0.1))._repr_html_()
print(json.dumps({"display": after_import, "mpl_for_tables": tables_only,
                  "pyplot": "matplotlib.pyplot" in sys.modules,
                  "mpl_for_figure": "matplotlib" in sys.modules}))
"""


def test_display_keeps_imports_light():
    """import poromech loads no display; a table loads no matplotlib; a figure no pyplot."""
    run = subprocess.run(
        [sys.executable, "-c", IMPORT_PROBE], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout.strip().splitlines()[-1])
    assert report == {
        "display": False,
        "mpl_for_tables": False,
        "pyplot": False,
        "mpl_for_figure": True,
    }


def test_long_series_are_thinned_for_the_figure():
    keep = thin(10 * MAX_FIGURE_POINTS + 7)
    assert len(keep) <= MAX_FIGURE_POINTS
    assert keep[0] == 0 and keep[-1] == 10 * MAX_FIGURE_POINTS + 6
    assert np.all(np.diff(keep) > 0)
    assert list(thin(5)) == [0, 1, 2, 3, 4]


def test_values_of_arrays():
    assert display.values(0.5) == num(0.5)
    assert display.values(np.array([1.0, 2.0])) == f"{num(1)}, {num(2)} (2 values)"
    assert display.values(np.ones((2, 3))) == f"{num(1)} (all 2×3 values)"
    assert display.values(np.arange(5.0)).endswith(f"…, {num(4)} (5 values)")


# --- the tutorial notebook -----------------------------------------------------------------

NOTEBOOK_PACKAGES = ("jupytext", "nbclient", "nbformat", "ipykernel")


def html_outputs(cell) -> list[str]:
    return [
        out["data"]["text/html"]
        for out in cell.get("outputs", [])
        if "text/html" in out.get("data", {})
    ]


@pytest.mark.slow
def test_the_tutorial_notebook_executes(tmp_path, monkeypatch):
    """jupytext makes a notebook of examples/tutorial.md; an ipykernel kernel runs it all."""
    for name in NOTEBOOK_PACKAGES:
        pytest.importorskip(name, reason=f"{name} runs the notebook: pip install -e '.[test]'")
    import jupytext
    from nbclient import NotebookClient

    monkeypatch.delenv("MPLBACKEND", raising=False)  # the kernel draws inline, as in Jupyter
    monkeypatch.setenv("JUPYTER_RUNTIME_DIR", str(tmp_path / "runtime"))
    monkeypatch.setenv("IPYTHONDIR", str(tmp_path / "ipython"))
    notebook = jupytext.read(TUTORIAL)
    code = [c for c in notebook.cells if c.cell_type == "code"]
    assert len(code) >= 8
    client = NotebookClient(
        notebook,
        timeout=120,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()  # raises CellExecutionError, naming the cell, if any cell fails
    for cell in code:
        assert not [o for o in cell.outputs if o.output_type == "error"], cell.source
    shown = {c.source.strip().splitlines()[-1]: html_outputs(c) for c in code}
    for last_line in ("model", "state", "sweep", "run", "gel"):
        (text,) = shown[last_line]
        assert 'class="poromech-repr"' in text, last_line
        parse(text)
    assert "<svg" in shown["run"][0] and "<svg" in shown["state"][0]
    assert "Solution of nonlinear-k0" in shown["run"][0]
    images = [o for c in code for o in c.outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 2  # the two plots, drawn inline


# --- protocols and displacement control --------------------------------------------------------


def test_a_protocol_shows_its_segments_in_order_with_units():
    p = pm.Protocol(
        pm.RampTo(displacement=0.1, over=0.2),
        pm.Hold(2.0),
        pm.Step(load=-0.3),
        pm.Oscillate(load=0.01, frequency=3.0, cycles=2),
        drainage="piston",
    )
    page = parse(p._repr_html_())
    assert page.caption == "Protocol"
    assert cells(page, "drainage") == ["through the piston only"]
    assert cells(page, "segment 1") == [
        f"ramp the displacement to {num(0.1)} L over {num(0.2)} Tpe"
    ]
    assert cells(page, "segment 2") == [f"hold for {num(2.0)} Tpe"]
    assert cells(page, "segment 3") == [f"step the load to {num(-0.3)} M"]
    assert cells(page, "segment 4") == [
        f"oscillate the load by {num(0.01)} M at ω = {num(3.0)} rad/Tpe, {num(2)} cycles"
    ]
    assert cells(page, "duration")[0].startswith(num(p.duration))
    step = parse(pm.Step(load=-1.0)._repr_html_())
    assert step.caption == "Step" and cells(step, "segment") == [f"step the load to {num(-1.0)} M"]


def test_runs_of_protocols_and_displacements_display_their_loading(model):
    p = pm.Protocol(pm.RampTo(displacement=0.05, over=0.1), pm.Hold(0.2))
    run = pm.solve(model, p, 0.3, t_eval=[0.1, 0.3], cells=30)
    page = parse(run._repr_html_())
    assert cells(page, "problem") == ["a protocol of 2 segments, drained through both faces"]
    assert cells(page, "segment 2") == [f"hold for {num(0.2)} Tpe"]
    relax = pm.Consolidation(displacement=pm.RampHold(0.05, 0.1), drainage="piston")
    run = pm.solve(model, relax, 0.3, t_eval=[0.1, 0.3], cells=30)
    page = parse(run._repr_html_())
    assert cells(page, "problem") == [
        "consolidation under an imposed displacement, drained through the piston only"
    ]
    assert cells(page, "imposed displacement") == [
        f"ramp 0 → {num(0.05)} L over {num(0.1)} Tpe, then held"
    ]


def test_the_paper_scale_is_the_materials_own():
    from poromech.display import is_default_scale

    assert pm.Material().is_paper_scale and is_default_scale(pm.Material())
    for changed in ({"M": 2.0}, {"L": 0.5}, {"k0": 3.0}, {"mu": 1e-3}):
        assert not pm.Material(**changed).is_paper_scale
    assert pm.Material(phi0=0.3, poisson=0.1).is_paper_scale  # (only the scales count)

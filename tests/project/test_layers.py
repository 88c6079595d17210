"""The package's layers hold, read from the code's own imports (module- and function-level).

From the bottom (docs/development.md, "Project layout"): the physics (laws, material,
models, problems with their histories and protocols, fields, units), the results, the exact
solutions every method is checked against (steady states, the linear series), the solve
layer (option rules, step driver, state, errors, checks, accuracy), the methods (engine,
finite volumes: peers that never import each other), the dispatch ``solve``, the analysis
built on solves (relaxation times, cyclic tests), fitting, and the presentation (display,
plot, config, sweep, reproduce, explore, cli). No module imports a layer above its own,
except the hooks that draw a result (``_repr_html_`` into ``display``, ``plot`` into
``plot``).
"""

import ast
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGE = SRC / "poromech"

#: The layers from the bottom, each a list of module prefixes (the longest prefix decides).
LAYERS = [
    (
        "physics",
        [
            "_validate",
            "_files",
            "units",
            "laws",
            "material",
            "models",
            "soil",
            "problems",
            "fields",
        ],
    ),
    ("results", ["results"]),
    ("exact solutions", ["steady", "linear"]),
    ("solve layer", ["solving"]),
    ("methods", ["engine", "finite_volume"]),
    ("dispatch", ["solver", "batch"]),
    ("analysis", ["analysis"]),
    ("fitting", ["fitting"]),
    ("presentation", ["display", "plot", "config", "sweep", "reproduce", "explore", "cli"]),
    ("package", ["__init__", "__main__"]),
]
#: The hooks that draw a result, by function name: allowed to import presentation.
HOOKS = {"_repr_html_": "display", "plot": "plot"}
#: Names any module may read from the package itself: its version, set before any
#: submodule is imported.
PACKAGE_FACTS = {"poromech.__version__"}
#: The most modules at the top of the package (__init__ and __main__ not counted).
MAX_TOP_MODULES = 10


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {module_name(p) for p in PACKAGE.rglob("*.py")}


def imports(path: Path):
    """(imported module, line, enclosing top-level function or None) for each import of
    poromech in ``path``, relative imports resolved, names imported from a package counted
    as its submodules where they are modules."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []

    def visit(node, function):
        for child in ast.iter_child_nodes(node):
            inner = function
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                inner = child.name if function is None else function
            if isinstance(child, ast.Import):
                found.extend((a.name, child.lineno, inner) for a in child.names)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")[: len(package.split(".")) - child.level + 1]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module or ""
                found.extend((f"{target}.{a.name}", child.lineno, inner) for a in child.names)
            visit(child, inner)

    visit(ast.parse(path.read_text(encoding="utf-8")), None)
    return [
        (_module(t), line, f)
        for t, line, f in found
        if t.split(".")[0] == "poromech" and t not in PACKAGE_FACTS
    ]


def _module(target: str) -> str:
    while target not in MODULES and "." in target:
        target = target.rpartition(".")[0]
    return target


def layer(module: str) -> tuple[int, str]:
    inside = module.split(".", 1)[1] if "." in module else "__init__"
    best = None
    for i, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if inside == prefix or inside.startswith(prefix + "."):
                if best is None or len(prefix) > len(best[1]):
                    best = (i, prefix)
    if best is None:
        raise AssertionError(f"module {module} is in no layer: add it to LAYERS")
    return best


def edges():
    for path in sorted(PACKAGE.rglob("*.py")):
        source = module_name(path)
        for target, line, function in imports(path):
            yield source, target, line, function


def test_every_module_is_in_a_layer():
    for module in MODULES:
        layer(module)


def test_no_module_imports_a_layer_above_its_own():
    upward = []
    for source, target, line, function in edges():
        (low, _), (high, prefix) = layer(source), layer(target)
        if high > low and not (function in HOOKS and prefix == HOOKS[function]):
            upward.append(f"{source}:{line} ({function or 'module level'}) imports {target}")
    assert not upward, "imports upward:\n" + "\n".join(upward)


@pytest.mark.parametrize(
    "method, other", [("engine", "finite_volume"), ("finite_volume", "engine")]
)
def test_the_methods_stand_alone(method, other):
    """Neither method imports the other, nor the results (the solve layer's State and
    errors are theirs to share)."""
    wrong = [
        f"{s}:{line} imports {t}"
        for s, t, line, _ in edges()
        if s.startswith(f"poromech.{method}")
        and (t.startswith(f"poromech.{other}") or t == "poromech.results")
    ]
    assert not wrong, "\n".join(wrong)


def test_results_import_no_method():
    wrong = [
        f"{s}:{line} imports {t}"
        for s, t, line, _ in edges()
        if s == "poromech.results" and layer(t)[0] >= layer("poromech.solving")[0]
    ]
    assert not wrong, "\n".join(wrong)


def test_few_modules_at_the_top():
    top = sorted(p.stem for p in PACKAGE.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert len(top) <= MAX_TOP_MODULES, top


def test_the_checker_sees_an_upward_import(tmp_path, monkeypatch):
    """The check can fail: a function-level import of the fitting from the laws is found."""
    fake = tmp_path / "poromech" / "laws"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("def f():\n    from poromech.fitting import fit\n")
    here = sys.modules[__name__]
    monkeypatch.setattr(here, "MODULES", MODULES | {"poromech.laws", "poromech.fitting"})
    monkeypatch.setattr(here, "SRC", tmp_path)
    found = [(t, f) for t, _, f in imports(fake / "__init__.py")]
    assert found == [("poromech.fitting", "f")]
    assert layer("poromech.fitting")[0] > layer("poromech.laws")[0]

"""The package's layout: imports flow one way (docs/architecture.md), no cycle, no module doing two jobs.

The import graph is read from the source (every ``import`` and ``from ... import`` a module
runs, at its top or inside a function; imports under ``if TYPE_CHECKING:`` are only for type
hints and never run). These tests fail on an import cycle anywhere in the package, on a module
importing a layer above its own, and on ``analysis/`` importing anything but numpy, scipy,
numba (compiled hot loops), the standard library, ``geardiag.errors`` and itself.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "src" / "geardiag"

LAYERS = (
    ("geardiag.errors", "geardiag.published"),
    ("geardiag.geometry",),
    ("geardiag.params",),
    ("geardiag.io.config",),
    ("geardiag.stiffness", "geardiag.frequencies", "geardiag.analysis"),
    ("geardiag.model",),
    ("geardiag.solve", "geardiag.channels"),
    ("geardiag.operating", "geardiag.measurement"),
    ("geardiag.io",),
    ("geardiag.limits", "geardiag.pipeline"),
    ("geardiag.features", "geardiag.condition"),
    ("geardiag.sweep",),
    ("geardiag.diagnose", "geardiag.baseline"),
    ("geardiag.report",),
    ("geardiag.study",),
    ("geardiag.cli",),
)
"""Layers, lowest first: a module may import its own layer and the layers below it."""

ANALYSIS_MAY_IMPORT = ("numpy", "scipy", "numba", "geardiag.errors", "geardiag.analysis")
MAX_LINES = 600


def _name(path: Path) -> str:
    parts = ("geardiag",) + path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts).removesuffix(".__init__")


MODULES = {_name(p): p for p in sorted(ROOT.rglob("*.py"))}
PACKAGES = {n for n, p in MODULES.items() if p.name == "__init__.py"}


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(module: str) -> set[str]:
    """Every module ``module`` imports at run time (absolute names; ``from a import b`` gives a.b if it is a module)."""
    tree = ast.parse(MODULES[module].read_text())
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_type_checking(node):
            skip |= {id(n) for stmt in node.body for n in ast.walk(stmt)}
    package = module if module in PACKAGES else module.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parent + ([base] if base else []))
            out.add(base)
            out |= {f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in MODULES}
    return out


GRAPH = {m: {t for t in _imports(m) if t in MODULES and t != m} for m in MODULES}


def _layer(module: str) -> int:
    best, rank = -1, None
    for i, group in enumerate(LAYERS):
        for prefix in group:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, rank = len(prefix), i
    return rank


def test_every_module_has_a_layer():
    missing = [m for m in MODULES if m != "geardiag" and _layer(m) is None]
    assert not missing, f"modules outside every layer of docs/architecture.md: {missing}"


def test_no_import_cycle():
    """Tarjan's strongly connected components of the import graph; package faces (__init__) re-export only."""
    graph = {m: {t for t in deps if t not in PACKAGES} for m, deps in GRAPH.items() if m not in PACKAGES}
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []
    sys.setrecursionlimit(10_000)

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m != "geardiag"))
def test_imports_go_only_downward(module):
    up = sorted(t for t in GRAPH[module] if t != "geardiag" and _layer(t) > _layer(module))
    assert not up, f"{module} (layer {_layer(module)}) imports a higher layer: {up}"


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m.startswith("geardiag.analysis")))
def test_analysis_is_numerics_only(module):
    stdlib = set(sys.stdlib_module_names) | {"__future__"}
    bad = sorted(t for t in _imports(module)
                 if t.split(".")[0] not in stdlib and not t.startswith(ANALYSIS_MAY_IMPORT))
    assert not bad, f"{module} imports {bad}: analysis/ may import only numpy, scipy, numba and geardiag.errors"


def test_solver_knows_no_gears():
    bad = sorted({t for m in MODULES if m.startswith("geardiag.solve") for t in GRAPH[m]
                  if not t.startswith(("geardiag.solve", "geardiag.errors"))})
    assert not bad, f"geardiag.solve imports {bad}: the solver takes matrices and tables, nothing about gears"


def test_no_message_in_analysis_names_a_command_line_option():
    flagged = []
    for module, path in MODULES.items():
        if module.startswith("geardiag.analysis"):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.Constant) and isinstance(node.value, str) and "(--" in node.value:
                    flagged.append((module, node.value[:60]))
    assert not flagged, f"analysis/ messages naming CLI options: {flagged}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_module_does_two_jobs(module):
    lines = len(MODULES[module].read_text().splitlines())
    assert lines <= MAX_LINES, f"{MODULES[module]} has {lines} lines (> {MAX_LINES}): split it by job"

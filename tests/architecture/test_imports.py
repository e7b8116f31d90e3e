"""The architecture, checked by walking every import: the solver imports only numpy, scipy
and the libraries behind its own interfaces; no module imports itself round a circle; layers
import downwards only (the order the README's layout section states)."""
from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).parents[2]
PACKAGES = ("solver", "wingviz")

SOLVER_MAY_IMPORT = {
    "numpy": "arrays",
    "scipy": "linear algebra, special functions, root finding, bracketed minimisation",
    "threadpoolctl": "one BLAS thread per process (solver.threads)",
    "ambiance": "the ICAO standard atmosphere (solver.atmosphere)",
    "panelaero": "the vortex- and doublet-lattice influence matrices (solver.aero.influence)",
}
"""Third-party libraries the solver may import, and what for."""

LAYERS = (
    ("solver.rules", "solver.model", "solver.notes", "solver.threads", "solver.atmosphere",
     "solver.resources", "solver.kept"),
    ("solver.structure",),
    ("solver.aero",),
    ("solver.stability",),
    ("solver.analysis",),
    ("solver.studies",),
    ("solver.design",),
    ("solver.io", "solver"),
    ("wingviz.text", "wingviz.samples", "wingviz.cluster"),
    ("wingviz.display", "wingviz.plots", "wingviz.console"),
    ("wingviz.viewer", "wingviz.editor"),
    ("wingviz.cli", "wingviz", "wingviz.__main__"),
)
"""Groups of modules, lowest first: a module may import its own group or one below."""


def _modules() -> dict[str, Path]:
    out = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            out[name] = path
    return out


MODULES = _modules()


def _type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def _imports(path: Path, name: str) -> set[str]:
    """Every module ``name`` imports (run-time imports, wherever they are in the file)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped = {id(n) for node in ast.walk(tree) if _type_checking(node)
               for n in ast.walk(node)}
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[:len(package.split(".")) - node.level + 1]
                                + ([base] if base else []))
            for a in node.names:
                sub = f"{base}.{a.name}"
                found.add(sub if sub in MODULES else base)
    return found


GRAPH = {name: {i for i in _imports(path, name) if i in MODULES} for name, path in MODULES.items()}


def _layer(module: str) -> int:
    best, rank = -1, -1
    for i, group in enumerate(LAYERS):
        for prefix in group:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best:
                best, rank = len(prefix), i
    assert rank >= 0, f"{module} is in no layer"
    return rank


def test_the_solver_imports_only_numpy_scipy_and_its_own_back_ends():
    stdlib = set(sys.stdlib_module_names)
    for name, path in MODULES.items():
        if not name.startswith("solver"):
            continue
        for imported in _imports(path, name):
            top = imported.split(".")[0]
            assert top in stdlib or top == "solver" or top in SOLVER_MAY_IMPORT, \
                f"{name} imports {imported}"


def test_no_import_circles():
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):                                  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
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
            if len(component) > 1 or v in GRAPH[v]:
                cycles.append(sorted(component))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert cycles == []


def test_layers_import_downwards_only():
    upward = [f"{a} -> {b}" for a, targets in GRAPH.items() for b in targets
              if _layer(b) > _layer(a)]
    assert upward == []


def test_every_module_is_in_a_layer():
    for name in MODULES:
        _layer(name)


def test_the_readme_states_the_layers():
    """The README's layout lists every layer, lowest first, in this test's order."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## Documentation and layout"):]
    block = section[section.index("```"):section.index("```", section.index("```") + 3)]
    positions = []
    for group in LAYERS:
        for module in group:
            if module in ("solver", "wingviz", "wingviz.__main__"):
                continue
            name = module.split(".")[-1]
            token = f"{name}/" if (ROOT / module.replace(".", "/")).is_dir() else f"{name}.py"
            assert token in block, f"{module} is not in the README's layout"
            positions.append(block.index(token))
    assert positions == sorted(positions)

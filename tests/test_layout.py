"""The package layout: imports flow one way (physics <- numerics <- analysis <- interfaces), and the
CLI sub-command modules never import the ``airspring.cli`` package that builds the app from them."""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "src" / "airspring"

#: layer of each top-level part of the package (one entry per sub-package); a module may import only from its own
#: layer or lower ones.
#: File formats (io) sit beside the model they read and write; plotting beside the analyses whose results
#: draw themselves (``result.plot()``); the command line on top.
LAYERS = {
    "_jit": 0,
    "_exports": 0,
    "_notice": 0,
    "_startup": 0,
    "physics": 1,
    "numerics": 2,
    "excitation": 2,
    "model": 2,
    "io": 2,
    "analysis": 3,
    "plotting": 3,
    "plotting_records": 3,
    "identification": 4,
    "vehicle": 5,
    "fmu": 5,
    "__main__": 9,
    "cli": 9,
}


def _imports(path: Path):
    """(level, module) of every import in ``path``, made absolute inside the package."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    rel = path.relative_to(PKG).with_suffix("").parts
    pkg = list(rel[:-1]) if rel[-1] != "__init__" else list(rel[:-1])
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[: len(pkg) - node.level + 1] if node.level > 1 else pkg
                mod = ".".join(base + ([node.module] if node.module else []))
                yield node, mod, [a.name for a in node.names]
            elif node.module and node.module.startswith("airspring"):
                yield node, node.module.removeprefix("airspring").lstrip("."), [a.name for a in node.names]


def _top(mod: str) -> str:
    return mod.split(".")[0] if mod else ""


@pytest.mark.parametrize(
    "path",
    sorted(p for p in PKG.rglob("*.py") if p.parent != PKG or p.stem != "__init__"),
    ids=lambda p: str(p.relative_to(PKG)),
)
def test_imports_flow_one_way(path):
    here = _top(str(path.relative_to(PKG).with_suffix("")).replace("/", "."))
    if here not in LAYERS:
        pytest.fail(f"{path.relative_to(PKG)}: top-level part {here!r} has no layer in tests/test_layout.py")
    for node, mod, names in _imports(path):
        top = _top(mod) or (names[0] if names else "")
        if top in LAYERS and top != here:
            assert LAYERS[top] <= LAYERS[here], (
                f"{path.relative_to(PKG)}:{node.lineno} imports {mod or names} (layer {LAYERS[top]}) "
                f"from layer {LAYERS[here]}"
            )


def test_cli_submodules_never_import_the_package_back():
    for path in sorted((PKG / "cli").glob("*.py")):
        if path.stem == "__init__":
            continue
        for node, mod, names in _imports(path):
            assert mod != "cli", f"cli/{path.name}:{node.lineno} imports the cli package ({names})"


def test_import_selects_no_matplotlib_backend():
    """Importing the package (plots included) leaves matplotlib's backend and pyplot alone."""
    import subprocess
    import sys

    code = (
        "import sys, matplotlib; before = matplotlib.rcParams._get_backend_or_none(); "
        "import airspring, airspring.plotting, airspring.plotting_records, airspring.identification; "
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'; "
        "assert matplotlib.rcParams._get_backend_or_none() == before, 'backend changed'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def _module_of(path: Path) -> str:
    """Dotted name of ``path`` inside the package (``""`` for the package itself)."""
    rel = path.relative_to(PKG).with_suffix("").parts
    return ".".join(rel[:-1] if rel[-1] == "__init__" else rel)


def _import_graph() -> dict[str, set[str]]:
    """module -> the package's modules it imports anywhere in its source (also inside functions: a lazy import
    closes a circle as well), each named module or package counted, and a submodule that ``from P import x``
    names."""
    modules = {_module_of(p): p for p in PKG.rglob("*.py")}
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for mod, path in modules.items():
        targets = [(m, names) for _, m, names in _imports(path)]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets += [
                    (a.name.removeprefix("airspring").lstrip("."), [])
                    for a in node.names
                    if a.name == "airspring" or a.name.startswith("airspring.")
                ]
        for target, names in targets:
            if target in modules:
                graph[mod].add(target)
            for name in names:  # from package import submodule
                sub = f"{target}.{name}" if target else name
                if sub in modules:
                    graph[mod].add(sub)
        graph[mod].discard(mod)
    return graph


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_circle_finder_finds_a_circle():
    # the check itself: a circle of three modules and a tail into it, next to a module that stands alone
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert _circles(graph) == [["a", "b", "c"]]
    assert _circles({"a": {"b"}, "b": set()}) == []


#: circles left to the owner of the compiled engine (numerics may not be edited while its kinds are extended):
#: ``multibody.Multibody.block`` imports ``MechanicsBlock`` back from its package inside the method. The test fails
#: when one of these is gone too, so that the entry is removed with the circle.
KNOWN_CIRCLES = [["numerics.mechanics", "numerics.mechanics.multibody"]]


def test_no_import_circles_among_the_modules():
    """No module imports itself back through other modules, inside a sub-package or across them."""
    graph = _import_graph()
    assert "analysis.linear" in graph["analysis.scaling"]  # the graph sees the package's own imports
    assert "analysis.linear" in graph["cli.model"]  # ... and those inside functions
    circles = _circles(graph)
    new = [c for c in circles if c not in KNOWN_CIRCLES]
    assert not new, "import circles: " + "; ".join(" <-> ".join(c) for c in new)
    gone = [c for c in KNOWN_CIRCLES if c not in circles]
    assert not gone, f"no longer a circle, remove it from KNOWN_CIRCLES: {gone}"

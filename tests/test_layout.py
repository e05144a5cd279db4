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
LAYERS = {"_jit": 0, "_exports": 0, "_notice": 0, "physics": 1, "numerics": 2, "excitation": 2, "model": 2, "io": 2, "analysis": 3,
          "plotting": 3, "plotting_records": 3, "identification": 4, "vehicle": 5, "fmu": 5, "__main__": 9, "cli": 9}


def _imports(path: Path):
    """(level, module) of every import in ``path``, made absolute inside the package."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    rel = path.relative_to(PKG).with_suffix("").parts
    pkg = list(rel[:-1]) if rel[-1] != "__init__" else list(rel[:-1])
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[:len(pkg) - node.level + 1] if node.level > 1 else pkg
                mod = ".".join(base + ([node.module] if node.module else []))
                yield node, mod, [a.name for a in node.names]
            elif node.module and node.module.startswith("airspring"):
                yield node, node.module.removeprefix("airspring").lstrip("."), [a.name for a in node.names]


def _top(mod: str) -> str:
    return mod.split(".")[0] if mod else ""


@pytest.mark.parametrize("path", sorted(p for p in PKG.rglob("*.py") if p.parent != PKG or p.stem != "__init__"),
                         ids=lambda p: str(p.relative_to(PKG)))
def test_imports_flow_one_way(path):
    here = _top(str(path.relative_to(PKG).with_suffix("")).replace("/", "."))
    if here not in LAYERS:
        pytest.fail(f"{path.relative_to(PKG)}: top-level part {here!r} has no layer in tests/test_layout.py")
    for node, mod, names in _imports(path):
        top = _top(mod) or (names[0] if names else "")
        if top in LAYERS and top != here:
            assert LAYERS[top] <= LAYERS[here], (
                f"{path.relative_to(PKG)}:{node.lineno} imports {mod or names} (layer {LAYERS[top]}) "
                f"from layer {LAYERS[here]}")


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
    code = ("import sys, matplotlib; before = matplotlib.rcParams._get_backend_or_none(); "
            "import airspring, airspring.plotting, airspring.plotting_records, airspring.identification; "
            "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'; "
            "assert matplotlib.rcParams._get_backend_or_none() == before, 'backend changed'")
    subprocess.run([sys.executable, "-c", code], check=True)

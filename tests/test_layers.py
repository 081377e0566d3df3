"""The architecture stays visible: kinacc's layers import only downwards, and nothing cycles.

Every import in the package is read from the source (module level and inside functions alike:
a lazy import is still a dependency), resolved to the kinacc module it names, and checked
against the layer rule of ``docs/library.md``:

    cli, kinacc (the API)  →  report  →  derive | verify  →  analysis  →  input | solve
                           →  model  →  geometry  →  core

A module imports only from its own layer or from layers below it; the two layers that share a
level (``derive`` and ``verify``; ``input`` and ``solve``) do not import each other.
"""

from __future__ import annotations

import ast
import pathlib

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parent.parent / "kinacc"

_BASE = {"core"}
_GEOMETRY = _BASE | {"geometry"}
_MODEL = _GEOMETRY | {"model"}
_ANALYSIS = _MODEL | {"input", "solve", "analysis"}
_ABOVE = _ANALYSIS | {"derive", "verify"}
#: Layer → the layers its modules may import (its own included).
ALLOWED = {
    "core": _BASE,
    "geometry": _GEOMETRY,
    "model": _MODEL,
    "input": _MODEL | {"input"},
    "solve": _MODEL | {"solve"},
    "analysis": _ANALYSIS,
    "derive": _ANALYSIS | {"derive"},
    "verify": _ANALYSIS | {"verify"},
    "report": _ABOVE | {"report"},
    "cli": _ABOVE | {"report", "cli", "api"},
    "api": _ABOVE | {"report", "cli", "api"},
}


def layer(module: str) -> str:
    """``kinacc.solve.wrist`` → ``solve``; ``kinacc.cli`` → ``cli``; ``kinacc`` → ``api``."""
    parts = module.split(".")
    if len(parts) == 1:
        return "api"
    if parts[1] == "__main__":
        return "cli"
    return parts[1]


def modules() -> dict:
    """Module name → source path of every module of the package."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = ("kinacc",) + path.relative_to(PACKAGE).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def imports(module: str, path: pathlib.Path, known) -> set:
    """The kinacc modules ``module`` imports, anywhere in its source (``known``: every module
    name of the package)."""
    is_package = path.name == "__init__.py"
    package = module.split(".") if is_package else module.split(".")[:-1]
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names if a.name.split(".")[0] == "kinacc"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "kinacc":
                continue
            # ``from kinacc.solve import wrist`` imports the module kinacc.solve.wrist
            subs = {f"{target}.{a.name}" for a in node.names} & known
            names |= subs or {target}
    return {n for n in names if n != module}


_MODULES = modules()
GRAPH = {m: imports(m, p, set(_MODULES)) for m, p in _MODULES.items()}


def test_every_package_of_kinacc_has_a_layer():
    unplaced = {layer(m) for m in GRAPH} - set(ALLOWED)
    assert not unplaced, f"place {sorted(unplaced)} in ALLOWED and in docs/library.md"


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_imports_go_down_the_layers(module):
    upward = {target for target in GRAPH[module] if layer(target) not in ALLOWED[layer(module)]}
    assert not upward, f"{module} ({layer(module)}) imports {sorted(upward)} from a layer above"


def test_no_import_cycles():
    """Depth-first search for a back edge; the cycle found is named."""
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for target in sorted(GRAPH.get(m, ())):
            if state.get(target) == "open":
                cycles.append(stack[stack.index(target):] + [target])
            elif target not in state:
                visit(target)
        stack.pop()
        state[m] = "done"

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)
    assert not cycles, "import cycles: " + "; ".join(" → ".join(c) for c in cycles)


def test_the_checker_sees_lazy_and_package_imports():
    """The walk counts an import inside a function and ``from package import module`` (so the
    tests above can fail)."""
    assert "kinacc.solve.wrist" in GRAPH["kinacc.solve.tracking"]  # from . import wrist
    assert "kinacc.solve.closed_forms" in GRAPH["kinacc.solve.branch"]  # inside a function
    assert "kinacc.analysis" in GRAPH["kinacc"]


def test_the_top_level_holds_the_layers_and_little_else():
    top = sorted(p.name for p in PACKAGE.iterdir() if p.name != "__pycache__")
    assert top == ["__init__.py", "__main__.py", "analysis.py", "cli.py", "core", "derive",
                   "geometry", "input", "model", "report", "solve", "verify"]

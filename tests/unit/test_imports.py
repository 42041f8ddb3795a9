"""The package's imports flow one way: no cycle between modules, no import up the layers.

Every ``import`` and ``from ... import`` statement of every module under
src/slipdamp is read from the source (those inside functions included) and
resolved to the module it loads.  The layers, top to bottom::

    cli -> jobs -> report -> figures, interop -> studies -> measure -> nonlinear
        -> analysis, solver, modes -> record -> contact -> model, excitation -> config
        -> errors, io, provenance

A module may import its own package's modules and anything in a lower layer.
"""

from __future__ import annotations

import ast
from pathlib import Path

import slipdamp

SRC = Path(slipdamp.__file__).parent

#: rank of each top-level part of the package: imports go to a strictly lower rank
RANK = {
    "__main__": 10,
    "cli": 9,
    "jobs": 8,
    "report": 7,
    "figures": 6,
    "interop": 6,
    "studies": 5,
    "measure": 4.6,
    "nonlinear": 4.5,
    "analysis": 4,
    "solver": 4,
    "modes": 4,
    "record": 3.4,
    "contact": 3.2,
    "model": 3.0,
    "excitation": 3.0,
    "config": 2,
    "errors": 1,
    "io": 1,
    "provenance": 1,
    "_version": 1,
    "_numba_cache": 1,
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in SRC.rglob("*.py")}


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The slipdamp modules ``name`` imports (anywhere in its source)."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            # ``from pkg import mod`` loads pkg.mod; ``from mod import name`` loads mod
            targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in known else mod
                       for a in node.names]
        else:
            continue
        for t in targets:
            # the longest known module the target names (a module, or a name in one)
            while t and t not in known:
                t = t.rpartition(".")[0]
            if t and t != name and t.startswith("slipdamp"):
                out.add(t)
    return out


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    return {m: _imports(m, p, set(mods)) for m, p in mods.items()}


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_every_part_of_the_package_has_a_layer():
    assert {_part(m) for m in _modules()} - {"__init__"} <= set(RANK)


def test_no_module_imports_a_higher_or_equal_layer():
    bad = [
        f"{a} -> {b}"
        for a, deps in _graph().items()
        for b in deps
        if _part(a) not in ("__init__", _part(b))
        and _part(b) != "__init__"
        and RANK[_part(b)] >= RANK[_part(a)]
    ]
    assert bad == []


def test_nothing_imports_the_package_root():
    """The root (slipdamp/__init__.py) is the user's entry point, above everything."""
    assert [a for a, deps in _graph().items() if "slipdamp" in deps] == []


def test_no_import_cycle():
    graph = _graph()
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    cycles: list[list[str]] = []

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                cycles.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d, stack)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])
    assert cycles == []


def test_the_walker_sees_imports_inside_functions():
    """The check would fail on wrong code: a function-level import is an edge too."""
    graph = _graph()
    # the command line imports each job inside its command function
    assert "slipdamp.jobs.run" in graph["slipdamp.cli"]
    assert "slipdamp.jobs.reproduce" in graph["slipdamp.cli"]


#: class names defined in more than one module on purpose: each transient solver's
#: kernel bundles its own compiled arguments under these names, and only its own
#: problem module imports them (never both side by side)
SHARED_CLASS_NAMES = {"Arrays", "Operators"}


def _class_names() -> dict[str, list[str]]:
    """Public top-level class name -> the modules that define it."""
    out: dict[str, list[str]] = {}
    for name, path in _modules().items():
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                out.setdefault(node.name, []).append(name)
    return out


def test_each_class_name_has_one_meaning():
    """No two modules define a public class of the same name (a config section is
    ``...Section``; the model's pairs are ``InterfacePairs``, the frequency-domain
    element is ``ContactPairs``)."""
    names = _class_names()
    assert names["MaterialSection"] == ["slipdamp.config.schema"]
    twice = {n: m for n, m in names.items() if len(m) > 1 and n not in SHARED_CLASS_NAMES}
    assert twice == {}
    assert all(len(names[n]) == 2 for n in SHARED_CLASS_NAMES)

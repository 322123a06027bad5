"""The layering of the package, as contracts over every import (inside functions too).

Layers, top to bottom: ``cli`` > ``figures`` > ``families``, ``sweeps`` > ``stability`` >
``reduced`` > ``waves`` > ``lattice`` (a sweep may chart the stability of waves; the spectra
know nothing of sweeps or branches); a module may import its own layer's package and the layers
below it, never one above, and the packages of one layer do not import each other. The
top-level private modules of ``nanoptera`` (``_status``, ``_validation``, ``_json``, ...) sit
below every layer. ``continuation`` is independent: it never imports ``nanoptera``. The imports
between the modules of the package have no cycle. See docs/ARCHITECTURE.md.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the layers, top first; the packages of one layer are independent of each other
LAYERS = (("cli",), ("figures",), ("families", "sweeps"), ("stability",), ("reduced",), ("waves",),
          ("lattice",))
RANK = {pkg: i for i, layer in enumerate(LAYERS) for pkg in layer}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports_of(path: Path, module: str) -> set[str]:
    """Absolute names of the modules ``path`` (the module ``module``) imports, anywhere in it."""
    is_pkg = path.name == "__init__.py"
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                pkg = base[:len(base) - node.level + 1]
                name = ".".join(pkg + ([node.module] if node.module else []))
            else:
                name = node.module
            out.add(name)
            out.update(f"{name}.{a.name}" for a in node.names)  # `from pkg import submodule`
    return out


def _graph(top: str) -> dict[str, set[str]]:
    files = {_module_name(p): p for p in (ROOT / top).rglob("*.py")}
    return {m: {i for i in imports_of(p, m) if i in files or i.split(".")[0] in ("nanoptera", "continuation")}
            for m, p in files.items()}


def _layer(module: str):
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in RANK else None


def layer_violations(graph: dict[str, set[str]]) -> list[str]:
    """``importer -> imported`` pairs that point up a layer or across packages of one layer."""
    bad = []
    for mod, deps in graph.items():
        a = _layer(mod)
        if a is None:
            if mod in ("nanoptera", "nanoptera.__main__") or not mod.split(".")[1].startswith("_"):
                continue  # the package root and the entry point sit above every layer
            # a top-level private module (or the package root) imports no layer
            bad.extend(f"{mod} -> {d}" for d in deps if _layer(d) is not None and mod != "nanoptera")
            continue
        for d in deps:
            b = _layer(d)
            if b is not None and b != a and RANK[b] <= RANK[a]:
                bad.append(f"{mod} -> {d}")
    return sorted(bad)


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Import cycles between modules (each as the path that closes it)."""
    nodes = set(graph)
    state, found = {}, []

    def visit(m, stack):
        state[m] = 1
        for d in sorted(graph[m] & nodes):
            if d.startswith(m + "."):   # a package importing its own submodules is no cycle
                continue
            if state.get(d) == 1:
                found.append(stack + [m, d])
            elif d not in state:
                visit(d, stack + [m])
        state[m] = 2

    for m in sorted(nodes):
        if m not in state:
            visit(m, [])
    return found


def test_layers_point_down():
    assert layer_violations(_graph("nanoptera")) == []


def test_continuation_never_imports_nanoptera():
    bad = [f"{m} -> {d}" for m, deps in _graph("continuation").items() for d in deps
           if d.split(".")[0] == "nanoptera"]
    assert bad == []


@pytest.mark.parametrize("top", ["nanoptera", "continuation"])
def test_no_import_cycle(top):
    graph = _graph(top)
    # a package's __init__ re-exports its submodules: cycles are looked for between modules
    packages = {m for m in graph if (ROOT / Path(*m.split(".")) / "__init__.py").exists()}
    graph = {m: deps - packages - {m} for m, deps in graph.items() if m not in packages}
    assert cycles(graph) == []


def test_stability_knows_nothing_of_sweeps_or_families():
    """The chart's edge points one way: sweeps may import stability, never the reverse."""
    graph = {"nanoptera.stability.verdict": {"nanoptera.sweeps.engine"},
             "nanoptera.sweeps.wave_stability": {"nanoptera.stability"}}
    assert layer_violations(graph) == ["nanoptera.stability.verdict -> nanoptera.sweeps.engine"]


def test_the_contracts_can_fail(tmp_path):
    """A function-level import of a layer above, and a cycle, are both seen."""
    graph = {"nanoptera.waves.solve": {"nanoptera.families.trace"},
             "nanoptera.families.trace": {"nanoptera.waves.solve"}}
    assert layer_violations(graph) == ["nanoptera.waves.solve -> nanoptera.families.trace"]
    assert cycles(graph)
    f = tmp_path / "mod.py"
    f.write_text("def g():\n    from ..families import trace\n    return trace\n")
    assert "nanoptera.families.trace" in imports_of(f, "nanoptera.waves.mod")

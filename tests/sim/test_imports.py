"""The sim package is layered: no module imports a module that imports it back.

Every import counts, also one inside a function or under ``TYPE_CHECKING``: a lazy import
hides a circle from the interpreter but not from a reader (the world once imported the heap
and the trials inside its methods while they imported the world).
"""

from __future__ import annotations

import ast
from pathlib import Path

import dexnet

SOURCE = Path(dexnet.__file__).resolve().parent.parent


def module_files(root: Path, package: str) -> dict[str, Path]:
    """``{dotted module name: file}`` of every module of ``package`` under ``root``."""
    files = {}
    for path in (root / package.replace(".", "/")).rglob("*.py"):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        files[".".join(parts)] = path
    return files


def imports_of(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """Modules in ``known`` that ``name`` imports anywhere in its source.

    ``from a import b`` counts as importing ``a.b`` when that is a module, else ``a``.
    """
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name in known}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parent, base] if base else parent)
            for alias in node.names:
                full = f"{base}.{alias.name}"
                found.add(full if full in known else base)
    return found & set(known) - {name}


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in graph.get(node, ()):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return cycles


def import_graph(root: Path, package: str) -> dict[str, set[str]]:
    files = module_files(root, package)
    return {name: imports_of(name, path, files) for name, path in files.items()}


def test_no_module_of_dexnet_sim_is_on_an_import_circle():
    graph = import_graph(SOURCE, "dexnet")
    assert "dexnet.sim.world" in graph and "dexnet.sim.jaw_trial" in graph["dexnet.sim.execute"]
    on_circles = [c for c in import_cycles(graph) if any(m.startswith("dexnet.sim") for m in c)]
    assert on_circles == []


def test_the_world_imports_no_task_that_takes_a_world():
    graph = import_graph(SOURCE, "dexnet")
    tasks = {"heap", "trials", "jaw_trial", "suction_trial", "execute", "contacts"}
    assert not {f"dexnet.sim.{t}" for t in tasks} & graph["dexnet.sim.world"]


def test_the_checker_finds_a_circle_hidden_in_a_function(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "world.py").write_text("def run():\n    from pkg.trial import go\n")
    (package / "trial.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .world import run\n"
    )
    (package / "base.py").write_text("from pkg import world\n")
    assert import_cycles(import_graph(tmp_path, "pkg")) == [["pkg.trial", "pkg.world"]]

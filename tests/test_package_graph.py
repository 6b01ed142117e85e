"""The house drawn from the imports: no circles between dexnet's subpackages.

Every ``import dexnet.<pkg>...`` in a module of another subpackage is an edge, whether at the
top of the file or inside a function (a lazy import is still a dependency); imports under
``if TYPE_CHECKING:`` are annotations only and are not counted. Top-level modules
(``dexnet/errors.py``, ``dexnet/config.py``, ...) are their own nodes.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import dexnet

SOURCE = Path(dexnet.__file__).parent


def _node(module: str) -> str | None:
    """``dexnet.policy.cem`` -> ``policy``; ``dexnet.errors`` -> ``errors``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "dexnet" else None


def _imports(tree: ast.Module) -> list[str]:
    typing_only = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            typing_only |= {id(inner) for inner in ast.walk(node)}
    found = []
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "dexnet":
                found += [f"dexnet.{alias.name}" for alias in node.names]
            else:
                found.append(node.module)
        elif isinstance(node, ast.Import):
            found += [alias.name for alias in node.names]
    return found


def package_graph() -> dict[str, set[str]]:
    """Subpackage (or top-level module) -> the others it imports."""
    graph: dict[str, set[str]] = defaultdict(set)
    for path in SOURCE.rglob("*.py"):
        relative = path.relative_to(SOURCE)
        source = relative.parts[0].removesuffix(".py")
        if source == "__init__":
            continue  # the root package names its subpackages for lazy access
        for module in _imports(ast.parse(path.read_text())):
            target = _node(module)
            if target is not None and target != source:
                graph[source].add(target)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a list of nodes, or None (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for start in sorted(graph):
        if start not in state and (found := visit(start)):
            return found
    return None


def test_the_checker_finds_a_planted_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    tree = ast.parse("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import dexnet.x\n")
    assert [m for m in _imports(tree) if m.startswith("dexnet")] == []


def test_no_circles_between_subpackages():
    graph = package_graph()
    assert {"geometry", "policy", "learn", "viz", "bench"} <= set(graph)  # the walk saw them
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_the_lower_layers_stay_below():
    """DESIGN.md section 2: geometry imports nothing of ours; quality never imports render;
    learn never imports sim; viz draws and imports none of the planners."""
    graph = package_graph()
    assert graph["geometry"] <= {"errors", "constants", "config"}
    assert "render" not in graph["quality"]
    assert "sim" not in graph["learn"]
    assert not graph["viz"] & {"policy", "bench", "learn", "sim", "rollouts"}

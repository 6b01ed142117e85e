"""House rules of STYLE.md that an AST walk can check, so that they stay true (issue 22).

- every public function and method with two or more arguments documents them in a numpydoc
  ``Parameters`` section (typer commands excepted: their docstring is the ``--help`` text and
  each argument has its ``typer.Option(help=...)``);
- library code raises dexnet's error types, not a bare ``ValueError`` (pydantic validators
  excepted: pydantic needs ``ValueError`` to build its ValidationError);
- figures are drawn in ``dexnet.viz`` only: no other module imports matplotlib.
"""

from __future__ import annotations

import ast
from pathlib import Path

import dexnet

SOURCE = Path(dexnet.__file__).parent
#: Typer command modules: their docstrings are --help texts.
COMMAND_MODULES = ("commands", "cli.py")
#: Helpers that pydantic validators call (their ValueError becomes a ValidationError).
VALIDATOR_HELPERS = {"_check_ranges"}


def _modules():
    for path in sorted(SOURCE.rglob("*.py")):
        yield path.relative_to(SOURCE), ast.parse(path.read_text())


def _arguments(function: ast.FunctionDef) -> int:
    a = function.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg not in ("self", "cls")]
    return len(names) + (a.vararg is not None) + (a.kwarg is not None)


def _public_functions(tree: ast.Module):
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            yield node.name, node
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for item in node.body:
                if isinstance(item, ast.FunctionDef | ast.AsyncFunctionDef):
                    yield f"{node.name}.{item.name}", item


def undocumented(tree: ast.Module) -> list[str]:
    """Public functions/methods with >= 2 arguments and no ``Parameters`` section."""
    out = []
    for name, function in _public_functions(tree):
        if function.name.startswith("_") or _arguments(function) < 2:
            continue
        decorators = {ast.unparse(d) for d in function.decorator_list}
        if decorators & {"property", "overload", "typing.overload"}:
            continue
        if "Parameters" not in (ast.get_docstring(function) or ""):
            out.append(f"{name} (line {function.lineno})")
    return out


def bare_value_errors(tree: ast.Module) -> list[int]:
    """Lines of ``raise ValueError`` outside pydantic validators."""
    allowed = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef):
            validator = any("validator" in ast.unparse(d) for d in node.decorator_list)
            if validator or node.name in VALIDATOR_HELPERS:
                allowed |= {id(inner) for inner in ast.walk(node)}
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and node.exc is not None and id(node) not in allowed:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(exc, ast.Name) and exc.id == "ValueError":
                lines.append(node.lineno)
    return lines


def matplotlib_imports(tree: ast.Module) -> list[int]:
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [node.module or ""]
        else:
            continue
        if any(name.split(".")[0] == "matplotlib" for name in names):
            lines.append(node.lineno)
    return lines


def test_the_checks_catch_what_they_look_for():
    tree = ast.parse(
        "def f(a, b):\n    '''No section.'''\n    raise ValueError('x')\n"
        "class C:\n    def g(self, a, b):\n        '''Parameters\n        ----------\n        '''\n"
        "    @model_validator(mode='after')\n    def _v(self):\n        raise ValueError('ok')\n"
        "def h():\n    import matplotlib.pyplot as plt\n"
    )
    assert undocumented(tree) == ["f (line 1)"]
    assert bare_value_errors(tree) == [3]
    assert matplotlib_imports(tree) == [13]


def test_every_public_function_documents_its_parameters():
    missing = {
        str(relative): found
        for relative, tree in _modules()
        if relative.parts[0] not in COMMAND_MODULES and (found := undocumented(tree))
    }
    assert not missing, missing


def test_library_code_raises_dexnet_errors():
    bare = {
        str(relative): lines for relative, tree in _modules() if (lines := bare_value_errors(tree))
    }
    assert not bare, bare


def test_figures_are_drawn_in_viz_only():
    outside = {
        str(relative): lines
        for relative, tree in _modules()
        if relative.parts[0] != "viz" and (lines := matplotlib_imports(tree))
    }
    assert not outside, outside

"""Lazy package attributes: a package names its public API, modules load on first access.

>>> __getattr__, __dir__ = lazy_exports(__name__, globals(), {"Scene": "dexnet.render.scene"})

Keeps ``import dexnet.<package>`` cheap (no trimesh, scipy or torch until a name is used)
while ``dexnet.<package>.<name>`` and ``dexnet.<package>.<submodule>`` still work as
attributes.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, namespace: dict[str, Any], exports: Mapping[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Module ``__getattr__`` and ``__dir__`` for ``package``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    namespace : dict
        The package's ``globals()``: a loaded name is cached there.
    exports : mapping of str to str
        Public name -> the module that defines it.

    Returns
    -------
    (__getattr__, __dir__)
        ``__getattr__(name)`` imports the defining module of an exported name, or the
        submodule ``package.name``, and raises AttributeError otherwise.
    """

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is not None:
            value = getattr(importlib.import_module(module), name)
            namespace[name] = value
            return value
        if not name.startswith("__"):
            try:
                return importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as error:
                if error.name != f"{package}.{name}":
                    raise
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__

"""Gripper models: parallel jaw (geometry, closing, collision) and suction cup.

Names are imported on first use: the gripper models need only numpy and pydantic, the
closing and collision checks bring trimesh, Embree and FCL when they are used.
"""

from __future__ import annotations

import importlib

#: Public name -> the module that defines it, imported on first access.
_EXPORTS = {
    "ClosingResult": "dexnet.grippers.closing",
    "close_jaws": "dexnet.grippers.closing",
    "BOX_NAMES": "dexnet.grippers.collision",
    "GripperCollisionChecker": "dexnet.grippers.collision",
    "Box": "dexnet.grippers.parallel_jaw",
    "Contacts": "dexnet.grippers.parallel_jaw",
    "ParallelJawGripper": "dexnet.grippers.parallel_jaw",
    "get_gripper": "dexnet.grippers.registry",
    "gripper_names": "dexnet.grippers.registry",
    "SuctionGripper": "dexnet.grippers.suction",
}


def __getattr__(name: str):
    """Import the module defining ``name`` (or the submodule ``name``) when first used."""
    module = _EXPORTS.get(name)
    if module is not None:
        value = getattr(importlib.import_module(module), name)
        globals()[name] = value
        return value
    if not name.startswith("__"):
        try:
            return importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as error:
            if error.name != f"{__name__}.{name}":
                raise
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


__all__ = [
    "BOX_NAMES",
    "Box",
    "ClosingResult",
    "Contacts",
    "GripperCollisionChecker",
    "ParallelJawGripper",
    "SuctionGripper",
    "close_jaws",
    "get_gripper",
    "gripper_names",
]

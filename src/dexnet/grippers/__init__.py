"""Gripper models: parallel jaw (geometry, closing, collision) and suction cup.

Names are imported on first use: the gripper models need only numpy and pydantic, the
closing and collision checks bring trimesh, Embree and FCL when they are used.
"""

from __future__ import annotations

from dexnet.lazy import lazy_exports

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


__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS)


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

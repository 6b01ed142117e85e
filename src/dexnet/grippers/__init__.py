"""Gripper models: parallel jaw (geometry, closing, collision) and suction cup."""

from __future__ import annotations

from dexnet.grippers.closing import ClosingResult, close_jaws
from dexnet.grippers.collision import BOX_NAMES, GripperCollisionChecker
from dexnet.grippers.parallel_jaw import Box, Contacts, ParallelJawGripper
from dexnet.grippers.registry import get_gripper, gripper_names
from dexnet.grippers.suction import SuctionGripper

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

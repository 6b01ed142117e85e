"""Gripper models: the parallel-jaw gripper (geometry, closing, collision boxes)."""

from __future__ import annotations

from dexnet.grippers.closing import ClosingResult, close_jaws
from dexnet.grippers.parallel_jaw import Box, Contacts, ParallelJawGripper
from dexnet.grippers.registry import get_gripper, gripper_names

__all__ = [
    "Box",
    "ClosingResult",
    "Contacts",
    "ParallelJawGripper",
    "close_jaws",
    "get_gripper",
    "gripper_names",
]

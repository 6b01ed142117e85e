"""Find grippers by name (presets) or by path (the original ``params.json`` format)."""

from __future__ import annotations

from pathlib import Path

from dexnet.errors import UnknownNameError
from dexnet.grippers.parallel_jaw import ParallelJawGripper
from dexnet.grippers.suction import SuctionGripper

__all__ = ["get_gripper", "gripper_names"]

_PRESETS = {"yumi": ParallelJawGripper.yumi, "suction": SuctionGripper}


def gripper_names() -> list[str]:
    """Names of the preset grippers."""
    return sorted(_PRESETS)


def get_gripper(spec: str | Path) -> ParallelJawGripper | SuctionGripper:
    """A preset gripper by name, or one read from a ``params.json`` file or its folder.

    Raises
    ------
    UnknownNameError
        Neither a preset name nor an existing path.
    """
    text = str(spec)
    if text in _PRESETS:
        return _PRESETS[text]()
    if Path(text).exists():
        return ParallelJawGripper.from_params(text)
    raise UnknownNameError(
        f"unknown gripper {text!r}: use one of {', '.join(gripper_names())} or a path to a "
        "params.json (keys min_width, max_width, finger_radius, force_limit)"
    )

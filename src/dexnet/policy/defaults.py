"""The shipped default GQ-CNN models, found without configuration.

Model directories live under ``models/`` of the repository (or ``$DEXNET_MODELS``):
``gqcnn-4.0-pj-32`` for the parallel-jaw gripper and ``gqcnn-4.0-suction-32`` for suction,
rebuilt by the commands in the README. Policies that score grasps with a GQ-CNN use them when
no model is given.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["DEFAULT_MODELS", "default_model_path", "models_dir"]

#: Model directory name per gripper.
DEFAULT_MODELS = {"parallel_jaw": "gqcnn-4.0-pj-32", "suction": "gqcnn-4.0-suction-32"}


def models_dir() -> Path:
    """``$DEXNET_MODELS`` if set, else ``models/`` at the repository root."""
    env = os.environ.get("DEXNET_MODELS")
    return Path(env) if env else Path(__file__).resolve().parents[3] / "models"


def default_model_path(gripper: str = "parallel_jaw") -> Path | None:
    """Directory of the shipped model for ``gripper``, or None if it is not installed."""
    path = models_dir() / DEFAULT_MODELS.get(gripper, "")
    return path if (path / "config.json").is_file() else None

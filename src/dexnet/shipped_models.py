"""The shipped default GQ-CNN models, found without configuration.

Model directories live under ``models/`` of the repository (or ``$DEXNET_MODELS``), rebuilt by
the commands in the README; :data:`DEFAULT_MODELS` names them. Policies that score grasps with
a GQ-CNN use them when no model is given: the per-grasp policies (ranking, CEM, composite) the
``parallel_jaw`` and ``suction`` models, the fully-convolutional policy the ``dense`` one, a
'valid'-padded network on plain depth, whose dense map equals the per-thumbnail network
exactly and costs one pass per angle for all depth bins (a network on depth minus gripper
depth needs one pass per depth bin).
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["DEFAULT_MODELS", "ROLE_GRIPPERS", "default_model_path", "models_dir"]

#: Model directory name per role: per-grasp parallel jaw and suction, and the dense
#: (fully-convolutional) parallel-jaw model, trained on single objects (Dex-Net 2.0/3.0
#: style); the heap-trained models (Dex-Net 4.0: parallel jaw and suction trained on
#: supervisor rollouts in heaps; Dex-Net 2.1: the single-object parallel-jaw model with its
#: fully connected layers fine-tuned on heap rollouts).
DEFAULT_MODELS = {
    "parallel_jaw": "fc-gqcnn-4.0-pj-32-wide-sub",
    "suction": "fc-gqcnn-4.0-suction-32-sub",
    "dense": "fc-gqcnn-4.0-pj-32",
    "heap_parallel_jaw": "dexnet-4.0-pj",
    "heap_suction": "dexnet-4.0-suction",
    "heap_parallel_jaw_2_1": "dexnet-2.1-pj",
}
#: The gripper each role's model scores grasps for.
ROLE_GRIPPERS = {
    "parallel_jaw": "parallel_jaw",
    "suction": "suction",
    "dense": "parallel_jaw",
    "heap_parallel_jaw": "parallel_jaw",
    "heap_suction": "suction",
    "heap_parallel_jaw_2_1": "parallel_jaw",
}


def models_dir() -> Path:
    """``$DEXNET_MODELS`` if set, else ``models/`` at the repository root."""
    env = os.environ.get("DEXNET_MODELS")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "models"


def default_model_path(gripper: str = "parallel_jaw") -> Path | None:
    """Directory of the shipped model for ``gripper`` (or ``"dense"``), None if not installed.

    ``"dense"`` falls back to the parallel-jaw model when no dense model is installed.
    """
    name = DEFAULT_MODELS.get(gripper)
    path = models_dir() / name if name else None
    if path is not None and (path / "config.json").is_file():
        return path
    return default_model_path("parallel_jaw") if gripper == "dense" else None

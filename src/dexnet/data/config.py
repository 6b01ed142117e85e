"""Configuration of the generation stages (``dexnet generate database|dataset``).

:class:`GenerationConfig` extends the top-level :class:`~dexnet.config.DexnetConfig` with
the database and dataset sections, so one YAML file describes a whole run. Defaults follow
Dex-Net 2.0 (parallel jaw, thesis 4.2.2) and Dex-Net 3.0 (suction, 7.3, 7.7).
"""

from __future__ import annotations

import hashlib
import json
from typing import Literal

from pydantic import BaseModel, Field, model_validator

from dexnet.config import DexnetConfig, DexnetModel, ObjectConfig
from dexnet.render.config import (
    CameraSamplingConfig,
    NoiseConfig,
    PlanarPoseConfig,
    ThumbnailConfig,
)

__all__ = ["DatabaseConfig", "DatasetConfig", "GenerationConfig", "fingerprint"]


class DatabaseConfig(DexnetModel):
    """Which objects, which grippers, how many grasps per object [4.2.2, 7.7.3]."""

    source: str = Field("builtin", description="'builtin', 'pybullet' or a folder of meshes.")
    keys: list[str] | None = Field(None, description="Only these object keys (default: all).")
    limit: int | None = Field(None, ge=1, description="Only the first N keys of the source.")
    grippers: list[Literal["yumi", "suction"]] = Field(
        ["yumi", "suction"], description="Grippers to sample and label grasps for."
    )
    num_grasps: int = Field(100, ge=1, description="Grasps per object and gripper [4.2.2].")
    max_stable_poses: int = Field(5, ge=1, description="Likeliest stable poses kept per object.")
    axis_table_tolerance: float = Field(
        0.0873, ge=0, description="Grasp axis within this angle of the table plane, rad (5°)."
    )


class DatasetConfig(DexnetModel):
    """Rendered images and grasp thumbnails per object stable pose [4.2, 7.3]."""

    gripper: Literal["yumi", "suction"] = Field("yumi", description="Whose grasps to render.")
    images_per_pose: int = Field(
        20, ge=1, description="Rendered images per stable pose (each a new camera and planar pose)."
    )
    camera: CameraSamplingConfig = CameraSamplingConfig()
    planar_pose: PlanarPoseConfig = PlanarPoseConfig()
    thumbnail: ThumbnailConfig = ThumbnailConfig()
    noise: NoiseConfig | None = Field(
        None,
        description="Bake depth noise into the images; None: clean images, noise is "
        "added online during training [4.2.3].",
    )
    shard_rows: int = Field(10_000, ge=1, description="Rows per shard.")
    occlusion_tolerance: float = Field(
        0.05, gt=0, description="A grasp center may lie this far behind the rendered surface, m."
    )
    require_collision_free: bool = Field(
        True, description="Positive labels need a collision-free approach (2.0 label rule)."
    )


class GenerationConfig(DexnetConfig):
    """A whole generation run: objects, metrics, database and dataset sections."""

    # fit the smallest dimension inside the YuMi opening, leaving 1 cm [4.2.2]; smaller
    # objects (thin parts) keep their size instead of being blown up
    objects: ObjectConfig = ObjectConfig(
        rescale="min_extent", rescale_to=0.04, rescale_only_shrinks=True
    )
    database: DatabaseConfig = DatabaseConfig()
    dataset: DatasetConfig = DatasetConfig()

    @model_validator(mode="after")
    def _check_gripper(self) -> GenerationConfig:
        if self.dataset.gripper not in self.database.grippers:
            raise ValueError(
                f"dataset.gripper={self.dataset.gripper!r} is not in database.grippers="
                f"{self.database.grippers}"
            )
        return self


def fingerprint(*models: BaseModel, omit_defaults: tuple[str, ...] = ()) -> str:
    """Short digest of configuration sections (what a stage's results depend on).

    Parameters
    ----------
    *models : pydantic.BaseModel
        The sections, in order.
    omit_defaults : tuple of str
        Top-level fields left out of a section while they hold their default: settings added
        after results were stored without them, so those results keep their digest.

    Returns
    -------
    str
        16 hex digits of the SHA-256 of the sections' JSON.
    """
    dumps = []
    for m in models:
        dump = m.model_dump(mode="json")
        for name in omit_defaults:
            field = type(m).model_fields.get(name)
            if field is not None and getattr(m, name) == field.get_default(
                call_default_factory=True
            ):
                dump.pop(name, None)
        dumps.append(dump)
    payload = json.dumps(dumps, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:16]

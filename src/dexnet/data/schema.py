"""Field schemas of the training datasets (one row per grasp thumbnail).

Conventions: thumbnails are float32 depth in meters, channels last, centered on the grasp
pixel with the grasp axis along the middle row (parallel jaw) or the approach along the
middle column (suction), DESIGN.md section 3 and thesis 4.2 / 7.3. The network inputs are
``depth_images`` and ``grasp_depths`` (plus ``approach_angles`` for suction); the rest locates
each row in its image, object and stable pose (for splits, debugging and evaluation).
"""

from __future__ import annotations

from dexnet.data.dataset import FieldSpec
from dexnet.errors import ConfigError

__all__ = ["PARALLEL_JAW_FIELDS", "SUCTION_FIELDS", "schema_for"]


def _common(size: int) -> dict[str, FieldSpec]:
    return {
        "depth_images": FieldSpec(
            "float32", (size, size, 1), "grasp-aligned depth thumbnail, meters"
        ),
        "grasp_depths": FieldSpec(
            "float32", (), "depth of the grasp center along the optical axis, m"
        ),
        "grasp_centers": FieldSpec("float32", (2,), "grasp center in the full image (u, v), px"),
        "labels": FieldSpec("uint8", (), "1 = robust grasp (metric above threshold)"),
        "metrics": FieldSpec("float32", (), "robust metric value (label source)"),
        "object_ids": FieldSpec("int32", (), "index into metadata['objects']"),
        "pose_ids": FieldSpec("int32", (), "stable pose index of the object"),
        "image_ids": FieldSpec("int64", (), "global rendered-image index"),
        "grasp_ids": FieldSpec("int32", (), "grasp index in the object database"),
    }


def schema_for(gripper: str, size: int = 32) -> dict[str, FieldSpec]:
    """Schema of a ``"parallel_jaw"`` or ``"suction"`` dataset with ``size``² thumbnails.

    Parameters
    ----------
    gripper : {"parallel_jaw", "suction"}
        Gripper kind; adds its grasp fields to the common ones.
    size : int
        Thumbnail side in pixels (32 for Dex-Net 2.0/3.0, 96 for 4.0).

    Returns
    -------
    dict of str to FieldSpec
        Field name to dtype, per-row shape and description (units in each description).

    Raises
    ------
    ConfigError
        ``gripper`` is neither kind.
    """
    fields = _common(size)
    if gripper == "parallel_jaw":
        fields["grasp_angles"] = FieldSpec("float32", (), "in-plane axis angle from +u, rad")
        fields["grasp_widths"] = FieldSpec("float32", (), "opening width in the image, px")
        fields["collision_free"] = FieldSpec("uint8", (), "1 = gripper approach collision-free")
    elif gripper == "suction":
        fields["approach_angles"] = FieldSpec("float32", (), "approach vs optical axis, rad")
        fields["approach_image_angles"] = FieldSpec(
            "float32", (), "in-plane angle of the projected approach from +u, rad"
        )
    else:
        raise ConfigError(f"gripper must be 'parallel_jaw' or 'suction', got {gripper!r}")
    return fields


PARALLEL_JAW_FIELDS = schema_for("parallel_jaw")
SUCTION_FIELDS = schema_for("suction")

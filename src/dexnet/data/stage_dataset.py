"""Dataset stage for one object: render each stable pose, project grasps, cut thumbnails.

Pure function of (object record, object index, config, seed). For every stable pose and
``images_per_pose`` times: sample a planar pose on the table and a camera (thesis 4.1 /
7.7.3), render depth with the table, optionally add noise, project the object's grasps for
that pose into the image, keep the visible ones (inside the image by half a crop, not
occluded; parallel jaw: axis parallel to the table), and cut grasp-aligned thumbnails.
"""

from __future__ import annotations

import numpy as np

from dexnet.data.config import GenerationConfig
from dexnet.data.schema import schema_for
from dexnet.data.seeding import derive_rng
from dexnet.data.stage_database import grasps_of

__all__ = ["render_object_rows"]

#: Suction target points must be on the visible surface within this depth (m).
SUCTION_VISIBILITY_TOL = 0.005


def render_object_rows(
    record: dict, object_id: int, config: GenerationConfig, backend: str = "auto"
) -> dict:
    """Dataset rows of one object (every field of the gripper's schema).

    Parameters
    ----------
    record : dict
        The object's database record.
    object_id : int
        Index of the object in the dataset's object list.
    config : GenerationConfig
    backend : str
        Render backend (:func:`dexnet.render.backend_names`; ``"auto"`` picks one).

    Returns
    -------
    dict of str to ndarray
        Rows in (pose, image, grasp) order; possibly zero rows.
    """
    import trimesh

    from dexnet.render import Scene, add_noise, place_on_table, render, sample_cameras
    from dexnet.render.scene import sample_planar_poses

    ds = config.dataset
    gripper_kind = "suction" if ds.gripper == "suction" else "parallel_jaw"
    schema = schema_for(gripper_kind, ds.thumbnail.size)
    key = record["@attrs"]["key"]
    mesh = trimesh.Trimesh(record["mesh"]["vertices"], record["mesh"]["faces"], process=False)
    poses = record["stable_poses"]["T_table_obj"]
    blocks = []
    for p, T_table_obj in enumerate(poses):
        grasps = grasps_of(record, ds.gripper, p)
        for i in range(ds.images_per_pose):
            rng = derive_rng(config.seed, "image", key, p, i)
            camera = sample_cameras(rng, 1, ds.camera)[0]
            x, y, theta = sample_planar_poses(rng, 1, ds.planar_pose)[0]
            placed = place_on_table(mesh, T_table_obj, x, y, theta, name=key)
            depth, _ = render(Scene((placed,)), camera, backend=backend)
            if ds.noise is not None:
                depth = add_noise(depth, rng, ds.noise)
            T_camera_obj = camera.T_camera_world @ placed.T_world_obj
            image_id = (object_id * config.database.max_stable_poses + p) * ds.images_per_pose + i
            rows = _rows_for_image(depth, camera, T_camera_obj, grasps, config)
            if rows is None:
                continue
            n = len(rows["labels"])
            rows.update(
                object_ids=np.full(n, object_id),
                pose_ids=np.full(n, p),
                image_ids=np.full(n, image_id),
            )
            blocks.append(rows)
    if not blocks:
        return {name: np.zeros((0, *spec.shape), spec.dtype) for name, spec in schema.items()}
    return {
        name: np.concatenate([b[name] for b in blocks]).astype(spec.dtype)
        for name, spec in schema.items()
    }


def _rows_for_image(depth, camera, T_camera_obj, grasps, config) -> dict | None:
    from dexnet.geometry import transform_points
    from dexnet.render.image_grasps import (
        in_image,
        project_grasps,
        project_suction_grasps,
        unoccluded,
    )
    from dexnet.render.thumbnails import grasp_thumbnails, suction_thumbnails

    ds = config.dataset
    margin = 0.5 * ds.thumbnail.crop_size
    index = np.arange(len(grasps["metric"]))
    if grasps["kind"] == "parallel_jaw":
        # both jaw tips must lie in front of the camera to project
        half = 0.5 * grasps["widths"][:, None] * grasps["axes"]
        tips = np.concatenate([grasps["centers"] - half, grasps["centers"] + half])
        in_front = (transform_points(T_camera_obj, tips)[:, 2] > 0).reshape(2, -1).all(axis=0)
        keep = grasps["aligned"] & in_front
        image = project_grasps(
            None,
            T_camera_obj,
            camera.intrinsics,
            centers=grasps["centers"][keep],
            axes=grasps["axes"][keep],
            widths=grasps["widths"][keep],
        )
        visible = in_image(image.centers, depth.shape, margin) & unoccluded(
            image.centers, image.depths, depth, ds.occlusion_tolerance
        )
    else:
        keep = transform_points(T_camera_obj, grasps["points"])[:, 2] > 0
        image = project_suction_grasps(
            grasps["points"][keep], grasps["approaches"][keep], T_camera_obj, camera.intrinsics
        )
        facing = image.approach_angles < 0.5 * np.pi  # approach points away from the camera
        visible = (
            facing
            & in_image(image.centers, depth.shape, margin)
            & unoccluded(image.centers, image.depths, depth, SUCTION_VISIBILITY_TOL)
        )
    chosen = index[keep][visible]
    if len(chosen) == 0:
        return None
    image = _select(image, np.flatnonzero(visible))
    metric = grasps["metric"][chosen]
    free = grasps["collision_free"][chosen]
    positive = metric > grasps["threshold"]
    if ds.require_collision_free:
        positive &= free
    rows = {
        "grasp_depths": image.depths,
        "grasp_centers": image.centers,
        "labels": positive.astype(np.uint8),
        "metrics": metric,
        "grasp_ids": chosen,
    }
    if grasps["kind"] == "parallel_jaw":
        rows["depth_images"] = grasp_thumbnails(depth, image, ds.thumbnail)[..., None]
        rows.update(
            grasp_angles=image.angles,
            grasp_widths=image.widths,
            collision_free=free.astype(np.uint8),
        )
    else:
        rows["depth_images"] = suction_thumbnails(depth, image, ds.thumbnail)[..., None]
        rows.update(approach_angles=image.approach_angles, approach_image_angles=image.angles)
    return rows


def _select(batch, index: np.ndarray):
    """Rows ``index`` of an image-grasp batch (either kind)."""
    from dexnet.render.image_grasps import ImageSuctionGraspBatch

    if isinstance(batch, ImageSuctionGraspBatch):
        return ImageSuctionGraspBatch(
            batch.centers[index],
            batch.angles[index],
            batch.approach_angles[index],
            batch.depths[index],
        )
    return batch[index]

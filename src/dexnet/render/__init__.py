"""Synthetic observations: scenes, cameras, depth rendering, sensor noise, grasp thumbnails.

>>> cam = dexnet.render.sample_cameras(rng, 1)[0]                       # thesis distribution
>>> scene = dexnet.render.Scene((dexnet.render.place_on_table(obj.mesh, pose.T_table_obj),))
>>> depth, mask = dexnet.render.render(scene, cam)                      # float32 m, uint16
>>> noisy = dexnet.render.add_noise(depth, rng)                          # y = α ŷ + ε
>>> grasps = dexnet.render.project_grasps(cands, cam.T_camera_world @ T_world_obj, cam.intrinsics)
>>> thumbs = dexnet.render.grasp_thumbnails(noisy, grasps)              # (N, 32, 32)

Frames and units follow DESIGN.md section 3 (OpenCV camera frame, meters, pixel centers at
integer ``(u, v)``). Renderers are imported lazily (:mod:`dexnet.render.backends`).
"""

from __future__ import annotations

from dexnet.errors import (
    BackendUnavailableError,
    CameraError,
    DepthImageError,
    RenderError,
    SceneError,
)
from dexnet.render.backends import backend_names, get_backend, register_backend
from dexnet.render.camera import Camera, load_camera, sample_cameras
from dexnet.render.config import (
    CameraSamplingConfig,
    NoiseConfig,
    PlanarPoseConfig,
    RenderConfig,
    ThumbnailConfig,
)
from dexnet.render.image_grasps import (
    ImageGraspBatch,
    ImageSuctionGraspBatch,
    axis_parallel_to_table,
    in_image,
    project_grasps,
    project_suction_grasps,
    unoccluded,
)
from dexnet.render.noise import add_noise, sample_correlated_noise, sample_multiplicative_noise
from dexnet.render.preprocess import (
    as_depth_image,
    as_segmask,
    inpaint_depth,
    missing_pixels,
    prepare_depth,
)
from dexnet.render.rendering import depth, render
from dexnet.render.scene import (
    LABEL_BIN,
    LABEL_FIRST_OBJECT,
    LABEL_NONE,
    LABEL_TABLE,
    Scene,
    SceneObject,
    bin_walls,
    object_label,
    place_on_table,
    planar_pose,
    sample_planar_poses,
    table_mesh,
)
from dexnet.render.tf_files import FrameTransform, read_tf, write_tf
from dexnet.render.thumbnails import (
    extract_thumbnails,
    grasp_thumbnails,
    suction_thumbnails,
    thumbnail_affines,
)

__all__ = [
    "LABEL_BIN",
    "LABEL_FIRST_OBJECT",
    "LABEL_NONE",
    "LABEL_TABLE",
    "BackendUnavailableError",
    "Camera",
    "CameraError",
    "CameraSamplingConfig",
    "DepthImageError",
    "FrameTransform",
    "ImageGraspBatch",
    "ImageSuctionGraspBatch",
    "NoiseConfig",
    "PlanarPoseConfig",
    "RenderConfig",
    "RenderError",
    "Scene",
    "SceneError",
    "SceneObject",
    "ThumbnailConfig",
    "add_noise",
    "as_depth_image",
    "as_segmask",
    "axis_parallel_to_table",
    "backend_names",
    "bin_walls",
    "depth",
    "extract_thumbnails",
    "get_backend",
    "grasp_thumbnails",
    "in_image",
    "inpaint_depth",
    "load_camera",
    "missing_pixels",
    "object_label",
    "place_on_table",
    "planar_pose",
    "prepare_depth",
    "project_grasps",
    "project_suction_grasps",
    "read_tf",
    "register_backend",
    "render",
    "sample_cameras",
    "sample_correlated_noise",
    "sample_multiplicative_noise",
    "sample_planar_poses",
    "suction_thumbnails",
    "table_mesh",
    "thumbnail_affines",
    "unoccluded",
    "write_tf",
]

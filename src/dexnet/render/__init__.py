"""Synthetic observations: scenes, cameras, depth rendering, sensor noise, grasp thumbnails.

>>> cam = dexnet.render.sample_cameras(rng, 1)[0]                       # thesis distribution
>>> scene = dexnet.render.Scene((dexnet.render.place_on_table(obj.mesh, pose.T_table_obj),))
>>> depth, mask = dexnet.render.render(scene, cam)                      # float32 m, uint16
>>> noisy = dexnet.render.add_noise(depth, rng)                          # y = α ŷ + ε
>>> grasps = dexnet.render.project_grasps(cands, cam.T_camera_world @ T_world_obj, cam.intrinsics)
>>> thumbs = dexnet.render.grasp_thumbnails(noisy, grasps)              # (N, 32, 32)

Frames and units follow DESIGN.md section 3 (OpenCV camera frame, meters, pixel centers at
integer ``(u, v)``). Renderers are imported lazily (:mod:`dexnet.render.backends`), and so is
every name below: ``import dexnet.render`` imports none of its modules (nor trimesh) until one
is used.
"""

from __future__ import annotations

from dexnet.lazy import lazy_exports

#: Public name -> the module that defines it, imported on first access.
_EXPORTS = {
    "BackendUnavailableError": "dexnet.errors",
    "CameraError": "dexnet.errors",
    "DepthImageError": "dexnet.errors",
    "RenderError": "dexnet.errors",
    "SceneError": "dexnet.errors",
    "backend_names": "dexnet.render.backends",
    "get_backend": "dexnet.render.backends",
    "register_backend": "dexnet.render.backends",
    "unregister_backend": "dexnet.render.backends",
    "Camera": "dexnet.render.camera",
    "load_camera": "dexnet.render.camera",
    "sample_cameras": "dexnet.render.camera",
    "CameraSamplingConfig": "dexnet.render.config",
    "NoiseConfig": "dexnet.render.config",
    "PlanarPoseConfig": "dexnet.render.config",
    "RenderConfig": "dexnet.render.config",
    "ThumbnailConfig": "dexnet.render.config",
    "ImageGraspBatch": "dexnet.render.image_grasps",
    "ImageSuctionGraspBatch": "dexnet.render.image_grasps",
    "axis_parallel_to_table": "dexnet.render.image_grasps",
    "in_image": "dexnet.render.image_grasps",
    "project_grasps": "dexnet.render.image_grasps",
    "project_suction_grasps": "dexnet.render.image_grasps",
    "unoccluded": "dexnet.render.image_grasps",
    "add_noise": "dexnet.render.noise",
    "sample_correlated_noise": "dexnet.render.noise",
    "sample_multiplicative_noise": "dexnet.render.noise",
    "as_depth_image": "dexnet.render.preprocess",
    "as_segmask": "dexnet.render.preprocess",
    "inpaint_depth": "dexnet.render.preprocess",
    "missing_pixels": "dexnet.render.preprocess",
    "prepare_depth": "dexnet.render.preprocess",
    "depth": "dexnet.render.rendering",
    "render": "dexnet.render.rendering",
    "LABEL_BIN": "dexnet.render.scene",
    "LABEL_FIRST_OBJECT": "dexnet.render.scene",
    "LABEL_NONE": "dexnet.render.scene",
    "LABEL_TABLE": "dexnet.render.scene",
    "Scene": "dexnet.render.scene",
    "SceneObject": "dexnet.render.scene",
    "bin_walls": "dexnet.render.scene",
    "object_label": "dexnet.render.scene",
    "place_on_table": "dexnet.render.scene",
    "planar_pose": "dexnet.render.scene",
    "sample_planar_poses": "dexnet.render.scene",
    "table_mesh": "dexnet.render.scene",
    "FrameTransform": "dexnet.render.tf_files",
    "read_tf": "dexnet.render.tf_files",
    "write_tf": "dexnet.render.tf_files",
    "extract_thumbnails": "dexnet.render.thumbnails",
    "grasp_thumbnails": "dexnet.render.thumbnails",
    "suction_thumbnails": "dexnet.render.thumbnails",
    "thumbnail_affines": "dexnet.render.thumbnails",
}


__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS)


__all__ = sorted(_EXPORTS)

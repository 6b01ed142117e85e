"""Pure geometry for dexnet: rigid transforms, rotations, se(3), cameras and camera poses.

Numpy only; the only I/O is reading and writing ``.intr`` camera intrinsics files.

Frames and conventions (DESIGN.md section 3):

- Units are meters and radians; every array is float64 unless stated.
- A transform ``T_a_b`` is a (4, 4) homogeneous matrix mapping frame-``b`` coordinates to
  frame ``a``: ``p_a = R_a_b p_b + t_a_b``. Batches put the batch axes first: (N, 4, 4),
  (N, 3), (N, k, 3); batch axes broadcast as in numpy.
- World/table frame: z up, table plane z = 0.
- Camera frame (OpenCV): x right, y down, z forward along the optical axis; depth is
  camera-frame z. Pixels are (u, v) = (column, row) with pixel centers at integer
  coordinates. Camera poses are returned as ``T_world_camera``.
- Twists are ordered translation first, ``xi = (v, omega)``; rotation vectors are axis times
  angle; quaternions are ordered (w, x, y, z).
- Random functions take a ``numpy.random.Generator``.
"""

from __future__ import annotations

from dexnet.geometry.intrinsics import CameraIntrinsics
from dexnet.geometry.rotations import (
    hat,
    quaternion_to_rotation,
    random_rotation,
    rotation_about_z,
    rotation_from_axis_angle,
    rotation_to_quaternion,
    so3_exp,
    so3_log,
    vee,
)
from dexnet.geometry.se3 import perturb_transform, se3_exp, se3_log
from dexnet.geometry.spherical import (
    camera_pose_from_spherical,
    camera_pose_looking_at,
    sample_camera_poses,
    spherical_to_cartesian,
)
from dexnet.geometry.transforms import (
    compose,
    invert_transform,
    is_rigid_transform,
    make_transform,
    transform_points,
    transform_vectors,
)

__all__ = [
    "CameraIntrinsics",
    "camera_pose_from_spherical",
    "camera_pose_looking_at",
    "compose",
    "hat",
    "invert_transform",
    "is_rigid_transform",
    "make_transform",
    "perturb_transform",
    "quaternion_to_rotation",
    "random_rotation",
    "rotation_about_z",
    "rotation_from_axis_angle",
    "rotation_to_quaternion",
    "sample_camera_poses",
    "se3_exp",
    "se3_log",
    "so3_exp",
    "so3_log",
    "spherical_to_cartesian",
    "transform_points",
    "transform_vectors",
    "vee",
]

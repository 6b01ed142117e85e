"""Bad input gives clear errors or an explicit all-missing image, never garbage."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from render_helpers import make_camera

from dexnet.errors import DexnetError, IntrinsicsError, UnknownNameError
from dexnet.geometry import CameraIntrinsics, camera_pose_looking_at
from dexnet.render import Camera, CameraError, Scene, SceneError, SceneObject, render


def test_zero_focal_length_is_refused():
    with pytest.raises(IntrinsicsError, match="fx must be > 0"):
        CameraIntrinsics(fx=0.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)


def test_camera_looking_away_gives_all_missing_image(backend):
    intrinsics = make_camera().intrinsics
    up = Camera.from_pose(intrinsics, camera_pose_looking_at([0, 0, 0.7], [0, 0, 2.0], [1, 0, 0]))
    box = SceneObject(trimesh.creation.box([0.05] * 3), np.eye(4))
    depth, mask = render(Scene((box,)), up, backend=backend)
    assert depth.shape == (480, 640) and not depth.any() and not mask.any()
    sideways = Camera.from_pose(intrinsics, camera_pose_looking_at([3, 0, 0.7], [6, 0, 0.7]))
    depth, mask = render(Scene((box,), table=False), sideways, backend=backend)
    assert not depth.any() and not mask.any()


def test_empty_scene_is_an_error():
    with pytest.raises(SceneError, match="empty"):
        Scene((), table=False)
    with pytest.raises(SceneError, match="empty"):
        render([], make_camera(), table=False)


def test_invalid_meshes_and_poses():
    with pytest.raises(SceneError, match="no faces"):
        SceneObject(trimesh.Trimesh(), np.eye(4))
    with pytest.raises(SceneError, match="rigid"):
        SceneObject(trimesh.creation.box(), np.diag([2.0, 1, 1, 1]))
    with pytest.raises(SceneError, match="rigid"):
        SceneObject(trimesh.creation.box(), np.full((4, 4), np.nan))
    with pytest.raises(CameraError, match="rigid"):
        Camera(make_camera().intrinsics, np.eye(3))
    with pytest.raises(SceneError, match="conflicts"):
        render(Scene(), make_camera(), table=False)


def test_unknown_backend_lists_known_ones():
    with pytest.raises(UnknownNameError, match="auto, egl, opengl, osmesa, raycast"):
        render(Scene(), make_camera(), backend="povray")


def test_errors_are_dexnet_errors():
    assert issubclass(SceneError, DexnetError) and issubclass(CameraError, DexnetError)

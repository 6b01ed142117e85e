"""Helpers for the policy tests: rendered scenes with known geometry and a test-double model.

``GeometricTestModel`` is a TEST DOUBLE obeying the dexnet.learn model contract
(``config.gripper/input_size/crop_size``, ``predict``, ``predict_image``); its q comes from
thumbnail geometry (material between the jaws, room under the jaw tips), not from learning.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import trimesh

from dexnet.geometry import CameraIntrinsics, camera_pose_from_spherical
from dexnet.policy import Observation
from dexnet.render import BackendUnavailableError, Camera, render

FIXTURES = Path("/work/shared/fixtures/original-dexnet")
TABLE_RADIUS = 0.7  # camera distance from the table center, meters


def fixture_path(relative: str) -> Path:
    """Original-dexnet fixture file, or skip (research-only data, never in the repo)."""
    path = FIXTURES / relative
    if not path.exists():
        pytest.skip(f"fixture {path} not available")
    return path


def make_camera(polar: float = 0.0, azimuth: float = 0.0, f: float = 525.0) -> Camera:
    intrinsics = CameraIntrinsics(fx=f, fy=f, cx=319.5, cy=239.5, width=640, height=480)
    return Camera.from_pose(
        intrinsics, camera_pose_from_spherical(TABLE_RADIUS, polar, azimuth, (0, 0, 0))
    )


@dataclass
class RenderedScene:
    """A rendered scene: depth (m), object mask, camera, and the object's height (m)."""

    depth: np.ndarray
    mask: np.ndarray
    camera: Camera
    height: float
    name: str

    def observation(self, with_pose: bool = False, masked: bool = True) -> Observation:
        pose = self.camera.T_world_camera if with_pose else None
        return Observation.create(
            self.depth, self.camera.intrinsics, self.mask if masked else None, pose
        )


def _scene_meshes(name: str):
    if name == "box":  # 3 cm x 8 cm x 4 cm: graspable only across its 3 cm side
        mesh = trimesh.creation.box([0.03, 0.08, 0.04])
        return [(mesh, _lift(0.02, 0.3))], 0.04
    if name == "cylinder":  # lying can, radius 2 cm, 10 cm long
        mesh = trimesh.creation.cylinder(radius=0.02, height=0.1, sections=48)
        T = _lift(0.02, 0.0)
        T[:3, :3] = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])[:3, :3]
        return [(mesh, T)], 0.04
    if name == "flat-box":  # 3 cm x 8 cm x 1.2 cm: barely taller than the pads reach
        mesh = trimesh.creation.box([0.03, 0.08, 0.012])
        return [(mesh, _lift(0.006, 0.3))], 0.012
    if name == "two-boxes":  # clutter: two boxes side by side
        a = trimesh.creation.box([0.03, 0.06, 0.05])
        b = trimesh.creation.box([0.04, 0.04, 0.03])
        Ta, Tb = _lift(0.025, 0.0), _lift(0.015, 0.0)
        Ta[0, 3], Tb[0, 3] = -0.04, 0.05
        return [(a, Ta), (b, Tb)], 0.05
    raise ValueError(name)


def _lift(z: float, theta: float) -> np.ndarray:
    T = trimesh.transformations.rotation_matrix(theta, [0, 0, 1])
    T[2, 3] = z
    return T


def render_scene(name: str, polar: float = 0.0, backend: str = "raycast") -> RenderedScene:
    """Render a named scene on the table (raycast backend: exact, no GL needed)."""
    items, height = _scene_meshes(name)
    camera = make_camera(polar=polar)
    try:
        depth, labels = render(items, camera, backend=backend)
    except BackendUnavailableError as error:
        pytest.skip(str(error))
    return RenderedScene(depth, labels >= 3, camera, height, name)


class GeometricTestModel:
    """TEST DOUBLE of a GQ-CNN (see the module docstring); deterministic."""

    def __init__(self, gripper: str = "parallel_jaw", focal: float = 525.0) -> None:
        self.config = SimpleNamespace(gripper=gripper, input_size=32, crop_size=96)
        self.focal = focal
        self.calls = 0

    def predict(self, depth_images, grasp_depths, approach_angles=None) -> np.ndarray:
        self.calls += 1
        t = np.asarray(depth_images, dtype=np.float64)[..., 0]
        assert t.ndim == 3 and t.shape[1:] == (32, 32)
        z = np.asarray(grasp_depths, dtype=np.float64)
        m = 16
        if self.config.gripper == "suction":
            patch = t[:, m - 2 : m + 3, m - 2 : m + 3].reshape(len(t), -1)
            flat = np.exp(-patch.std(axis=1) / 0.002)
            return flat * np.cos(np.asarray(approach_angles, dtype=np.float64))
        reach = np.clip(np.rint(0.5 * 0.05 * self.focal / z / 3.0).astype(int) + 1, 1, 14)
        rows = np.arange(len(t))
        tips = np.minimum(t[rows, m, m - reach], t[rows, m, m + reach])
        center = t[:, m, m]
        return _sigmoid((tips - z) / 0.004) * _sigmoid((z - center) / 0.004)

    def predict_image(self, depth, grasp_depths) -> np.ndarray:
        """(A=8, D, H/4, W/4) q on a same-padding stride-4 grid."""
        depth = np.asarray(depth, dtype=np.float64)
        grid = depth[2::4, 2::4]
        out = []
        for angle in np.arange(8) * np.pi / 8:
            per_depth = []
            for z in grasp_depths:
                reach = 0.5 * 0.05 * self.focal / z + 3
                du, dv = np.rint(reach * np.cos(angle)), np.rint(reach * np.sin(angle))
                tips = np.minimum(
                    _shift(depth, du, dv)[2::4, 2::4], _shift(depth, -du, -dv)[2::4, 2::4]
                )
                per_depth.append(_sigmoid((tips - z) / 0.004) * _sigmoid((z - grid) / 0.004))
            out.append(per_depth)
        return np.asarray(out)


def _shift(image: np.ndarray, du: float, dv: float) -> np.ndarray:
    height, width = image.shape
    rows = np.clip(np.arange(height) + int(dv), 0, height - 1)
    cols = np.clip(np.arange(width) + int(du), 0, width - 1)
    return image[rows][:, cols]


def _sigmoid(x):
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def extent_along_axis(mask: np.ndarray, center, angle: float, depth: float, f: float) -> float:
    """Meters of mask along the grasp axis line through the center (the jaws must span it)."""
    t = np.arange(-200, 201)
    u = np.rint(center[0] + t * np.cos(angle)).astype(int)
    v = np.rint(center[1] + t * np.sin(angle)).astype(int)
    inside = (u >= 0) & (u < mask.shape[1]) & (v >= 0) & (v < mask.shape[0])
    hits = np.zeros(len(t), bool)
    hits[inside] = mask[v[inside], u[inside]]
    # the connected run of mask pixels that contains the center
    if not hits[200]:
        return np.inf
    left = 200
    while left > 0 and hits[left - 1]:
        left -= 1
    right = 200
    while right < len(t) - 1 and hits[right + 1]:
        right += 1
    return (right - left + 1) * depth / f

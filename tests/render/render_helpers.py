"""Helpers for the render tests: cameras, rays, fixture paths (imported by the tests)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dexnet.geometry import CameraIntrinsics, camera_pose_from_spherical
from dexnet.render import Camera

FIXTURES = Path("/work/shared/fixtures/original-dexnet")


def fixture_path(relative: str) -> Path:
    """Path of an original-dexnet fixture file, skipping the test when it is absent."""
    path = FIXTURES / relative
    if not path.exists():
        pytest.skip(f"fixture {path} not available (research-only data, not in the repo)")
    return path


def make_camera(
    radius: float = 0.7, polar: float = 0.0, azimuth: float = 0.0, f: float = 525.0,
    width: int = 640, height: int = 480, target=(0.0, 0.0, 0.0), fy: float | None = None,
) -> Camera:  # fmt: skip
    intrinsics = CameraIntrinsics(
        fx=f, fy=f if fy is None else fy, cx=(width - 1) / 2, cy=(height - 1) / 2,
        width=width, height=height,
    )  # fmt: skip
    return Camera.from_pose(intrinsics, camera_pose_from_spherical(radius, polar, azimuth, target))


def pixel_rays_world(camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """Camera center (3,) and world directions (H, W, 3) of rays K⁻¹(u, v, 1) (camera z = 1)."""
    rows, cols = np.indices(camera.shape, dtype=np.float64)
    rays = camera.intrinsics.deproject(np.stack([cols, rows], -1), 1.0)
    return camera.position, rays @ camera.T_world_camera[:3, :3].T

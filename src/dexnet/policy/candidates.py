"""Batches of grasp candidates in an image, with what the samplers learned about them.

A candidate batch wraps an image grasp batch of :mod:`dexnet.render.image_grasps`
(DESIGN.md section 3) and adds the evidence the heuristics need: the edge pixels and
image-plane normals of an antipodal pair, or the point-cloud normal under a suction cup.
Their 3D frames (``T_camera_grasp``, OpenCV camera frame) come from :func:`grasp_poses`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.geometry import CameraIntrinsics
from dexnet.render.image_grasps import ImageGraspBatch, ImageSuctionGraspBatch

__all__ = [
    "ParallelJawCandidates",
    "SuctionCandidates",
    "grasp_poses",
    "opening_pixels",
    "suction_frames",
]

PARALLEL_JAW = "parallel_jaw"
SUCTION = "suction"


def opening_pixels(
    angles: ArrayLike, depths: ArrayLike, width: float, intrinsics: CameraIntrinsics
) -> NDArray[np.float64]:
    """(N,) pixel distance between jaw tips ``width`` meters apart at ``depths``.

    The inverse of the width conversion in :meth:`ImageGraspBatch.poses`, so image grasps
    built with it lift back to exactly ``width`` meters.

    Parameters
    ----------
    angles : (N,) float
        In-plane axis angles from +u towards +v, radians (image pixels).
    depths : (N,) float
        Camera-frame z of the grasp centers, meters.
    width : float
        Jaw opening, meters, along an axis perpendicular to the optical axis.
    intrinsics : CameraIntrinsics
        Focal lengths and skew, pixels.

    Returns
    -------
    (N,) float64
        Distance between the projected jaw tips, pixels.
    """
    a = np.asarray(angles, dtype=np.float64)
    b_y = np.sin(a) / intrinsics.fy
    b_x = (np.cos(a) - intrinsics.skew * b_y) / intrinsics.fx
    norm = np.hypot(b_x, b_y)
    b_x, b_y = b_x / norm, b_y / norm
    pixel_length = np.hypot(intrinsics.fx * b_x + intrinsics.skew * b_y, intrinsics.fy * b_y)
    return width * pixel_length / np.asarray(depths, dtype=np.float64)


@dataclass(frozen=True)
class ParallelJawCandidates:
    """N parallel-jaw candidates.

    Attributes
    ----------
    grasps : ImageGraspBatch
        Centers, axis angles, depths (m) and open-jaw widths (px) at the gripper's opening.
    opening : float
        Gripper opening width, meters.
    contacts : (N, 2, 2) float64 or None
        Edge pixels ``(u, v)`` of the antipodal pair (None for resampled grasps).
    normals : (N, 2, 2) float64 or None
        Unit image-plane outward normals (depth gradient directions) at the contacts.
    """

    grasps: ImageGraspBatch
    opening: float
    contacts: NDArray[np.float64] | None = None
    normals: NDArray[np.float64] | None = None

    kind = PARALLEL_JAW

    def __len__(self) -> int:
        return len(self.grasps)

    def subset(self, index: ArrayLike) -> ParallelJawCandidates:
        """Candidates at an integer or boolean ``index`` (in its order)."""
        i = np.arange(len(self))[np.asarray(index)]
        pick = None if self.contacts is None else self.contacts[i]
        normals = None if self.normals is None else self.normals[i]
        return ParallelJawCandidates(self.grasps[i], self.opening, pick, normals)

    def contact_widths(self, intrinsics: CameraIntrinsics) -> NDArray[np.float64] | None:
        """(N,) distance between the contacts at the grasp depth, meters (None if unknown)."""
        if self.contacts is None:
            return None
        ends = intrinsics.deproject(self.contacts, self.grasps.depths[:, None])
        return np.linalg.norm(ends[:, 1] - ends[:, 0], axis=-1)

    @staticmethod
    def concatenate(batches: list[ParallelJawCandidates]) -> ParallelJawCandidates:
        """One batch from several (contacts kept only if every batch has them)."""
        g = [b.grasps for b in batches]
        grasps = ImageGraspBatch(
            np.concatenate([x.centers for x in g]),
            np.concatenate([x.angles for x in g]),
            np.concatenate([x.depths for x in g]),
            np.concatenate([x.widths for x in g]),
        )
        keep = all(b.contacts is not None for b in batches)
        contacts = np.concatenate([b.contacts for b in batches]) if keep else None
        normals = np.concatenate([b.normals for b in batches]) if keep else None
        return ParallelJawCandidates(grasps, batches[0].opening, contacts, normals)


@dataclass(frozen=True)
class SuctionCandidates:
    """N suction candidates.

    Attributes
    ----------
    grasps : ImageSuctionGraspBatch
        Contact pixels, approach angles and contact depths (m).
    """

    grasps: ImageSuctionGraspBatch

    kind = SUCTION

    def __len__(self) -> int:
        return len(self.grasps)

    def subset(self, index: ArrayLike) -> SuctionCandidates:
        """Candidates at an integer or boolean ``index``."""
        i = np.arange(len(self))[np.asarray(index)]
        g = self.grasps
        return SuctionCandidates(
            ImageSuctionGraspBatch(g.centers[i], g.angles[i], g.approach_angles[i], g.depths[i])
        )

    @staticmethod
    def concatenate(batches: list[SuctionCandidates]) -> SuctionCandidates:
        """One batch from several."""
        g = [b.grasps for b in batches]
        return SuctionCandidates(
            ImageSuctionGraspBatch(
                np.concatenate([x.centers for x in g]),
                np.concatenate([x.angles for x in g]),
                np.concatenate([x.approach_angles for x in g]),
                np.concatenate([x.depths for x in g]),
            )
        )


def suction_frames(points: ArrayLike, approaches: ArrayLike) -> NDArray[np.float64]:
    """(N, 4, 4) suction frames: origin at the contact, z = approach, x ⟂ z nearest camera x.

    Parameters
    ----------
    points : (N, 3) float
        Contact points, meters, camera frame.
    approaches : (N, 3) float
        Approach directions (the cup moves along +z), camera frame; normalized here.

    Returns
    -------
    (N, 4, 4) float64
        ``T_camera_grasp``, OpenCV camera frame, meters.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    z = np.asarray(approaches, dtype=np.float64).reshape(-1, 3)
    z = z / np.linalg.norm(z, axis=-1, keepdims=True)
    ref = np.where(np.abs(z[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    x = ref - np.sum(ref * z, axis=-1, keepdims=True) * z
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    T = np.zeros((len(p), 4, 4))
    T[:, :3, 0], T[:, :3, 1], T[:, :3, 2] = x, np.cross(z, x), z
    T[:, :3, 3], T[:, 3, 3] = p, 1.0
    return T


def grasp_poses(
    candidates: ParallelJawCandidates | SuctionCandidates, intrinsics: CameraIntrinsics
) -> NDArray[np.float64]:
    """(N, 4, 4) ``T_camera_grasp`` of candidates (DESIGN.md section 3 grasp frames).

    Parallel jaw: x = grasp axis, z = optical axis (approach), origin at the jaw center
    (:meth:`ImageGraspBatch.poses`). Suction: :func:`suction_frames` of the contact point
    and approach.

    Parameters
    ----------
    candidates : ParallelJawCandidates or SuctionCandidates
        N candidates: center pixels (u, v), angles (radians), depths (meters).
    intrinsics : CameraIntrinsics
        Of the camera the candidates' image is from, pixels.

    Returns
    -------
    (N, 4, 4) float64
        ``T_camera_grasp``: grasp frames in the OpenCV camera frame, meters.
    """
    if isinstance(candidates, ParallelJawCandidates):
        return candidates.grasps.poses(intrinsics)[0]
    points, approaches = candidates.grasps.poses(intrinsics)
    return suction_frames(points, approaches)

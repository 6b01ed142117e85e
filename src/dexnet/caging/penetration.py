"""Certified penetration depths of a posed part against obstacles, vectorized over poses.

For convex polygons ``A`` (the posed part piece) and ``B`` (an obstacle piece) whose interiors
overlap, the translational penetration depth is the distance from the origin to the boundary
of the Minkowski difference ``B + (-A)``, a convex polygon whose edge normals are ``B``'s and
``-A``'s. With support functions ``h``, it is exactly

    PD(A, B) = min over those normals n of  h_B(n) + h_A(-n),

and ``A`` and ``B`` are disjoint (up to touching) when some term is ``<= 0``. No iteration, no
tolerance (the separating axis theorem in closed form); tested against shapely's Minkowski
difference. For non-convex shapes the maximum over pairs of convex pieces is a lower bound on
the generalized penetration depth (Zhang et al. [188], thesis 6.6).

Why a ball of poses around ``q`` is in collision: if every point of the part moves less than
``PD`` between ``q`` and ``q'``, a line separating ``A(q')`` from ``B`` would separate
``A(q)`` moved by less than ``PD`` along its normal, contradicting the depth. A pose change
``(dx, dy, dtheta)`` moves no point farther than ``|dt| + radius * |dtheta|``, at most
``sqrt(2)`` times the Euclidean norm of ``(dx, dy, radius * dtheta)``: the lifted space of
:mod:`dexnet.caging.complex` therefore uses balls of radius ``PD / sqrt(2)``, or larger for
pieces closer to the center of mass (:func:`ball_weights`).
"""

from __future__ import annotations

import numpy as np

#: Poses per vectorized block; bounds memory at ~ block * 16 * 16 * 8 bytes per array.
POSE_BLOCK = 65536


def _outward_normals(vertices: np.ndarray) -> np.ndarray:
    """``(k, 2)`` unit outward normals of a CCW convex polygon's edges ``v_i -> v_{i+1}``."""
    edges = np.roll(vertices, -1, axis=0) - vertices
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


def convex_penetration(
    part_piece: np.ndarray, obstacle_piece: np.ndarray, poses: np.ndarray
) -> np.ndarray:
    """Exact translational penetration depth of a posed convex piece into a convex obstacle.

    Parameters
    ----------
    part_piece : (k, 2) float, meters, part frame
        Counter-clockwise vertices of a convex piece of the part.
    obstacle_piece : (m, 2) float, meters, world frame
        Counter-clockwise vertices of a convex obstacle piece.
    poses : (S, 3) float
        Part poses ``(x, y, theta)``: meters, meters, radians.

    Returns
    -------
    (S,) float64, meters
        Penetration depth, 0 where the interiors do not overlap.
    """
    a = np.asarray(part_piece, dtype=np.float64)
    b = np.asarray(obstacle_piece, dtype=np.float64)
    poses = np.asarray(poses, dtype=np.float64)
    out = np.empty(len(poses))
    a_normals = _outward_normals(a)
    a_offsets = np.einsum("kd,kd->k", a_normals, a)  # h_A0(n_i): edge i's support
    b_normals = _outward_normals(b)
    b_support = (b_normals @ b.T).max(axis=1)  # h_B(n_j)
    for start in range(0, len(poses), POSE_BLOCK):
        block = poses[start : start + POSE_BLOCK]
        cos, sin = np.cos(block[:, 2]), np.sin(block[:, 2])
        t = block[:, :2]
        # Normals of -A(q): -R(theta) n_i.  h_B(-R n) + h_A(R n) = h_B(-R n) + d_i + (R n) . t
        rn = np.stack(
            [
                cos[:, None] * a_normals[None, :, 0] - sin[:, None] * a_normals[None, :, 1],
                sin[:, None] * a_normals[None, :, 0] + cos[:, None] * a_normals[None, :, 1],
            ],
            axis=2,
        )  # (S, k, 2)
        h_b = np.einsum("skd,md->skm", -rn, b).max(axis=2)
        depth_a = h_b + a_offsets[None, :] + np.einsum("skd,sd->sk", rn, t)
        # Normals of B: h_B(n_j) + h_A(-n_j) = h_B(n_j) - n_j . t - min_i n_j . R a_i
        ra = np.stack(
            [
                cos[:, None] * a[None, :, 0] - sin[:, None] * a[None, :, 1],
                sin[:, None] * a[None, :, 0] + cos[:, None] * a[None, :, 1],
            ],
            axis=2,
        )  # (S, k, 2)
        min_a = np.einsum("md,skd->smk", b_normals, ra).min(axis=2)
        depth_b = b_support[None, :] - t @ b_normals.T - min_a
        depth = np.minimum(depth_a.min(axis=1), depth_b.min(axis=1))
        out[start : start + len(block)] = np.maximum(depth, 0.0)
    return out


def penetration_lower_bound(
    part_pieces: tuple, obstacle_pieces: tuple, poses: np.ndarray, piece_weights=None
) -> np.ndarray:
    """Lower bound on the generalized penetration depth: the deepest pair of convex pieces.

    Pairs whose bounding circles cannot meet at a pose are skipped for that pose.

    Parameters
    ----------
    part_pieces : sequence of (k_i, 2) float, meters, part frame
    obstacle_pieces : sequence of (m_j, 2) float, meters, world frame
    poses : (S, 3) float, meters and radians
    piece_weights : sequence of float, optional
        Factor applied to each part piece's depths before the maximum (see
        :func:`ball_weights`); 1 by default.

    Returns
    -------
    (S,) float64, meters: 0 for poses with no overlapping pair.
    """
    poses = np.asarray(poses, dtype=np.float64)
    best = np.zeros(len(poses))
    cos, sin = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    weights = np.ones(len(part_pieces)) if piece_weights is None else piece_weights
    for piece, weight in zip(part_pieces, weights, strict=True):
        center = piece.mean(axis=0)
        reach = np.linalg.norm(piece - center, axis=1).max()
        world = poses[:, :2] + np.stack(
            [cos * center[0] - sin * center[1], sin * center[0] + cos * center[1]], axis=1
        )
        for obstacle in obstacle_pieces:
            o_center = obstacle.mean(axis=0)
            o_reach = np.linalg.norm(obstacle - o_center, axis=1).max()
            near = np.flatnonzero(np.linalg.norm(world - o_center, axis=1) < reach + o_reach)
            if len(near):
                depth = convex_penetration(piece, obstacle, poses[near])
                best[near] = np.maximum(best[near], weight * depth)
    return best


def ball_weights(part_pieces: tuple, radius: float) -> np.ndarray:
    """Per-piece factors turning a piece's depth into a certified radius in the lift.

    Under a pose change ``(dt, dtheta)`` no point of piece ``i`` moves more than
    ``|dt| + rho_i |dtheta|`` (``rho_i``: its farthest vertex from the center of mass). Over
    a ball of radius ``R`` in the lift ``(x, y, radius * theta)`` that is at most
    ``R sqrt(1 + (rho_i / radius)^2)``, so depth ``d`` certifies ``R = d / sqrt(1 + (rho_i /
    radius)^2)``: ``d / sqrt(2)`` for the piece reaching farthest, more for pieces near the
    center.

    Parameters
    ----------
    part_pieces : sequence of (k_i, 2) float
        Convex pieces of the part, meters, part frame (center of mass at the origin).
    radius : float
        The lift's radius (the part's radius), meters, > 0.

    Returns
    -------
    (n_pieces,) float64 in ``[1 / sqrt(2), 1]``.
    """
    reach = np.array([np.linalg.norm(piece, axis=1).max() for piece in part_pieces])
    return 1.0 / np.sqrt(1.0 + (np.minimum(reach, radius) / radius) ** 2)

"""Seal formation of a suction cup on a mesh: the quasi-static spring model (thesis 7.2.1, 7.6).

For a target point p and approach direction v (into the surface), the undeformed cup is
placed on the approach line and its ring is projected along v onto the mesh:

1. ring vertices c_i and ``samples_per_edge`` points along each perimeter spring are cast
   along v; the perimeter springs follow the surface through those hits (a miss: no seal);
2. the apex a lies on the approach line at the mean ring depth minus the cone height h, and
   never below the surface: depth(a) = min(mean_i depth(c_i) − h, 0) relative to p (the thesis
   states the same with the opposite sign convention for v);
3. the seal is feasible when every perimeter, cone and flexion spring changes length by at
   most ``stretch_limit`` (10 %), the surface inside the ring has no hole, and nothing inside
   the ring rises above the cone (the cone faces would hit the object on approach).

Depths are distances along v from the point where the approach line meets the surface, so
the model works for perturbed target points that lie slightly off the surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.contacts.soft_finger import tangent_frames
from dexnet.geometry.mesh_rays import MeshRayCaster

__all__ = ["SEAL_REASONS", "SealBatch", "seal_batch"]

SEALED, MISSES, OFF_SURFACE, HOLE, UNDECIDABLE, PERIMETER, CONE, FLEXION, COLLISION = range(9)
SEAL_REASONS = {
    SEALED: "seal formed",
    MISSES: "the approach line misses the object",
    OFF_SURFACE: "the contact ring leaves the object surface (edge or gap)",
    HOLE: "the surface has a hole inside the contact ring",
    UNDECIDABLE: "hole test undecidable: the mesh is open (not watertight) under the cup",
    PERIMETER: "a perimeter spring stretches beyond the limit",
    CONE: "a cone spring stretches beyond the limit",
    FLEXION: "a flexion spring stretches beyond the limit",
    COLLISION: "the cup cone would collide with the object inside the ring",
}

#: Depth tolerance (m) for the cone-collision test: surface bumps below 0.1 mm are ignored.
CONE_CLEARANCE_TOL = 1e-4


@dataclass(frozen=True)
class SealBatch:
    """Seal computations for a batch of suction grasps.

    Attributes
    ----------
    sealed : (N,) bool
    reason : (N,) int
        Key of :data:`SEAL_REASONS`.
    center : (N, 3) float64
        Where the approach line meets the surface (contact origin), object frame.
    frame : (N, 3, 3) float64
        Contact frame columns (t1, t2, v): z along the approach, into the object.
    ring : (N, n, 3) float64
        Contact ring vertices on the surface (NaN where missing).
    apex : (N, 3) float64
        Cup apex in the contact configuration.
    stretch : (N, 3) float64
        Largest relative length change of perimeter, cone and flexion springs.
    """

    sealed: np.ndarray
    reason: np.ndarray
    center: np.ndarray
    frame: np.ndarray
    ring: np.ndarray
    apex: np.ndarray
    stretch: np.ndarray

    @property
    def max_stretch(self) -> np.ndarray:
        """(N,) float64: the largest stretch over all springs (spring-stretch metric)."""
        return self.stretch.max(axis=1)


def seal_batch(
    caster: MeshRayCaster,
    points: np.ndarray,
    approaches: np.ndarray,
    cup,
    standoff: float,
    watertight: bool = True,
) -> SealBatch:
    """Compute seal formation for many suction grasps at once.

    Parameters
    ----------
    caster : MeshRayCaster
        Ray caster of the object mesh.
    points : (N, 3) float
        Target points, meters, object frame.
    approaches : (N, 3) float
        Unit approach directions (into the surface).
    cup : SuctionGripper
        Radius, height, vertex count, stretch limit, sampling density.
    standoff : float
        Distance behind the target point the rays start from (beyond the object's extent).
    watertight : bool
        Whether the mesh is closed; a ray missing inside the ring is then a hole, otherwise
        the hole test is undecidable.

    Returns
    -------
    SealBatch
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    v = np.asarray(approaches, dtype=np.float64).reshape(-1, 3)
    v = v / np.linalg.norm(v, axis=1, keepdims=True)
    N, n, k = len(p), cup.num_vertices, cup.samples_per_edge
    t1, t2 = tangent_frames(v)
    frame = np.stack([t1, t2, v], axis=-1)

    # 2D sample layout in the cup plane: ring vertices + edge samples, then interior rings
    angles = 2 * np.pi * np.arange(n) / n
    corners = cup.radius * np.c_[np.cos(angles), np.sin(angles)]  # (n, 2)
    steps = np.arange(k) / k
    edges = (
        corners[:, None] + steps[None, :, None] * (np.roll(corners, -1, axis=0) - corners)[:, None]
    )
    fractions = np.arange(1, cup.interior_rings + 1) / (cup.interior_rings + 1)
    interior = np.vstack([np.zeros((1, 2))] + [f * corners for f in fractions])  # (m, 2)
    layout = np.vstack([interior, edges.reshape(-1, 2)])  # center first
    origins = (
        p[:, None]
        - standoff * v[:, None]
        + layout[None, :, 0, None] * t1[:, None]
        + layout[None, :, 1, None] * t2[:, None]
    )
    dirs = np.broadcast_to(v[:, None], origins.shape)
    distance, _, normal = caster.first_hit(origins.reshape(-1, 3), dirs.reshape(-1, 3))
    distance = distance.reshape(N, -1) - standoff  # depth along v relative to the target point
    facing = np.einsum("nsc,nc->ns", np.nan_to_num(normal.reshape(N, -1, 3)), v) < 0
    hit = np.isfinite(distance) & facing
    m = len(interior)
    # grasps with misses fail below; fill their depths with 0 so the geometry stays finite
    safe = np.where(hit, distance, 0.0)
    center_depth = safe[:, 0]
    depth = safe - center_depth[:, None]  # relative to the surface point on the line
    center = p + center_depth[:, None] * v
    perim_depth = depth[:, m:].reshape(N, n, k)
    perim_2d = edges  # (n, k, 2)
    perim = (
        center[:, None, None]
        + perim_2d[None, ..., 0, None] * t1[:, None, None]
        + perim_2d[None, ..., 1, None] * t2[:, None, None]
        + perim_depth[..., None] * v[:, None, None]
    )
    ring = perim[:, :, 0]  # (N, n, 3) vertices
    ring_depth = perim_depth[:, :, 0].mean(axis=1)
    apex_depth = np.minimum(ring_depth - cup.height, 0.0)
    apex = center + apex_depth[:, None] * v

    # spring stretches
    path = np.concatenate([perim.reshape(N, n * k, 3), perim[:, :1, 0]], axis=1)
    segment = np.linalg.norm(np.diff(path, axis=1), axis=-1).reshape(N, n, k).sum(axis=-1)
    rest_perimeter = 2 * cup.radius * np.sin(np.pi / n)
    cone = np.linalg.norm(ring - apex[:, None], axis=-1)
    rest_cone = np.hypot(cup.radius, cup.height)
    flexion = np.linalg.norm(ring - np.roll(ring, -2, axis=1), axis=-1)
    rest_flexion = 2 * cup.radius * np.sin(2 * np.pi / n)
    stretch = np.stack(
        [
            np.abs(segment / rest_perimeter - 1).max(axis=1),
            np.abs(cone / rest_cone - 1).max(axis=1),
            np.abs(flexion / rest_flexion - 1).max(axis=1),
        ],
        axis=1,
    )

    # cone clearance: the cone surface at radial fraction ρ sits at depth apex + ρ (ring − apex)
    rho = np.concatenate([[0.0], np.repeat(fractions, n)])
    cone_depth = apex_depth[:, None] + rho[None] * (ring_depth - apex_depth)[:, None]
    collides = (depth[:, :m] < cone_depth - CONE_CLEARANCE_TOL).any(axis=1)

    reason = np.full(N, SEALED)
    checks = [
        (COLLISION, collides),
        (FLEXION, stretch[:, 2] > cup.stretch_limit),
        (CONE, stretch[:, 1] > cup.stretch_limit),
        (PERIMETER, stretch[:, 0] > cup.stretch_limit),
        (UNDECIDABLE if not watertight else HOLE, ~hit[:, 1:m].all(axis=1)),
        (OFF_SURFACE, ~hit[:, m:].all(axis=1)),
        (MISSES, ~hit[:, 0]),
    ]
    for code, failed in checks:  # later checks take precedence: the most basic failure wins
        reason[failed] = code
    if not watertight:
        # a ray that enters an open mesh through a gap and meets a back face, or a miss inside
        # the ring: hole or not cannot be told from an open surface
        backface = np.isfinite(distance) & ~facing
        reason[(reason == HOLE) | (backface.any(axis=1) & (reason != SEALED))] = UNDECIDABLE
    stretch[~(hit[:, 0] & hit[:, m:].all(axis=1))] = np.inf  # no contact ring on the surface
    return SealBatch(
        sealed=reason == SEALED,
        reason=reason,
        center=center,
        frame=frame,
        ring=ring,
        apex=apex,
        stretch=stretch,
    )

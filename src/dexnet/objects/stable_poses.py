"""Quasi-static stable resting poses of a rigid object on a plane (thesis 4.1, ref. [49]).

The object is dropped in a uniformly random orientation. It first lands on the convex-hull
triangle hit by the downward ray from the center of mass, with probability equal to the solid
angle that triangle subtends at the COM over 4π. If the COM does not project inside that
triangle, the object topples across the edge whose sector (from the triangle centroid) holds
the projected COM onto the neighbouring triangle, and so on until it reaches a triangle that
holds the projection: a stable face. Coplanar stable triangles are one resting pose, so a box
has 6. This is the algorithm of the original Dex-Net and of ``trimesh.poses``, vectorized: the
topple graph is a successor array and its sinks are found by pointer jumping.

A tessellated round surface splits one physical rest into many facets: a sphere into one per
triangle, a can or capsule lying on its side into one per side section, each under the
probability threshold. :func:`stable_poses` therefore merges rests that are the same up to a
spin about the table normal and sums their probabilities. Two rests are the same when the
resting shapes, after the best spin, are within the Hausdorff distance a
:data:`MERGE_TILT` tilt moves the farthest point of the hull (for convex bodies the Hausdorff
distance is the largest difference of the support functions, which we sample). Only rests
whose contact normals are within :data:`MERGE_SEARCH_ANGLE` are compared, and merging is
transitive along such chains: the continuous families of tessellated round surfaces collapse,
while the discrete copies of a symmetric polyhedron (the six faces of a cube, the sides of
a hexagonal prism) stay separate poses, as in the original Dex-Net. When no rest exceeds the
threshold even after merging, the likeliest one is kept, flagged and logged.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import trimesh

from dexnet.config import StablePoseConfig
from dexnet.constants import NORMAL_PARALLEL_TOL
from dexnet.errors import InvalidMeshError
from dexnet.objects.pose_merging import MERGE_SEARCH_ANGLE, MERGE_TILT, merge_labels

__all__ = [
    "MERGE_SEARCH_ANGLE",
    "MERGE_TILT",
    "StablePose",
    "compute_stable_poses",
    "stable_poses",
]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class StablePose:
    """One resting pose of an object on the table plane z = 0.

    Attributes
    ----------
    T_table_obj : (4, 4) float64
        Maps object-frame points to the table frame: the object rests on z = 0 (its lowest
        point has z = 0) with the center of mass above the table origin (x = y = 0).
    probability : float
        Quasi-static probability of coming to rest in this pose from a random drop.
    normal : (3,) float64
        Outward unit normal, object frame, of the hull facet touching the table (the
        likeliest of the merged facets).
    num_facets : int
        Hull facets merged into this pose: rests that differ only by a spin about the table
        normal (1 for a box face, one per side section for a can lying on its side).
    below_threshold : bool
        True when no pose exceeded ``min_probability`` and this, the likeliest, was kept so
        that a valid object always has a pose.
    """

    T_table_obj: np.ndarray
    probability: float
    normal: np.ndarray
    num_facets: int = 1
    below_threshold: bool = False


def stable_poses(obj, config: StablePoseConfig | None = None) -> list[StablePose]:
    """Stable poses of a :class:`~dexnet.objects.GraspableObject`, likeliest first.

    Rests that differ only by a spin about the table normal are merged first (see the module
    docstring), then the threshold applies to the merged probabilities.

    Parameters
    ----------
    obj : GraspableObject
        Object with ``.mesh`` and ``.center_of_mass`` in the object frame.
    config : StablePoseConfig, optional
        ``min_probability`` (default 0.01, as in the original configs) and ``max_poses``.

    Returns
    -------
    list of StablePose
        Poses with probability above ``min_probability``; not renormalized, so the
        probabilities of a thresholded list sum to less than 1. Never empty: when no pose
        exceeds the threshold, the likeliest is returned with ``below_threshold=True`` and a
        warning is logged.
    """
    config = config or StablePoseConfig()
    transforms, probabilities, normals, counts = _stable_poses(
        obj.mesh.vertices, obj.center_of_mass, min_probability=0.0, merge=True
    )
    keep = probabilities > config.min_probability
    below_threshold = not keep.any()
    if below_threshold:
        keep[0] = True  # likeliest first
        log.warning(
            "%s: none of its %d stable poses exceeds min_probability=%g (likeliest %.4g); "
            "keeping the likeliest, flagged below_threshold",
            getattr(obj, "key", "object"),
            len(probabilities),
            config.min_probability,
            probabilities[0],
        )
    poses = [
        StablePose(
            T_table_obj=T,
            probability=float(p),
            normal=n,
            num_facets=int(c),
            below_threshold=below_threshold,
        )
        for T, p, n, c in zip(
            transforms[keep], probabilities[keep], normals[keep], counts[keep], strict=True
        )
    ]
    return poses[: config.max_poses] if config.max_poses else poses


def compute_stable_poses(
    vertices: np.ndarray,
    center_of_mass: np.ndarray,
    min_probability: float = 0.0,
    merge: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stable resting poses of the convex hull of ``vertices`` with the given COM.

    Parameters
    ----------
    vertices : (n, 3) float
        Object points (mesh vertices), meters, object frame.
    center_of_mass : (3,) float
        Meters, object frame; must lie strictly inside the hull.
    min_probability : float
        Keep poses whose probability exceeds this value (after merging, if ``merge``).
    merge : bool
        Merge rests that differ only by a spin about the table normal and sum their
        probabilities (see the module docstring). False gives one pose per resting hull facet,
        as ``trimesh.poses`` and the original Dex-Net do.

    Returns
    -------
    T_table_obj : (k, 4, 4) float64
        Resting transforms, likeliest first (see :class:`StablePose`). ``k`` may be 0 when
        no pose exceeds ``min_probability`` (e.g. a finely tessellated sphere without
        ``merge``, which rests on any facet with equal probability).
    probabilities : (k,) float64
        Sum to 1 over all poses when ``min_probability`` is 0.
    normals : (k, 3) float64
        Outward facet normals in the object frame (of the likeliest merged facet).

    Raises
    ------
    InvalidMeshError
        The points are flat (no hull volume) or the COM lies outside the hull.
    """
    transforms, probabilities, normals, _ = _stable_poses(
        vertices, center_of_mass, min_probability, merge
    )
    return transforms, probabilities, normals


def _stable_poses(
    vertices: np.ndarray, center_of_mass: np.ndarray, min_probability: float, merge: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`compute_stable_poses` plus the number of facets merged into each pose, (k,) int."""
    com = np.asarray(center_of_mass, dtype=np.float64)
    hull = _convex_hull(np.asarray(vertices, dtype=np.float64))
    normals, mass = _facet_rests(hull, com)
    counts = np.ones(len(mass), dtype=np.int64)
    if merge:
        labels = merge_labels(hull, com, normals)
        counts = np.bincount(labels)
        mass = np.bincount(labels, weights=mass)
        # representative: the lowest COM of the group (e.g. a lemon on its side, not tilted)
        height = (hull.vertices @ normals.T).max(axis=0) - normals @ com
        normals = normals[np.lexsort((height, labels))[np.cumsum(counts) - counts]]
    keep = np.flatnonzero(mass > min_probability)
    keep = keep[np.argsort(-mass[keep], kind="stable")]
    normals = normals[keep].reshape(-1, 3)
    transforms = np.array([_resting_transform(hull.vertices, com, n) for n in normals])
    return transforms.reshape(-1, 4, 4), mass[keep], normals, counts[keep]


def _facet_rests(hull: trimesh.Trimesh, com: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Resting facets of the hull and their quasi-static probabilities, likeliest first.

    Parameters
    ----------
    hull : trimesh.Trimesh
        Convex hull, meters, object frame.
    com : (3,) float64
        Center of mass, meters, object frame.

    Returns
    -------
    normals : (k, 3) float64
        Outward unit normal of each facet with positive probability, object frame.
    probabilities : (k,) float64
        Descending; sum to 1.
    """
    triangles = hull.triangles
    normals = hull.face_normals
    heights = np.einsum("ij,ij->i", normals, com - triangles[:, 0])  # ≤ 0 inside the hull
    if heights.max() >= 0:
        raise InvalidMeshError(
            f"center of mass {com.tolist()} lies on or outside the convex hull; "
            "stable poses are undefined"
        )
    face_probability = _solid_angle_fraction(triangles, com)
    projected = com - heights[:, None] * normals
    stable = _inside_triangles(triangles, normals, projected)
    successor = np.arange(len(triangles))
    unstable = np.flatnonzero(~stable)
    if unstable.size:
        neighbors, edges = _triangle_neighbors(hull)
        successor[unstable] = _topple_targets(
            triangles[unstable],
            normals[unstable],
            projected[unstable],
            neighbors[unstable],
            hull.vertices[edges[unstable]],
        )
    sinks = _resolve_sinks(successor, -heights)
    mass = np.bincount(sinks, weights=face_probability, minlength=len(triangles))
    labels = _coplanar_labels(hull)
    facet_mass = np.bincount(labels, weights=mass)
    facet_ids = np.flatnonzero(facet_mass > 0.0)
    facet_ids = facet_ids[np.argsort(-facet_mass[facet_ids], kind="stable")]
    # representative face per facet: the heaviest sink triangle in it
    order = np.lexsort((-mass, labels))
    first = order[np.searchsorted(labels[order], facet_ids)]
    return normals[first], facet_mass[facet_ids]


def _convex_hull(vertices: np.ndarray) -> trimesh.Trimesh:
    """Convex hull with outward normals (qhull through trimesh, as the reference uses)."""
    if len(vertices) < 4 or np.linalg.matrix_rank(vertices - vertices.mean(axis=0)) < 3:
        raise InvalidMeshError("the points are flat or too few: no convex hull volume")
    return trimesh.convex.convex_hull(vertices)


def _solid_angle_fraction(triangles: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Solid angle of each triangle seen from ``point``, over 4π (Van Oosterom-Strackee).

    Parameters
    ----------
    triangles : (m, 3, 3) float
    point : (3,) float

    Returns
    -------
    (m,) float64 in [0, 1/2]
    """
    r = triangles - point
    a, b, c = r[:, 0], r[:, 1], r[:, 2]
    la, lb, lc = (np.linalg.norm(v, axis=1) for v in (a, b, c))
    numerator = np.abs(np.einsum("ij,ij->i", a, np.cross(b, c)))
    denominator = (
        la * lb * lc
        + np.einsum("ij,ij->i", a, b) * lc
        + np.einsum("ij,ij->i", a, c) * lb
        + np.einsum("ij,ij->i", b, c) * la
    )
    return 2.0 * np.arctan2(numerator, denominator) / (4.0 * np.pi)


def _inside_triangles(triangles: np.ndarray, normals: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Whether each point (in its triangle's plane) lies inside or on that triangle.

    Parameters
    ----------
    triangles : (m, 3, 3) float
    normals : (m, 3) float
        Unit normals, counter-clockwise winding seen from outside.
    points : (m, 3) float

    Returns
    -------
    (m,) bool
    """
    edge = np.roll(triangles, -1, axis=1) - triangles  # (m, 3, 3): v1-v0, v2-v1, v0-v2
    to_point = points[:, None, :] - triangles
    side = np.einsum("mkj,mj->mk", np.cross(edge, to_point), normals)
    scale = np.einsum("mj,mj->m", np.cross(edge[:, 0], -edge[:, 2]), normals)[:, None]
    return (side / scale >= 0).all(axis=1)


def _triangle_neighbors(hull: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """The three neighbouring triangles of every hull triangle and the shared edges.

    Returns
    -------
    neighbors : (m, 3) int
    edges : (m, 3, 2) int
        Vertex indices of the edge shared with each neighbour.
    """
    pairs = hull.face_adjacency
    shared = hull.face_adjacency_edges
    owner = np.concatenate([pairs[:, 0], pairs[:, 1]])
    other = np.concatenate([pairs[:, 1], pairs[:, 0]])
    edges = np.concatenate([shared, shared])
    m = len(hull.faces)
    if len(owner) != 3 * m or np.bincount(owner, minlength=m).max() != 3:
        raise InvalidMeshError("convex hull is not a closed triangle surface")
    order = np.argsort(owner, kind="stable")
    return other[order].reshape(m, 3), edges[order].reshape(m, 3, 2)


def _topple_targets(
    triangles: np.ndarray,
    normals: np.ndarray,
    projected: np.ndarray,
    neighbors: np.ndarray,
    edge_points: np.ndarray,
) -> np.ndarray:
    """Neighbour each unstable triangle topples onto.

    The sector between the triangle centroid and each edge that holds the projected COM
    names the edge; the object rotates about it onto the neighbour sharing it.

    Parameters
    ----------
    triangles : (u, 3, 3) float
    normals : (u, 3) float
    projected : (u, 3) float
        COM projected onto each triangle's plane.
    neighbors : (u, 3) int
    edge_points : (u, 3, 2, 3) float
        End points of the edge shared with each neighbour.

    Returns
    -------
    (u,) int
        Index of the neighbour toppled onto.
    """
    centroid = triangles.mean(axis=1)[:, None, :]  # (u, 1, 3)
    n = normals[:, None, :]
    p1, p2 = edge_points[:, :, 0], edge_points[:, :, 1]
    ccw = np.einsum("ukj,uj->uk", np.cross(p1 - centroid, p2 - centroid), normals) >= 0
    first = np.where(ccw[..., None], p1, p2)
    second = np.where(ccw[..., None], p2, p1)
    q = projected[:, None, :]
    # side of the planes through (centroid, first edge point) and (centroid, second) with n
    left = np.einsum("ukj,ukj->uk", np.cross(first - centroid, n), q - centroid)
    right = np.einsum("ukj,ukj->uk", np.cross(n, second - centroid), q - centroid)
    margin = np.minimum(-left, -right)  # ≥ 0 inside the sector
    return neighbors[np.arange(len(neighbors)), np.argmax(margin, axis=1)]


def _resolve_sinks(successor: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Follow topple edges to their sinks by pointer jumping.

    A cycle (possible only through round-off on nearly degenerate hulls) is broken at its
    member with the lowest center of mass, the physically stable choice.

    Parameters
    ----------
    successor : (m,) int
        Topple target of each triangle (itself when stable).
    height : (m,) float
        COM height above each triangle's plane, meters.

    Returns
    -------
    (m,) int
        Sink triangle reached from each triangle.
    """
    successor = successor.copy()
    steps = int(np.ceil(np.log2(max(len(successor), 2)))) + 1
    while True:
        for _ in range(steps):
            successor = successor[successor]
        looping = successor[successor] != successor
        if not looping.any():
            return successor
        cyclic = np.flatnonzero(looping)
        lowest = cyclic[np.argmin(height[cyclic])]
        successor[lowest] = lowest


def _coplanar_labels(hull: trimesh.Trimesh) -> np.ndarray:
    """Label each hull triangle by its facet (connected set of coplanar triangles).

    Returns
    -------
    (m,) int
        Facet label per triangle, 0..f-1.
    """
    pairs = hull.face_adjacency
    normals = hull.face_normals
    cos = np.einsum("ij,ij->i", normals[pairs[:, 0]], normals[pairs[:, 1]])
    coplanar = pairs[cos > 1.0 - 0.5 * NORMAL_PARALLEL_TOL**2]
    return trimesh.graph.connected_component_labels(coplanar, node_count=len(hull.faces))


def _resting_transform(points: np.ndarray, com: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Transform resting ``points`` on z = 0 on the facet with outward ``normal``.

    The table z axis is -normal; the table x axis is the one trimesh and the original
    Dex-Net choose, so rotations are comparable. The COM lands above the table origin.

    Returns
    -------
    T_table_obj : (4, 4) float64
    """
    z = -normal
    x = np.array([-z[1], z[0], 0.0])
    norm = np.linalg.norm(x)
    x = np.array([1.0, 0.0, 0.0]) if norm == 0.0 else x / norm
    y = np.cross(z, x)
    rotation = np.stack([x, y / np.linalg.norm(y), z])
    T = np.eye(4)
    T[:3, :3] = rotation
    rotated_com = rotation @ com
    T[:3, 3] = [-rotated_com[0], -rotated_com[1], -(points @ rotation[2]).min()]
    return T

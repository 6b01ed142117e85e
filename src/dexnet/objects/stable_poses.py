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
from scipy.spatial import cKDTree

from dexnet.config import StablePoseConfig
from dexnet.constants import NORMAL_PARALLEL_TOL
from dexnet.errors import InvalidMeshError

__all__ = [
    "MERGE_SEARCH_ANGLE",
    "MERGE_TILT",
    "StablePose",
    "compute_stable_poses",
    "stable_poses",
]

log = logging.getLogger(__name__)

#: Two rests are one pose when their resting shapes differ, after the best spin about the
#: table normal, by less than a tilt of this angle (radians) moves the farthest hull point:
#: 2° is 9x the mismatch (0.23°) of neighbouring rests on a 1280-face sphere and moves the
#: surface of a 5 cm object by under 1 mm.
MERGE_TILT = np.radians(2.0)

#: Rests are compared only when their contact normals are within this angle (radians): above
#: the 22.5° between the sides of a 16-section capsule, below the 45° of an octagonal prism,
#: so boxes and prisms of up to 14 sides keep one pose per face.
MERGE_SEARCH_ANGLE = np.radians(25.0)

#: Directions (a Fibonacci sphere) on which support functions are compared; their spacing
#: (~0.22 rad) is finer than the cone of directions a handle or a corner dominates.
_NUM_SUPPORT_DIRECTIONS = 256

#: Candidate rest pairs tested per vectorized step (a work size, not a tolerance).
_PAIR_BATCH = 64

#: Vertex-direction products up to which support values are computed by brute force (one
#: matrix product, 8 MB) rather than by steepest ascent on the hull (work size).
_BRUTE_FORCE_SIZE = 1 << 20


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
        labels = _merge_labels(hull, com, normals)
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


def _merge_labels(
    hull: trimesh.Trimesh, center_of_mass: np.ndarray, normals: np.ndarray
) -> np.ndarray:
    """Group rests that differ only by a spin about the table normal.

    Rest ``i`` puts the hull on the table with the object-frame direction ``normals[i]``
    pointing down. Rests ``i`` and ``j`` are linked when their normals are within
    :data:`MERGE_SEARCH_ANGLE` and a rotation ``Q`` about the COM with
    ``Q normals[i] = normals[j]`` maps the hull to within ``R sin(MERGE_TILT)`` of itself in
    Hausdorff distance, ``R`` the largest distance from the COM to a hull vertex. Groups are
    the connected components of the links. The rotations tried are the shortest one and,
    for each principal axis of the hull's inertia, the rotation about that axis that best
    carries ``normals[i]`` to ``normals[j]`` followed by the shortest correction: a body
    invariant under rotations about an axis through its centroid has that axis as a
    principal axis, so these find the spins of spheres, capsules, cones and many-sided
    prisms without searching.

    Parameters
    ----------
    hull : trimesh.Trimesh
        Convex hull, meters, object frame.
    center_of_mass : (3,) float
        Meters, object frame.
    normals : (k, 3) float
        Outward unit contact normals of the rests, object frame.

    Returns
    -------
    (k,) int
        Group label per rest, 0..g-1, numbered in the order of each group's first rest: for
        rests listed likeliest first, label order is the order of the groups' likeliest rests.
    """
    support = _SupportFunction(hull, center_of_mass)
    tolerance = support.radius * np.sin(MERGE_TILT)
    normals = np.asarray(normals, dtype=np.float64)
    pairs = cKDTree(normals).query_pairs(2 * np.sin(MERGE_SEARCH_ANGLE / 2), output_type="ndarray")
    i, j = pairs.reshape(-1, 2).T
    # a congruence keeps the COM height and the top height: exact necessary conditions
    below, above = support.values(normals), support.values(-normals)
    close = (np.abs(below[i] - below[j]) <= tolerance) & (np.abs(above[i] - above[j]) <= tolerance)
    i, j = i[close], j[close]
    order = np.argsort(-np.einsum("ij,ij->i", normals[i], normals[j]), kind="stable")
    i, j = i[order], j[order]  # closest first: most links are found, the rest skipped
    axes = np.asarray(hull.principal_inertia_vectors, dtype=np.float64)
    parent = np.arange(len(normals))  # union-find forest; each root is its group's minimum
    for start in range(0, len(i), _PAIR_BATCH):
        a, b = i[start : start + _PAIR_BATCH], j[start : start + _PAIR_BATCH]
        apart = parent[a] != parent[b]  # parent is kept flat: entries are roots
        a, b = a[apart], b[apart]
        if not a.size:
            continue
        linked = support.distance(_rotations_between(normals[a], normals[b])) <= tolerance
        retry = np.flatnonzero(~linked)
        if retry.size:
            spun = _axis_candidates(normals[a[retry]], normals[b[retry]], axes)  # (r, 3, 3, 3)
            distance = support.distance(spun.reshape(-1, 3, 3)).reshape(retry.size, -1)
            linked[retry] = distance.min(axis=1) <= tolerance
        for k in np.flatnonzero(linked):
            rx, ry = _root(parent, a[k]), _root(parent, b[k])
            parent[max(rx, ry)] = min(rx, ry)
        while np.any(parent[parent] != parent):
            parent = parent[parent]
    return np.unique(parent, return_inverse=True)[1].reshape(-1)


def _axis_candidates(a: np.ndarray, b: np.ndarray, axes: np.ndarray) -> np.ndarray:
    """Rotations taking unit vectors ``a`` (p, 3) to ``b`` (p, 3) through spins about ``axes``.

    For each unit axis (m, 3): the rotation about it by the angle between the projections of
    ``a`` and ``b`` on its normal plane, followed by the shortest rotation from the result
    to ``b``.

    Returns
    -------
    (p, m, 3, 3) float64
    """
    candidates = []
    for axis in axes:
        pa = a - np.outer(a @ axis, axis)
        pb = b - np.outer(b @ axis, axis)
        angle = np.arctan2(np.cross(pa, pb) @ axis, np.einsum("ij,ij->i", pa, pb))
        spin = _axis_rotations(np.broadcast_to(axis, a.shape), angle)
        spun = np.einsum("pij,pj->pi", spin, a)
        candidates.append(_rotations_between(spun, b) @ spin)
    return np.stack(candidates, axis=1)


class _SupportFunction:
    """Support function of a convex hull about a point, sampled and evaluated exactly.

    ``h(u) = max_v (v - c)·u`` over the hull vertices. For convex bodies the Hausdorff
    distance between ``A`` and ``Q A`` is ``max_u |h(u) - h(Qᵀu)|``; it is sampled on a
    Fibonacci sphere of :data:`_NUM_SUPPORT_DIRECTIONS` directions. Values at rotated
    directions come from steepest ascent along hull edges, started at the maximizer of the
    unrotated direction: a linear function on a convex polytope has no other local maximum,
    so the ascent is exact and visits few vertices for small rotations.
    """

    def __init__(self, hull: trimesh.Trimesh, center: np.ndarray):
        self.points = np.asarray(hull.vertices, dtype=np.float64) - center  # (v, 3)
        self.radius = float(np.linalg.norm(self.points, axis=1).max())
        edges = np.asarray(hull.edges_unique)
        edges = np.concatenate([edges, edges[:, ::-1]])
        edges = edges[np.argsort(edges[:, 0], kind="stable")]
        self.neighbors = edges[:, 1]
        self.offsets = np.concatenate(
            [[0], np.cumsum(np.bincount(edges[:, 0], minlength=len(self.points)))]
        )
        self.directions = _fibonacci_directions(_NUM_SUPPORT_DIRECTIONS)  # (d, 3)
        dots = self.points @ self.directions.T
        self.argmax = dots.argmax(axis=0)  # (d,)
        self.sampled = dots.max(axis=0)  # (d,)

    def values(self, queries: np.ndarray) -> np.ndarray:
        """Support values (m,) at unit ``queries`` (m, 3), by brute force over the vertices."""
        return (self.points @ queries.T).max(axis=0)

    def distance(self, rotations: np.ndarray) -> np.ndarray:
        """Sampled Hausdorff distance between the hull and its image under each rotation.

        Parameters
        ----------
        rotations : (p, 3, 3) float
            Rotations about the center.

        Returns
        -------
        (p,) float64
            Meters.
        """
        queries = (self.directions @ rotations).reshape(-1, 3)  # rows Qᵀu
        if len(self.points) * len(queries) <= _BRUTE_FORCE_SIZE:
            moved = self.values(queries)
        else:
            moved = self._climb(np.tile(self.argmax, len(rotations)), queries)
        moved = moved.reshape(len(rotations), len(self.directions))
        return np.abs(moved - self.sampled).max(axis=1, initial=0.0)

    def _climb(self, start: np.ndarray, queries: np.ndarray) -> np.ndarray:
        """Exact support values (m,) at ``queries`` (m, 3) by ascent from vertices ``start``."""
        current = start.copy()
        value = np.einsum("ij,ij->i", self.points[current], queries)
        active = np.arange(len(queries))
        while active.size:
            vertex = current[active]
            count = self.offsets[vertex + 1] - self.offsets[vertex]
            first = np.cumsum(count) - count
            row = np.repeat(np.arange(active.size), count)
            candidate = self.neighbors[
                np.repeat(self.offsets[vertex] - first, count) + np.arange(count.sum())
            ]
            dots = np.einsum("ij,ij->i", self.points[candidate], queries[active[row]])
            best = np.maximum.reduceat(dots, first)
            improved = best > value[active]
            is_best = np.flatnonzero(dots == best[row])
            choice = np.empty(active.size, dtype=np.int64)
            choice[row[is_best[::-1]]] = candidate[is_best[::-1]]  # first maximizer per row
            current[active[improved]] = choice[improved]
            value[active[improved]] = best[improved]
            active = active[improved]
        return value


def _root(parent: np.ndarray, a: int) -> int:
    """Root of ``a`` in the union-find forest ``parent`` (n,) int."""
    while parent[a] != a:
        a = parent[a]
    return int(a)


def _rotations_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Shortest rotations taking unit vectors ``a`` (p, 3) to ``b`` (p, 3), not antiparallel.

    Returns
    -------
    (p, 3, 3) float64
    """
    skew = _skew(np.cross(a, b))
    c = np.einsum("ij,ij->i", a, b)[:, None, None]
    return np.eye(3) + skew + skew @ skew / (1.0 + c)


def _axis_rotations(axes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Rotations by ``angles`` (p,), radians, about unit ``axes`` (p, 3) (Rodrigues).

    Returns
    -------
    (p, 3, 3) float64
    """
    skew = _skew(axes)
    angles = np.asarray(angles, dtype=np.float64)[:, None, None]
    return np.eye(3) + np.sin(angles) * skew + (1.0 - np.cos(angles)) * (skew @ skew)


def _skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices of vectors (p, 3): ``_skew(v)[k] @ x == cross(v[k], x)``.

    Returns
    -------
    (p, 3, 3) float64
    """
    zero = np.zeros(len(v))
    x, y, z = v.T
    return np.stack([zero, -z, y, z, zero, -x, -y, x, zero], axis=-1).reshape(-1, 3, 3)


def _fibonacci_directions(count: int) -> np.ndarray:
    """Nearly uniform unit directions on the sphere (Fibonacci lattice).

    Returns
    -------
    (count, 3) float64
    """
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    azimuth = np.pi * (1.0 + np.sqrt(5.0)) * k
    r = np.sqrt(1.0 - z**2)
    return np.stack([r * np.cos(azimuth), r * np.sin(azimuth), z], axis=1)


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

"""Merging stable rests that are the same up to a spin about the table normal (issue 15).

A tessellated round surface splits one physical rest into many convex-hull facets (a sphere
into one per triangle, a can lying down into one per side section). :func:`merge_labels`
groups rests whose resting shapes agree, after the best spin, within the Hausdorff distance
a :data:`MERGE_TILT` tilt moves the farthest hull point; :mod:`dexnet.objects.stable_poses`
sums the probabilities of each group.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import cKDTree

__all__ = ["MERGE_SEARCH_ANGLE", "MERGE_TILT", "merge_labels"]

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


def merge_labels(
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

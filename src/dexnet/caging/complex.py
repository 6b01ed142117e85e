"""The sampled configuration-space complex of EBCS-2D (thesis 6.1.3, Algorithm 3 lines 2-12).

Poses are drawn uniformly in ``W = [-l, l]^2 x [0, 2 pi)`` around the obstacles, with
``l = diam(obstacles) + diam(part)`` (Algorithm 3, line 2), until ``s`` of them have a
certified penetration depth ``r > 0`` (rejection sampling, lines 4-9). Each is lifted to
``R^3`` as ``(x, y, radius * theta)`` (the part's
radius makes a turn and a shift that move the part equally far comparable) and carries a ball
of radius ``nu * max(w r - eps, 0)`` that lies inside the collision space, ``w`` between
``1 / sqrt(2)`` and 1 by the depth's piece (:func:`~dexnet.caging.penetration.ball_weights`;
``eps``, ``nu`` as thesis 6.6).

The circle of angles is glued back: samples with ``theta`` within ``angle_margin`` of the seam
are copied one turn over, the triangulation is built on the unrolled range, and only the
tetrahedra whose centroid lies in one turn ``[0, 2 pi radius)`` are kept as nodes of the free
space; a neighbour across the seam is replaced by its translate one turn over (the regular
triangulation is locally periodic away from the ends of the unrolled range). A neighbour with
no translate counts as the outside, which can only lower a bound. So a part that spins freely
inside a cage is still caged, and every free path in SE(2) is a path in this graph.

gudhi builds the weighted Delaunay (regular) triangulation ``D`` and its weighted alpha shape
at alpha = 0, ``A`` (simplices whose filtration value is ``<= 0``), a subset of the union of
balls and so of the collision space [37]. The free space is represented by the simplices of
``D - A``: tetrahedra joined through shared free triangles; triangles on the convex hull of
``D`` lead outside ("infinity").
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from dexnet.caging.penetration import ball_weights, penetration_lower_bound
from dexnet.caging.polygons import Obstacles, Part
from dexnet.errors import ConfigError

#: Numeric slack subtracted from every penetration depth (thesis 6.6 ``eps``), meters. Our
#: depths are closed-form (no GJK/EPA iteration), so only float rounding needs covering.
DEPTH_SLACK = 1e-9
#: Shrinkage of the certified radii (thesis 6.6 ``nu``): margin for float error in the
#: triangulation and the angle lift.
DEPTH_SHRINK = 0.95
#: Forbidden poses allowed at most, so one call's memory stays bounded (~2 GB of simplices).
MAX_FORBIDDEN = 800_000
#: Give up when fewer than one in this many drawn poses is in collision.
MAX_DRAWS_PER_SAMPLE = 200


@dataclass
class ConfigurationComplex:
    """Weighted Delaunay triangulation of the forbidden pose samples and its free simplices.

    Attributes
    ----------
    points : (N, 3) float64
        Lifted forbidden samples ``(x, y, radius * theta)``, meters.
    radii : (N,) float64, meters
        Certified ball radii in the lift.
    radius : float, meters
        The part's radius used to lift angles.
    tets : (T, 4) int64
        Vertex indices of the free tetrahedra (of ``D - A``) whose centroid lies in the
        fundamental turn ``0 <= z < 2 pi radius``.
    triangles : (F, 3) int64
        Free triangles, matching ``triangle_tets``.
    triangle_tets : (F, 2) int64
        The free tetrahedra (indices into ``tets``) on either side of each free triangle;
        ``-1`` means the outside (a hull triangle, or a seam neighbour without a translate).
        Only triangles touching a tetrahedron of the fundamental turn are kept, and both
        sides are tetrahedra of that turn.
    angle_range : (2,) float64, radians
        Unrolled angle range covered by the lift.
    samples : int
        Poses in collision sampled (``s`` of the thesis), before angle copies.
    drawn : int
        Poses drawn in total to find them (rejection sampling).
    alpha_simplices : int
        Simplices of ``D`` in the alpha shape ``A``.
    seconds : dict
        ``"sampling"`` (poses and penetration depths) and ``"alpha"`` (triangulation, alpha
        shape, free-space graph), seconds.
    """

    points: np.ndarray
    radii: np.ndarray
    radius: float
    tets: np.ndarray
    triangles: np.ndarray
    triangle_tets: np.ndarray
    angle_range: np.ndarray
    samples: int
    drawn: int
    alpha_simplices: int
    seconds: dict = field(default_factory=dict)
    simplex_tree: object = None

    def tet_poses(self) -> np.ndarray:
        """``(T, 3)`` float64: centroid of each free tetrahedron as a pose ``(x, y, theta)``."""
        return self.to_pose(self.points[self.tets].mean(axis=1))

    def to_pose(self, lifted: np.ndarray) -> np.ndarray:
        """Lifted points ``(..., 3)`` to poses ``(x, y, theta)`` with theta in ``[0, 2 pi)``."""
        lifted = np.asarray(lifted, dtype=np.float64)
        theta = np.mod(lifted[..., 2] / self.radius, 2 * math.pi)
        return np.concatenate([lifted[..., :2], theta[..., None]], axis=-1)

    def lift(self, pose) -> np.ndarray:
        """A pose ``(x, y, theta)`` to the lift, theta taken in ``[0, 2 pi)``: ``(3,)`` float64."""
        x, y, theta = (float(v) for v in pose)
        return np.array([x, y, self.radius * (theta % (2 * math.pi))])


def sample_window(part: Part, obstacles: Obstacles) -> tuple[np.ndarray, float]:
    """Center and half-width ``l`` of the sampling window (Algorithm 3, line 2).

    Parameters
    ----------
    part : Part
        The part; its ``radius`` (meters) widens the window.
    obstacles : Obstacles
        Obstacles in the world frame, meters.

    Returns
    -------
    center : (2,) float64
        Center of the obstacles' bounding box, meters, world frame.
    half : float
        ``l``: the bounding box's diagonal plus twice the part's radius, meters.
    """
    min_x, min_y, max_x, max_y = obstacles.bounds()
    center = np.array([(min_x + max_x) / 2, (min_y + max_y) / 2])
    half = math.hypot(max_x - min_x, max_y - min_y) + 2 * part.radius
    return center, half


def build_complex(
    part: Part,
    obstacles: Obstacles,
    samples: int,
    rng: np.random.Generator,
    *,
    angle_margin: float = math.pi / 2,
    keep_tree: bool = False,
    glue: bool = True,
    progress=None,
) -> ConfigurationComplex:
    """Sample poses, certify the forbidden ones and build the configuration-space complex.

    Parameters
    ----------
    part, obstacles : Part, Obstacles
    samples : int
        Poses in collision ``s`` to collect by rejection sampling, uniformly in the window
        (thesis: 200,000; Algorithm 3 line 5 "RejectionSample").
    rng : numpy Generator
    angle_margin : float, radians
        How far past the seam the circle of angles is unrolled (see the module docstring).
    keep_tree : bool
        Keep gudhi's simplex tree (for the persistence diagram).
    glue : bool
        Glue the angle seam (the default). ``False`` keeps the whole unrolled triangulation,
        whose voids are exactly gudhi's diagram of the simplex tree (used by the tests).
    progress : callable, optional
        ``progress(stage: str)`` at each stage, for a CLI's status line.
    """
    import gudhi

    if not 100 <= samples <= MAX_FORBIDDEN:
        raise ConfigError(f"EBCS-2D needs 100 to {MAX_FORBIDDEN:,} pose samples, got {samples}")
    if not 0 < angle_margin <= math.pi:
        raise ConfigError(f"angle_margin must be in (0, pi], got {angle_margin}")
    seconds = {}
    start = time.perf_counter()
    if progress:
        progress("sampling poses")
    poses, radii, drawn = _forbidden_samples(part, obstacles, samples, rng)
    origin = np.arange(len(poses))
    low = poses[:, 2] > 2 * math.pi - angle_margin
    high = poses[:, 2] < angle_margin
    theta = np.concatenate([poses[:, 2], poses[low, 2] - 2 * math.pi, poses[high, 2] + 2 * math.pi])
    xy = np.concatenate([poses[:, :2], poses[low, :2], poses[high, :2]])
    radii = np.concatenate([radii, radii[low], radii[high]])
    points = np.column_stack([xy, part.radius * theta])
    origin = np.concatenate([origin, origin[low], origin[high]])
    turn = np.concatenate(
        [
            np.zeros(len(poses), np.int64),
            -np.ones(low.sum(), np.int64),
            np.ones(high.sum(), np.int64),
        ]
    )
    seconds["sampling"] = time.perf_counter() - start

    start = time.perf_counter()
    if progress:
        progress(f"weighted alpha shape of {len(points):,} forbidden samples")
    alpha = gudhi.AlphaComplex(points=points, weights=radii**2, precision="safe")
    tree = alpha.create_simplex_tree()
    free_tets, free_triangles, in_alpha = _free_simplices(tree)
    if not keep_tree:
        del alpha, tree
        tree = None
    sides = _triangle_tets(free_tets, free_triangles, len(points))
    if glue:
        free_tets, free_triangles, triangle_tets = _glue_turn(
            points, origin, turn, part.radius, free_tets, free_triangles, sides
        )
    else:
        triangle_tets = sides
    seconds["alpha"] = time.perf_counter() - start
    return ConfigurationComplex(
        points=points,
        radii=radii,
        radius=part.radius,
        tets=free_tets,
        triangles=free_triangles,
        triangle_tets=triangle_tets,
        angle_range=np.array([-angle_margin, 2 * math.pi + angle_margin]),
        samples=samples,
        drawn=drawn,
        alpha_simplices=in_alpha,
        seconds=seconds,
        simplex_tree=tree,
    )


def _forbidden_samples(part: Part, obstacles: Obstacles, samples: int, rng: np.random.Generator):
    """Rejection-sample ``samples`` poses in collision (Algorithm 3, lines 4-9).

    Returns ``(poses (samples, 3), certified radii (samples,), poses drawn in total)``.
    """
    center, half = sample_window(part, obstacles)
    weights = ball_weights(part.pieces, part.radius)
    kept_poses, kept_radii, kept, drawn = [], [], 0, 0
    batch = min(4 * samples, 2_000_000)
    while kept < samples:
        if drawn >= MAX_DRAWS_PER_SAMPLE * samples:
            raise ConfigError(
                f"only {kept} of {drawn} poses drawn overlap the obstacles: the part barely "
                f"touches them in the sampling window (half-width {half:.3f} m)"
            )
        poses = np.empty((batch, 3))
        poses[:, :2] = center + rng.uniform(-half, half, size=(batch, 2))
        poses[:, 2] = rng.uniform(0.0, 2 * math.pi, size=batch)
        depth = penetration_lower_bound(part.pieces, obstacles.pieces, poses, weights)
        radii = DEPTH_SHRINK * np.maximum(depth - DEPTH_SLACK, 0.0)
        hit = np.flatnonzero(radii > 0)[: samples - kept]
        kept_poses.append(poses[hit])
        kept_radii.append(radii[hit])
        kept += len(hit)
        drawn += int(hit[-1]) + 1 if kept == samples else batch
    return np.concatenate(kept_poses), np.concatenate(kept_radii), drawn


def _free_simplices(tree) -> tuple:
    """Free tetrahedra ``(T, 4)`` and triangles ``(F, 3)`` (alpha filtration > 0), sorted rows.

    Also returns how many simplices lie in the alpha shape. Streams the simplex tree once,
    keeping flat vertex lists only (a tree of ~10 M simplices fits in well under 1 GB).
    """
    tets, triangles = [], []
    in_alpha = 0
    for simplex, value in tree.get_simplices():
        if value <= 0:
            in_alpha += 1
        elif len(simplex) == 4:
            tets.extend(simplex)
        elif len(simplex) == 3:
            triangles.extend(simplex)
    tets = np.sort(np.asarray(tets, dtype=np.int64).reshape(-1, 4), axis=1)
    triangles = np.sort(np.asarray(triangles, dtype=np.int64).reshape(-1, 3), axis=1)
    return tets, triangles, in_alpha


def _glue_turn(points, origin, turn, radius, tets, triangles, sides):
    """Keep one turn of the unrolled complex and glue its seam (see the module docstring).

    Returns the fundamental turn's tetrahedra, the triangles touching them, and each
    triangle's two sides as indices into the returned tetrahedra (-1 = outside).
    """
    period = 2 * math.pi * radius
    z = points[tets, 2].mean(axis=1)
    home = (z >= 0) & (z < period)
    copy_of = {(int(o), int(k)): i for i, (o, k) in enumerate(zip(origin, turn, strict=True))}
    new_index = np.full(len(tets), -1, dtype=np.int64)
    new_index[home] = np.arange(home.sum())
    key_of_home = {
        tuple(t): new_index[i]
        for i, t in zip(np.flatnonzero(home), tets[home].tolist(), strict=True)
    }
    away = np.flatnonzero(~home)
    for i in away:
        step = 1 if z[i] < 0 else -1
        moved = []
        for v in tets[i].tolist():
            j = copy_of.get((int(origin[v]), int(turn[v]) + step))
            if j is None:
                break
            moved.append(j)
        if len(moved) == 4:
            new_index[i] = key_of_home.get(tuple(sorted(moved)), -1)
    mapped = np.where(sides >= 0, new_index[np.maximum(sides, 0)], -1)
    touches_home = ((sides >= 0) & home[np.maximum(sides, 0)]).any(axis=1)
    return tets[home], triangles[touches_home], mapped[touches_home]


def _keys(triples: np.ndarray, n: int) -> np.ndarray:
    """One int64 key per sorted vertex triple (n < 2**21 vertices)."""
    return (triples[:, 0] * n + triples[:, 1]) * n + triples[:, 2]


def _triangle_tets(tets: np.ndarray, triangles: np.ndarray, n: int) -> np.ndarray:
    """``(F, 2)`` free tetrahedra on either side of each free triangle, -1 for outside.

    A free triangle's cofaces are all free (the alpha shape is closed under faces), so each
    free triangle finds its one (hull) or two tetrahedra among the free ones; a free
    tetrahedron's faces that lie in the alpha shape are walls and join nothing.
    """
    if n >= 2**21:
        raise ConfigError(f"{n} lifted samples exceed the 2**21 this index supports")
    out = np.full((len(triangles), 2), -1, dtype=np.int64)
    if len(triangles) == 0:
        return out
    tri_keys = _keys(triangles, n)
    order = np.argsort(tri_keys)
    sorted_keys = tri_keys[order]
    faces = np.concatenate(
        [tets[:, [1, 2, 3]], tets[:, [0, 2, 3]], tets[:, [0, 1, 3]], tets[:, [0, 1, 2]]]
    )
    owners = np.tile(np.arange(len(tets)), 4)
    face_keys = _keys(faces, n)
    where = np.searchsorted(sorted_keys, face_keys)
    where = np.minimum(where, len(sorted_keys) - 1)
    found = sorted_keys[where] == face_keys  # faces in the alpha shape are walls
    triangle, owners = order[where[found]], owners[found]
    # Each triangle gets its first owner in slot 0 and its second in slot 1.
    first = np.full(len(triangles), -1, dtype=np.int64)
    by_triangle = np.argsort(triangle, kind="stable")
    tri_sorted, own_sorted = triangle[by_triangle], owners[by_triangle]
    starts = np.r_[True, tri_sorted[1:] != tri_sorted[:-1]]
    first[tri_sorted[starts]] = own_sorted[starts]
    out[:, 0] = first
    second = ~starts
    out[tri_sorted[second], 1] = own_sorted[second]
    return out

"""EBCA-2D: a certified lower bound on the escape energy of one part pose (thesis 6.1, [107]).

``escape_energy(part, obstacles, pose)`` samples the configuration space, builds the complex
(:mod:`dexnet.caging.complex`), finds the free tetrahedron holding the pose and returns
``escape level - P(pose)`` (:mod:`dexnet.caging.filtration`): ``math.inf`` for a complete
cage, 0 when the part can leave at no cost.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely

from dexnet.caging.complex import ConfigurationComplex, build_complex
from dexnet.caging.filtration import EscapeLevels, escape_levels
from dexnet.caging.polygons import Obstacles, Part, make_obstacles, make_part
from dexnet.caging.potential import LinearPotential, gravity
from dexnet.errors import ConfigError, PolygonError, PoseInCollisionError

#: Overlap area (m^2) below which a placed part only touches an obstacle.
TOUCH_AREA = 1e-12


@dataclass
class Escape:
    """Result of :func:`escape_analysis`.

    Attributes
    ----------
    energy : float
        Certified lower bound on the minimum escape energy, in the potential's units (meters
        for ``gravity()`` and ``push(...)`` with unit force); ``inf`` for a complete cage.
    pose : (3,) float64
        The analysed pose ``(x, y, theta)``.
    escape_level : float
        Potential at which the pose's free component reaches the outside.
    located : str
        "free" (inside a free tetrahedron), "outside" (beyond the sampled complex: energy 0),
        or "alpha" (inside the certified collision space by float error: energy 0).
    samples : int
        Poses in collision sampled.
    drawn : int
        Poses drawn to find them.
    seconds : dict
        Time per stage: sampling, alpha, filtration, seconds.
    """

    energy: float
    pose: np.ndarray
    escape_level: float
    located: str
    samples: int
    drawn: int
    seconds: dict = field(default_factory=dict)


def as_part(part, *, name: str = "part") -> Part:
    """A :class:`Part` whose frame is the caller's: the centroid must already be the origin.

    Parameters
    ----------
    part : Part, shapely Polygon, (n, 2) vertices or file path
        A Part is returned as is; anything else goes through :func:`make_part`, meters,
        part frame.
    name : str
        Name of the part in messages and reports.

    Returns
    -------
    Part

    Raises
    ------
    PolygonError
        If the polygon is unusable, or its centroid is not at the origin.
    """
    if isinstance(part, Part):
        return part
    made = make_part(part, name=name)
    if np.linalg.norm(made.offset) > 1e-9 + 1e-6 * made.radius:
        raise PolygonError(
            f"part {name}: its centroid {made.offset.tolist()} is not the origin; poses and "
            f"potentials refer to the center of mass, so move it there "
            f"(dexnet.caging.make_part(polygon) does, and reports the offset)"
        )
    return made


def as_obstacles(obstacles) -> Obstacles:
    """:class:`Obstacles` from an Obstacles or a sequence of polygons."""
    return obstacles if isinstance(obstacles, Obstacles) else make_obstacles(list(obstacles))


def as_potential(potential) -> LinearPotential:
    """A :class:`LinearPotential` from one, or from the name "gravity"."""
    if isinstance(potential, LinearPotential):
        return potential
    if potential == "gravity":
        return gravity()
    raise ConfigError(
        f"potential must be 'gravity' or a LinearPotential (dexnet.caging.push(...)); "
        f"got {potential!r}"
    )


def in_collision(part: Part, obstacles: Obstacles, poses: np.ndarray) -> np.ndarray:
    """Exact interior-overlap test (shapely) of the part at each pose.

    Parameters
    ----------
    poses : (S, 3) float, meters and radians

    Returns
    -------
    (S,) bool
    """
    poses = np.atleast_2d(np.asarray(poses, dtype=np.float64))
    placed = np.array([part.placed(q) for q in poses], dtype=object)
    union = obstacles.union
    hits = shapely.intersects(placed, union)
    out = np.zeros(len(poses), dtype=bool)
    for i in np.flatnonzero(hits):
        out[i] = placed[i].intersection(union).area > TOUCH_AREA
    return out


def locate(complex_: ConfigurationComplex, point: np.ndarray) -> int:
    """Index of the free tetrahedron containing a lifted point, or -1.

    Parameters
    ----------
    point : (3,) float64, lifted coordinates
    """
    corners = complex_.points[complex_.tets]  # (T, 4, 3)
    low, high = corners.min(axis=1), corners.max(axis=1)
    candidates = np.flatnonzero(((low <= point) & (point <= high)).all(axis=1))
    if len(candidates) == 0:
        return -1
    c = corners[candidates]
    basis = np.transpose(c[:, 1:] - c[:, :1], (0, 2, 1))  # (K, 3, 3)
    ok = np.abs(np.linalg.det(basis)) > 1e-30
    weights = np.full((len(c), 3), -1.0)
    weights[ok] = np.linalg.solve(basis[ok], (point - c[ok, 0])[..., None])[..., 0]
    inside = (weights >= -1e-12).all(axis=1) & (weights.sum(axis=1) <= 1 + 1e-12)
    hits = candidates[inside]
    return int(hits[0]) if len(hits) else -1


def escape_energy(
    part,
    obstacles,
    pose: Sequence[float],
    potential="gravity",
    *,
    samples: int = 200_000,
    rng: np.random.Generator | None = None,
    angle_margin: float = math.pi / 2,
) -> float:
    """Certified lower bound on the energy the part needs to escape from ``pose`` (EBCA-2D).

    ``math.inf`` for a complete cage, 0 when the part can leave at no cost.
    :func:`escape_analysis` takes the same arguments and also returns the timing and where the
    pose was found.

    Parameters
    ----------
    part : shapely Polygon, (n, 2) vertices, file path or Part
        The part in its own frame, meters, center of mass (centroid) at the origin.
    obstacles : Obstacles or sequence of shapely Polygons
        Fixed obstacles in the world frame, meters.
    pose : (3,) float
        The part's ``(x, y, theta)`` in meters and radians, world frame; collision free.
    potential : "gravity" or LinearPotential
        "gravity": energy per unit weight (meters); ``push(direction)``: meters of travel
        against a unit push force.
    samples : int
        Pose samples in collision ``s`` (thesis 200,000).
    rng : numpy.random.Generator, optional
        Seeded generator; ``default_rng(0)`` when omitted.
    angle_margin : float
        Radians past the angle seam that the circle of angles is unrolled.

    Returns
    -------
    float
        Certified lower bound on the escape energy, in the potential's units.

    Raises
    ------
    PoseInCollisionError
        The pose overlaps an obstacle.
    ConfigError
        The pose is not three finite numbers, or the potential or a setting is invalid.
    PolygonError
        The part or an obstacle is unusable.
    """
    return escape_analysis(
        part, obstacles, pose, potential, samples=samples, rng=rng, angle_margin=angle_margin
    ).energy


def escape_analysis(
    part,
    obstacles,
    pose: Sequence[float],
    potential="gravity",
    *,
    samples: int = 200_000,
    rng: np.random.Generator | None = None,
    angle_margin: float = math.pi / 2,
) -> Escape:
    """:func:`escape_energy` with its details: the bound, escape level, timing per stage.

    Parameters
    ----------
    part : shapely Polygon, (n, 2) vertices, file path or Part
        The part in its own frame, meters, center of mass (centroid) at the origin.
    obstacles : Obstacles or sequence of shapely Polygons
        Fixed obstacles in the world frame, meters (a gripper's jaws, a table, a cup).
    pose : (3,) float
        The part's ``(x, y, theta)`` in meters and radians; must be collision free.
    potential : "gravity" or LinearPotential
        "gravity" returns energy per unit weight (a height, meters); ``push(direction)``
        returns meters of travel against a unit push force.
    samples : int
        Pose samples in collision ``s`` (thesis 200,000).
    rng : numpy Generator, optional
        Seeded generator; ``default_rng(0)`` when omitted, so results are reproducible.
    angle_margin : float
        Radians past the angle seam that the circle of angles is unrolled
        (:func:`~dexnet.caging.complex.build_complex`).

    Returns
    -------
    Escape

    Raises
    ------
    PoseInCollisionError
        The pose overlaps an obstacle.
    ConfigError
        The pose is not three finite numbers, or the potential or a setting is invalid.
    """
    part = as_part(part)
    obstacles = as_obstacles(obstacles)
    potential = as_potential(potential)
    pose = np.asarray(pose, dtype=np.float64).reshape(-1)
    if pose.shape != (3,) or not np.isfinite(pose).all():
        raise ConfigError(f"pose must be three finite numbers (x, y, theta); got {pose.tolist()}")
    if in_collision(part, obstacles, pose[None])[0]:
        raise PoseInCollisionError(f"pose {pose.tolist()} of {part.name} overlaps {obstacles.name}")
    complex_ = build_complex(
        part, obstacles, samples, rng or np.random.default_rng(0), angle_margin=angle_margin
    )
    start = time.perf_counter()
    levels: EscapeLevels = escape_levels(complex_, potential)
    seconds = dict(complex_.seconds, filtration=time.perf_counter() - start)
    lifted = complex_.lift(pose)
    period = 2 * math.pi * complex_.radius
    tet = -1
    for shift in (0.0, period, -period):  # the pose's tetrahedron may be a seam translate
        tet = locate(complex_, lifted + (0.0, 0.0, shift))
        if tet >= 0:
            break
    here = float(potential(pose[:2]))
    if tet < 0:
        located = "alpha" if _inside_hull(complex_, pose) else "outside"
        return Escape(0.0, pose, here, located, samples, complex_.drawn, seconds)
    level = float(levels.escape[tet])
    energy = max(level - here, 0.0)
    return Escape(energy, pose, level, "free", samples, complex_.drawn, seconds)


def _inside_hull(complex_: ConfigurationComplex, pose: np.ndarray) -> bool:
    from scipy.spatial import ConvexHull

    equations = ConvexHull(complex_.points).equations
    point = complex_.lift(pose)
    return bool((equations[:, :3] @ point + equations[:, 3] <= 0).all())

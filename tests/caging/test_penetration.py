"""Penetration depths: exact against shapely's Minkowski difference; certified balls collide."""

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPoint, Point

from dexnet.caging.grippers import zymark_jaws
from dexnet.caging.parts import named_part
from dexnet.caging.penetration import convex_penetration, penetration_lower_bound
from dexnet.caging.verify import poses_in_collision


def _convex(rng, count, scale):
    hull = MultiPoint(rng.normal(size=(count, 2)) * scale).convex_hull
    return np.asarray(shapely.orient_polygons(hull).exterior.coords)[:-1]


def _minkowski_depth(a, b, pose):
    """Reference: distance from the origin to the boundary of B - A(pose), shapely."""
    x, y, t = pose
    rotation = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    placed = a @ rotation.T + (x, y)
    difference = MultiPoint((b[:, None] - placed[None]).reshape(-1, 2)).convex_hull
    origin = Point(0, 0)
    return difference.exterior.distance(origin) if difference.contains(origin) else 0.0


def test_convex_depth_equals_minkowski_difference_distance():
    rng = np.random.default_rng(3)
    errors, overlapping = [], 0
    for _ in range(150):
        a, b = _convex(rng, 7, 0.02), _convex(rng, 5, 0.03)
        pose = np.r_[rng.normal(size=2) * 0.03, rng.uniform(0, 2 * math.pi)]
        depth = convex_penetration(a, b, pose[None])[0]
        reference = _minkowski_depth(a, b, pose)
        overlapping += reference > 0
        errors.append(abs(depth - reference))
    assert overlapping > 30  # the comparison covers real overlaps, not only zeros
    assert max(errors) < 1e-12


def test_separated_and_touching_pieces_have_zero_depth():
    square = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float) * 0.01
    poses = np.array([[0.02, 0, 0], [0.05, 0.0, 0.3], [0.0, 0.0, 0.0]])
    depth = convex_penetration(square, square, poses)
    assert depth[0] == pytest.approx(0.0, abs=1e-15)  # faces touch
    assert depth[1] == 0.0
    assert depth[2] == pytest.approx(0.02)  # full overlap: one side length


def _random_poses(rng, count):
    """(count, 3) poses around the jaws: x, y in [-5, 5] cm, any angle."""
    return np.column_stack(
        [rng.uniform(-0.05, 0.05, (count, 2)), rng.uniform(0, 2 * math.pi, count)]
    )


def _moved_within(rng, part, poses, radius, low):
    """Each pose moved in the lift by a random vector of length in [low, 0.999] x radius."""
    direction = rng.normal(size=(len(poses), 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    lifted = direction * (radius * rng.uniform(low, 0.999, len(poses)))[:, None]
    return poses + np.column_stack([lifted[:, :2], lifted[:, 2] / part.radius])


def test_certified_ball_is_inside_the_collision_space():
    """Any pose within PD / sqrt(2) (lifted metric) of a sampled pose collides (shapely)."""
    part, jaws = named_part("hook"), zymark_jaws(0.03)
    rng = np.random.default_rng(0)
    poses = _random_poses(rng, 4000)
    depth = penetration_lower_bound(part.pieces, jaws.pieces, poses)
    deep, radius = poses[depth > 1e-4][:300], depth[depth > 1e-4][:300] / math.sqrt(2)
    moved = _moved_within(rng, part, deep, radius, 0.0)
    assert poses_in_collision(part.polygon, list(jaws.polygons), moved).all()


def test_lower_bound_is_zero_exactly_when_the_part_is_free():
    part, jaws = named_part("cross"), zymark_jaws(0.03)
    rng = np.random.default_rng(1)
    poses = _random_poses(rng, 3000)
    depth = penetration_lower_bound(part.pieces, jaws.pieces, poses)
    truth = poses_in_collision(part.polygon, list(jaws.polygons), poses)
    assert truth.sum() > 300
    np.testing.assert_array_equal(depth > 1e-12, truth)


def test_weighted_balls_of_pieces_near_the_center_are_inside_the_collision_space():
    """The per-piece radii (larger than PD / sqrt(2) for inner pieces) are still certified."""
    from dexnet.caging.penetration import ball_weights

    part, jaws = named_part("dumbbell"), zymark_jaws(0.03)
    weights = ball_weights(part.pieces, part.radius)
    assert weights.max() > 1 / math.sqrt(2) + 0.05  # the central piece gains
    rng = np.random.default_rng(4)
    poses = _random_poses(rng, 6000)
    radius = penetration_lower_bound(part.pieces, jaws.pieces, poses, weights)
    keep = radius > 1e-4
    moved = _moved_within(rng, part, poses[keep][:400], radius[keep][:400], 0.9)  # near the rim
    assert poses_in_collision(part.polygon, list(jaws.polygons), moved).all()

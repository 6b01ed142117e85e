"""Gripper collision checks: closed-form cases and an independent exact reference."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from dexnet.grasps import ParallelJawGrasp, grasp_frames
from dexnet.grippers import ParallelJawGripper
from dexnet.grippers.collision import BOX_NAMES, GripperCollisionChecker
from rigid_helpers import random_rigid

# box object: 3 cm across x (the grasp axis), 10 cm along y, 3 cm tall (z), centered
BOX_SIZE = (0.03, 0.10, 0.03)


@pytest.fixture
def gripper() -> ParallelJawGripper:
    return ParallelJawGripper.yumi()  # 5 cm opening


@pytest.fixture
def box_mesh() -> trimesh.Trimesh:
    return trimesh.creation.box(BOX_SIZE)


@pytest.fixture
def checker(gripper, box_mesh) -> GripperCollisionChecker:
    return GripperCollisionChecker(gripper, box_mesh)


def frame(center, axis, approach) -> np.ndarray:
    grasp = ParallelJawGrasp(np.asarray(center, float), axis, 0.05)
    return grasp.with_approach(approach).T_obj_grasp


def test_box_geometry_matches_gripper_boxes(gripper, checker):
    widths = np.array([0.0, 0.02, 0.05])
    for swept in (False, True):
        centers, sizes = checker.box_geometry(3, widths, swept)
        for i, w in enumerate(widths):
            boxes = gripper.collision_boxes(w, swept)
            np.testing.assert_allclose(centers[i], [b.center for b in boxes], atol=1e-15)
            np.testing.assert_allclose(sizes, [b.size for b in boxes], atol=1e-15)


def test_centered_grasp_from_above_is_free(checker):
    T = frame([0, 0, 0], [1, 0, 0], [0, 0, -1])  # approach down, axis across the 3 cm side
    assert np.allclose(T[:3, 2], [0, 0, -1])
    for swept in (False, True):
        assert not checker.collides(T, swept=swept)[0]
        assert not checker.box_collisions(T, swept=swept).any()


def test_approach_into_long_side_hits_palm(checker):
    T = frame([0, 0, 0], [1, 0, 0], [0, 1, 0])  # gripper moves +y into the 10 cm side
    hits = checker.box_collisions(T)[0]
    assert dict(zip(BOX_NAMES, hits.tolist(), strict=True)) == {
        "finger_1": False,
        "finger_2": False,
        "palm": True,
    }
    assert checker.collides(T)[0]


def test_width_smaller_than_object_fingers_collide(checker):
    T = frame([0, 0, 0], [1, 0, 0], [0, 0, -1])
    hits = checker.box_collisions(T, width=0.02, swept=False)[0]
    assert hits[0] and hits[1] and not hits[2]
    # per-pose widths
    widths = np.array([0.05, 0.02, 0.031, 0.029])
    got = checker.collides(np.broadcast_to(T, (4, 4, 4)), width=widths, swept=False)
    np.testing.assert_array_equal(got, [False, True, False, True])


def test_sweep_catches_what_the_final_pose_misses(gripper, box_mesh):
    checker = GripperCollisionChecker(gripper, box_mesh)
    # the gripper moves +y through the box and stops past its far end (y = 0.05): the palm
    # (grasp z in [-0.05, -0.02]) is clear at y = 0.12, but the sweep reaches back to y = 0.02
    T = frame([0, 0.12, 0], [1, 0, 0], [0, 1, 0])
    assert not checker.collides(T, swept=False)[0]
    assert checker.collides(T, swept=True)[0]


def test_box_wholly_inside_a_large_object_collides(gripper):
    big = trimesh.creation.box((0.5, 0.5, 0.5))
    checker = GripperCollisionChecker(gripper, big)
    T = frame([0, 0, 0], [1, 0, 0], [0, 0, -1])
    assert checker.box_collisions(T, swept=False)[0].all()


def test_far_away_pose_is_free(checker):
    T = frame([1.0, 0, 0], [1, 0, 0], [0, 0, -1])
    assert not checker.collides(T)[0]


def test_table_collision(checker):
    T_table_obj = np.eye(4)
    T_table_obj[2, 3] = BOX_SIZE[2] / 2  # box resting on the table
    # approach down: finger pads reach finger_radius = 1 cm below the grasp center
    low = frame([0, 0, -0.01], [1, 0, 0], [0, 0, -1])  # pads at obj z -0.02 < -0.015
    high = frame([0, 0, 0.0], [1, 0, 0], [0, 0, -1])  # pads at obj z -0.01
    got = checker.table_collides(np.stack([low, high]), T_table_obj)
    np.testing.assert_array_equal(got, [True, False])
    per_box = checker.table_box_collisions(low, T_table_obj)[0]
    np.testing.assert_array_equal(per_box, [True, True, False])
    # approaching upward from below the table: the sweep starts under the table
    up = frame([0, 0, 0.0], [1, 0, 0], [0, 0, 1])
    assert checker.table_collides(up, T_table_obj, swept=True)[0]
    # per-pose table transforms
    lifted = T_table_obj.copy()
    lifted[2, 3] += 0.01
    got = checker.table_collides(np.stack([low, low]), np.stack([T_table_obj, lifted]))
    np.testing.assert_array_equal(got, [True, False])


def test_table_matches_corner_check(gripper, checker, rng):
    T = np.stack([random_rigid(rng, 0.05) for _ in range(200)])
    T_table_obj = random_rigid(rng, 0.05)
    widths = rng.uniform(0.0, 0.05, 200)
    got = checker.table_box_collisions(T, T_table_obj, widths, swept=True)
    for i in range(200):
        for b, box in enumerate(gripper.collision_boxes(widths[i], swept=True)):
            corners = trimesh.transform_points(box.corners(), T_table_obj @ T[i])
            assert got[i, b] == (corners[:, 2] < 0).any()


# ---------------------------------------------------------------- independent reference
def box_intersects_triangles(center, rotation, size, triangles) -> bool:
    """Separating-axis test of one oriented box against triangles (exact, numpy)."""
    local = (triangles - center) @ rotation  # (T, 3, 3) box frame
    half = 0.5 * np.asarray(size)
    edges = np.stack([local[:, 1] - local[:, 0], local[:, 2] - local[:, 1],
                      local[:, 0] - local[:, 2]], axis=1)  # fmt: skip
    basis = np.eye(3)
    axes = [np.broadcast_to(basis[k], (len(local), 3)) for k in range(3)]
    axes.append(np.cross(edges[:, 0], edges[:, 1]))
    axes += [np.cross(basis[k], edges[:, j]) for k in range(3) for j in range(3)]
    separated = np.zeros(len(local), dtype=bool)
    for a in axes:
        p = np.einsum("tvj,tj->tv", local, a)
        r = np.abs(a) @ half
        separated |= (p.min(axis=1) > r) | (p.max(axis=1) < -r)
    return bool((~separated).any())


def reference_collisions(gripper, mesh, T, width, swept) -> np.ndarray:
    out = np.zeros(3, dtype=bool)
    for b, box in enumerate(gripper.collision_boxes(width, swept)):
        center = T[:3, :3] @ box.center + T[:3, 3]
        surface = box_intersects_triangles(center, T[:3, :3], box.size, mesh.triangles)
        out[b] = surface or bool(mesh.contains(center[None])[0])
    return out


@pytest.mark.parametrize("swept", [False, True])
def test_matches_separating_axis_reference(gripper, asymmetric_mesh, rng, swept):
    checker = GripperCollisionChecker(gripper, asymmetric_mesh)
    n = 300
    T = np.stack([random_rigid(rng, 0.04) for _ in range(n)])
    widths = rng.uniform(0.0, 0.05, n)
    got = checker.box_collisions(T, widths, swept)
    expected = np.array([reference_collisions(gripper, asymmetric_mesh, T[i], widths[i], swept)
                         for i in range(n)])  # fmt: skip
    assert 0.1 < expected.mean() < 0.9  # a mix of free and colliding boxes
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(checker.collides(T, widths, swept), expected.any(axis=1))


def test_grasp_frames_batch(gripper, checker):
    # many approach angles about the x axis at the box center: only approaches with a
    # y component large enough to send the palm into the 10 cm side collide
    angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    T = grasp_frames(np.zeros((16, 3)), np.tile([1.0, 0, 0], (16, 1)), angles)
    got = checker.collides(T)
    approach_y = np.abs(T[:, 1, 2])
    assert got[approach_y > 0.9].all()
    assert not got[approach_y < 1e-9].any()

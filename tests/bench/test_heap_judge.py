"""Full-state labels of arbitrary grasps in a heap, on hand-built bins of boxes."""

from __future__ import annotations

import numpy as np
import pytest

from dexnet.bench.heap_judge import HEAP_REASONS, HeapJudge
from dexnet.bench.judge import BenchPlan
from dexnet.geometry import make_transform

# the camera looks straight down from 0.6 m: camera z = world −z
T_CAMERA = make_transform(np.diag([1.0, -1.0, -1.0]), [0.0, 0.0, 0.6])
DOWN = np.diag([1.0, -1.0, -1.0])  # a grasp frame whose z (approach) points down
QUARTER = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def _jaw(R, center, width=None):
    pose = np.linalg.inv(T_CAMERA) @ make_transform(R, center)
    return BenchPlan("parallel_jaw", pose, None, width)


def _cup(point):
    pose = np.linalg.inv(T_CAMERA) @ make_transform(DOWN, point)
    return BenchPlan("suction", pose, None)


@pytest.fixture(scope="module")
def pair(world_with):
    # a 2 cm cube with a 2 cm cube 3 cm away along x (inside a 5 cm opening across x),
    # and a lone 2 cm cube far along −y
    return world_with([
        ([0.02, 0.02, 0.02], [0.0, 0.0, 0.0101]),
        ([0.02, 0.02, 0.02], [0.03, 0.0, 0.0101]),
        ([0.02, 0.02, 0.02], [0.0, -0.09, 0.0101]),
    ])  # fmt: skip


def test_a_clean_pinch_on_a_lone_cube_is_a_success_with_that_cube_as_target(pair):
    world, (_a, _b, lone) = pair
    judge = HeapJudge(world, T_CAMERA)
    center = world.pose(lone)[:3, 3] + [0.0, 0.0, 0.006]  # 4 mm below the top: clear of the table
    verdict = judge.judge(_jaw(DOWN, center), np.random.default_rng(0))
    assert verdict.success and verdict.reason == "ok" and verdict.target == lone
    assert verdict.robust and verdict.quality > 0


def test_two_objects_between_the_jaws_and_empty_space_are_not_successes(pair):
    world, (a, _b, _lone) = pair
    judge = HeapJudge(world, T_CAMERA)
    center = world.pose(a)[:3, 3] + [0.0, 0.0, 0.006]
    rng = np.random.default_rng(0)
    across_x = judge.judge(_jaw(DOWN, center), rng)  # the neighbour's near half is inside
    assert (across_x.success, across_x.reason, across_x.target) == (False, "several_objects", None)
    across_y = judge.judge(_jaw(DOWN @ QUARTER, center), rng)  # closing along y: a alone
    assert (across_y.success, across_y.reason, across_y.target) == (True, "ok", a)
    assert judge.between_jaws(make_transform(DOWN @ QUARTER, center), 0.05) == [a]
    empty = judge.judge(_jaw(DOWN, [0.0, 0.09, 0.0101]), rng)
    assert (empty.success, empty.reason) == (False, "missed")
    assert judge.judge(BenchPlan("parallel_jaw", None, None, declined=True), rng).reason == (
        "missed"
    )


def test_a_finger_coming_down_on_a_neighbour_is_a_collision(world_with):
    # a 2 cm target beside a 4 cm tall block whose face is 1 mm outside the 2 cm opening
    world, (target, _tall) = world_with([
        ([0.02, 0.02, 0.02], [0.0, 0.0, 0.0101]),
        ([0.02, 0.04, 0.04], [0.022, 0.0, 0.0201]),
    ])  # fmt: skip
    judge = HeapJudge(world, T_CAMERA)
    center = world.pose(target)[:3, 3] + [0.0, 0.0, 0.006]
    verdict = judge.judge(_jaw(DOWN, center, width=0.022), np.random.default_rng(0))
    assert (verdict.success, verdict.reason, verdict.target) == (False, "collision", target)
    alone, (only,) = world_with([([0.02, 0.02, 0.02], [0.0, 0.0, 0.0101])])
    same = HeapJudge(alone, T_CAMERA).judge(
        _jaw(DOWN, alone.pose(only)[:3, 3] + [0.0, 0.0, 0.006], width=0.022),
        np.random.default_rng(0),
    )
    assert same.target == only and same.reason != "collision"  # the neighbour's doing


def test_suction_on_a_tile_top_succeeds_and_a_neighbour_in_the_lips_path_does_not(world_with):
    world, (tile, _cube) = world_with([
        ([0.04, 0.04, 0.02], [0.0, 0.0, 0.0101]),
        ([0.02, 0.02, 0.02], [0.031, 0.0, 0.0101]),
    ])  # fmt: skip
    judge = HeapJudge(world, T_CAMERA)
    top = world.pose(tile)[:3, 3] + [0.0, 0.0, 0.01]
    rng = np.random.default_rng(0)
    center = judge.judge(_cup(top + [-0.01, 0.0, 0.0]), rng)
    assert center.success and center.target == tile and center.reason == "ok"
    edge = judge.judge(_cup(top + [0.015, 0.0, 0.0]), rng)  # the cube's face is within reach
    assert (edge.success, edge.reason) == (False, "several_objects")
    air = judge.judge(_cup([0.0, 0.09, 0.03]), rng)
    assert (air.success, air.reason) == (False, "missed")
    assert judge.first_hit(np.array([0.031, 0.0, 0.3]), np.array([0.0, 0.0, -1.0])) == _cube


def test_reasons_are_the_documented_vocabulary():
    assert HEAP_REASONS[0] == "ok" and len(set(HEAP_REASONS)) == len(HEAP_REASONS)


def test_batched_labels_equal_one_at_a_time_on_clear_cut_plans(pair):
    world, (a, _b, lone) = pair
    judge = HeapJudge(world, T_CAMERA)
    lift = [0.0, 0.0, 0.006]
    plans = [
        _jaw(DOWN, world.pose(lone)[:3, 3] + lift),
        _jaw(DOWN, world.pose(a)[:3, 3] + lift),  # two objects
        _jaw(DOWN @ QUARTER, world.pose(a)[:3, 3] + lift),
        _jaw(DOWN, [0.0, 0.09, 0.0101]),  # nothing
        _cup([0.0, 0.09, 0.03]),  # nothing under the cup
    ]
    many = judge.judge_many(plans, np.random.default_rng(0))
    single = [judge.judge(p, np.random.default_rng(0)) for p in plans]
    assert [(v.reason, v.target, v.success) for v in many] == [
        (v.reason, v.target, v.success) for v in single
    ]
    assert [v.reason for v in many] == ["ok", "several_objects", "ok", "missed", "missed"]
    again = judge.judge_many(plans, np.random.default_rng(0))
    assert [v.quality for v in again] == pytest.approx([v.quality for v in many], nan_ok=True)

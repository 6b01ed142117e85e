"""Full-state oracle in a bin: it picks from the top of the heap, clear of the other objects."""

from __future__ import annotations

import numpy as np
import pytest

from dexnet.bench.bin import BinBenchConfig, _heap, run_bin
from dexnet.bench.heap_oracle import plan_heap_oracle, top_objects
from dexnet.geometry import invert_transform
from dexnet.grippers import GripperCollisionChecker


def _config(objects, **overrides):
    settings = dict(seed=1, episodes=1, num_objects=4, max_attempts=6, objects=objects,
                    backend="raycast")  # fmt: skip
    return BinBenchConfig(**{**settings, **overrides})


@pytest.fixture(scope="module")
def heap(bench_objects):
    world, camera, _ = _heap(_config(bench_objects), 0)
    return world, camera


def test_top_objects_are_sorted_by_height(heap):
    world, _ = heap
    keys = top_objects(world, len(world.keys))
    assert sorted(keys) == sorted(world.keys)
    tops = []
    for key in keys:
        T = world.pose(key)
        vertices = np.asarray(world.object(key).mesh.vertices)
        tops.append((vertices @ T[:3, :3].T + T[:3, 3])[:, 2].max())
    assert tops == sorted(tops, reverse=True)
    assert top_objects(world, 2) == keys[:2]


def test_oracle_grasp_clears_the_whole_heap(heap):
    world, camera = heap
    pick = plan_heap_oracle("parallel_jaw", world, camera.T_world_camera,
                            np.random.default_rng(0), num_samples=30, max_objects=2)  # fmt: skip
    assert not pick.plan.declined and pick.key in top_objects(world, 2)
    assert 0.0 <= pick.plan.q <= 1.0
    T_world_grasp = camera.T_world_camera @ pick.plan.pose
    gripper = world.parallel_jaw
    for key in world.keys:  # the gripper at the chosen pose touches no mesh in the bin
        checker = GripperCollisionChecker(gripper, world.object(key).mesh)
        T = invert_transform(world.pose(key)) @ T_world_grasp
        assert not checker.collides(T, gripper.max_width)[0], key
    walls = GripperCollisionChecker(gripper, world.bin_mesh())
    assert not walls.collides(T_world_grasp, gripper.max_width)[0]
    assert not walls.table_collides(T_world_grasp, np.eye(4), gripper.max_width)[0]


def test_oracle_suction_approaches_from_above(heap):
    world, camera = heap
    pick = plan_heap_oracle("suction", world, camera.T_world_camera, np.random.default_rng(0),
                            num_samples=30)  # fmt: skip
    assert not pick.plan.declined and pick.key in world.keys
    approach = (camera.T_world_camera @ pick.plan.pose)[:3, 2]
    assert approach[2] < 0


def test_oracle_clears_a_small_heap(tmp_path, bench_objects):
    result = run_bin(tmp_path, _config(bench_objects), ["oracle"])
    (episode,) = result.records
    attempts = episode["attempts"]
    assert all(a["target"] is not None for a in attempts)
    # physics is being recalibrated: a loose bound, far above the image heuristics' usual rate
    picks = sum(a["success"] for a in attempts)
    assert picks >= 0.5 * len(attempts)
    assert all(a["object"] == a["target"] for a in attempts if a["success"])

"""Parallel-jaw trials judged by physics: holds, slips, collisions, misses, timing."""

from __future__ import annotations

import numpy as np
import pytest
from sim_helpers import top_down

from dexnet.grasps import InvalidGraspError, ParallelJawGrasp
from dexnet.sim import (
    PhysicsWorld,
    SimConfig,
    SimulationError,
    execute_grasp,
    execute_parallel_jaw,
)


def _bar_world(bar, T_bar, config=None, **object_kwargs):
    world = PhysicsWorld(config)
    key = world.add_object(bar, **object_kwargs)
    world.place_object(key, T_bar)
    assert world.settle().settled
    return world, key


def test_bar_grasped_across_its_3cm_side_at_the_center_is_held(bar, T_bar):
    world, key = _bar_world(bar, T_bar)
    outcome = execute_parallel_jaw(world, top_down(0.0, 0.0, 0.015))
    assert outcome.success, outcome
    assert outcome.reason == "held"
    assert outcome.object_key_contacted == key
    assert outcome.lifted_height > 0.14  # lift 0.15 m; the bar barely slips
    assert outcome.slip < 0.005
    assert world.keys == []  # held objects leave the world (they reached the receptacle)
    assert outcome.wall_time < 1.0, f"{outcome.wall_time:.3f} s per trial"


@pytest.mark.parametrize(
    ("object_kwargs", "why"),
    [
        ({"mass": 2.5}, "24.5 N weight > 2 x 0.5 x 20 N friction"),
        ({"mass": 1.0, "friction_coef": 0.2}, "9.81 N weight > 2 x 0.2 x 20 N friction"),
    ],
)
def test_bar_grasped_near_an_end_slips_when_friction_cannot_carry_it(
    bar, T_bar, object_kwargs, why
):
    world, key = _bar_world(bar, T_bar, **object_kwargs)
    outcome = execute_parallel_jaw(world, top_down(0.0, 0.04, 0.015))
    assert not outcome.success, why
    assert outcome.reason == "dropped"
    assert outcome.lifted_height < 0.01
    assert world.keys == [key]  # it fell back onto the table
    assert world.pose(key)[2, 3] < 0.05


def test_1kg_bar_grasped_near_an_end_pivots_but_is_held(bar, T_bar):
    # 1 kg at 4 cm: friction carries the weight, torsion cannot carry the 0.39 N·m torque,
    # so the bar swings about the closing axis and hangs, still between the fingers.
    world, _ = _bar_world(bar, T_bar, mass=1.0)
    outcome = execute_parallel_jaw(world, top_down(0.0, 0.04, 0.015))
    assert outcome.success
    assert outcome.slip > 0.02


def test_approach_into_the_table_fails_as_a_collision(bar, T_bar):
    world, key = _bar_world(bar, T_bar)
    outcome = execute_parallel_jaw(world, top_down(0.0, 0.0, 0.004))  # fingertips 6 mm deep
    assert not outcome.success
    assert outcome.reason == "collision"
    assert "table" in outcome.detail
    assert world.keys == [key]
    np.testing.assert_allclose(world.pose(key)[:3, 3], T_bar[:3, 3], atol=2e-3)


def test_approach_onto_the_object_fails_as_a_collision(bar, T_bar):
    world, key = _bar_world(bar, T_bar)
    T = top_down(0.0, 0.0, 0.015)
    T[:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]  # across the 10 cm side
    outcome = execute_parallel_jaw(world, T)
    assert (outcome.reason, outcome.detail) == ("collision", f"the approach hit the {key}")


def test_jaws_closing_beside_the_object_miss(bar, T_bar):
    world, _ = _bar_world(bar, T_bar)
    outcome = execute_parallel_jaw(world, top_down(0.2, 0.0, 0.015))
    assert (outcome.reason, outcome.detail) == ("missed", "the jaws closed on nothing")
    assert outcome.object_key_contacted is None


def test_opening_wider_than_the_gripper_is_refused(bar, T_bar):
    world, _ = _bar_world(bar, T_bar)
    with pytest.raises(InvalidGraspError, match="outside the yumi range"):
        execute_parallel_jaw(world, top_down(0.0, 0.0, 0.015), width=0.06)


def test_object_frame_grasp_through_execute(bar, T_bar):
    world, key = _bar_world(bar, T_bar)
    # object frame: long side x, so close along object y at the center, approach from above
    down_in_obj = np.linalg.inv(world.pose(key))[:3, :3] @ [0.0, 0.0, -1.0]
    grasp = ParallelJawGrasp(np.zeros(3), [0.0, 1.0, 0.0], 0.05).with_approach(down_in_obj)
    assert execute_grasp(world, grasp, key).success
    with pytest.raises(SimulationError, match="cannot execute a ndarray"):
        execute_grasp(world, np.eye(4), key)


def test_trials_are_deterministic_from_a_snapshot(bar, T_bar):
    config = SimConfig(trial={"remove_held": False})
    world, key = _bar_world(bar, T_bar, config)
    state = world.snapshot()
    first = execute_parallel_jaw(world, top_down(0.0, 0.03, 0.015))
    pose = world.pose(key)
    world.restore(state)
    second = execute_parallel_jaw(world, top_down(0.0, 0.03, 0.015))
    assert (first.success, first.reason, first.lifted_height, first.slip, first.steps) == (
        second.success,
        second.reason,
        second.lifted_height,
        second.slip,
        second.steps,
    )
    np.testing.assert_array_equal(world.pose(key), pose)


def test_jaws_closing_on_two_objects_side_by_side_fail_as_multiple_objects():
    import trimesh

    from dexnet.objects import make_object

    slab = make_object(trimesh.creation.box([0.02, 0.08, 0.03]), key="slab")
    assert np.allclose(slab.extents, [0.08, 0.03, 0.02])  # PCA order
    world = PhysicsWorld()
    for name, x in (("a", -0.0105), ("b", 0.0105)):  # 2 cm thick along x, 4.1 cm together
        T = np.eye(4)
        T[:3, :3] = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        T[:3, 3] = [x, 0.0, 0.015]
        world.place_object(world.add_object(slab, name), T)
    world.settle()
    outcome = execute_parallel_jaw(world, top_down(0.0, 0.0, 0.015))
    assert outcome.reason == "multiple_objects", outcome
    assert set(outcome.contacted_keys) == {"a", "b"}

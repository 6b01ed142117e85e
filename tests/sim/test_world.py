"""PhysicsWorld: resting contact, object bookkeeping, snapshots, determinism."""

from __future__ import annotations

import numpy as np
import pytest

import dexnet
from dexnet.errors import UnknownNameError
from dexnet.geometry import so3_log
from dexnet.sim import PhysicsWorld, SimulationError


def _rotation_deg(A: np.ndarray, B: np.ndarray) -> float:
    return float(np.degrees(np.linalg.norm(so3_log(A[:3, :3].T @ B[:3, :3]))))


@pytest.mark.parametrize("key", ["builtin/box-00", "builtin/cylinder-00", "pybullet/duck"])
def test_object_rests_on_table_without_sinking_or_jitter(key, convex_cache):
    obj = dexnet.objects.load(key)
    pose = dexnet.objects.stable_poses(obj)[0].T_table_obj
    config = dexnet.sim.SimConfig(decomposition={"cache_dir": convex_cache, "method": "hull"})
    world = PhysicsWorld(config)
    world.place_object(obj, pose)
    assert world.settle().settled
    settled = world.pose(obj.key)
    world.step(int(1.0 / world.timestep))  # one more second at rest
    after = world.pose(obj.key)
    assert np.linalg.norm(after[:3, 3] - settled[:3, 3]) < 1e-3
    assert _rotation_deg(settled, after) < 1.0
    # no sinking: the lowest point stays on the table within the soft-contact penetration
    lowest = (obj.mesh.vertices @ after[:3, :3].T + after[:3, 3])[:, 2].min()
    assert -1e-3 < lowest < 1e-3
    assert np.linalg.norm(after[:3, 3] - pose[:3, 3]) < 2e-3


def test_objects_are_parked_until_placed_and_after_removal(bar, T_bar):
    world = PhysicsWorld()
    key = world.add_object(bar)
    assert world.keys == [] and world.poses() == {}
    world.place_object(key, T_bar)
    assert world.keys == [key]
    np.testing.assert_allclose(world.pose(key), T_bar, atol=1e-12)
    world.remove_object(key)
    world.step(100)
    assert world.keys == []
    assert world.pose(key)[2, 3] > 10  # parked far above, not falling
    world.place_object(key, T_bar)
    assert world.settle().settled


def test_bad_requests_raise_specific_errors(bar, T_bar):
    world = PhysicsWorld()
    key = world.add_object(bar)
    with pytest.raises(SimulationError, match="already"):
        world.add_object(bar)
    with pytest.raises(UnknownNameError, match="no object 'mug'"):
        world.pose("mug")
    with pytest.raises(SimulationError, match="rigid"):
        world.place_object(key, 2 * T_bar)
    with pytest.raises(SimulationError, match="mass"):
        world.add_object(bar, "light", mass=0.0)


def test_mass_override_scales_mass_and_inertia(bar):
    world = PhysicsWorld()
    world.add_object(bar, "heavy", mass=3.0)
    body = world.ids.objects[0].body
    assert world.model.body_mass[body] == pytest.approx(3.0)
    expected = np.sort(np.linalg.eigvalsh(bar.mass_properties.inertia * 3.0))
    np.testing.assert_allclose(np.sort(world.model.body_inertia[body]), expected, rtol=1e-6)


def test_snapshot_restore_replays_exactly(bar, T_bar):
    world = PhysicsWorld()
    dropped = T_bar.copy()
    dropped[2, 3] = 0.1  # falling and bouncing: a state with contacts and velocities
    world.place_object(bar, dropped)
    world.step(50)
    state = world.snapshot()
    world.step(300)
    first = world.pose("bar")
    world.restore(state)
    world.step(300)
    np.testing.assert_array_equal(world.pose("bar"), first)


def test_restore_refuses_a_snapshot_from_before_an_add(bar):
    world = PhysicsWorld()
    state = world.snapshot()
    world.add_object(bar)
    with pytest.raises(SimulationError, match="snapshot has 0 objects"):
        world.restore(state)


def test_scene_renders_current_poses_and_bin(bar, T_bar):
    world = PhysicsWorld(bin=True)
    world.place_object(bar, T_bar)
    scene = world.scene()
    assert len(scene.objects) == 1 and scene.bin is not None
    np.testing.assert_allclose(scene.objects[0].T_world_obj, T_bar, atol=1e-12)
    np.testing.assert_allclose(scene.bin.bounds, world.bin_mesh().bounds)

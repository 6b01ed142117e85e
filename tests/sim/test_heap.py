"""Heaps in a bin (thesis 5.3.5): settling, staying inside, determinism, re-drops."""

from __future__ import annotations

import numpy as np
import pytest

import dexnet
from dexnet.sim import PhysicsWorld, SimConfig, drop_heap, escaped, redrop_escaped

KEYS = [f"pybullet/random_urdfs/{i:03d}" for i in range(5)]


@pytest.fixture(scope="module")
def five():
    return [dexnet.objects.load(key) for key in KEYS]


def _assert_inside_bin(world, poses):
    (lx, ly), height = world.bin.inner_size, world.bin.height
    for key, T in poses.items():
        vertices = world.object(key).mesh.vertices @ T[:3, :3].T + T[:3, 3]
        assert vertices[:, 2].min() > -2e-3, f"{key} sank into the table"
        assert vertices[:, 2].max() < height + 0.1, f"{key} sticks far out of the bin"
        assert abs(T[0, 3]) < lx / 2 and abs(T[1, 3]) < ly / 2, f"{key} left the bin"


def _check_heap(world, poses):
    assert sorted(poses) == sorted(KEYS)
    _assert_inside_bin(world, poses)
    assert escaped(world) == []
    assert world.settle(max_time=0.4).settled  # already at rest


def test_heap_of_five_settles_inside_the_bin(five):
    world, poses = drop_heap(
        five, np.random.default_rng(0), config=SimConfig(decomposition={"method": "hull"})
    )
    assert len(poses) == len(five)
    _check_heap(world, poses)


@pytest.mark.slow
def test_heap_of_five_decomposed_objects_settles_inside_the_bin(five, convex_cache):
    """random_urdfs are unions of convex solids: collided as those solids, not their hulls."""
    config = SimConfig(decomposition={"cache_dir": convex_cache})
    world, poses = drop_heap(five, np.random.default_rng(0), config=config)
    shapes = [world.collision_shape(k) for k in KEYS]
    assert all(s.method == "components" and len(s.parts) >= 2 for s in shapes)
    _check_heap(world, poses)


def test_same_seed_same_heap_exactly(five):
    config = SimConfig(decomposition={"method": "hull"})
    _, first = drop_heap(five, np.random.default_rng(7), config=config)
    _, second = drop_heap(five, np.random.default_rng(7), config=config)
    _, other = drop_heap(five, np.random.default_rng(8), config=config)
    for key in KEYS:
        np.testing.assert_array_equal(first[key], second[key])
    assert any(not np.allclose(first[k], other[k]) for k in KEYS)


def test_escaped_objects_are_redropped_into_the_workspace(five):
    world = PhysicsWorld(SimConfig(decomposition={"method": "hull"}), bin=True)
    key = world.add_object(five[0])
    T = np.eye(4)
    T[:3, 3] = [0.35, 0.0, 0.05]  # outside the bin, on the table
    world.place_object(key, T)
    world.settle()
    assert escaped(world) == [key]
    assert redrop_escaped(world, np.random.default_rng(0)) == [key]
    _assert_inside_bin(world, world.poses())


def test_without_a_bin_the_workspace_is_the_thesis_radius(five):
    world = PhysicsWorld(SimConfig(decomposition={"method": "hull"}))
    key = world.add_object(five[0])
    T = np.eye(4)
    T[:3, 3] = [0.15, 0.15, 0.05]  # 0.21 m from the center > W = 0.2 m
    world.place_object(key, T)
    world.settle()
    assert escaped(world) == [key]


def test_held_object_removal_leaves_the_rest_of_the_heap(five):
    world, poses = drop_heap(
        five, np.random.default_rng(0), config=SimConfig(decomposition={"method": "hull"})
    )
    top = max(poses, key=lambda k: poses[k][2, 3])
    world.remove_object(top)
    world.settle()
    assert sorted(world.keys) == sorted(k for k in KEYS if k != top)
    _assert_inside_bin(world, world.poses())

"""Suction trials judged analytically (``suction_judge="analytic"``): seal by geometry,
attachment limited by the suction-ring wrench bounds. The physics judge:
test_suction_physics.py."""

from __future__ import annotations

import numpy as np
import pytest

import dexnet
from dexnet.grippers import SuctionGripper
from dexnet.sim import PhysicsWorld, SimConfig, execute_suction
from dexnet.sim.hands import teleport
from dexnet.sim.suction_trial import _attach, _contact_wrench, cup_frame

DOWN = np.array([0.0, 0.0, -1.0])
ANALYTIC = SimConfig(trial={"suction_judge": "analytic"})


@pytest.fixture(scope="module")
def cube():
    """builtin/box-00: 5.7 × 5.7 × 5.0 cm, 1 kg."""
    return dexnet.objects.load("builtin/box-00")


def _cube_world(cube, suction=None, mass=None):
    world = PhysicsWorld(ANALYTIC, suction=suction)
    key = world.add_object(cube, mass=mass)
    world.place_object(key, dexnet.objects.stable_poses(cube)[0].T_table_obj)
    assert world.settle().settled
    T = world.pose(cube.key)
    top = (cube.mesh.vertices @ T[:3, :3].T + T[:3, 3])[:, 2].max()
    return world, np.array([T[0, 3], T[1, 3], top])


def test_suction_at_the_center_of_the_top_holds(cube):
    world, top = _cube_world(cube)
    outcome = execute_suction(world, top, DOWN)
    assert outcome.success, outcome
    assert outcome.object_key_contacted == cube.key
    assert outcome.lifted_height > 0.14
    assert outcome.slip < 1e-3  # the weld holds the object rigidly
    assert outcome.wall_time < 1.0


@pytest.mark.parametrize("offset", [0.02, 0.0265])
def test_suction_at_the_edge_forms_no_seal(cube, offset):
    world, top = _cube_world(cube)
    outcome = execute_suction(world, top + [offset, 0.0, 0.0], DOWN)
    assert not outcome.success
    assert outcome.reason == "no_seal"
    assert outcome.object_key_contacted == cube.key
    assert world.keys == [cube.key]


def test_suction_into_the_air_touches_nothing(cube):
    world, top = _cube_world(cube)
    outcome = execute_suction(world, top + [0.2, 0.0, 0.05], DOWN)
    assert (outcome.reason, outcome.object_key_contacted) == ("no_contact", None)


def test_suction_onto_the_table_is_a_collision(cube):
    world, _ = _cube_world(cube)
    outcome = execute_suction(world, np.array([0.2, 0.0, 0.0]), DOWN)
    assert (outcome.reason, outcome.detail) == ("collision", "the cup hit the table")


def test_off_center_seal_breaks_at_the_material_torque_limit(cube):
    # 1 kg 1.5 cm off the COM: gravity alone loads 9.81 × 0.015 = 0.147 N·m; with the lift's
    # acceleration that exceeds π r κ / √2 = 0.167 N·m at κ = 10, not at κ = 50 (0.83 N·m)
    # (V = 250 N, the thesis's, so that only κ binds)
    weak, top = _cube_world(cube, SuctionGripper(vacuum_force=250.0, material_limit=10.0), 1.0)
    outcome = execute_suction(weak, top + [0.015, 0.0, 0.0], DOWN)
    assert outcome.reason == "seal_broke"
    assert "material" in outcome.detail
    strong, top = _cube_world(cube, SuctionGripper(vacuum_force=250.0, material_limit=50.0), 1.0)
    assert execute_suction(strong, top + [0.015, 0.0, 0.0], DOWN).success


@pytest.mark.parametrize(("offset", "held"), [(0.004, True), (0.015, False)])
def test_payload_mass_object_off_center_with_the_default_cup(cube, offset, held):
    # 0.25 kg (the default trial mass): the default ring limit is the cup's peel torque,
    # 0.024 N·m (ring_limits); 4 mm off loads 0.011 N·m with the lift, 15 mm off 0.042 N·m
    world, top = _cube_world(cube)
    outcome = execute_suction(world, top + [offset, 0.0, 0.0], DOWN)
    assert outcome.success is held
    if not held:
        assert "material" in outcome.detail


@pytest.mark.parametrize("offset", [0.0, 0.01])
def test_weld_wrench_of_a_still_hanging_object_is_its_weight(cube, offset):
    """α about the seal center in the contact frame: (0, 0, -m g, ±m g d, ...)."""
    world = PhysicsWorld()
    T = np.eye(4)
    T[2, 3] = 0.3
    world.place_object(world.add_object(cube, mass=1.0), T)
    top = np.array([offset, 0.0, 0.3 + cube.extents[2] / 2])
    teleport(world.data, world.ids.suction_hand, cup_frame(top, DOWN))
    center = np.array([offset, 0.0, cube.extents[2] / 2])  # object frame = world minus 0.3 z
    _attach(world, 0, center)
    world.step(250)
    frame = cup_frame(np.zeros(3), DOWN)[:3, :3]
    alpha = _contact_wrench(world, 0, center, frame)
    g = world.config.physics.gravity
    # force: the cup pulls up, against the approach (f_z = -m g); torque: the cup balances the
    # weight's moment about the seal center, -(com - center) × weight, in contact axes
    np.testing.assert_allclose(alpha[:3], [0.0, 0.0, -g], atol=0.02)  # still swaying a little
    expected_torque = -np.cross(frame.T @ [-offset, 0.0, 0.0], frame.T @ [0.0, 0.0, -g])
    np.testing.assert_allclose(alpha[3:], expected_torque, atol=1e-3)
    assert abs(alpha[4]) == pytest.approx(g * offset, abs=1e-3)

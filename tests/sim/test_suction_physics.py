"""The physics judge of suction: known answers, decided by contacts and the vacuum force.

None of these trials may call the analytic seal model or the suction-ring limits that label
the training data (``forbid_analytic``).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import dexnet
from dexnet.config import ObjectConfig
from dexnet.objects import make_object
from dexnet.sim import PhysicsWorld, SimConfig, execute_suction
from dexnet.sim.suction_physics import use_judge

DOWN = np.array([0.0, 0.0, -1.0])
CONFIG = SimConfig(trial={"suction_judge": "physics"}, decomposition={"method": "hull"})


@pytest.fixture(autouse=True)
def forbid_analytic(monkeypatch):
    """Fail any test that reaches the analytic seal or ring-wrench models."""

    def forbidden(*args, **kwargs):
        raise AssertionError("the physics judge called an analytic suction model")

    monkeypatch.setattr(dexnet.quality, "suction_seal", forbidden)
    monkeypatch.setattr("dexnet.sim.suction_trial.ring_constraints", forbidden)


def _world(obj, T_world_obj, mass=None, config=CONFIG):
    """A world with ``obj`` settled at ``T_world_obj``; returns it and its top-center point."""
    world = PhysicsWorld(config)
    key = world.add_object(obj, mass=mass)
    world.place_object(key, T_world_obj)
    assert world.settle().settled
    T = world.pose(key)
    top = (obj.mesh.vertices @ T[:3, :3].T + T[:3, 3])[:, 2].max()
    return world, np.array([T[0, 3], T[1, 3], top])


def _lying(height):
    T = np.eye(4)
    T[2, 3] = 0.5 * height
    return T


@pytest.fixture(scope="module")
def box():
    """An 8 × 6 × 5 cm box (the benchmark's 0.25 kg in the trials)."""
    return make_object(trimesh.creation.box([0.08, 0.06, 0.05]), key="box")


def test_config_default_is_the_physics_judge():
    assert SimConfig().trial.suction_judge == "physics"


def test_centered_on_a_flat_box_top_lifts_and_transports_it(box):
    world, top = _world(box, _lying(0.05))
    outcome = execute_suction(world, top, DOWN)
    assert outcome.success, outcome
    assert (outcome.reason, outcome.object_key_contacted) == ("held", "box")
    assert outcome.lifted_height > 0.14
    assert outcome.slip < 3e-3  # the lip relaxes from the press to the vacuum preload
    assert outcome.wall_time < 2.0


def test_the_vacuum_pulls_with_pressure_times_the_area_inside_the_lip(box):
    world, top = _world(box, _lying(0.05))
    lip = use_judge(world, physics=True)
    from dexnet.sim.hands import teleport
    from dexnet.sim.suction_trial import cup_frame

    teleport(world.data, world.ids.suction_hand, cup_frame(top, DOWN))
    world._mujoco.mj_forward(world.model, world.data)
    force, at = lip.vacuum_force()
    cup, params = world.suction, world.config.physics.suction_cup
    expected = params.vacuum_pressure * np.pi * cup.radius**2  # 8.8 N: the 0.9 kg payload
    np.testing.assert_allclose(force, [0.0, 0.0, expected], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(at, top, atol=1e-9)
    assert expected == pytest.approx(0.9 * 9.81, rel=0.01)


@pytest.mark.parametrize("offset", [0.04, 0.036])  # the top ends at x = 0.04; lip r = 7.5 mm
def test_across_the_box_edge_forms_no_seal(box, offset):
    world, top = _world(box, _lying(0.05))
    outcome = execute_suction(world, top + [offset, 0.0, 0.0], DOWN)
    assert (outcome.success, outcome.reason) == (False, "no_seal"), outcome
    assert outcome.object_key_contacted == "box"
    assert "of 16 lip elements touch it" in outcome.detail
    assert world.keys == ["box"]


def test_just_inside_the_box_edge_seals(box):
    # the lip reaches 7.5 + 1.2 mm from the target: 3 cm off center it stays 1.3 mm inside
    world, top = _world(box, _lying(0.05), mass=0.05)
    assert execute_suction(world, top + [0.0, 0.02, 0.0], DOWN).success


def test_on_a_3_mm_rod_forms_no_seal():
    rod = make_object(trimesh.creation.cylinder(radius=0.0015, height=0.1, sections=32), key="rod")
    world, top = _world(rod, _lying(0.003))
    outcome = execute_suction(world, top, DOWN)
    assert (outcome.success, outcome.reason) == (False, "no_seal"), outcome
    assert outcome.object_key_contacted == "rod"


def _peel_offset_by_hand(world, mass):
    """Offset of the COM from the seal at which the first lip element lifts off, m.

    Hanging below the cup the lip springs share the net pull P = ΔP·A - m g', and a moment
    M = m g' d about the ring center relieves the elements on one side; linear springs lose
    the first element at M = P r / 2 (a rigid ring tipping about its edge would hold P r).
    g' adds the lift's peak acceleration to gravity (cosine profile: π²/2 · h / T²).
    """
    cfg, cup = world.config, world.suction
    T = cfg.trial.lift_height / cfg.trial.lift_speed
    g = cfg.physics.gravity + np.pi**2 / 2 * cfg.trial.lift_height / T**2
    pull = cfg.physics.suction_cup.vacuum_pressure * np.pi * cup.radius**2
    return cup.radius * (pull - mass * g) / (2 * mass * g)


@pytest.fixture(scope="module")
def long_bar():
    """A 30 × 4 × 3 cm bar, long side along x."""
    return make_object(trimesh.creation.box([0.30, 0.04, 0.03]), key="bar")


@pytest.mark.parametrize(
    ("mass", "fraction", "holds"),
    [(0.25, 0.0, True), (0.25, 0.8, True), (0.25, 1.25, False), (0.25, 3.0, False)],
)
def test_off_center_seal_on_a_long_bar_peels_where_the_lip_springs_give_way(
    long_bar, mass, fraction, holds
):
    # 0.25 kg: by hand the first element lifts off 8.2 mm from the COM during the lift
    # (9.8 mm hanging still); measured, the seal holds at 7.5 mm and peels at 8.75 mm
    world, top = _world(long_bar, _lying(0.03), mass=mass)
    d = fraction * _peel_offset_by_hand(world, mass)
    assert 0.007 < _peel_offset_by_hand(world, mass) < 0.009
    outcome = execute_suction(world, top + [d, 0.0, 0.0], DOWN)
    assert outcome.success == holds, (d, outcome)
    if not holds:
        assert outcome.reason == "seal_broke"
        assert "lip elements lost contact during lift" in outcome.detail


def test_a_heavier_bar_peels_closer_to_its_com(long_bar):
    # 0.5 kg: the net pull drops to 3.9 N, by hand 2.2 mm; it still lifts on its COM
    world, top = _world(long_bar, _lying(0.03), mass=0.5)
    assert 0.002 < _peel_offset_by_hand(world, 0.5) < 0.0025
    assert execute_suction(world, top, DOWN).success
    world, top = _world(long_bar, _lying(0.03), mass=0.5)
    assert not execute_suction(world, top + [0.005, 0.0, 0.0], DOWN).success


def test_more_than_the_vacuum_can_hold_is_not_lifted(box):
    # 1.2 kg weighs 11.8 N, more than ΔP·A = 8.8 N: the lip lets go on the lift
    world, top = _world(box, _lying(0.05), mass=1.2)
    outcome = execute_suction(world, top, DOWN)
    assert (outcome.success, outcome.reason) == (False, "seal_broke"), outcome


@pytest.mark.parametrize("vacuum_on_approach", [False, True])
def test_a_running_vacuum_holds_a_light_block_the_press_would_push_away(vacuum_on_approach):
    # a 30 g, 4 × 4 × 6 cm block approached sideways, square onto its side face: the press
    # (2 mm past touch) slides it along the table before the lip can close, unless the
    # vacuum already runs and grips it the step the lip closes all around
    box = trimesh.creation.box([0.04, 0.04, 0.06])
    block = make_object(box, key="block", config=ObjectConfig(frame="none"))  # 6 cm tall
    config = CONFIG.model_copy(
        update={"trial": CONFIG.trial.model_copy(
            update={"suction_vacuum_on_approach": vacuum_on_approach}
        )}
    )  # fmt: skip
    world, _ = _world(block, _lying(0.06), mass=0.03, config=config)
    center = world.pose("block")[:3, 3]
    side = center + np.array([-0.02, 0.0, 0.01])
    outcome = execute_suction(world, side, np.array([1.0, 0.0, 0.0]))
    if vacuum_on_approach:
        assert (outcome.success, outcome.reason) == (True, "held"), outcome
    else:
        assert (outcome.success, outcome.reason) == (False, "no_seal"), outcome
        assert "0 of 16" in outcome.detail  # pushed clear of the lip

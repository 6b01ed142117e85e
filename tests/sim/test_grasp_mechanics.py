"""Closed-form checks of the physics judge: good grasps hold, cone-violating ones drop.

A jaw pressing with force F on a face whose outward normal tilts up by θ pushes the object
down with F tan θ-ish while friction can lift at most μ N cos θ: per finger the net lift
capacity is N (μ cos θ - sin θ), negative beyond the friction-cone angle atan μ = 26.6° at
μ = 0.5, whatever the force (an antipodal grasp outside its friction cones).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from sim_helpers import top_down

from dexnet.objects import make_object
from dexnet.sim import PhysicsWorld, execute_parallel_jaw

HEIGHT, LENGTH, MID_HALF_WIDTH = 0.03, 0.06, 0.015


def _wedge(tilt_deg: float):
    """A prism along y whose x faces lean inward by ``tilt_deg`` (3 cm wide at mid-height)."""
    lean = 0.5 * HEIGHT * np.tan(np.radians(tilt_deg))
    bottom, top = MID_HALF_WIDTH + lean, MID_HALF_WIDTH - lean
    section = [(-bottom, 0.0), (bottom, 0.0), (top, HEIGHT), (-top, HEIGHT)]
    vertices = [(x, y, z) for y in (-LENGTH / 2, LENGTH / 2) for x, z in section]
    mesh = trimesh.Trimesh(vertices=vertices, process=False).convex_hull  # world frame
    obj = make_object(mesh, key=f"wedge-{tilt_deg:g}")
    assert obj.scale == 1.0
    return obj, np.linalg.inv(obj.T_obj_file)  # T_world_obj: the mesh where it was built


@pytest.mark.parametrize(
    ("tilt_deg", "held", "why"),
    [
        (10.0, True, "2 x 18.7 N x (0.5 cos 10° - sin 10°) = 11.9 N lift > 2.45 N weight"),
        (35.0, False, "0.5 cos 35° - sin 35° < 0: the squeeze pushes it down, never up"),
    ],
)
def test_wedge_is_held_inside_the_friction_cone_and_dropped_outside(tilt_deg, held, why):
    obj, T_world_obj = _wedge(tilt_deg)
    world = PhysicsWorld()
    key = world.place_object(world.add_object(obj), T_world_obj)
    assert world.settle().settled
    outcome = execute_parallel_jaw(world, top_down(0.0, 0.0, 0.5 * HEIGHT), width=0.05)
    assert outcome.success is held, (why, outcome)
    if not held:
        assert outcome.reason == "dropped"
        assert world.keys == [key]
        assert world.pose(key)[2, 3] < 0.5 * HEIGHT + 0.005  # still on the table


def test_1kg_bar_grasped_at_its_center_is_held(bar, T_bar):
    # 9.81 N weight < 2 x 0.5 x 20 N friction, no torque: a good grasp holds even at 1 kg
    world = PhysicsWorld()
    world.place_object(world.add_object(bar, mass=1.0), T_bar)
    world.settle()
    outcome = execute_parallel_jaw(world, top_down(0.0, 0.0, 0.015))
    assert outcome.success, outcome
    assert outcome.slip < 0.005


def test_trial_mass_is_the_payload_unless_given(bar):
    world = PhysicsWorld()
    default = world.add_object(bar, "default")
    heavy = world.add_object(bar, "heavy", mass=1.0)
    masses = {k: world.model.body_mass[world.ids.objects[world._entry(k).index].body]
              for k in (default, heavy)}  # fmt: skip
    assert masses == pytest.approx({"default": 0.25, "heavy": 1.0})


SPHERE_RADIUS = 0.02
#: YuMi finger boxes reach 1 cm past the grasp point along the approach (grasp-frame z).
FINGERTIP_PAST_GRASP = 0.01


@pytest.mark.parametrize(
    ("tilt_deg", "held", "why"),
    [
        (0.0, True, "pads span the equator: horizontal normals, 2 x 0.5 x 18.7 N >> 2.45 N"),
        (11.5, True, "2 x 18.7 N x (0.5 cos 11.5° - sin 11.5°) = 10.9 N lift > 2.45 N weight"),
        (30.0, False, "0.5 cos 30° - sin 30° < 0: the pad edges squeeze the sphere down"),
    ],
)
def test_jaws_on_a_sphere_hold_at_the_equator_and_slip_off_it(tilt_deg, held, why):
    # The pad's lower edge meets the sphere at height r sin θ above its center, where the
    # surface normal tilts up by θ; past the friction-cone angle atan 0.5 = 26.6° it slips.
    sphere = make_object(trimesh.creation.icosphere(4, SPHERE_RADIUS), key="sphere")
    world = PhysicsWorld()
    T = np.eye(4)
    T[2, 3] = SPHERE_RADIUS
    key = world.place_object(world.add_object(sphere), T)
    assert world.settle().settled
    center = world.pose(key)[:3, 3]
    edge_height = SPHERE_RADIUS * np.sin(np.radians(tilt_deg)) if tilt_deg else -0.005
    grasp_z = center[2] + edge_height + FINGERTIP_PAST_GRASP
    outcome = execute_parallel_jaw(world, top_down(center[0], center[1], grasp_z), width=0.05)
    assert outcome.success is held, (why, outcome)
    if not held:
        assert outcome.reason == "dropped", outcome


def _grasp_box_across_its_narrow_faces(config=None):
    """Jaws closing on a 4 × 8 × 5 cm box (the 250 g payload) across its 4 cm; the outcome."""
    box = make_object(trimesh.creation.box([0.04, 0.08, 0.05]), key="box")
    world = PhysicsWorld(config)
    T = np.linalg.inv(box.T_obj_file)  # as built: 4 cm along x (the closing axis), 5 cm tall
    T[2, 3] += 0.025
    key = world.place_object(world.add_object(box), T)
    assert world.settle().settled
    center = world.pose(key)[:3, 3]
    # the palm sits 2 cm behind the grasp point: 8 mm above the center keeps it off the top
    return execute_parallel_jaw(world, top_down(center[0], center[1], center[2] + 0.008))


def test_jaws_across_a_box_s_narrow_faces_lift_it():
    outcome = _grasp_box_across_its_narrow_faces()
    assert outcome.success, outcome
    assert outcome.slip < 0.005


def test_the_bin_protocol_judges_without_the_shake():
    """``trial.jaw_shake=False`` (bin picking, thesis 5.3) skips exactly the shake phase."""
    from dexnet.sim.config import SimConfig, TrialConfig

    times = {}
    for shake in (True, False):
        outcome = _grasp_box_across_its_narrow_faces(SimConfig(trial=TrialConfig(jaw_shake=shake)))
        assert outcome.success, outcome
        assert ("shake" in outcome.detail) is shake
        times[shake] = outcome.sim_time
    cfg = TrialConfig()
    assert times[True] - times[False] == pytest.approx(
        cfg.shake_cycles / cfg.shake_frequency, abs=0.02
    )

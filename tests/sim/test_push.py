"""Linear pushes with the closed jaws: what moves, what does not, bad input."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from dexnet.geometry import make_transform
from dexnet.objects import make_object
from dexnet.sim import PhysicsWorld, SimulationError
from dexnet.sim.push import execute_push


def _world(fast_config, boxes):
    world = PhysicsWorld(fast_config)
    keys = []
    for i, (extents, xy) in enumerate(boxes):
        obj = make_object(trimesh.creation.box(extents), key=f"box{i}")
        keys.append(world.add_object(obj, mass=0.05))
        world.place_object(keys[-1], make_transform(np.eye(3), [*xy, 0.5 * extents[2]]))
    world.settle()
    return world, keys


def test_a_push_moves_the_box_in_its_path_and_leaves_the_other(fast_config):
    world, (a, b) = _world(fast_config, [([0.04, 0.04, 0.04], (0.0, 0.0)),
                                         ([0.04, 0.04, 0.04], (0.0, 0.15))])  # fmt: skip
    start = np.array([-0.05, 0.0, 0.02])  # 3 cm behind box a's face, half its height
    end = start + [0.10, 0.0, 0.0]
    before = world.pose(a)[:3, 3].copy()
    outcome = execute_push(world, start, end)
    after = world.pose(a)[:3, 3]
    assert outcome.contacted_keys[0] == a and b not in outcome.contacted_keys
    assert outcome.blocked is None and outcome.height == pytest.approx(0.02, abs=1e-3)
    # the fingers travel 10 cm and meet the box after 3 cm: it moves ~7 cm along +x
    assert 0.05 < after[0] - before[0] < 0.09
    assert abs(after[1] - before[1]) < 0.01
    assert outcome.moved[a] == pytest.approx(np.linalg.norm((after - before)[:2]))
    assert outcome.moved[b] < 1e-3
    assert after[2] == pytest.approx(0.02, abs=2e-3)  # still resting on the table


def test_a_descent_onto_an_object_stops_there_and_pushes_from_above(fast_config):
    world, (a,) = _world(fast_config, [([0.06, 0.06, 0.04], (0.0, 0.0))])
    outcome = execute_push(world, [0.0, 0.0, 0.01], [0.05, 0.0, 0.01])
    assert outcome.blocked == a
    assert outcome.height > 0.035  # the fingertips stopped on its top, not inside it


def test_a_push_must_run_level_and_somewhere(fast_config):
    world, _ = _world(fast_config, [([0.04, 0.04, 0.04], (0.0, 0.0))])
    with pytest.raises(SimulationError, match="level"):
        execute_push(world, [0, 0, 0.02], [0.1, 0, 0.03])
    with pytest.raises(SimulationError, match="1 mm"):
        execute_push(world, [0, 0, 0.02], [0.0, 0, 0.02])

"""The outcome vocabulary: every trial result maps onto one name, collisions by body kind."""

from __future__ import annotations

import pytest
from sim_helpers import top_down

from dexnet.sim import PhysicsWorld, execute_parallel_jaw
from dexnet.sim.model_ids import CUP
from dexnet.sim.outcome import OUTCOMES, GraspOutcome, outcome_of


@pytest.mark.parametrize(
    ("reason", "detail", "phase", "body", "expected"),
    [
        ("held", "held after lift, transport and shake", "hold", None, "held"),
        ("declined", "", None, None, "declined"),
        ("collision", "the approach hit the bin", None, "bin", "collision_bin"),
        ("collision", "the approach hit the table", None, "table", "collision_table"),
        ("collision", "the approach hit the can", None, "object", "collision_object"),
        ("missed", "the jaws closed on nothing", None, None, "missed"),
        ("no_contact", "the cup touched nothing", None, None, "missed"),
        ("dropped", "lost during lift", "lift", None, "slipped_lift"),
        ("dropped", "lost during transport", "transport", None, "dropped_transport"),
        ("dropped", "lost during shake", "shake", None, "dropped_transport"),
        ("dropped", "not lifted clear of the table", "hold", None, "not_lifted"),
        ("no_seal", "on can: 3 of 16 lip elements touch it", None, None, "no_seal"),
        ("seal_broke", "2 of 16 lip elements lost contact during lift", "lift", None,
         "seal_broken"),
        ("multiple_objects", "lifted bar, can", "hold", None, "multiple_objects"),
    ],
)  # fmt: skip
def test_reasons_map_onto_the_vocabulary(reason, detail, phase, body, expected):
    assert expected in OUTCOMES
    assert outcome_of(reason, detail, phase, body) == expected


def test_unknown_reasons_and_body_kinds_are_refused():
    with pytest.raises(ValueError, match="unknown reason"):
        outcome_of("exploded")
    with pytest.raises(ValueError, match="unknown body kind"):
        GraspOutcome(False, "collision", "", "yumi", collision_with="ceiling")


def test_jaw_collisions_record_the_body_kind_and_drops_the_phase(bar, T_bar):
    world = PhysicsWorld()
    key = world.add_object(bar)
    snapshot = None
    world.place_object(key, T_bar)
    world.settle()
    snapshot = world.snapshot()
    table = execute_parallel_jaw(world, top_down(0.0, 0.0, 0.004))  # fingertips 6 mm deep
    assert (table.outcome, table.collision_with, table.collided_key) == (
        "collision_table", "table", None
    )  # fmt: skip
    world.restore(snapshot)
    T = top_down(0.0, 0.0, 0.015)
    T[:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]  # across the 10 cm side
    onto = execute_parallel_jaw(world, T)
    assert (onto.outcome, onto.collided_key) == ("collision_object", key)
    world.restore(snapshot)
    held = execute_parallel_jaw(world, top_down(0.0, 0.0, 0.015))
    assert (held.outcome, held.phase, held.collision_with) == ("held", "hold", None)


def test_every_part_of_the_suction_cup_is_owned_by_the_cup():
    world = PhysicsWorld()
    model, mujoco = world.model, world._mujoco
    n = world.config.physics.suction_cup.lip_elements
    names = [f"suction:lip:{i}" for i in range(n)] + ["suction:body", "suction:cup"]
    geoms = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) for name in names]
    assert min(geoms) >= 0
    assert (world.ids.geom_owner[geoms] == CUP).all()

"""Full-state oracle in a bin: it picks from the top of the heap, clear of the other objects."""

from __future__ import annotations

import numpy as np
import pytest

from dexnet.bench.bin import BinBenchConfig, _heap, run_bin
from dexnet.bench.heap_oracle import pinned_objects, plan_heap_oracle, top_objects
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


def test_collecting_the_scored_candidates_leaves_the_plan_unchanged_and_holds_it(heap):
    """The heap datasets' mixing reads the supervisor's candidates; the pick must not move."""
    world, camera = heap
    T = camera.T_world_camera
    plain = plan_heap_oracle("composite", world, T, np.random.default_rng(3), num_samples=20)
    scored = []
    again = plan_heap_oracle("composite", world, T, np.random.default_rng(3), num_samples=20,
                             collect=scored)  # fmt: skip
    np.testing.assert_array_equal(again.plan.pose, plain.plan.pose)
    assert again.key == plain.key and again.plan.kind == plain.plan.kind
    assert {g for g, *_ in scored} == {"parallel_jaw", "suction"}
    assert all(key in world.keys for _, key, *_ in scored)
    mine = [c for c in scored if c[0] == plain.plan.kind and c[1] == plain.key]
    assert any(np.array_equal(c[3], plain.plan.pose) for c in mine)  # the pick is one of them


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


def test_an_object_with_another_on_top_is_pinned_and_neighbours_are_not(world_with):
    world, (plate, block, _beside) = world_with([
        ([0.12, 0.1, 0.02], [0.0, 0.0, 0.0101]),
        ([0.04, 0.04, 0.03], [0.0, 0.0, 0.0352]),
        ([0.04, 0.04, 0.03], [0.12, 0.0, 0.0151]),
    ])  # fmt: skip
    assert pinned_objects(world) == {plate}
    world.remove_object(block)
    world.settle()
    assert pinned_objects(world) == set()


def test_composite_supervisor_takes_suction_where_jaws_cannot_and_jaws_where_suction_cannot(
    world_with,
):
    # a 9 × 9 × 2.5 cm tile lying flat: wider than the 5 cm jaws from above, flat for the cup
    T_camera = np.eye(4)
    T_camera[:3, :3] = np.diag([1.0, -1.0, -1.0])  # looking down
    T_camera[2, 3] = 0.6
    world, (tile,) = world_with([([0.09, 0.09, 0.025], [0.0, 0.0, 0.0126])])
    rng = np.random.default_rng(0)
    assert plan_heap_oracle("parallel_jaw", world, T_camera, rng, num_samples=20).plan.declined
    pick = plan_heap_oracle("composite", world, T_camera, rng, num_samples=20)
    assert (pick.plan.kind, pick.key) == ("suction", tile) and pick.plan.q > 0.5
    # a 12 mm wide, 2 cm tall rod: no point where the 15 mm lip reaches round, an easy
    # pinch for the jaws
    world, (rod,) = world_with([([0.1, 0.012, 0.02], [0.0, 0.0, 0.0101])])
    assert plan_heap_oracle("suction", world, T_camera, rng, num_samples=20).plan.declined
    pick = plan_heap_oracle("composite", world, T_camera, rng, num_samples=20)
    assert (pick.plan.kind, pick.key) == ("parallel_jaw", rod) and pick.plan.q > 0


def test_unknown_supervisor_kind_is_refused(heap):
    world, camera = heap
    with pytest.raises(ValueError, match="unknown supervisor kind"):
        plan_heap_oracle("vacuum", world, camera.T_world_camera, np.random.default_rng(0))


def test_supervisor_searches_down_the_heap_when_the_top_objects_have_no_good_grasp(world_with):
    T_camera = np.eye(4)
    T_camera[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T_camera[2, 3] = 0.6
    # the tile is higher (2.5 cm) but too wide for the jaws; the 2 cm rod beside it is easy
    world, (tile, rod) = world_with([
        ([0.09, 0.09, 0.025], [-0.07, 0.0, 0.0126]),
        ([0.1, 0.012, 0.02], [0.07, 0.0, 0.0101]),
    ])  # fmt: skip
    assert top_objects(world, 2) == [tile, rod]
    rng = np.random.default_rng(0)
    only_top = plan_heap_oracle("parallel_jaw", world, T_camera, rng, num_samples=20,
                                max_objects=1, search_objects=1)  # fmt: skip
    assert only_top.plan.declined
    deeper = plan_heap_oracle("parallel_jaw", world, T_camera, rng, num_samples=20,
                              max_objects=1, search_objects=2)  # fmt: skip
    assert deeper.key == rod and not deeper.plan.declined


def test_a_neighbour_between_the_open_jaws_is_a_pinch_and_one_beside_them_is_not(world_with):
    from dexnet.bench.heap_oracle import _Obstacles
    from dexnet.geometry import make_transform

    # 2 cm cubes 3 cm apart (centers) along x: the neighbour's near half is inside the
    # 5 cm opening of jaws that close along x on the target
    world, (target, _near) = world_with([
        ([0.02, 0.02, 0.02], [0.0, 0.0, 0.0101]),
        ([0.02, 0.02, 0.02], [0.03, 0.0, 0.0101]),
    ])  # fmt: skip
    obstacles = _Obstacles(world, world.parallel_jaw, world.suction)
    assert world.parallel_jaw.max_width == pytest.approx(0.05)
    down = np.diag([1.0, -1.0, -1.0])  # grasp z (the approach) pointing down
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    center = world.pose(target)[:3, 3]
    across_x = make_transform(down, center)  # closes along x: the neighbour is in the sweep
    across_y = make_transform(down @ quarter, center)  # along y: the neighbour is beside
    hit = obstacles.pinches_neighbour(np.array([across_x, across_y]), target)
    assert hit.tolist() == [True, False]


def test_a_neighbour_in_the_cups_path_blocks_suction_and_one_clear_of_it_does_not(world_with):
    from dexnet.bench.heap_oracle import _Obstacles

    # a 4 × 4 × 2 cm tile with a 2 cm cube beside it, 2.6 cm between centers along x
    world, (tile, _cube) = world_with([
        ([0.04, 0.04, 0.02], [0.0, 0.0, 0.0101]),
        ([0.02, 0.02, 0.02], [0.031, 0.0, 0.0101]),
    ])  # fmt: skip
    obstacles = _Obstacles(world, world.parallel_jaw, world.suction)
    top = world.pose(tile)[:3, 3] + [0.0, 0.0, 0.01]
    down = np.array([[0.0, 0.0, -1.0]] * 3)
    # the cup's lip (7.5 mm ring + 2.2 mm) reaches 9.7 mm from its axis; the cube's near
    # face is at x = 2.1 cm and level with the tile's top
    targets = top + np.array([[0.015, 0.0, 0.0], [0.0, 0.0, 0.0], [-0.01, 0.0, 0.0]])
    hit = obstacles.cup_touches_neighbour(targets, down, tile)
    assert hit.tolist() == [True, False, False]
    # the housing (1 cm radius, starting 1 cm above the target) misses the cube's top
    apexes = targets - world.suction.height * down
    assert not obstacles.housing_collides(apexes, down, tile).any()


def test_jaw_check_meets_the_convex_parts_the_physics_collides_not_only_the_mesh():
    import shapely.geometry as sg
    import trimesh

    from dexnet.bench.heap_oracle import _Obstacles
    from dexnet.bench.settings import bench_objects, bench_sim
    from dexnet.geometry import make_transform
    from dexnet.objects import make_object
    from dexnet.sim import PhysicsWorld
    from dexnet.sim.config import DecompositionConfig

    # a U, 8 cm wide, 4 cm tall, 3 cm deep, notch 5 cm wide from 5 mm above the bottom;
    # collided as its convex hull, which fills the notch
    u = sg.Polygon([(-0.04, 0), (0.04, 0), (0.04, 0.04), (0.025, 0.04), (0.025, 0.005),
                    (-0.025, 0.005), (-0.025, 0.04), (-0.04, 0.04)])  # fmt: skip
    mesh = trimesh.creation.extrude_polygon(u, 0.03)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    mesh.apply_translation(-mesh.bounds.mean(axis=0))
    world = PhysicsWorld(bench_sim(decomposition=DecompositionConfig(method="hull")), bin=True)
    config = bench_objects().model_copy(update={"frame": "none", "rescale": "none"})
    key = world.add_object(make_object(mesh, "u", config))
    world.place_object(key, make_transform(np.eye(3), [0.0, 0.0, 0.0201]))
    world.settle()
    T_world_obj = world.pose(key)
    assert world.collision_shape(key).mesh.volume == pytest.approx(0.08 * 0.04 * 0.03)
    # jaws from above on the left wall (x in [-4, -2.5] cm), 1 cm below its top: the right
    # finger hangs in the notch, clear of the mesh and inside the hull
    down = np.diag([1.0, -1.0, -1.0])
    wall = make_transform(down, T_world_obj[:3, :3] @ [-0.0325, 0.0, 0.01] + T_world_obj[:3, 3])
    above = make_transform(down, T_world_obj[:3, 3] + [0.0, 0.0, 0.12])
    frames = np.array([wall, above])
    in_mesh = GripperCollisionChecker(world.parallel_jaw, world.object(key).mesh)
    T_obj_grasp = invert_transform(T_world_obj) @ frames
    assert in_mesh.collides(T_obj_grasp, world.parallel_jaw.max_width).tolist() == [False, False]
    obstacles = _Obstacles(world, world.parallel_jaw, world.suction)
    hit = obstacles.jaw_collides(frames, world.parallel_jaw.max_width, key)
    assert hit.tolist() == [True, False]


def test_the_lip_must_reach_round_the_targets_parts_within_the_press(world_with):
    from dexnet.bench.heap_oracle import _Obstacles
    from dexnet.geometry import rotation_from_axis_angle

    world, (tile,) = world_with([([0.06, 0.06, 0.02], [0.0, 0.0, 0.0101])])
    obstacles = _Obstacles(world, world.parallel_jaw, world.suction)
    assert obstacles.press == pytest.approx(0.002) and world.suction.radius == pytest.approx(0.0075)
    top = world.pose(tile)[:3, 3] + [0.0, 0.0, 0.01]
    down = np.array([0.0, 0.0, -1.0])

    def tilted(degrees):
        return rotation_from_axis_angle([1.0, 0.0, 0.0], np.radians(degrees)) @ down

    # the ring's 15 mm span meets a plane tilted by θ over 15 tan θ: 1.3 mm at 5°, 2.7 at 10°
    points = np.array([top, top, top, top + [0.027, 0.0, 0.0]])
    approaches = np.array([down, tilted(5.0), tilted(10.0), down])  # last: 3 mm from the edge
    assert obstacles.lip_misses_parts(points, approaches, tile).tolist() == [
        False, False, True, True,
    ]  # fmt: skip


def test_the_bounding_sphere_pruning_never_drops_a_point_within_reach():
    from dexnet.bench.heap_oracle import _Obstacles

    rng = np.random.default_rng(3)
    obstacles = _Obstacles.__new__(_Obstacles)  # only the cloud cache is needed
    obstacles._clouds = {"a": rng.normal(0.0, 0.02, (500, 3)) + [0.1, 0.0, 0.05]}
    obstacles._spheres = {}
    origins = rng.uniform(-0.1, 0.3, (4000, 3))
    for reach in (0.005, 0.02, 0.06):
        near = obstacles.near("a", origins, reach)
        gaps = np.linalg.norm(origins[:, None] - obstacles._clouds["a"][None], axis=2)
        within = (gaps <= reach).any(axis=1)
        assert np.all(near[within])  # every origin with a point in reach is kept
        assert 0 < near.sum() < len(origins)  # and the test prunes some

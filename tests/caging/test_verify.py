"""The brute-force SE(2) escape-energy judge against closed-form answers."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon, box

from dexnet.caging.potential import gravity, push
from dexnet.caging.verify import (
    GridEscape,
    grid_escape_energy,
    path_is_free,
    poses_in_collision,
)
from dexnet.errors import ConfigError, PolygonError, PoseInCollisionError

SIDE = 0.02  # square part side, m
FLOOR_TOP = 0.0
WALL_TOP = 0.05

SQUARE = box(-SIDE / 2, -SIDE / 2, SIDE / 2, SIDE / 2)
RADIUS = 0.01
DISK = Polygon(
    [(RADIUS * math.cos(a), RADIUS * math.sin(a)) for a in np.arange(64) * (2 * math.pi / 64)]
)


def cup() -> list[Polygon]:
    """U-shaped cup opened to +y: a floor (top at y = 0) and two 1 cm walls up to y = 5 cm."""
    return [
        box(-0.05, -0.01, 0.05, FLOOR_TOP),
        box(-0.05, FLOOR_TOP, -0.04, WALL_TOP),
        box(0.04, FLOOR_TOP, 0.05, WALL_TOP),
    ]


def rotate_scene(polygons: list[Polygon], angle: float) -> list[Polygon]:
    return [affinity.rotate(p, angle, origin=(0.0, 0.0), use_radians=True) for p in polygons]


def rot(angle: float, xy: tuple[float, float]) -> tuple[float, float]:
    c, s = math.cos(angle), math.sin(angle)
    return (c * xy[0] - s * xy[1], s * xy[0] + c * xy[1])


def check_path(result: GridEscape, pose, potential) -> None:
    """The path starts at the pose, takes single grid steps and realises the energy."""
    path = result.path
    assert path.shape[1] == 3 and len(path) >= 1
    np.testing.assert_array_equal(path[0], np.asarray(pose, dtype=float))
    steps = np.abs(np.diff(path, axis=0))
    moved = steps > 1e-12
    assert np.all(moved.sum(axis=1) == 1)
    theta_step = 2 * math.pi / result.angles
    assert np.allclose(steps[:, :2][moved[:, :2]], result.resolution)
    assert np.allclose(steps[:, 2][moved[:, 2]], theta_step)
    energies = potential(path[:, :2])
    assert energies.max() - energies[0] == pytest.approx(result.energy, abs=1e-12)


def test_square_in_cup_gravity() -> None:
    # Resting on the floor (touching is free), the COM is at FLOOR_TOP + SIDE/2; to leave,
    # the bottom must clear the wall top, COM at WALL_TOP + SIDE/2.
    pose = (0.0, FLOOR_TOP + SIDE / 2, 0.0)
    result = grid_escape_energy(SQUARE, cup(), pose, gravity())
    expected = WALL_TOP - FLOOR_TOP
    assert abs(result.energy - expected) <= 2 * result.resolution
    assert result.energy >= expected - 1e-9  # the grid cannot clear the wall lower than this
    check_path(result, pose, gravity())
    assert 0 < result.free_fraction < 1 and result.nodes > 0 and result.seconds > 0
    assert result.resolution == pytest.approx(0.01 * 0.05 / 0.06 / 4)  # 2 A / P / 4 of a wall


def test_disk_in_cup_gravity() -> None:
    # 64-gon with a vertex straight down: the start COM is RADIUS above the floor, and the
    # least COM height above the lowest point over all rotations is the apothem.
    pose = (0.01, FLOOR_TOP + RADIUS, 0.0)
    result = grid_escape_energy(DISK, cup(), pose, gravity())
    expected = WALL_TOP + RADIUS * math.cos(math.pi / 64) - (FLOOR_TOP + RADIUS)
    assert abs(result.energy - expected) <= 2 * result.resolution
    check_path(result, pose, gravity())


def test_rotated_cup_rotated_gravity() -> None:
    # The whole scene turned by 30 degrees with gravity turned alike: the same answer, on a
    # grid that is no longer aligned with the walls.
    alpha = math.pi / 6
    pose = (*rot(alpha, (0.0, FLOOR_TOP + SIDE / 2 + 1e-9)), alpha)
    potential = push(math.pi / 2 + alpha)
    result = grid_escape_energy(SQUARE, rotate_scene(cup(), alpha), pose, potential)
    assert abs(result.energy - (WALL_TOP - FLOOR_TOP)) <= 2 * result.resolution
    check_path(result, pose, potential)


def sideways_cup() -> list[Polygon]:
    """The cup turned to open towards +x: a back wall at x <= 0 and 5 cm long side walls."""
    return rotate_scene(cup(), -math.pi / 2)


def test_push_into_cup_must_clear_the_walls() -> None:
    # P = x: pushed towards +x in the gripper frame the part lies against the back wall and
    # must travel the walls' length (5 cm) to get out of the open end.
    pose = (SIDE / 2, 0.0, 0.0)
    assert not poses_in_collision(SQUARE, sideways_cup(), np.array([pose]))[0]
    result = grid_escape_energy(SQUARE, sideways_cup(), pose, push(0.0))
    assert abs(result.energy - WALL_TOP) <= 2 * result.resolution
    check_path(result, pose, push(0.0))


def test_push_out_of_the_open_end_is_free() -> None:
    # P = -x: leaving through the opening only loses energy.
    pose = (SIDE / 2, 0.0, 0.0)
    result = grid_escape_energy(SQUARE, sideways_cup(), pose, push(math.pi))
    assert result.energy == pytest.approx(0.0, abs=1e-12)
    check_path(result, pose, push(math.pi))


def test_part_on_a_table_escapes_for_free() -> None:
    table = [box(-0.05, -0.02, 0.05, 0.0)]
    pose = (0.0, SIDE / 2, 0.0)
    result = grid_escape_energy(SQUARE, table, pose, gravity(), resolution=0.002, angles=8)
    assert result.energy == pytest.approx(0.0, abs=1e-12)
    assert any("angles raised" in note for note in result.notes)  # 2 pi R / 2 mm > 8 steps
    assert result.angles == math.ceil(2 * math.pi * math.hypot(0.01, 0.01) / 0.002)
    assert path_is_free(SQUARE, table, result.path)


def test_part_far_from_obstacles_is_already_out() -> None:
    result = grid_escape_energy(SQUARE, cup(), (1.0, 0.2, 0.0), gravity())
    assert result.energy == 0.0
    np.testing.assert_array_equal(result.path, [[1.0, 0.2, 0.0]])
    assert result.nodes == 1 and any("already escaped" in note for note in result.notes)


def pinwheel_box(gap: float) -> list[Polygon]:
    """A 6 cm square room with 1 cm walls and one slot of width ``gap`` at each corner."""
    bottom = box(-0.04, -0.04, 0.03 - gap, -0.03)
    return [affinity.rotate(bottom, 90 * k, origin=(0.0, 0.0)) for k in range(4)]


def test_complete_cage_has_infinite_energy() -> None:
    pose = (0.0, -0.03 + SIDE / 2, 0.0)  # resting on the bottom wall
    result = grid_escape_energy(SQUARE, pinwheel_box(0.005), pose, gravity())
    assert result.energy == math.inf
    assert result.path.shape == (0, 3)


def test_box_with_wide_slots_is_not_a_cage() -> None:
    walls = pinwheel_box(0.025)
    pose = (0.0, -0.03 + SIDE / 2, 0.0)
    result = grid_escape_energy(SQUARE, walls, pose, gravity())
    # The left wall's slot (25 mm high) starts at the room's floor: slide out at rest height.
    assert result.energy == pytest.approx(0.0, abs=1e-12)
    assert path_is_free(SQUARE, walls, result.path)


def test_start_in_collision_raises() -> None:
    with pytest.raises(PoseInCollisionError, match=r"x=0\.0, y=0\.005"):
        grid_escape_energy(SQUARE, cup(), (0.0, 0.005, 0.0), gravity())


def test_touching_is_free_and_overlap_is_not() -> None:
    poses = np.array([[0.0, SIDE / 2, 0.0], [0.0, SIDE / 2 - 1e-9, 0.0], [0.03, 0.02, 0.0]])
    np.testing.assert_array_equal(poses_in_collision(SQUARE, cup(), poses), [False, True, False])
    # A square corner-down, resting on its corner.
    corner = np.array([[0.0, SIDE / math.sqrt(2) + 1e-12, math.pi / 4]])
    assert not poses_in_collision(SQUARE, cup(), corner)[0]


def test_path_is_free_on_escape_and_not_through_a_wall() -> None:
    obstacles = cup()
    pose = (0.0, FLOOR_TOP + SIDE / 2, 0.0)
    result = grid_escape_energy(SQUARE, obstacles, pose, gravity())
    assert path_is_free(SQUARE, obstacles, result.path, max_step=1e-4)
    through_wall = np.array([pose, (0.1, FLOOR_TOP + SIDE / 2 + 0.01, 0.0)])
    assert not path_is_free(SQUARE, obstacles, through_wall)
    sliding = np.array([(-0.02, SIDE / 2, 0.0), (0.02, SIDE / 2, 0.0)])  # touching the floor
    assert path_is_free(SQUARE, obstacles, sliding)
    # A full turn in place hits the floor (the square's corners swing below its sides).
    assert not path_is_free(SQUARE, obstacles, np.array([pose, (*pose[:2], math.pi / 2)]))


def test_bad_inputs() -> None:
    pose = (0.0, SIDE / 2, 0.0)
    with pytest.raises(PolygonError, match="empty"):
        grid_escape_energy(Polygon(), cup(), pose, gravity())
    bowtie = Polygon([(0, 0), (0.01, 0.01), (0.01, 0), (0, 0.01)])
    with pytest.raises(PolygonError, match="not a valid polygon"):
        grid_escape_energy(SQUARE, [*cup(), bowtie], pose, gravity())
    with pytest.raises(ConfigError, match="finite"):
        grid_escape_energy(SQUARE, cup(), (0.0, math.nan, 0.0), gravity())
    with pytest.raises(ConfigError, match="at least one obstacle"):
        grid_escape_energy(SQUARE, [], pose, gravity())
    with pytest.raises(ConfigError, match="resolution"):
        grid_escape_energy(SQUARE, cup(), pose, gravity(), resolution=-1.0)
    with pytest.raises(ConfigError, match="max_nodes"):
        grid_escape_energy(SQUARE, cup(), pose, gravity(), resolution=1e-4)
    with pytest.raises(ConfigError, match="path"):
        path_is_free(SQUARE, cup(), np.zeros((0, 3)))


def heap_bottleneck(part, obstacles, pose, potential, resolution, angles) -> float:
    """A plain heapq minimax Dijkstra over the grid the docstring specifies."""
    q0 = np.asarray(pose, dtype=float)
    minx, miny, maxx, maxy = shapely.total_bounds(np.array(obstacles, dtype=object))
    radius = max(math.hypot(*c) for c in part.exterior.coords)
    half = max(maxx - minx, maxy - miny) / 2 + radius + 2 * resolution
    cx, cy = (minx + maxx) / 2, (miny + maxy) / 2
    i_lo = math.floor((cx - half - q0[0]) / resolution)
    i_hi = math.ceil((cx + half - q0[0]) / resolution)
    j_lo = math.floor((cy - half - q0[1]) / resolution)
    j_hi = math.ceil((cy + half - q0[1]) / resolution)
    xs = q0[0] + np.arange(i_lo, i_hi + 1) * resolution
    ys = q0[1] + np.arange(j_lo, j_hi + 1) * resolution
    thetas = q0[2] + np.arange(angles) * (2 * math.pi / angles)
    grid = np.stack(np.meshgrid(xs, ys, thetas, indexing="ij"), axis=-1)
    free = ~poses_in_collision(part, obstacles, grid.reshape(-1, 3)).reshape(grid.shape[:3])
    energy = potential(grid[:, :, 0, :2])
    nx, ny = energy.shape
    start = (-i_lo, -j_lo, 0)
    best = {start: energy[start[:2]]}
    heap = [(energy[start[:2]], start)]
    done = set()
    while heap:
        cost, node = heapq.heappop(heap)
        if node in done:
            continue
        done.add(node)
        i, j, k = node
        if i in (0, nx - 1) or j in (0, ny - 1):
            return cost - energy[start[:2]]
        for di, dj, dk in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
            nxt = (i + di, j + dj, (k + dk) % angles)
            if 0 <= nxt[0] < nx and 0 <= nxt[1] < ny and free[nxt]:
                c = max(cost, energy[nxt[:2]])
                if c < best.get(nxt, math.inf):
                    best[nxt] = c
                    heapq.heappush(heap, (c, nxt))
    return math.inf


@pytest.mark.parametrize("seed", [6, 11])  # energies finite > 0, zero and infinite
def test_bisection_matches_a_heap_dijkstra_in_clutter(seed: int) -> None:
    rng = np.random.default_rng(seed)
    part = Polygon([(0.01, 0), (0.0, 0.006), (-0.008, -0.004), (0.002, -0.007)])
    centres = rng.uniform(-0.05, 0.05, (45, 2))
    obstacles = [
        box(*(c - 0.005), *(c + 0.005)) if rng.random() < 0.5 else Point(*c).buffer(0.006, 3)
        for c in centres
    ]
    for _ in range(3):
        potential = push(rng.uniform(0, 2 * math.pi))
        while True:
            pose = np.array([*rng.uniform(-0.02, 0.02, 2), rng.uniform(0, 2 * math.pi)])
            if not poses_in_collision(part, obstacles, pose[None])[0]:
                break
        result = grid_escape_energy(part, obstacles, pose, potential, resolution=0.003, angles=24)
        expected = heap_bottleneck(part, obstacles, pose, potential, 0.003, result.angles)
        assert result.energy == pytest.approx(expected, abs=1e-12) or result.energy == expected
        if math.isfinite(result.energy):
            check_path(result, pose, potential)
            assert not poses_in_collision(part, obstacles, result.path).any()

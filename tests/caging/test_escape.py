"""EBCA-2D escape energies: closed forms, the independent grid judge, and the diagram."""

import math

import numpy as np
import pytest
from shapely.geometry import Point, box

from dexnet.caging import (
    escape_analysis,
    escape_energy,
    four_finger_disc,
    gravity,
    parallel_jaws,
    push,
    u_cup,
)
from dexnet.caging.complex import build_complex
from dexnet.caging.filtration import escape_levels, gudhi_void_pairs
from dexnet.caging.parts import named_part
from dexnet.caging.verify import grid_escape_energy
from dexnet.errors import PolygonError, PoseInCollisionError

SQUARE = box(-0.01, -0.01, 0.01, 0.01)
CUP = u_cup(0.03, 0.02)  # floor top y = 0, walls 20 mm high, 30 mm apart
REST = (0.0, 0.0105, 0.0)  # 0.5 mm above the floor


def test_disk_in_a_cup_must_rise_by_the_wall_height():
    """The issue's closed form: a disk (a 32-gon, radius 10 mm) resting in the cup."""
    disk = Point(0, 0).buffer(0.01, quad_segs=8)
    result = escape_analysis(disk, CUP, REST, samples=20_000)
    apothem = 0.01 * math.cos(math.pi / 32)  # the polygon's lowest point below its center
    exact = 0.02 + apothem - REST[1]
    assert result.located == "free" and 0.75 * exact <= result.energy <= exact + 1e-9
    assert set(result.seconds) == {"sampling", "alpha", "filtration"}


def test_square_in_a_cup_must_rise_over_the_wall():
    """Exact answer: the COM must reach wall top + half side, 30 mm, from 10.5 mm."""
    exact = 0.03 - REST[1]
    bounds = [escape_energy(SQUARE, CUP, REST, samples=s) for s in (5_000, 20_000)]
    assert all(b <= exact + 1e-9 for b in bounds)  # a lower bound, never above
    assert bounds[1] >= 0.75 * exact  # and a tight one at 20k samples (measured 0.81)
    assert bounds[1] >= bounds[0] - 1e-3  # more samples do not loosen it (beyond noise)


def test_square_in_a_cup_agrees_with_the_grid_judge():
    bound = escape_energy(SQUARE, CUP, REST, samples=20_000)
    judged = grid_escape_energy(SQUARE, list(CUP.polygons), REST, gravity())
    assert judged.energy == pytest.approx(0.03 - REST[1], abs=2 * judged.resolution)
    assert bound <= judged.energy + judged.resolution


def test_part_clear_of_the_obstacles_escapes_for_free():
    assert escape_energy(SQUARE, parallel_jaws(0.03), (0.0, 0.08, 0.3), samples=5_000) == 0.0


def test_part_below_the_cup_falls_away():
    assert escape_energy(SQUARE, CUP, (0.0, -0.03, 0.0), samples=5_000) == 0.0


def test_four_fingers_cage_a_square_completely_even_when_it_spins():
    """The fingers' gaps (14.8 mm) are narrower than the 20 mm square; its 28.3 mm diagonal
    fits inside the ring (30 mm), so it spins freely: the glued angle seam must still see a
    closed cage."""
    fingers = four_finger_disc(0.026, finger_radius=0.011, rotation=0.0)
    assert math.isinf(escape_energy(SQUARE, fingers, (0.0, 0.0, 0.3), gravity(), samples=20_000))
    judged = grid_escape_energy(SQUARE, list(fingers.polygons), (0.0, 0.0, 0.3), gravity())
    assert math.isinf(judged.energy)


@pytest.mark.parametrize(
    ("part_name", "gripper", "pose", "field"),
    [
        ("square", CUP, REST, push(math.pi / 2 + math.pi / 8)),
        ("tee", parallel_jaws(0.02), (0.0, 0.019, 0.0), push(math.pi / 2)),
        ("tee", parallel_jaws(0.02), (0.0, 0.019, 0.0), push(math.pi / 2 + math.pi / 8)),
    ],
)
def test_bound_never_exceeds_the_grid_judge(part_name, gripper, pose, field):
    part = named_part(part_name)
    bound = escape_energy(part, gripper, pose, field, samples=20_000)
    judged = grid_escape_energy(part.polygon, list(gripper.polygons), pose, field)
    assert bound <= judged.energy + 2 * judged.resolution * field.scale


def test_union_find_voids_equal_gudhi_persistent_homology():
    part = named_part("tee")
    complex_ = build_complex(
        part, parallel_jaws(0.02), 4_000, np.random.default_rng(2), keep_tree=True, glue=False
    )
    for field in (gravity(), push(math.pi / 2 + 0.3)):
        ours = escape_levels(complex_, field).pairs
        theirs = gudhi_void_pairs(complex_, field)
        assert len(ours) > 5
        key = lambda pairs: np.array(sorted(map(tuple, np.round(pairs, 12))))  # noqa: E731
        np.testing.assert_array_equal(key(ours), key(theirs))


def test_same_seed_same_bound():
    a = escape_energy(SQUARE, CUP, REST, samples=3_000, rng=np.random.default_rng(7))
    b = escape_energy(SQUARE, CUP, REST, samples=3_000, rng=np.random.default_rng(7))
    assert a == b


def test_bad_inputs_raise():
    with pytest.raises(PoseInCollisionError):
        escape_energy(SQUARE, CUP, (0.0, 0.0, 0.0), samples=1_000)
    with pytest.raises(PolygonError, match="centroid"):
        escape_energy(box(0, 0, 0.02, 0.02), CUP, (0.0, 0.02, 0.0), samples=1_000)

"""EBCS-2D synthesis: every cage verified by the independent grid judge; reachability; CLI."""

import json
import math

import numpy as np
import pytest
from shapely.geometry import box
from typer.testing import CliRunner

from dexnet.caging import (
    gravity,
    in_collision,
    make_part,
    parallel_jaws,
    push,
    push_directions,
    push_reachable,
    synthesize,
    u_cup,
)
from dexnet.caging.parts import named_part
from dexnet.caging.verify import grid_escape_energy

SQUARE = make_part(box(-0.01, -0.01, 0.01, 0.01), name="square")


def _verified(result):
    """Every cage is collision free and never claims more than the grid judge finds."""
    for cage in result.cages:
        gripper = result.grippers[cage.gripper_index]
        assert not in_collision(result.part, gripper, cage.pose[None])[0]
        judged = grid_escape_energy(
            result.part.polygon, list(gripper.polygons), cage.pose, cage.potential
        )
        assert cage.energy <= judged.energy + 2 * judged.resolution * cage.potential.scale, cage


def test_square_in_a_cup_is_found_near_the_floor():
    result = synthesize(SQUARE, u_cup(0.03, 0.02), gravity(), samples=20_000, max_cages=2)
    best = result.cages[0]
    assert best.pose[1] < 0.013  # resting near the floor (COM 10 mm above it)
    assert 0.75 * 0.02 <= best.energy <= 0.02 + 1e-9  # exact: rise by the wall height
    _verified(result)


def test_push_cages_of_a_tee_by_parallel_jaws_are_certified_and_reachable():
    part = named_part("tee")
    result = synthesize(part, parallel_jaws(0.02), push_directions(math.pi / 8, 3), samples=15_000)
    assert result.cages, "a tee hangs on the jaw tips: there must be push cages"
    energies = [c.energy for c in result.cages]
    assert energies == sorted(energies, reverse=True)
    assert all(c.reachable for c in result.cages)
    assert all(c.energy >= 0.002 for c in result.cages)
    _verified(result)


def test_sweep_over_openings_ranks_across_configurations():
    part = named_part("tee")
    result = synthesize(
        part, [parallel_jaws(0.016), parallel_jaws(0.02)], push(math.pi / 2), samples=6_000
    )
    assert {c.gripper for c in result.cages} <= {g.name for g in result.grippers}
    assert len(result.drawn) == 2 and set(result.seconds) >= {
        "sampling",
        "alpha",
        "persistence",
        "pruning",
    }


def test_same_seed_same_cages():
    runs = [
        synthesize(
            SQUARE, u_cup(0.03, 0.02), gravity(), samples=4_000, rng=np.random.default_rng(5)
        )
        for _ in range(2)
    ]
    assert [c.describe() for c in runs[0].cages] == [c.describe() for c in runs[1].cages]


def test_push_reachability():
    jaws, cup = parallel_jaws(0.03), u_cup(0.03, 0.02)
    assert push_reachable(SQUARE, jaws, (0.0, 0.0, 0.0), math.pi / 2)
    assert push_reachable(SQUARE, cup, (0.0, 0.011, 0.0), math.pi / 2)  # enters from above
    assert not push_reachable(SQUARE, cup, (0.0, 0.011, 0.0), -math.pi / 2)  # through the floor


@pytest.mark.parametrize("command", ["synthesize", "analyze"])
def test_cage_command(tmp_path, command):
    from dexnet.cli import app

    if command == "synthesize":
        args = [
            "cage",
            "synthesize",
            "tee",
            "--size",
            "0.02",
            "--samples",
            "10000",
            "--directions",
            "3",
        ]
        args += ["--out", str(tmp_path)]
    else:
        args = ["cage", "analyze", "square", "--gripper", "four-finger", "--size", "0.026"]
        args += ["--pose", "0,0,0.3", "--samples", "4000"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    if command == "synthesize":
        record = json.loads((tmp_path / "cages.json").read_text())
        assert record["samples"] == 10000 and record["cages"]
        assert (tmp_path / "cages.png").stat().st_size > 1000
        assert (tmp_path / "persistence.png").stat().st_size > 1000
    else:
        assert "û =" in result.output

"""Fixtures for the benchmark tests: small graspable meshes written to temporary files."""

from __future__ import annotations

import pytest
import trimesh

pytest.importorskip("mujoco")


@pytest.fixture(scope="session")
def bench_objects(tmp_path_factory) -> tuple[str, ...]:
    """Paths of a 3 cm bar and a 3 cm-diameter can: graspable by the 5 cm YuMi jaws."""
    root = tmp_path_factory.mktemp("bench-objects")
    bar, can = root / "bar.obj", root / "can.obj"
    trimesh.creation.box([0.03, 0.08, 0.04]).export(bar)
    trimesh.creation.cylinder(radius=0.015, height=0.1, sections=32).export(can)
    return (str(bar), str(can))


def _build_world_with(boxes):
    """A world (with the bin) holding boxes ``[(extents, center xyz)]``, settled.

    The boxes weigh what the benchmarks' objects would (their volume at the bench density).
    Returns the world and the boxes' keys.
    """
    import numpy as np

    from dexnet.bench.settings import bench_objects, bench_sim
    from dexnet.geometry import make_transform
    from dexnet.objects import make_object
    from dexnet.sim import PhysicsWorld

    world = PhysicsWorld(bench_sim(), bin=True)
    config = bench_objects().model_copy(update={"frame": "none", "rescale": "none"})
    keys = []
    for i, (extents, center) in enumerate(boxes):
        obj = make_object(trimesh.creation.box(extents), f"box{i}", config)
        keys.append(world.add_object(obj))
        world.place_object(keys[-1], make_transform(np.eye(3), center))
    world.settle()
    return world, keys


@pytest.fixture(scope="session")
def world_with():
    """``world_with(boxes) -> (world, keys)``: a settled bin of boxes (see _build_world_with)."""
    return _build_world_with

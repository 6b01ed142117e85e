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

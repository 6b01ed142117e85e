"""Tests of the built-in procedural object set (dexnet.objects.sources.builtin)."""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import trimesh

from dexnet.constants import DEGENERATE_AREA_TOL
from dexnet.errors import InvalidMeshError, UnknownNameError
from dexnet.objects.sources import builtin

NAMES = builtin.builtin_names()
SRC = Path(__file__).resolve().parents[2] / "src"


def _digest(mesh: trimesh.Trimesh) -> str:
    """Hash of the exact vertex and face bytes (and their dtypes and shapes)."""
    h = hashlib.blake2b(digest_size=16)
    for array in (mesh.vertices, mesh.faces):
        array = np.ascontiguousarray(array)
        h.update(f"{array.dtype}{array.shape}".encode())
        h.update(array.tobytes())
    return h.hexdigest()


def _ngon_area(sides: int, radius: float) -> float:
    """Area of the regular polygon with ``sides`` vertices on a circle of ``radius``."""
    return 0.5 * sides * radius**2 * math.sin(2.0 * math.pi / sides)


@pytest.fixture(scope="module")
def meshes() -> dict[str, trimesh.Trimesh]:
    return {name: builtin.make_builtin(name) for name in NAMES}


# --- the name set ----------------------------------------------------------------------


def test_name_set_has_enough_objects_and_families():
    families = builtin.builtin_families()
    counts = Counter(name.rpartition("-")[0] for name in NAMES)
    assert len(NAMES) >= 66
    assert len(families) >= 7
    assert set(counts) == set(families)
    assert min(counts.values()) >= 8, counts
    assert {"box", "cylinder", "revolve", "extrusion", "union", "blob", "thin"} <= set(families)


def test_names_are_sorted_unique_and_well_formed():
    assert sorted(NAMES) == NAMES
    assert len(set(NAMES)) == len(NAMES)
    assert all(re.fullmatch(r"[a-z]+-\d{2}", name) for name in NAMES), NAMES
    assert builtin.builtin_names() == NAMES  # stable across calls


# --- every mesh is a valid, graspable-sized solid ----------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_mesh_is_a_valid_solid_of_graspable_size(meshes, name):
    mesh = meshes[name]
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.volume > 0
    assert mesh.body_count == 1
    assert len(mesh.faces) <= 4000
    assert mesh.vertices.dtype == np.float64
    assert np.all(np.isfinite(mesh.vertices))
    assert mesh.area_faces.min() > DEGENERATE_AREA_TOL
    extents = np.sort(mesh.extents)
    assert 0.03 <= extents[-1] <= 0.25, extents
    assert extents[0] >= 0.004, extents


@pytest.mark.parametrize("name", NAMES)
def test_description_is_one_line_naming_the_family(name):
    description = builtin.builtin_description(name)
    assert description.startswith(name.rpartition("-")[0] + " ")
    assert "\n" not in description
    assert len(description) > len(name)


def test_volumes_are_outward_oriented(meshes):
    # trimesh's volume is signed: positive and at most the convex hull's for an outward-wound
    # simple solid; an inverted or doubled (overlapping) surface would fail one bound.
    for name, mesh in meshes.items():
        assert 0 < mesh.volume <= mesh.convex_hull.volume * (1 + 1e-9), name


# --- reproducibility ---------------------------------------------------------------------


def test_same_name_rebuilt_from_scratch_is_bit_identical(meshes):
    for name in NAMES:
        rebuilt, _ = builtin._generate(name)  # bypasses the cache
        assert rebuilt.vertices.tobytes() == meshes[name].vertices.tobytes(), name
        assert rebuilt.faces.tobytes() == meshes[name].faces.tobytes(), name


def test_meshes_are_identical_in_a_fresh_process_with_another_hash_seed(meshes):
    script = (
        "import hashlib, json, numpy as np\n"
        "from dexnet.objects.sources import builtin\n"
        "out = {}\n"
        "for n in builtin.builtin_names():\n"
        "    m = builtin.make_builtin(n)\n"
        "    h = hashlib.blake2b(digest_size=16)\n"
        "    for a in (m.vertices, m.faces):\n"
        "        a = np.ascontiguousarray(a)\n"
        "        h.update(f'{a.dtype}{a.shape}'.encode()); h.update(a.tobytes())\n"
        "    out[n] = h.hexdigest()\n"
        "print(json.dumps(out))\n"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345", "PYTHONPATH": str(SRC)}
    result = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
    )
    other = json.loads(result.stdout.strip().splitlines()[-1])
    assert other == {name: _digest(mesh) for name, mesh in meshes.items()}


def test_seed_is_the_blake2b_hash_of_the_name():
    expected = int.from_bytes(hashlib.blake2b(b"blob-03", digest_size=8).digest(), "little")
    assert builtin._seed("blob-03") == expected
    assert builtin._seed("blob-03") != builtin._seed("blob-04")


def test_different_names_give_different_meshes(meshes):
    digests = {_digest(mesh) for mesh in meshes.values()}
    assert len(digests) == len(NAMES)


def test_make_builtin_returns_an_independent_copy():
    first = builtin.make_builtin("box-03")
    original = first.vertices.copy()
    first.vertices += 1.0
    first.apply_scale(3.0)
    again = builtin.make_builtin("box-03")
    assert again is not first
    assert np.array_equal(again.vertices, original)


# --- canonical objects: closed-form geometry ---------------------------------------------

CANONICAL_VOLUMES = {
    "box-00": 0.05**3,
    "box-01": 0.10 * 0.06 * 0.03,
    "cylinder-00": _ngon_area(64, 0.02) * 0.10,
    "cylinder-01": _ngon_area(64, 0.04) * 0.012,
    "revolve-00": _ngon_area(48, 0.03) * 0.08 / 3.0,
    "revolve-01": _ngon_area(48, 0.03) * 0.01 + _ngon_area(48, 0.015) * 0.04,
    "extrusion-00": 1.5 * math.sqrt(3.0) * 0.025**2 * 0.04,  # hexagon area 3√3/2 R²
    "extrusion-01": (0.08 * 0.02 + 0.02 * 0.04) * 0.03,
    "thin-00": 0.08 * 0.06 * 0.004,
    "thin-01": (_ngon_area(64, 0.015) - _ngon_area(64, 0.008)) * 0.004,
}


@pytest.mark.parametrize(("name", "volume"), CANONICAL_VOLUMES.items())
def test_canonical_volume_matches_closed_form(meshes, name, volume):
    assert meshes[name].volume == pytest.approx(volume, rel=1e-9, abs=0.0)


def test_union_tee_volume_is_sum_minus_overlap(meshes):
    bar, stem, overlap = 0.10 * 0.02 * 0.02, 0.02 * 0.016 * 0.07, 0.02 * 0.016 * 0.01
    # manifold3d rounds vertices through float32: ~1e-8 relative, far below 1e-6
    assert meshes["union-00"].volume == pytest.approx(bar + stem - overlap, rel=1e-6)
    assert np.allclose(meshes["union-00"].extents, [0.10, 0.02, 0.08], atol=1e-7)


def test_canonical_cylinder_is_close_to_the_round_cylinder(meshes):
    exact_round = math.pi * 0.02**2 * 0.10
    ratio = meshes["cylinder-00"].volume / exact_round
    step = 2.0 * math.pi / 64
    assert 1.0 - step**2 / 6.0 < ratio < 1.0  # inscribed 64-gon: sin(x)/x
    assert np.allclose(meshes["cylinder-00"].extents, [0.04, 0.04, 0.10], atol=1e-12)


@pytest.mark.parametrize(
    ("name", "extents"),
    [
        ("box-00", [0.05, 0.05, 0.05]),
        ("box-01", [0.10, 0.06, 0.03]),
        ("extrusion-01", [0.08, 0.06, 0.03]),
        ("thin-00", [0.08, 0.06, 0.004]),
        ("revolve-00", [0.06, 0.06, 0.08]),
    ],
)
def test_canonical_extents(meshes, name, extents):
    assert np.allclose(meshes[name].extents, extents, rtol=0, atol=1e-12)


def test_canonical_sphere_and_ellipsoid(meshes):
    sphere, ellipsoid = meshes["blob-00"], meshes["blob-01"]
    assert np.allclose(np.linalg.norm(sphere.vertices, axis=1), 0.03, rtol=0, atol=1e-15)
    round_volume = 4.0 / 3.0 * math.pi * 0.03**3
    assert 0.99 * round_volume < sphere.volume < round_volume  # inscribed polyhedron
    # a diagonal scaling multiplies volume by its determinant
    ratio = (0.05 * 0.03 * 0.02) / 0.03**3
    assert ellipsoid.volume == pytest.approx(sphere.volume * ratio, rel=1e-12)
    assert np.allclose(ellipsoid.extents, [0.10, 0.06, 0.04], atol=1e-12)


# --- errors ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name", ["box-99", "box-10", "sphere-00", "box-0", "box", "", "Box-00", "box-\u0660\u0661"]
)
def test_unknown_name_raises_with_families_and_ranges(name):
    with pytest.raises(UnknownNameError) as info:
        builtin.make_builtin(name)
    message = str(info.value)
    assert repr(name) in message
    assert "box-00..box-09" in message
    assert all(family in message for family in builtin.builtin_families())
    assert isinstance(info.value, KeyError)


def test_unknown_name_in_description_raises():
    with pytest.raises(UnknownNameError, match="union-00"):
        builtin.builtin_description("union-42")


def test_finalize_rejects_bad_meshes():
    open_box = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    open_box = trimesh.Trimesh(open_box.vertices, open_box.faces[:-1], process=False)
    with pytest.raises(InvalidMeshError, match="not watertight"):
        builtin._finalize(open_box, "test-open")
    with pytest.raises(InvalidMeshError, match="largest extent"):
        builtin._finalize(trimesh.creation.box(extents=(1.0, 0.05, 0.05)), "test-huge")
    with pytest.raises(InvalidMeshError, match="smallest extent"):
        builtin._finalize(trimesh.creation.box(extents=(0.1, 0.05, 0.001)), "test-foil")
    two = trimesh.util.concatenate(
        [trimesh.creation.box(extents=(0.05,) * 3), trimesh.creation.box(extents=(0.01,) * 3)]
    )
    two.vertices[8:] += 0.1
    with pytest.raises(InvalidMeshError, match="disconnected"):
        builtin._finalize(two, "test-two")


def test_finalize_repairs_inverted_winding():
    inverted = trimesh.creation.box(extents=(0.05, 0.04, 0.03))
    inverted.invert()
    assert inverted.volume < 0
    fixed = builtin._finalize(inverted, "test-inverted")
    assert fixed.volume == pytest.approx(0.05 * 0.04 * 0.03, rel=1e-12)

import numpy as np
import pytest
import trimesh

from dexnet.objects import mass_properties, repair_mesh


def _box():
    return trimesh.creation.box([0.04, 0.03, 0.02])


def test_clean_mesh_is_unchanged():
    mesh, report = repair_mesh(_box())
    assert not report.changed
    assert report.watertight and report.winding_consistent and not report.issues
    assert mesh.volume == pytest.approx(0.04 * 0.03 * 0.02)


def test_unmerged_vertices_are_merged():
    soup = _box()
    soup = trimesh.Trimesh(
        soup.triangles.reshape(-1, 3), np.arange(36).reshape(-1, 3), process=False
    )
    assert not soup.is_watertight
    mesh, report = repair_mesh(soup)
    assert report.merged_vertices == 36 - 8
    assert mesh.is_watertight


def test_degenerate_and_duplicate_faces_are_dropped():
    box = _box()
    faces = np.vstack([box.faces, box.faces[:3], [[0, 0, 1], [1, 2, 2]]])
    mesh, report = repair_mesh(trimesh.Trimesh(box.vertices, faces, process=False))
    assert report.duplicate_faces == 3
    assert report.degenerate_faces == 2
    assert len(mesh.faces) == 12 and mesh.is_watertight


def test_zero_area_face_is_dropped():
    box = _box()
    # a sliver triangle on three collinear points, unconnected to the box
    vertices = np.vstack([box.vertices, [[0, 0, 0], [0.01, 0, 0], [0.02, 0, 0]]])
    faces = np.vstack([box.faces, [[8, 9, 10]]])
    mesh, report = repair_mesh(trimesh.Trimesh(vertices, faces, process=False))
    assert report.degenerate_faces == 1
    assert report.unreferenced_vertices == 3
    assert len(mesh.vertices) == 8


def test_inconsistent_and_inverted_winding_is_fixed():
    box = _box()
    faces = box.faces.copy()
    faces[::3] = faces[::3, ::-1]
    mesh, report = repair_mesh(trimesh.Trimesh(box.vertices, faces, process=False))
    assert report.flipped_faces > 0
    assert mesh.is_winding_consistent and mesh.volume > 0
    inverted = trimesh.Trimesh(box.vertices, box.faces[:, ::-1], process=False)
    assert inverted.volume < 0
    mesh, report = repair_mesh(inverted)
    assert report.flipped_faces == 12
    assert mesh.volume == pytest.approx(0.04 * 0.03 * 0.02)


def test_small_hole_is_filled():
    box = _box()
    mesh, report = repair_mesh(trimesh.Trimesh(box.vertices, box.faces[1:], process=False))
    assert report.filled_holes and mesh.is_watertight


def test_open_mesh_is_reported_and_gets_convex_hull_mass_properties():
    tube = trimesh.creation.cylinder(0.02, 0.1, sections=64)
    caps = np.abs(tube.face_normals[:, 2]) > 0.5
    open_tube = trimesh.Trimesh(tube.vertices, tube.faces[~caps], process=False)
    mesh, report = repair_mesh(open_tube)
    assert not report.watertight
    assert any("not watertight" in issue for issue in report.issues)
    props = mass_properties(mesh, mass=0.5)
    assert props.approximate and "convex hull" in props.method
    assert props.volume == pytest.approx(trimesh.convex.convex_hull(mesh.vertices).volume)
    assert props.mass == 0.5

import numpy as np
import pytest
import trimesh

from dexnet.errors import InvalidMeshError, MeshLoadError, UnitsError
from dexnet.objects import load, read_mesh


@pytest.mark.parametrize("ext", ["obj", "stl", "ply", "off", "glb"])
def test_reads_every_common_format(tmp_path, ext):
    box = trimesh.creation.box([0.04, 0.03, 0.02])
    path = tmp_path / f"box.{ext}"
    box.export(path)
    mesh = read_mesh(path)
    assert mesh.volume == pytest.approx(0.04 * 0.03 * 0.02, rel=1e-6)
    obj = load(path)
    assert obj.watertight
    np.testing.assert_allclose(obj.extents, [0.04, 0.03, 0.02], atol=1e-9)


def test_missing_file(tmp_path):
    with pytest.raises(MeshLoadError, match="no such file"):
        read_mesh(tmp_path / "nope.obj")


def test_empty_file_names_the_file(tmp_path):
    path = tmp_path / "empty.obj"
    path.write_text("")
    with pytest.raises(MeshLoadError, match=r"empty\.obj: the file is empty"):
        load(path)


def test_non_mesh_file(tmp_path):
    path = tmp_path / "notes.stl"
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4)
    with pytest.raises(MeshLoadError, match=r"notes\.stl"):
        load(path)


def test_text_that_is_not_a_mesh(tmp_path):
    path = tmp_path / "readme.obj"
    path.write_text("this is not a mesh\njust some words\n")
    with pytest.raises(MeshLoadError, match=r"readme\.obj.*no triangles"):
        load(path)


def test_nan_vertices(tmp_path):
    path = tmp_path / "nan.obj"
    path.write_text(
        "v 0 0 0\nv 0.1 0 0\nv 0 nan 0\nv 0 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"
    )
    with pytest.raises(InvalidMeshError, match=r"nan\.obj: 1 of 4 vertices have NaN"):
        load(path)


def test_point_cloud(tmp_path):
    path = tmp_path / "cloud.ply"
    trimesh.PointCloud(np.random.default_rng(0).random((50, 3)) * 0.1).export(path)
    with pytest.raises(MeshLoadError, match=r"cloud\.ply.*point cloud"):
        load(path)


def test_millimeter_mesh_is_refused_with_a_hint_and_accepted_with_scale(tmp_path):
    path = tmp_path / "mug_mm.stl"
    trimesh.creation.cylinder(40.0, 95.0, sections=32).export(path)  # millimeters
    with pytest.raises(UnitsError, match=r"mug_mm\.stl.*millimeters.*scale=0\.001"):
        load(path)
    obj = load(path, scale=0.001)
    assert obj.extents.max() == pytest.approx(0.095, rel=1e-6)
    assert obj.scale == pytest.approx(0.001)


def test_tiny_mesh_is_refused(tmp_path):
    path = tmp_path / "tiny.stl"
    trimesh.creation.box([1e-4, 1e-4, 1e-4]).export(path)
    with pytest.raises(UnitsError, match="not a plausible object size"):
        load(path)


def test_all_degenerate_faces(tmp_path):
    path = tmp_path / "line.obj"
    path.write_text("v 0 0 0\nv 0.05 0 0\nv 0.1 0 0\nf 1 2 3\n")
    with pytest.raises(InvalidMeshError, match="degenerate"):
        load(path)


def test_flat_mesh_has_no_mass_properties(tmp_path):
    path = tmp_path / "sheet.obj"
    path.write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nf 1 2 3\nf 2 4 3\n")
    with pytest.raises(InvalidMeshError, match="encloses no volume"):
        load(path)

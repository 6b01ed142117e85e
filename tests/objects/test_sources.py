import numpy as np
import pytest
import trimesh

from dexnet.errors import UnknownNameError
from dexnet.objects import get_source, list_keys, load
from dexnet.objects.sources.pybullet import parse_urdf_visual, pybullet_data_path


def test_pybullet_random_urdfs_are_all_listed_with_stable_keys():
    keys = list_keys("pybullet")
    random_keys = [k for k in keys if k.startswith("pybullet/random_urdfs/")]
    assert len(random_keys) == 1000
    assert random_keys[0] == "pybullet/random_urdfs/000"
    assert random_keys[-1] == "pybullet/random_urdfs/999"
    household = {"duck", "teddy", "lego", "mug", "bunny", "torus", "jenga", "domino", "toy-prism"}
    assert {f"pybullet/{name}" for name in household} <= set(keys)
    assert keys == list_keys("pybullet")


def test_pybullet_object_has_urdf_scale_applied():
    source = get_source("pybullet")
    raw = source.read("pybullet/random_urdfs/042")
    mesh_path, scale, _, mass = parse_urdf_visual(
        pybullet_data_path() / "random_urdfs/042/042.urdf"
    )
    np.testing.assert_allclose(scale, 0.015)
    assert mass == pytest.approx(0.1)
    original = trimesh.load(mesh_path, process=False, force="mesh")
    np.testing.assert_allclose(raw.mesh.extents, original.extents * 0.015, rtol=1e-9)
    obj = load("pybullet/random_urdfs/042")
    assert 0.01 < obj.extents.max() < 0.3  # meters, not URDF units


def test_folder_source_keys_are_relative_and_loadable(tmp_path):
    (tmp_path / "shelf" / "sub").mkdir(parents=True)
    trimesh.creation.box([0.05, 0.04, 0.03]).export(tmp_path / "shelf" / "a.stl")
    trimesh.creation.icosphere(radius=0.03).export(tmp_path / "shelf" / "sub" / "b.obj")
    (tmp_path / "shelf" / "notes.txt").write_text("not a mesh")
    source = get_source(tmp_path / "shelf")
    assert source.keys() == ["shelf/a", "shelf/sub/b"]
    obj = source.load("shelf/sub/b")
    assert obj.key == "shelf/sub/b"
    assert obj.extents.max() == pytest.approx(0.06, rel=1e-3)
    with pytest.raises(UnknownNameError, match="shelf/zzz"):
        source.load("shelf/zzz")


def test_builtin_source_is_registered():
    keys = list_keys("builtin")
    assert len(keys) >= 60
    assert all(k.startswith("builtin/") for k in keys)
    obj = load(keys[0])
    assert obj.watertight and obj.key == keys[0]


def test_unknown_key_and_source_are_clear():
    with pytest.raises(UnknownNameError, match="dexnet objects list"):
        load("nothing/here")
    with pytest.raises(UnknownNameError, match="unknown object 'builtin/nope-99'"):
        load("builtin/nope-99")
    with pytest.raises(UnknownNameError, match="unknown object source"):
        get_source("no-such-source")

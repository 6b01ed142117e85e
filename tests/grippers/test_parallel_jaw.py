import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from dexnet.config import ObjectConfig
from dexnet.errors import ConfigError, UnknownNameError
from dexnet.geometry.mesh_rays import MeshRayCaster
from dexnet.grasps import ParallelJawGrasp, grasp_frames, load_grasps, save_grasps
from dexnet.grippers import ParallelJawGripper, close_jaws, get_gripper
from dexnet.objects import make_object

FIXTURE = Path(__file__).resolve().parents[3] / "shared/fixtures/original-dexnet/grippers"


def test_yumi_preset_matches_the_original_params():
    g = ParallelJawGripper.yumi()
    assert (g.min_width, g.max_width, g.finger_radius, g.force_limit) == (0.0, 0.05, 0.01, 20.0)


def test_from_params_reads_the_original_file_format(tmp_path):
    original = FIXTURE / "yumi_metal_spline" / "params.json"
    if not original.is_file():
        pytest.skip("original gripper fixture not available")
    g = ParallelJawGripper.from_params(original.parent)
    assert g.name == "yumi_metal_spline" and g.max_width == 0.05 and g.force_limit == 20.0
    (tmp_path / "p.json").write_text(
        json.dumps(
            {"min_width": 0.01, "max_width": 0.08, "finger_radius": 0.005, "force_limit": 40}
        )
    )
    custom = get_gripper(tmp_path / "p.json")
    assert custom.max_width == 0.08 and custom.force_limit == 40.0


def test_bad_params_are_named(tmp_path):
    (tmp_path / "p.json").write_text(json.dumps({"max_width": 0.05}))
    with pytest.raises(ConfigError, match="lack min_width, finger_radius, force_limit"):
        ParallelJawGripper.from_params(tmp_path / "p.json")
    (tmp_path / "q.json").write_text(
        json.dumps({"min_width": 0.06, "max_width": 0.05, "finger_radius": 0.01, "force_limit": 20})
    )
    with pytest.raises(ConfigError, match=r"min_width \(0.06\) must be below max_width"):
        ParallelJawGripper.from_params(tmp_path / "q.json")
    with pytest.raises(UnknownNameError, match="unknown gripper 'robotiq'"):
        get_gripper("robotiq")


def test_finger_and_palm_boxes_straddle_the_grasp():
    g = ParallelJawGripper.yumi()
    left, right = g.finger_boxes(0.04)
    assert left.corners()[:, 0].max() == pytest.approx(-0.02)  # inner faces at ±width/2
    assert right.corners()[:, 0].min() == pytest.approx(0.02)
    assert left.corners()[:, 2].max() == pytest.approx(g.finger_radius)  # pad past the line
    palm = g.palm_box()
    assert palm.corners()[:, 2].max() == pytest.approx(left.corners()[:, 2].min())
    swept = g.collision_boxes(0.04, swept=True)[0]
    assert swept.corners()[:, 2].min() == pytest.approx(left.corners()[:, 2].min() - 0.05)


def test_grasp_frames_follow_the_design_convention(rng):
    axes = rng.normal(size=(50, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    T = grasp_frames(rng.normal(size=(50, 3)), axes, rng.uniform(0, 2 * np.pi, 50))
    R = T[:, :3, :3]
    np.testing.assert_allclose(
        R @ np.transpose(R, (0, 2, 1)), np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0)
    np.testing.assert_allclose(R[:, :, 0], axes, atol=1e-12)
    np.testing.assert_allclose(np.cross(R[:, :, 2], R[:, :, 0]), R[:, :, 1], atol=1e-12)


def test_approach_angle_round_trip_and_with_approach():
    grasp = ParallelJawGrasp([0.01, 0, 0], [1, 1, 0], 0.05, approach_angle=0.7)
    again = ParallelJawGrasp.from_frame(grasp.T_obj_grasp, 0.05)
    np.testing.assert_allclose(again.T_obj_grasp, grasp.T_obj_grasp, atol=1e-12)
    down = grasp.with_approach([0, 0, -1])
    np.testing.assert_allclose(down.approach, [0, 0, -1], atol=1e-12)  # axis ⟂ z: reachable


def test_disc_fingers_touch_first_on_a_tilted_face():
    # a box rotated about y: the disc's rim reaches the slanted face before its center
    box = trimesh.creation.box([0.03, 0.04, 0.04])
    box.apply_transform(trimesh.transformations.rotation_matrix(0.3, [0, 1, 0]))
    obj = make_object(box, "tilted", ObjectConfig(frame="none"))
    caster = MeshRayCaster(obj.mesh)
    args = (caster, np.zeros((1, 3)), np.array([[1.0, 0, 0]]), np.array([0.05]))
    point = close_jaws(*args, finger_model="point")
    disc = close_jaws(*args, finger_model="disc", finger_radius=0.01)
    assert point.found[0] and disc.found[0]
    travelled = lambda r: (r.points[0, 0] - (-0.025)) @ [1, 0, 0]  # noqa: E731
    assert travelled(disc) < travelled(point) - 1e-3


def test_jaw_starting_inside_is_reported():
    obj = make_object(trimesh.creation.box([0.03, 0.06, 0.1]), "b", ObjectConfig(frame="none"))
    result = close_jaws(
        MeshRayCaster(obj.mesh),
        np.zeros((2, 3)),
        np.array([[0, 1.0, 0], [1.0, 0, 0]]),
        np.array([0.05, 0.05]),
    )
    assert result.reason.tolist() == [2, 0]
    assert np.isnan(result.points[0]).all() and np.isfinite(result.points[1]).all()


def test_exact_hits_in_float64():
    box = trimesh.creation.box([0.0312345678, 0.06, 0.1])
    caster = MeshRayCaster(box)
    d, face, normal = caster.first_hit(np.array([[-1.0, 0.0123, 0.0345]]), np.array([[1.0, 0, 0]]))
    assert d[0] == pytest.approx(1.0 - 0.0312345678 / 2, abs=1e-15)
    assert face[0] >= 0
    np.testing.assert_allclose(normal[0], [-1, 0, 0])


def test_grasp_file_round_trip(tmp_path):
    grasps = [ParallelJawGrasp([0, 0, i * 0.01], [1, 0, 0], 0.05, 0.1 * i) for i in range(4)]
    save_grasps(tmp_path / "g.npz", grasps, {"object": "x"}, score=np.arange(4.0))
    loaded, metadata, arrays = load_grasps(tmp_path / "g.npz")
    assert metadata == {"object": "x"}
    np.testing.assert_array_equal(arrays["score"], np.arange(4.0))
    for a, b in zip(grasps, loaded, strict=True):
        np.testing.assert_array_equal(a.T_obj_grasp, b.T_obj_grasp)
    with pytest.raises(ValueError, match="3 rows for 4 grasps"):
        save_grasps(tmp_path / "h.npz", grasps, score=np.arange(3.0))

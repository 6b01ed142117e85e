import numpy as np
import pytest
import trimesh

from dexnet.config import ObjectConfig
from dexnet.grippers import SuctionGripper
from dexnet.grippers.suction_collision import SuctionCollisionChecker
from dexnet.objects import make_object, stable_poses
from dexnet.sampling import SuctionSamplerConfig, suction_grasps

CUP = SuctionGripper()


@pytest.fixture(scope="module")
def box():
    return make_object(trimesh.creation.box([0.1, 0.06, 0.04]), "box", ObjectConfig(frame="none"))


def test_points_on_surface_approach_along_inward_normal(box):
    grasps = suction_grasps(box, CUP, 60, rng=np.random.default_rng(0))
    assert len(grasps) == 60
    points = np.array([g.point for g in grasps])
    _, distance, faces = trimesh.proximity.closest_point(box.mesh, points)
    np.testing.assert_allclose(distance, 0, atol=1e-12)
    approaches = np.array([g.approach for g in grasps])
    np.testing.assert_allclose(np.abs(approaches).max(axis=1), 1.0, atol=1e-12)  # box normals
    outward = box.mesh.face_normals[faces]
    np.testing.assert_allclose(np.einsum("ij,ij->i", approaches, outward), -1.0, atol=1e-9)


def test_dedupe_and_determinism(box):
    config = SuctionSamplerConfig(min_distance=0.01)
    a = suction_grasps(box, CUP, 40, rng=np.random.default_rng(3), config=config)
    b = suction_grasps(box, CUP, 40, rng=np.random.default_rng(3), config=config)
    c = suction_grasps(box, CUP, 40, rng=np.random.default_rng(4), config=config)
    pa = np.array([g.point for g in a])
    np.testing.assert_array_equal(pa, np.array([g.point for g in b]))
    assert not np.array_equal(pa, np.array([g.point for g in c]))
    d = np.linalg.norm(pa[:, None] - pa[None], axis=-1) + np.eye(len(pa))
    assert d.min() >= 0.01


def test_approach_perturbation_statistics(box):
    config = SuctionSamplerConfig(approach_sigma=0.1, min_distance=0, check_collisions=False)
    grasps = suction_grasps(box, CUP, 2000, rng=np.random.default_rng(0), config=config)
    points = np.array([g.point for g in grasps])
    _, _, faces = trimesh.proximity.closest_point(box.mesh, points)
    cos = -np.einsum("ij,ij->i", [g.approach for g in grasps], box.mesh.face_normals[faces])
    angles = np.arccos(np.clip(cos, -1, 1))
    # angle of a 3D Gaussian rotation about random axes, projected off the normal: Rayleigh(σ)
    assert np.sqrt(np.mean(angles**2) / 2) == pytest.approx(0.1, rel=0.08)


def test_housing_collision_against_object_and_table(box):
    checker = SuctionCollisionChecker(CUP, box.mesh)
    top_apex = np.array([[0, 0, 0.02 + CUP.height]])
    assert not checker.collides(top_apex, [[0, 0, -1.0]])[0]  # from above: free
    # approaching a point on the side face from inside the box: the housing sits in the box
    assert checker.collides(np.array([[0.02, 0, 0]]), [[1.0, 0, 0]])[0]
    pose = stable_poses(box)[0]
    # in the resting pose, a grasp from below the table is impossible
    down = pose.T_table_obj[:3, :3].T @ [0, 0, 1.0]  # approach pointing up in the table frame
    bottom = pose.T_table_obj[:3, :3].T @ ([0, 0, 0.0] - pose.T_table_obj[:3, 3])
    apex = bottom - CUP.height * down
    assert checker.table_collides(apex[None], down[None], pose.T_table_obj)[0]
    up = -down
    top = pose.T_table_obj[:3, :3].T @ ([0, 0, box.extents.min()] - pose.T_table_obj[:3, 3])
    assert not checker.table_collides((top - CUP.height * up)[None], up[None], pose.T_table_obj)[0]

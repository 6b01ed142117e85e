import numpy as np
import pytest
import trimesh
from scipy.spatial import ConvexHull

from dexnet.config import StablePoseConfig
from dexnet.errors import InvalidMeshError
from dexnet.objects import compute_stable_poses, make_object, stable_poses
from rigid_helpers import random_rigid


def _trimesh_reference(mesh, com):
    """trimesh.poses (sigma = 0) probabilities keyed by the resting facet normal."""
    fresh = trimesh.Trimesh(mesh.vertices.copy(), mesh.faces.copy())
    transforms, probs = trimesh.poses.compute_stable_poses(fresh, center_mass=com)
    normals = -transforms[:, 2, :3]  # table +z in object coordinates is -normal
    return normals, probs


def _assert_matches_trimesh(mesh, com, atol=1e-9):
    _, probs, normals = compute_stable_poses(mesh.vertices, com)
    ref_normals, ref_probs = _trimesh_reference(mesh, com)
    assert len(probs) == len(ref_probs)
    # match each of our poses to the reference pose with the same normal
    cos = normals @ ref_normals.T
    match = np.argmax(cos, axis=1)
    assert np.all(cos[np.arange(len(match)), match] > 1 - 1e-9)
    assert len(set(match.tolist())) == len(match)
    np.testing.assert_allclose(probs, ref_probs[match], atol=atol)


def _rectangle_solid_angle(half_x, half_y, distance):
    """Solid angle of a rectangle seen from a point on its axis (closed form)."""
    return 4 * np.arcsin(
        half_x * half_y / np.sqrt((half_x**2 + distance**2) * (half_y**2 + distance**2))
    )


def test_unit_box_has_six_equal_poses():
    box = trimesh.creation.box([1.0, 1.0, 1.0])
    _, probs, normals = compute_stable_poses(box.vertices, np.zeros(3))
    assert len(probs) == 6
    np.testing.assert_allclose(probs, 1 / 6, atol=1e-12)
    np.testing.assert_allclose(np.abs(normals).sum(axis=1), 1.0, atol=1e-12)  # axis aligned


@pytest.mark.parametrize("dims", [(0.1, 0.03, 0.02), (0.2, 0.05, 0.05), (0.04, 0.04, 0.01)])
def test_box_probabilities_equal_closed_form_solid_angles(dims):
    box = trimesh.creation.box(dims)
    _, probs, normals = compute_stable_poses(box.vertices, np.zeros(3))
    half = np.asarray(dims) / 2
    for p, n in zip(probs, normals, strict=True):
        axis = int(np.argmax(np.abs(n)))
        others = [i for i in range(3) if i != axis]
        expected = _rectangle_solid_angle(half[others[0]], half[others[1]], half[axis]) / (
            4 * np.pi
        )
        assert p == pytest.approx(expected, abs=1e-12)
    assert probs.sum() == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize(
    "mesh",
    [
        trimesh.creation.box([0.1, 0.03, 0.02]),
        trimesh.creation.cylinder(0.02, 0.1, sections=128),
        trimesh.creation.cylinder(0.03, 0.02, sections=48),
        trimesh.creation.cone(0.03, 0.08, sections=64),
        trimesh.creation.capsule(0.1, 0.03),
        trimesh.creation.icosphere(2),
    ],
    ids=["elongated-box", "cylinder-128", "disc-48", "cone", "capsule", "icosphere"],
)
def test_agrees_with_trimesh(mesh):
    _assert_matches_trimesh(mesh, mesh.center_mass)


def test_agrees_with_trimesh_off_center_and_random_hulls(rng):
    box = trimesh.creation.box([0.1, 0.05, 0.02])
    _assert_matches_trimesh(box, np.array([0.03, 0.01, 0.002]))
    for _ in range(5):
        points = rng.normal(size=(60, 3)) * [0.05, 0.03, 0.02]
        hull = trimesh.convex.convex_hull(points)
        com = hull.center_mass + rng.normal(scale=0.003, size=3)
        _assert_matches_trimesh(hull, com)


def test_probabilities_sum_to_one_on_random_hulls(rng):
    for _ in range(10):
        points = rng.normal(size=(200, 3)) * rng.uniform(0.01, 0.1, size=3)
        hull = trimesh.convex.convex_hull(points)
        _, probs, _ = compute_stable_poses(points, hull.center_mass)
        assert probs.sum() == pytest.approx(1.0, abs=1e-10)
        assert np.all(probs > 0)
        assert np.all(np.diff(probs) <= 0)  # likeliest first


def test_resting_transforms_put_object_on_table_with_com_over_support(asymmetric_mesh):
    obj = make_object(asymmetric_mesh, "test/asym")
    poses = stable_poses(obj, StablePoseConfig(min_probability=0.0))
    assert len(poses) >= 4
    for pose in poses:
        T = pose.T_table_obj
        R = T[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        resting = trimesh.transform_points(obj.mesh.vertices, T)
        assert resting[:, 2].min() == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(R @ pose.normal, [0, 0, -1], atol=1e-12)
        com = T[:3, :3] @ obj.center_of_mass + T[:3, 3]
        np.testing.assert_allclose(com[:2], 0.0, atol=1e-12)
        # the COM projects inside the support polygon (the points touching the table)
        support = resting[np.abs(resting[:, 2]) < 1e-9][:, :2]
        hull = ConvexHull(support)
        eq = hull.equations  # a·x + b ≤ 0 inside
        assert np.all(eq[:, :2] @ com[:2] + eq[:, 2] <= 1e-12)


def test_threshold_and_max_poses(asymmetric_mesh):
    obj = make_object(asymmetric_mesh, "test/asym")
    everything = stable_poses(obj, StablePoseConfig(min_probability=0.0))
    kept = stable_poses(obj, StablePoseConfig(min_probability=0.05))
    assert all(p.probability > 0.05 for p in kept)
    assert len(kept) == sum(p.probability > 0.05 for p in everything)
    assert len(stable_poses(obj, StablePoseConfig(min_probability=0.0, max_poses=2))) == 2


def test_invariant_to_rigid_motion_of_the_input(asymmetric_mesh, rng):
    base = asymmetric_mesh
    _, probs, _ = compute_stable_poses(base.vertices, base.center_mass)
    moved = base.copy()
    moved.apply_transform(random_rigid(rng))
    _, moved_probs, _ = compute_stable_poses(moved.vertices, moved.center_mass)
    np.testing.assert_allclose(np.sort(moved_probs), np.sort(probs), atol=1e-9)


def test_com_outside_hull_and_flat_points_raise():
    box = trimesh.creation.box([0.1, 0.1, 0.1])
    with pytest.raises(InvalidMeshError, match="outside the convex hull"):
        compute_stable_poses(box.vertices, np.array([0.2, 0.0, 0.0]))
    flat = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=float) * 0.1
    with pytest.raises(InvalidMeshError, match="flat"):
        compute_stable_poses(flat, np.zeros(3))


def test_sphere_has_no_pose_above_threshold_and_that_is_not_an_error():
    sphere = trimesh.creation.icosphere(3, radius=0.03)
    transforms, probs, normals = compute_stable_poses(sphere.vertices, np.zeros(3), 0.01)
    assert transforms.shape == (0, 4, 4) and probs.shape == (0,) and normals.shape == (0, 3)
    _, all_probs, _ = compute_stable_poses(sphere.vertices, np.zeros(3))
    assert len(all_probs) == len(sphere.faces)  # neutral: every face is a resting face
    assert all_probs.sum() == pytest.approx(1.0)

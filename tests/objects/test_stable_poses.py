import logging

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


# --- merging rests that differ only by a spin about the table normal (issue 15) -------------


def _lemon(subdivisions=4):
    """Prolate spheroid 4.6 x 4 x 4 cm (semi-axes 23, 20, 20 mm), long axis x."""
    mesh = trimesh.creation.icosphere(subdivisions)
    mesh.apply_scale([0.023, 0.02, 0.02])
    return mesh


def _filleted_cylinder(radius, half_length, fillet, sections=64, arc_points=16):
    """Cylinder along z with flat ends joined to the side by quarter-circle fillets (revolve)."""
    t = np.linspace(0.0, np.pi / 2, arc_points)[1:]
    inner = radius - fillet
    bottom = np.c_[inner + fillet * np.sin(t), -(half_length - fillet) - fillet * np.cos(t)]
    top = np.c_[inner + fillet * np.cos(t), (half_length - fillet) + fillet * np.sin(t)]
    profile = np.vstack(
        [[0.0, -half_length], [inner, -half_length], bottom, top, [0.0, half_length]]
    )
    return trimesh.creation.revolve(profile, sections=sections)


def _merged(mesh, min_probability=0.0):
    return compute_stable_poses(mesh.vertices, mesh.center_mass, min_probability, merge=True)


def _axis_in_table(transforms, axis):
    """Object-frame ``axis`` expressed in the table frame of each pose, (k, 3)."""
    return transforms[:, :3, :3] @ np.asarray(axis, dtype=float)


def test_sphere_collapses_to_one_pose_of_probability_one():
    sphere = trimesh.creation.icosphere(3, radius=0.03)
    obj = make_object(sphere, "test/sphere")
    # the issue: one resting facet per triangle, none above the 0.01 threshold
    assert compute_stable_poses(obj.mesh.vertices, obj.center_of_mass, 0.01)[1].size == 0
    poses = stable_poses(obj)
    assert len(poses) == 1
    assert poses[0].probability == pytest.approx(1.0, abs=1e-9)
    assert poses[0].num_facets == len(sphere.faces)
    assert not poses[0].below_threshold


@pytest.mark.parametrize(
    ("subdivisions", "min_side"), [(2, 0.9), (4, 0.99)], ids=["320-faces", "5120-faces"]
)
def test_lemon_rests_on_its_side(subdivisions, min_side):
    lemon = _lemon(subdivisions)
    _, raw, _ = compute_stable_poses(lemon.vertices, lemon.center_mass)
    assert len(raw) >= 200 and raw.max() < 0.02  # hundreds of tessellation rests
    transforms, probs, _ = _merged(lemon)
    assert len(probs) <= 7
    assert probs.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.diff(probs) <= 0)
    # a smooth prolate spheroid is stable only on its side (COM height b < a): the likeliest
    # pose holds nearly all the probability, long axis horizontal
    assert probs[0] > min_side
    assert abs(_axis_in_table(transforms[:1], [1, 0, 0])[0, 2]) < 1e-6
    poses = stable_poses(make_object(lemon, "test/lemon"))
    assert len(poses) >= 1 and not poses[0].below_threshold
    assert poses[0].probability == pytest.approx(probs[0], abs=1e-9)


def test_capsule_lies_on_its_side_with_all_probability():
    # Capsule: cylinder of length L and radius r, hemispherical caps, COM at the center. A
    # ray from the COM at polar angle θ hits the cylinder when r |cot θ| <= L/2, so the side
    # is hit directly by the fraction |cos θ| <= L / sqrt(L² + 4 r²) of directions (cos θ is
    # uniform on a sphere). A landing on a cap at normal angle φ from the axis puts the COM
    # height at r + (L/2) cos φ, which falls as φ grows: the capsule rolls onto its side. So
    # the side family has probability 1, more than its direct share.
    length, radius = 0.1, 0.03
    capsule = trimesh.creation.capsule(height=length, radius=radius)
    direct_share = length / np.sqrt(length**2 + 4 * radius**2)
    _, raw, _ = compute_stable_poses(capsule.vertices, capsule.center_mass)
    assert len(raw) == 64 and raw.max() < 0.02  # one per side section
    transforms, probs, _ = _merged(capsule)
    assert len(probs) == 1
    assert probs[0] == pytest.approx(1.0, abs=1e-9)
    assert probs[0] > direct_share + 0.1  # 0.857: caps roll onto the side
    np.testing.assert_allclose(_axis_in_table(transforms, [0, 0, 1])[:, 2], 0.0, atol=1e-9)


def test_coarse_capsule_sides_merge_too():
    capsule = trimesh.creation.capsule(height=0.06, radius=0.02, count=[16, 16])  # 22.5° apart
    _, probs, _ = _merged(capsule)
    assert probs.tolist() == pytest.approx([1.0], abs=1e-9)


def test_cylinder_side_probability_is_the_closed_form_share():
    # flat ends: a landing on the side stays on the side, one on an end stays on that end,
    # so the side gets exactly its direct share L / sqrt(L² + 4 r²) (up to tessellation)
    radius, length = 0.02, 0.1
    cylinder = trimesh.creation.cylinder(radius, length, sections=128)
    transforms, probs, _ = _merged(cylinder)
    assert len(probs) == 3
    side = length / np.sqrt(length**2 + 4 * radius**2)
    assert probs[0] == pytest.approx(side, abs=2e-4)
    np.testing.assert_allclose(probs[1:], (1 - side) / 2, atol=2e-4)
    tilt = _axis_in_table(transforms, [0, 0, 1])[:, 2]
    np.testing.assert_allclose(np.abs(tilt), [0.0, 1.0, 1.0], atol=1e-9)


def test_filleted_cylinder_splits_at_the_fillet_center_circle():
    # Cylinder along z, radius r, half length H, fillets of radius f. Resting on the fillet at
    # normal angle φ from the axis, the COM height is f + (r - f) sin φ + (H - f) cos φ, a
    # maximum at tan φ* = (r - f) / (H - f): below φ* the object falls onto its end, above it
    # onto its side. The contact point at φ* lies on the ray from the COM through the fillet
    # center circle, so the side gets the directions with |cos θ| <= cos φ*.
    radius, half_length, fillet = 0.02, 0.04, 0.008
    mesh = _filleted_cylinder(radius, half_length, fillet)
    side = (half_length - fillet) / np.hypot(radius - fillet, half_length - fillet)  # 0.936
    poses = stable_poses(make_object(mesh, "test/filleted-cylinder"))
    _, probs, _ = _merged(mesh)
    assert probs.sum() == pytest.approx(1.0, abs=1e-12)
    assert probs[0] == pytest.approx(side, abs=0.01)
    assert len(poses) == 3  # side and both ends; tessellation rests on the fillets < 0.01
    assert poses[0].probability == pytest.approx(probs[0], abs=1e-6)  # PCA frame round-off
    for end in poses[1:]:
        assert end.probability == pytest.approx((1 - side) / 2, abs=0.01)


def test_cone_lying_on_its_side_merges_and_keeps_its_base():
    cone = trimesh.creation.cone(0.03, 0.08, sections=64)
    _, raw, _ = compute_stable_poses(cone.vertices, cone.center_mass)
    transforms, probs, _ = _merged(cone)
    assert len(raw) == 65 and len(probs) == 2
    assert probs.sum() == pytest.approx(1.0, abs=1e-12)
    base = int(np.argmax(np.abs(_axis_in_table(transforms, [0, 0, 1])[:, 2])))
    assert probs[base] == pytest.approx(raw.max(), abs=1e-12)  # the base facet alone


def test_nearly_coplanar_facets_are_one_rest():
    # a box whose top is a shallow gable roof: two facets 0.6° apart are one rest, the sum
    box = trimesh.creation.box([0.1, 0.06, 0.03])
    ridge = np.array([[-0.05, 0.0, 0.0153], [0.05, 0.0, 0.0153]])
    points = np.vstack([box.vertices, ridge])
    com = np.zeros(3)
    _, raw, raw_normals = compute_stable_poses(points, com)
    _, probs, normals = compute_stable_poses(points, com, merge=True)
    roof = raw_normals[:, 2] > 0.99
    assert roof.sum() == 2 and len(probs) == len(raw) - 1
    merged_roof = normals[:, 2] > 0.99
    assert probs[merged_roof].item() == pytest.approx(raw[roof].sum(), abs=1e-15)
    np.testing.assert_allclose(np.sort(probs[~merged_roof]), np.sort(raw[~roof]), atol=1e-15)


@pytest.mark.parametrize(
    "mesh",
    [
        trimesh.creation.box([0.1, 0.03, 0.02]),
        trimesh.creation.box([0.05, 0.05, 0.05]),
        trimesh.creation.box([0.04, 0.04, 0.01]),
        trimesh.creation.cylinder(0.03, 0.02, sections=6),
        trimesh.creation.cylinder(0.03, 0.05, sections=8),
    ],
    ids=["elongated-box", "cube", "square-plate", "hexagonal-prism", "octagonal-prism"],
)
def test_merging_keeps_distinct_rests_unchanged(mesh):
    # symmetric copies 45° or more apart (a cube's faces) stay separate poses, bit for bit
    raw = compute_stable_poses(mesh.vertices, mesh.center_mass)
    merged = compute_stable_poses(mesh.vertices, mesh.center_mass, merge=True)
    for a, b in zip(raw, merged, strict=True):
        np.testing.assert_array_equal(a, b)


def test_merging_keeps_asymmetric_objects_unchanged(asymmetric_mesh, rng):
    meshes = [asymmetric_mesh] + [
        trimesh.convex.convex_hull(rng.normal(size=(60, 3)) * [0.05, 0.03, 0.02]) for _ in range(5)
    ]
    for mesh in meshes:
        raw = compute_stable_poses(mesh.vertices, mesh.center_mass)
        merged = compute_stable_poses(mesh.vertices, mesh.center_mass, merge=True)
        for a, b in zip(raw, merged, strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    "mesh",
    [_lemon(2), trimesh.creation.capsule(0.1, 0.03), _filleted_cylinder(0.02, 0.04, 0.008)],
    ids=["lemon", "capsule", "filleted-cylinder"],
)
def test_merged_poses_are_group_sums_and_the_list_is_the_likeliest(mesh):
    obj = make_object(mesh, "test/round")
    _, raw, _ = compute_stable_poses(obj.mesh.vertices, obj.center_of_mass)
    _, merged, _ = compute_stable_poses(obj.mesh.vertices, obj.center_of_mass, merge=True)
    assert merged.sum() == pytest.approx(raw.sum(), abs=1e-12)
    assert merged.max() >= raw.max() and np.all(np.diff(merged) <= 0)
    poses = stable_poses(obj)
    kept = np.array([p.probability for p in poses])
    np.testing.assert_allclose(kept, merged[merged > 0.01], atol=1e-12)  # the likeliest, in order
    assert kept.sum() <= 1 + 1e-12
    assert sum(p.num_facets for p in poses) <= len(raw)
    for pose in poses:  # the representative rest is a valid resting transform
        resting = trimesh.transform_points(obj.mesh.vertices, pose.T_table_obj)
        assert resting[:, 2].min() == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(pose.T_table_obj[:3, :3] @ pose.normal, [0, 0, -1], atol=1e-12)


def test_when_nothing_passes_the_threshold_the_likeliest_is_kept_and_flagged(caplog):
    obj = make_object(_lemon(2), "test/lemon")
    _, merged, _ = compute_stable_poses(obj.mesh.vertices, obj.center_of_mass, merge=True)
    with caplog.at_level(logging.WARNING, logger="dexnet.objects.stable_poses"):
        poses = stable_poses(obj, StablePoseConfig(min_probability=0.95))
    assert len(poses) == 1 and poses[0].below_threshold
    assert poses[0].probability == pytest.approx(merged[0], abs=1e-12) and merged[0] < 0.95
    assert "test/lemon" in caplog.text and "below_threshold" in caplog.text
    assert not any(p.below_threshold for p in stable_poses(obj))  # 0.01: normal result

"""Grasp features: moment arms and contact depthmaps against closed forms."""

import numpy as np
import pytest
import trimesh

from dexnet.config import ObjectConfig
from dexnet.geometry import rotation_from_axis_angle
from dexnet.grasps import ParallelJawGrasp
from dexnet.grippers import ParallelJawGripper
from dexnet.mab import contact_depthmaps, grasp_features
from dexnet.mab.features import PATCH_SIZE, PATCH_WIDTH, GraspFeatures
from dexnet.objects import make_object

NONE = ObjectConfig(frame="none", center_of_mass="centroid")  # turns with the mesh


def test_sphere_depthmap_is_the_spherical_cap():
    """At any contact on a sphere about its center, depth(r) = R − √(R² − r²)."""
    R = 0.03
    ball = make_object(trimesh.creation.icosphere(5, R), "ball", NONE)
    rng = np.random.default_rng(0)
    directions = rng.normal(size=(5, 3))
    contacts = R * directions / np.linalg.norm(directions, axis=1, keepdims=True)
    maps = contact_depthmaps(ball, contacts)
    grid = np.linspace(-0.5 * PATCH_WIDTH, 0.5 * PATCH_WIDTH, PATCH_SIZE)
    r2 = grid[None, :] ** 2 + grid[:, None] ** 2
    expected = R - np.sqrt(R**2 - r2)
    for depth in maps:
        np.testing.assert_allclose(depth, expected, atol=6e-5)


def test_box_face_center_is_flat_and_moment_arms_are_half_widths():
    box = make_object(trimesh.creation.box([0.03, 0.04, 0.07]), "box", NONE)
    grasp = ParallelJawGrasp(center=[0, 0, 0], axis=[-1, 0, 0], width=0.05)
    features = grasp_features(box, [grasp], ParallelJawGripper.yumi())
    assert features.found.all()
    np.testing.assert_allclose(features.params[0, :3], 0.0, atol=1e-12)
    np.testing.assert_allclose(features.params[0, 3:6], [1, 0, 0])  # axis sign made canonical
    np.testing.assert_allclose(features.params[0, 6:], [0.015, 0.015], atol=1e-9)
    np.testing.assert_allclose(features.gradients, 0.0, atol=1e-9)


def test_depthmaps_are_invariant_to_rotating_the_object_about_the_contact_axis():
    """A wedge-topped block turned about the line through a contact and the COM: same map."""
    mesh = trimesh.creation.box([0.08, 0.07, 0.05])
    corner = (mesh.vertices[:, 0] > 0) & (mesh.vertices[:, 1] > 0) & (mesh.vertices[:, 2] > 0)
    mesh.vertices[corner, 2] += 0.012  # one raised corner: a warped top
    block = make_object(mesh, "block", NONE)
    com = block.center_of_mass
    above = np.array([[com[0] + 0.004, com[1] - 0.003, 0.1]])
    hit, _, _ = block.mesh.ray.intersects_location(above, [[0.0, 0.0, -1.0]], multiple_hits=False)
    contact = hit[0]
    base = contact_depthmaps(block, contact[None])[0]
    assert np.ptp(base) > 1e-3  # not flat: the orientation matters
    axis = com - contact
    for angle in (0.7, 2.1, -2.8):
        R = rotation_from_axis_angle(axis / np.linalg.norm(axis), angle)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, com - R @ com
        turned = make_object(block.mesh.copy().apply_transform(T), "turned", NONE)
        again = contact_depthmaps(turned, (R @ (contact - com) + com)[None])[0]
        np.testing.assert_allclose(again, base, atol=5e-5)  # unoriented: off by 2-5 mm


def test_axis_projection_measures_the_surface_tilt_from_the_jaw():
    """A grasp tilted by θ from a box's face normal, off the center of mass: along the axis
    every pixel's gradient magnitude is tan θ; toward the center of mass it is not."""
    box = make_object(trimesh.creation.box([0.03, 0.08, 0.08]), "box", NONE)
    theta = np.deg2rad(20.0)
    grasp = ParallelJawGrasp(
        center=[0, 0, 0.02], axis=[np.cos(theta), np.sin(theta), 0.0], width=0.05
    )
    gripper = ParallelJawGripper.yumi()
    along = grasp_features(box, [grasp], gripper, projection="axis")
    np.testing.assert_allclose(along.tilts(PATCH_SIZE), np.tan(theta), atol=1e-6)
    toward = grasp_features(box, [grasp], gripper, projection="center_of_mass")
    assert np.abs(toward.tilts(3) - np.tan(theta)).max() > 0.1
    square = grasp_features(box, [ParallelJawGrasp([0, 0, 0.02], [1, 0, 0], 0.05)], gripper)
    np.testing.assert_allclose(square.tilts(5), 0.0, atol=1e-9)


def test_tilts_ignore_the_contacts_order_and_the_maps_orientation():
    rng = np.random.default_rng(3)
    maps = rng.normal(scale=1e-3, size=(4, 2, PATCH_SIZE, PATCH_SIZE))
    features = GraspFeatures(np.zeros((4, 8)), maps, np.ones(4, bool))
    turned = np.rot90(maps[:, ::-1], k=1, axes=(2, 3))  # swap c₁, c₂ and turn by 90°
    other = GraspFeatures(np.zeros((4, 8)), np.ascontiguousarray(turned), np.ones(4, bool))
    np.testing.assert_allclose(other.tilts(5), features.tilts(5), atol=1e-12)
    assert features.tilts(5).shape == (4, 50)
    with pytest.raises(ValueError, match="parity"):
        features.tilts(4)

"""Grasp features: moment arms and contact depthmaps against closed forms."""

import numpy as np
import trimesh

from dexnet.config import ObjectConfig
from dexnet.geometry import rotation_from_axis_angle
from dexnet.grasps import ParallelJawGrasp
from dexnet.grippers import ParallelJawGripper
from dexnet.mab import contact_depthmaps, grasp_features
from dexnet.mab.features import PATCH_SIZE, PATCH_WIDTH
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

import numpy as np
import pytest
import trimesh
from reference import original_wrenches, reference_epsilon
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from dexnet.config import ObjectConfig
from dexnet.contacts import ContactModel, wrench_basis
from dexnet.grasps import InvalidGraspError, ParallelJawGrasp
from dexnet.grippers import ParallelJawGripper
from dexnet.objects import make_object
from dexnet.quality import epsilon_from_wrenches, evaluate, ferrari_canny, force_closure

BOX = (0.03, 0.06, 0.1)  # meters; the grasp closes along x across the 3 cm side


@pytest.fixture(scope="module")
def box():
    return make_object(trimesh.creation.box(BOX), "box", ObjectConfig(frame="none"))


@pytest.fixture(scope="module")
def gripper():
    return ParallelJawGripper.yumi()


def test_centered_box_grasp_contacts_and_normals(box, gripper):
    grasp = ParallelJawGrasp(center=[0, 0, 0], axis=[1, 0, 0], width=0.05)
    c = gripper.contacts(box, grasp)
    np.testing.assert_allclose(c.points, [[-0.015, 0, 0], [0.015, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(c.normals, [[-1, 0, 0], [1, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(c.directions, [[1, 0, 0], [-1, 0, 0]])
    assert c.width == pytest.approx(0.03)


def test_centered_box_epsilon_by_the_bipyramid_decomposition(box, gripper):
    """Torsion columns lie on the τx axis and every other column has τx = 0, so the hull is a
    bipyramid with apexes ±H over the 5D base: 1/ε² = 1/ε5² + 1/H² (exact)."""
    mu, r, ts = 0.5, 0.01, 1000.0
    grasp = ParallelJawGrasp(center=[0, 0, 0], axis=[1, 0, 0], width=0.05)
    c = gripper.contacts(box, grasp)
    eps = ferrari_canny(c.points, c.normals, box.center_of_mass, mu, c.directions)
    H = np.pi * r**2 * mu * ts
    w, _ = wrench_basis(c.points, c.normals, box.center_of_mass, mu, c.directions)
    cones = w[:, :8].reshape(-1, 6)
    np.testing.assert_allclose(cones[:, 3], 0, atol=1e-12)  # base has τx = 0
    eps5 = reference_epsilon(np.delete(cones, 3, axis=1))  # 5D base, independent solver
    expected = 1.0 / np.sqrt(1.0 / eps5**2 + 1.0 / H**2)
    assert eps == pytest.approx(expected, rel=1e-6)
    assert eps < H  # the support along τx bounds it
    # two point contacts without torsion cannot resist torque about the grasp axis
    hard = ContactModel(soft_fingers=False)
    assert ferrari_canny(c.points, c.normals, box.center_of_mass, mu, None, hard) == 0


def _offset_contacts(tan_theta, offset_direction):
    """Contacts on the ±x faces of the box, the contact line tilted by θ off the normals."""
    half = BOX[0] / 2
    lateral = tan_theta * half * np.asarray(offset_direction)
    points = np.array([[-half, 0, 0] - lateral, [half, 0, 0] + lateral])
    normals = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    return points, normals


@pytest.mark.parametrize("mu", [0.3, 0.5, 0.8])
def test_force_closure_switches_where_the_discrete_cone_predicts(mu):
    # t1 = +y on both faces, so the y direction is a cone edge: the limit is tan θ = μ;
    # at 22.5° between edges the 8-facet pyramid is narrower: tan θ = μ cos(π/8).
    mid = [0, np.cos(np.pi / 8), np.sin(np.pi / 8)]
    for direction, limit in (([0, 1, 0], mu), ([0, 0, 1], mu), (mid, mu * np.cos(np.pi / 8))):
        for factor, closed in ((0.995, True), (1.005, False)):
            p, n = _offset_contacts(limit * factor, direction)
            assert force_closure(p, n, np.zeros(3), mu) is closed, (direction, factor)


def test_closing_direction_outside_the_continuous_cone_gives_zero(mu=0.5):
    # jaws closing along the tilted line: the friction-cone check (tan θ > μ) zeroes the grasp
    for tan_theta, positive in ((0.99 * mu, True), (1.01 * mu, False)):
        p, n = _offset_contacts(tan_theta, [0, 1, 0])
        d = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
        eps = ferrari_canny(p, n, np.zeros(3), mu, closing_directions=np.array([d, -d]))
        assert (eps > 0) is positive


def test_sphere_grasps_close_exactly_inside_the_friction_cone():
    r, mu = 0.02, 0.5
    sphere = make_object(trimesh.creation.icosphere(6, radius=r), "s", ObjectConfig(frame="none"))
    gripper = ParallelJawGripper.yumi()
    limit = np.sin(np.arctan(mu)) * r  # chord offset where the normal leaves the cone
    values = []
    for offset in (0.0, 0.9 * limit, 1.1 * limit):
        grasp = ParallelJawGrasp(center=[0, offset, 0], axis=[1, 0, 0], width=0.05)
        values.append(evaluate("ferrari_canny", sphere, [grasp], gripper)[0])
        c = gripper.contacts(sphere, grasp)
        np.testing.assert_allclose(np.linalg.norm(c.points, axis=1), r, rtol=2e-4)
    assert values[0] > values[1] > 0 and values[2] == 0


def test_matches_the_original_algorithm_on_random_contact_sets(rng):
    checked = 0
    for _ in range(12):
        points = rng.normal(scale=0.03, size=(2, 3))
        axis = (points[1] - points[0]) / np.linalg.norm(points[1] - points[0])
        normals = np.array([-axis, axis]) + rng.normal(scale=0.25, size=(2, 3))
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        com = rng.normal(scale=0.01, size=3)
        mu = rng.uniform(0.3, 0.9)
        ours = ferrari_canny(points, normals, com, mu)
        w, _ = wrench_basis(points, normals, com, mu)
        expected = reference_epsilon(w.reshape(-1, 6))
        assert ours == pytest.approx(expected, rel=1e-6, abs=1e-12)
        checked += expected > 0
    assert checked >= 4  # the comparison covered grasps in force closure


def _l_union(transform=None):
    """An L: two boxes joined by manifold3d, legs 0.08 (x) and 0.06 (y), 0.02 wide, 0.03 thick."""
    long_leg = trimesh.creation.box((0.08, 0.02, 0.03))
    long_leg.apply_translation((0.04, 0.01, 0.015))
    short_leg = trimesh.creation.box((0.02, 0.06, 0.03))
    short_leg.apply_translation((0.01, 0.03, 0.015))
    mesh = trimesh.boolean.union([long_leg, short_leg], engine="manifold")
    return mesh if transform is None else mesh.apply_transform(transform)


def _face_aligned_off_center_pairs(obj, gripper, count, seed):
    """Jaw contacts of grasps along sampled face normals: opposite parallel faces, ≥ 3 mm
    between the contact line and the center of mass."""
    rng = np.random.default_rng(seed)
    found = []
    while len(found) < count:
        points, faces = trimesh.sample.sample_surface(obj.mesh, 1, seed=int(rng.integers(2**31)))
        normal = obj.mesh.face_normals[faces[0]]
        for depth in (0.01, 0.015, 0.005):  # grasp center this far inside the face
            grasp = ParallelJawGrasp(center=points[0] - depth * normal, axis=normal, width=0.05)
            c = gripper.contacts(obj, grasp)
            if c is not None:
                break
        if c is None or abs(c.normals[0] @ c.normals[1] + 1) > 1e-9:
            continue
        line = (c.points[1] - c.points[0]) / np.linalg.norm(c.points[1] - c.points[0])
        if np.linalg.norm(np.cross(obj.center_of_mass - c.points[0], line)) > 0.003:
            found.append(c)
    return found


_TILT = np.eye(4)
_TILT[:3, :3] = Rotation.from_rotvec([0.3, 0.5, 0.2]).as_matrix()


@pytest.mark.parametrize(
    ("shape", "normal_noise"),
    [
        # axis-aligned faces with normals 1e-7 off the axes, as the original's SDF gradients
        # give them: its pyramids follow that round-off near ±x (we measured 9e-4 with ours)
        ("box", 1e-7),
        ("L", 1e-7),  # principal-axes frame: face normals (±0.894, ±0.447, 0) and ±z
        ("tilted L", 0.0),  # generic normals: the original's 1000-angle grid (1e-5 with ours)
    ],
)
@pytest.mark.parametrize("mu", [0.3, 0.5, 0.8])
def test_off_center_face_aligned_grasps_match_the_original(shape, normal_noise, mu, gripper):
    if shape == "box":
        obj = make_object(trimesh.creation.box(BOX), "box", ObjectConfig(frame="none"))
    elif shape == "L":
        obj = make_object(_l_union(), "L", ObjectConfig())
    else:
        obj = make_object(_l_union(_TILT), "tilted L", ObjectConfig(frame="none"))
    noise = np.random.default_rng(7)
    compared = 0
    for c in _face_aligned_off_center_pairs(obj, gripper, 3, seed=1):
        normals = c.normals + noise.normal(scale=normal_noise, size=(2, 3))
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        com = obj.center_of_mass
        rows = original_wrenches(c.points, normals, com, mu, c.directions)
        ours, _ = wrench_basis(c.points, normals, com, mu, c.directions)
        cones = ours[:, :8].reshape(-1, 6)
        np.testing.assert_allclose(cones, rows[:16], atol=1e-12)  # the same pyramids
        np.testing.assert_allclose(ours[:, 8:].transpose(1, 0, 2).reshape(-1, 6), rows[16:])
        expected = reference_epsilon(rows)
        eps = ferrari_canny(c.points, normals, com, mu, c.directions)
        assert eps == pytest.approx(expected, rel=1e-9)
        compared += expected > 0
    assert compared >= 2  # most pairs are in force closure


def test_three_and_four_contacts_match_the_reference(rng):
    for k in (3, 4):
        angles = 2 * np.pi * np.arange(k) / k + rng.uniform(-0.2, 0.2, size=k)
        normals = np.c_[np.cos(angles), np.sin(angles), rng.normal(scale=0.1, size=k)]
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        points = 0.03 * normals
        ours = ferrari_canny(points, normals, np.zeros(3), 0.5)
        w, _ = wrench_basis(points, normals, np.zeros(3), 0.5)
        assert ours == pytest.approx(reference_epsilon(w.reshape(-1, 6)), rel=1e-6)
        assert ours > 0


def test_batched_equals_loop(rng):
    points = rng.normal(scale=0.03, size=(6, 2, 3))
    normals = -points / np.linalg.norm(points, axis=-1, keepdims=True)
    normals *= -1  # outward at a sphere-like object
    com = np.zeros(3)
    batch = ferrari_canny(points, normals, com, 0.6)
    loop = [ferrari_canny(p, n, com, 0.6) for p, n in zip(points, normals, strict=True)]
    np.testing.assert_allclose(batch, loop)


def test_flat_wrench_set_is_zero_not_an_error():
    flat = np.zeros((20, 6))
    flat[:, :3] = np.random.default_rng(1).normal(size=(20, 3))
    assert epsilon_from_wrenches(flat) == 0.0
    assert ConvexHull(np.random.default_rng(1).normal(size=(20, 6))).volume > 0


def test_missed_grasp_scores_zero_and_wide_grasp_is_an_error(box, gripper):
    miss = ParallelJawGrasp(center=[0, 0.2, 0], axis=[1, 0, 0], width=0.05)
    assert gripper.contacts(box, miss) is None
    assert evaluate("ferrari_canny", box, [miss], gripper)[0] == 0
    inside = ParallelJawGrasp(center=[0, 0, 0], axis=[0, 1, 0], width=0.05)  # 6 cm side
    assert gripper.contacts(box, inside) is None  # jaws would start inside the box
    too_wide = ParallelJawGrasp(center=[0, 0, 0], axis=[1, 0, 0], width=0.08)
    with pytest.raises(InvalidGraspError, match="exceeds the yumi gripper's maximum"):
        gripper.contacts(box, too_wide)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"center": [0, 0, 0], "axis": [0, 0, 0], "width": 0.05}, "zero length"),
        ({"center": [np.nan, 0, 0], "axis": [1, 0, 0], "width": 0.05}, "not finite"),
        ({"center": [0, 0, 0], "axis": [1, 0, 0], "width": -0.01}, "must be positive"),
    ],
)
def test_invalid_grasps_are_rejected(kwargs, message):
    with pytest.raises(InvalidGraspError, match=message):
        ParallelJawGrasp(**kwargs)


def test_non_finite_contacts_are_rejected():
    with pytest.raises(ValueError, match="not finite"):
        ferrari_canny(np.array([[np.nan, 0, 0], [0.01, 0, 0]]), np.eye(3)[:2], np.zeros(3))

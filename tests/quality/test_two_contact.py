"""Two-contact force closure by the line-in-cones test, against closed forms and the hull."""

import numpy as np
import pytest
import trimesh

from dexnet.config import ObjectConfig
from dexnet.grasps import ParallelJawGrasp
from dexnet.grippers import ParallelJawGripper
from dexnet.mab import uncertainty_config
from dexnet.objects import make_object
from dexnet.quality import force_closure, robust
from dexnet.quality.two_contact import antipodal_force_closure, force_closure_two_contacts


def _pair(half_angle: float, mu: float):
    """Contacts at x = ±0.02 whose outward normals tilt by ``half_angle`` from the line."""
    points = np.array([[[-0.02, 0, 0], [0.02, 0, 0]]])
    c, s = np.cos(half_angle), np.sin(half_angle)
    normals = np.array([[[-c, s, 0], [c, s, 0]]])
    return points, normals, np.array([mu])


@pytest.mark.parametrize("mu", [0.2, 0.5, 0.9])
def test_closes_exactly_while_the_line_is_inside_the_pyramid(mu):
    """Closed form: the 8-facet pyramid's face is at atan(μ cos(π/8)) from the normal."""
    limit = np.arctan(mu * np.cos(np.pi / 8))  # tilt in the t-plane; along a face's normal
    for angle, expected in ((0.0, True), (0.98 * limit, None), (1.02 * np.arctan(mu), False)):
        points, normals, mus = _pair(angle, mu)
        fc = force_closure_two_contacts(points, normals, mus)[0]
        hull = force_closure(points[0], normals[0], np.zeros(3), mu)
        if expected is not None:
            assert fc == expected and hull == expected
        else:  # inside the inscribed circle of the pyramid: closed whatever its orientation
            assert fc and hull


def test_no_friction_coincident_contacts_and_slipping_fingers_do_not_close():
    points, normals, _ = _pair(0.0, 0.5)
    assert not force_closure_two_contacts(points, normals, np.array([0.0]))[0]
    same = np.array([[[0.0, 0, 0], [0.0, 0, 0]]])
    assert not force_closure_two_contacts(same, normals, np.array([0.5]))[0]
    # fingers pushing at 40° to the normals (μ = 0.5: 26.6° cone) slip
    push = np.array([[[np.cos(0.7), np.sin(0.7), 0], [-np.cos(0.7), np.sin(0.7), 0]]])
    assert not force_closure_two_contacts(points, normals, np.array([0.5]), push)[0]


def _random_pairs(n: int, seed: int):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(n, 2, 3)) * 0.02
    line = points[:, 1] - points[:, 0]
    line /= np.linalg.norm(line, axis=1, keepdims=True)
    normals = np.stack([-line, line], axis=1) + 0.5 * rng.normal(size=(n, 2, 3))
    normals /= np.linalg.norm(normals, axis=2, keepdims=True)
    mu = rng.uniform(0.0, 1.0, n)
    directions = np.stack([line, -line], axis=1)
    return points, normals, mu, directions


def test_line_test_is_sufficient_for_the_hull_test():
    """Every pair the line test closes, the 6-D hull closes; the hull closes a few more."""
    points, normals, mu, directions = _random_pairs(2000, 1)
    line = force_closure_two_contacts(points, normals, mu, directions)
    pairs = zip(points, normals, mu, directions, strict=True)
    hull = np.array([force_closure(p, n, np.zeros(3), m, d) for p, n, m, d in pairs])
    assert 0.1 < line.mean() < 0.5  # the sample has both outcomes
    assert not (line & ~hull).any()
    assert (hull & ~line).sum() < 0.05 * len(hull)


def test_metric_equals_the_hull_metric_on_perturbed_grasps():
    """antipodal_force_closure is the force_closure metric, sample by sample."""
    obj = make_object(trimesh.creation.icosphere(3, 0.02), "ball", ObjectConfig(frame="none"))
    box = make_object(trimesh.creation.box([0.03, 0.04, 0.07]), "box", ObjectConfig(frame="none"))
    gripper = ParallelJawGripper.yumi()
    rng = np.random.default_rng(0)
    config = uncertainty_config(num_samples=40)
    for target in (obj, box):
        centers, axes = rng.normal(size=(30, 3)) * 0.008, rng.normal(size=(30, 3))
        pairs = zip(centers, axes, strict=True)
        grasps = [ParallelJawGrasp(c, a, gripper.max_width) for c, a in pairs]
        hull = robust("force_closure", target, grasps, gripper, config, np.random.default_rng(4))
        fast = robust(antipodal_force_closure, target, grasps, gripper, config,
                      np.random.default_rng(4))  # fmt: skip
        assert 0.05 < hull.mean.mean() < 0.95
        np.testing.assert_array_equal(fast.samples, hull.samples)

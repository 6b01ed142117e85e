import numpy as np
import pytest

from dexnet.contacts import friction_cone_edges, tangent_frames, wrench_basis


def _unit(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_tangent_frames_are_orthonormal_and_right_handed(rng):
    n = _unit(rng, 200)
    t1, t2 = tangent_frames(n)
    for a, b in ((t1, t2), (t1, n), (t2, n)):
        np.testing.assert_allclose(np.sum(a * b, axis=1), 0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(t1, axis=1), 1, atol=1e-12)
    np.testing.assert_allclose(np.cross(t1, t2), n, atol=1e-12)


def test_t1_is_the_tangent_closest_to_x_like_the_original_search(rng):
    # the original Dex-Net searches 1000 angles for the tangent best aligned with +x
    n = _unit(rng, 50)
    t1, _ = tangent_frames(n)
    for normal, tangent in zip(n, t1, strict=True):
        basis = np.linalg.svd(normal.reshape(3, 1))[0][:, 1:]
        theta = 2 * np.pi * np.arange(1000) / 1000
        candidates = np.cos(theta)[:, None] * basis[:, 0] + np.sin(theta)[:, None] * basis[:, 1]
        best = candidates[np.argmax(candidates[:, 0])]
        assert np.degrees(np.arccos(np.clip(best @ tangent, -1, 1))) < 0.2


def test_normal_along_x_falls_back_to_y():
    t1, t2 = tangent_frames(np.array([[1.0, 0, 0], [-1.0, 0, 0]]))
    np.testing.assert_allclose(t1, [[0, 1, 0], [0, 1, 0]])
    np.testing.assert_allclose(t2, [[0, 0, 1], [0, 0, -1]])


def test_cone_edges_have_unit_normal_part_and_mu_tangential_part(rng):
    n = _unit(rng, 10)
    edges = friction_cone_edges(n, 0.4, num_facets=8)
    assert edges.shape == (10, 8, 3)
    along = np.einsum("nlc,nc->nl", edges, n)
    np.testing.assert_allclose(along, 1.0, atol=1e-12)
    tangential = edges - along[..., None] * n[:, None]
    np.testing.assert_allclose(np.linalg.norm(tangential, axis=-1), 0.4, atol=1e-12)
    # consecutive edges 45° apart in the tangent plane
    cos = np.einsum("nlc,nlc->nl", tangential, np.roll(tangential, -1, axis=1)) / 0.16
    np.testing.assert_allclose(cos, np.cos(np.pi / 4), atol=1e-12)


def test_wrench_columns_are_forces_and_scaled_moments():
    points = np.array([[[-0.02, 0.01, 0.0], [0.02, 0.01, 0.0]]])
    normals = np.array([[[-1.0, 0, 0], [1.0, 0, 0]]])
    com = np.array([0.0, 0.0, 0.005])
    w, valid = wrench_basis(points, normals, com, 0.5, torque_scaling=1000.0, finger_radius=0.01)
    assert valid.all()
    assert w.shape == (1, 2, 10, 6)
    forces, torques = w[0, :, :8, :3], w[0, :, :8, 3:]
    arms = points[0] - com
    np.testing.assert_allclose(torques, 1000.0 * np.cross(arms[:, None], forces), atol=1e-12)
    torsion = w[0, :, 8:]
    np.testing.assert_allclose(torsion[..., :3], 0)
    expected = np.pi * 0.01**2 * 0.5 * 1000.0 * (-normals[0])
    np.testing.assert_allclose(torsion[:, 0, 3:], expected, atol=1e-12)
    np.testing.assert_allclose(torsion[:, 1, 3:], -expected, atol=1e-12)


@pytest.mark.parametrize("mu", [0.2, 0.5, 0.9])
def test_closing_direction_outside_the_cone_is_invalid_and_inside_scales(mu):
    normals = np.array([[[-1.0, 0, 0], [1.0, 0, 0]]])
    points = np.array([[[-0.02, 0, 0], [0.02, 0, 0]]])
    limit = np.arctan(mu)
    for angle, ok in ((limit * 0.99, True), (limit * 1.01, False)):
        d = np.array([np.cos(angle), np.sin(angle), 0.0])
        dirs = np.array([[d, -d]])
        w, valid = wrench_basis(points, normals, np.zeros(3), mu, dirs)
        assert bool(valid[0]) is ok
        ref, _ = wrench_basis(points, normals, np.zeros(3), mu)
        np.testing.assert_allclose(w, np.cos(angle) * ref, atol=1e-12)

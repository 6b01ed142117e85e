import numpy as np
import pytest

from dexnet.contacts import ContactModel, friction_cone_edges, tangent_frames, wrench_basis
from dexnet.errors import ConfigError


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


def _search_like_the_original(inward_normal):
    """The original Contact3D.tangents(align_axes=True), written out: numpy's SVD tangent
    basis made right-handed, then the first of 1000 accumulated angles whose tangent has the
    largest strictly positive x component (the basis' first vector if none)."""
    u = np.linalg.svd(inward_normal.reshape(3, 1))[0]
    x, y = u[:, 1], u[:, 2]
    if np.cross(x, y) @ inward_normal < 0:
        y = -y
    best_theta, best, theta = 0.0, 0.0, 0.0
    for _ in range(1000):
        if (np.cos(theta) * x + np.sin(theta) * y)[0] > best:
            best_theta, best = theta, (np.cos(theta) * x + np.sin(theta) * y)[0]
        theta += 2 * np.pi / 1000
    return np.cos(best_theta) * x + np.sin(best_theta) * y


def _normals_with_axis_cases(rng):
    """Random unit normals, ± the axes exactly, and ± the axes with 1e-7 / 1e-15 noise."""
    axes = np.vstack([np.eye(3), -np.eye(3)])
    noisy = [axes + rng.normal(scale=s, size=axes.shape) for s in (1e-7, 1e-15)]
    n = np.vstack([_unit(rng, 60), axes, *noisy])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def test_original_convention_reproduces_the_original_search(rng):
    n = _normals_with_axis_cases(rng)
    t1, t2 = tangent_frames(n, "original")
    for normal, a, b in zip(n, t1, t2, strict=True):
        expected = _search_like_the_original(normal)
        np.testing.assert_allclose(a, expected, atol=1e-12)
        np.testing.assert_allclose(b, np.cross(normal, expected), atol=1e-12)


def test_continuous_t1_is_the_tangent_closest_to_x(rng):
    # away from ±x the original's grid search lands within half a step (0.18°) of it
    n = _unit(rng, 50)
    continuous, _ = tangent_frames(n)
    original, _ = tangent_frames(n, "original")
    projected = np.array([1.0, 0, 0]) - n[:, :1] * n
    projected /= np.linalg.norm(projected, axis=1, keepdims=True)
    np.testing.assert_allclose(continuous, projected, atol=1e-12)
    angle = np.degrees(np.arccos(np.clip(np.sum(original * continuous, axis=1), -1, 1)))
    assert angle.max() < 0.18 + 1e-6


def test_original_convention_follows_round_off_near_the_x_axis():
    # exactly ±x: the SVD basis' first tangent, +y (like the continuous fallback);
    # 1e-9 off x: the tangent closest to x, i.e. along the offset, not y
    exact, _ = tangent_frames(np.array([[1.0, 0, 0], [-1.0, 0, 0]]), "original")
    np.testing.assert_allclose(exact, [[0, 1, 0], [0, 1, 0]], atol=1e-15)
    tilted = np.array([[-1.0, 0.0, 1e-9]]) / np.sqrt(1 + 1e-18)
    t1, _ = tangent_frames(tilted, "original")
    assert abs(t1[0, 2]) > 0.999
    np.testing.assert_allclose(tangent_frames(tilted)[0], [[0, 1, 0]], atol=1e-12)


def test_unknown_tangent_convention_lists_the_known_ones():
    with pytest.raises(ValueError, match="original, continuous"):
        tangent_frames(np.array([[0.0, 0, 1]]), "aligned")


def test_wrench_basis_orients_pyramids_the_original_way_by_default(rng):
    normals = _unit(rng, 6).reshape(3, 2, 3)
    points = 0.03 * normals
    default, _ = wrench_basis(points, normals, np.zeros(3), 0.5)
    original, _ = wrench_basis(
        points, normals, np.zeros(3), 0.5, None, ContactModel(tangent_convention="original")
    )
    continuous, _ = wrench_basis(
        points, normals, np.zeros(3), 0.5, None, ContactModel(tangent_convention="continuous")
    )
    np.testing.assert_array_equal(default, original)
    assert not np.allclose(default, continuous, atol=1e-9)
    edges = friction_cone_edges(-normals, 0.5, 8, "original")
    np.testing.assert_allclose(edges, default[..., :8, :3], atol=1e-15)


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
    model = ContactModel(torque_scaling=1000.0, finger_radius=0.01)
    w, valid = wrench_basis(points, normals, com, 0.5, None, model)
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


@pytest.mark.parametrize(
    ("field", "value"),
    [("num_cone_facets", 2), ("finger_radius", -0.01), ("torque_scaling", 0.0),
     ("tangent_convention", "aligned"), ("friction", 0.5)],
)  # fmt: skip
def test_a_contact_model_is_validated_once_at_construction(field, value, tmp_path):
    from dexnet.config import load_config

    with pytest.raises(Exception, match=field):
        ContactModel(**{field: value})
    path = tmp_path / "contact_model.yaml"  # and a YAML typo or bad value names the key
    path.write_text(f"{field}: {value}\n")
    with pytest.raises(ConfigError, match=field):
        load_config(path, ContactModel)


def test_the_contact_model_reaches_every_column():
    """Torsion columns scale with r² and torque rows with torque_scaling, one value each."""
    points = np.array([[0.0, -0.02, 0.0], [0.0, 0.02, 0.0]])
    normals = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]])

    def basis(**model):
        return wrench_basis(points, normals, np.zeros(3), 0.5, None, ContactModel(**model))[0]

    base = basis()
    wide = basis(finger_radius=0.02)
    np.testing.assert_allclose(wide[:, 8:, 3:], 4 * base[:, 8:, 3:])  # π r² μ: r doubled
    np.testing.assert_allclose(wide[:, :8], base[:, :8])
    half = basis(torque_scaling=500.0)
    np.testing.assert_allclose(half[..., 3:], 0.5 * base[..., 3:])
    np.testing.assert_allclose(half[..., :3], base[..., :3])
    assert base.shape == (2, 10, 6)
    assert basis(soft_fingers=False).shape == (2, 8, 6)
    assert basis(num_cone_facets=6).shape == (2, 8, 6)

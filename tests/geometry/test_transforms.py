from __future__ import annotations

import numpy as np
import pytest

from dexnet.geometry import (
    compose,
    invert_transform,
    is_rigid_transform,
    make_transform,
    random_rotation,
    transform_points,
    transform_vectors,
)


def random_transforms(rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    translation = rng.standard_normal(3 if n is None else (n, 3))
    return make_transform(random_rotation(rng, n), translation)


def test_make_transform_layout_and_broadcasting() -> None:
    rng = np.random.default_rng(0)
    rotations = random_rotation(rng, 4)
    translation = np.array([0.1, -0.2, 0.3])
    transforms = make_transform(rotations, translation)
    assert transforms.shape == (4, 4, 4)
    assert transforms.dtype == np.float64
    np.testing.assert_array_equal(transforms[:, :3, :3], rotations)
    np.testing.assert_array_equal(transforms[:, :3, 3], np.broadcast_to(translation, (4, 3)))
    np.testing.assert_array_equal(transforms[:, 3], np.broadcast_to([0, 0, 0, 1.0], (4, 4)))


def test_invert_matches_numpy_inverse_and_gives_identity() -> None:
    transforms = random_transforms(np.random.default_rng(1), 100)
    inverse = invert_transform(transforms)
    np.testing.assert_allclose(inverse, np.linalg.inv(transforms), atol=1e-12)
    identity = np.broadcast_to(np.eye(4), transforms.shape)
    np.testing.assert_allclose(compose(transforms, inverse), identity, atol=1e-12)
    np.testing.assert_allclose(compose(inverse, transforms), identity, atol=1e-12)


def test_compose_is_associative_and_follows_frame_names() -> None:
    rng = np.random.default_rng(2)
    T_a_b, T_b_c, T_c_d = (random_transforms(rng, 10) for _ in range(3))
    left = compose(compose(T_a_b, T_b_c), T_c_d)
    right = compose(T_a_b, compose(T_b_c, T_c_d))
    np.testing.assert_allclose(left, right, atol=1e-12)
    np.testing.assert_allclose(compose(T_a_b, T_b_c, T_c_d), left, atol=1e-12)
    # T_a_c maps c-points to a-points the same way as chaining the maps.
    points_c = rng.standard_normal((10, 5, 3))
    T_a_c = compose(T_a_b, T_b_c)
    chained = transform_points(T_a_b, transform_points(T_b_c, points_c))
    np.testing.assert_allclose(transform_points(T_a_c, points_c), chained, atol=1e-12)


def test_compose_single_and_broadcast() -> None:
    rng = np.random.default_rng(3)
    single = random_transforms(rng)
    batch = random_transforms(rng, 6)
    np.testing.assert_array_equal(compose(single), single)
    broadcast = compose(single, batch)
    assert broadcast.shape == (6, 4, 4)
    np.testing.assert_allclose(broadcast[2], single @ batch[2], atol=1e-15)
    with pytest.raises(ValueError, match="at least one"):
        compose()


def test_transform_points_against_homogeneous_reference() -> None:
    rng = np.random.default_rng(4)
    transforms = random_transforms(rng, 8)
    points = rng.standard_normal((8, 20, 3))
    homogeneous = np.concatenate([points, np.ones((8, 20, 1))], axis=-1)
    expected = np.einsum("nij,nkj->nki", transforms, homogeneous)[..., :3]
    np.testing.assert_allclose(transform_points(transforms, points), expected, atol=1e-12)


def test_transform_points_batching_equals_loop() -> None:
    rng = np.random.default_rng(5)
    transforms = random_transforms(rng, 7)
    shared_points = rng.standard_normal((11, 3))
    batched = transform_points(transforms, shared_points)
    assert batched.shape == (7, 11, 3)
    looped = np.array([transform_points(t, shared_points) for t in transforms])
    np.testing.assert_allclose(batched, looped, atol=1e-15)
    single_point = transform_points(transforms, shared_points[0])
    assert single_point.shape == (7, 3)
    np.testing.assert_allclose(single_point, looped[:, 0], atol=1e-15)


def test_transform_vectors_ignores_translation() -> None:
    rng = np.random.default_rng(6)
    transform = random_transforms(rng)
    vectors = rng.standard_normal((9, 3))
    rotated = transform_vectors(transform, vectors)
    np.testing.assert_allclose(rotated, vectors @ transform[:3, :3].T, atol=1e-15)
    difference = transform_points(transform, vectors) - transform_points(transform, np.zeros(3))
    np.testing.assert_allclose(rotated, difference, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(rotated, axis=1), np.linalg.norm(vectors, axis=1))


def test_is_rigid_transform() -> None:
    rng = np.random.default_rng(7)
    transforms = random_transforms(rng, 5)
    assert is_rigid_transform(transforms).tolist() == [True] * 5
    assert bool(is_rigid_transform(np.eye(4)))
    reflection = np.diag([1.0, 1.0, -1.0, 1.0])
    scaled = np.diag([1.01, 1.0, 1.0, 1.0])
    bad_bottom = np.eye(4)
    bad_bottom[3, 0] = 0.5
    nan = np.full((4, 4), np.nan)
    flags = is_rigid_transform(np.stack([reflection, scaled, bad_bottom, nan, np.eye(4)]))
    assert flags.tolist() == [False, False, False, False, True]
    assert bool(is_rigid_transform(scaled, tol=0.05))


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: make_transform(np.eye(3), np.zeros(4)), r"translation.*\(\.\.\., 3\).*\(4,\)"),
        (lambda: make_transform(np.eye(4), np.zeros(3)), r"rotation.*got shape \(4, 4\)"),
        (lambda: invert_transform(np.eye(3)), r"transform.*got shape \(3, 3\)"),
        (lambda: compose(np.eye(4), np.eye(3)), r"transforms\[1\].*got shape \(3, 3\)"),
        (lambda: transform_points(np.eye(4), np.zeros((5, 2))), r"points.*got shape \(5, 2\)"),
        (lambda: transform_vectors(np.eye(4), np.zeros(4)), r"vectors.*got shape \(4,\)"),
        (lambda: is_rigid_transform(np.eye(3)), r"got shape \(3, 3\)"),
    ],
)
def test_wrong_shapes_raise_value_error_with_shape(call, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()


def test_non_finite_inputs_raise() -> None:
    transform = np.eye(4)
    transform[0, 3] = np.nan
    with pytest.raises(ValueError, match=r"transform \(shape \(4, 4\)\) has 1 non-finite"):
        invert_transform(transform)
    with pytest.raises(ValueError, match="non-finite"):
        transform_points(np.eye(4), [[np.inf, 0.0, 0.0]])

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from dexnet.geometry import (
    compose,
    hat,
    invert_transform,
    is_rigid_transform,
    make_transform,
    perturb_transform,
    random_rotation,
    se3_exp,
    se3_log,
    so3_exp,
)


def twist_matrix(xi: np.ndarray) -> np.ndarray:
    """4×4 matrix of the twist (v, omega), for the scipy expm reference."""
    matrix = np.zeros((4, 4))
    matrix[:3, :3] = hat(xi[3:])
    matrix[:3, 3] = xi[:3]
    return matrix


def random_twists(rng: np.random.Generator, n: int, angle: float | None = None) -> np.ndarray:
    xi = rng.standard_normal((n, 6))
    if angle is not None:
        xi[:, 3:] *= angle / np.linalg.norm(xi[:, 3:], axis=1, keepdims=True)
    return xi


def test_se3_exp_matches_matrix_exponential() -> None:
    xi = random_twists(np.random.default_rng(0), 50)
    expected = np.array([expm(twist_matrix(x)) for x in xi])
    np.testing.assert_allclose(se3_exp(xi), expected, atol=1e-12)


def test_se3_exp_translation_first_ordering() -> None:
    pure_translation = se3_exp([0.1, 0.2, 0.3, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(pure_translation, make_transform(np.eye(3), [0.1, 0.2, 0.3]))
    pure_rotation = se3_exp([0.0, 0.0, 0.0, 0.0, 0.0, 0.5])
    np.testing.assert_allclose(pure_rotation[:3, :3], so3_exp([0.0, 0.0, 0.5]), atol=1e-15)
    np.testing.assert_array_equal(pure_rotation[:3, 3], np.zeros(3))


@pytest.mark.parametrize("angle", [0.0, 1e-10, 1e-6, 9e-4, 1.1e-3, 0.3, 2.0, 3.0, np.pi - 1e-9])
def test_se3_log_inverts_exp(angle: float) -> None:
    xi = random_twists(np.random.default_rng(1), 300, angle)
    np.testing.assert_allclose(se3_log(se3_exp(xi)), xi, rtol=1e-10, atol=1e-12)


def test_se3_small_angles_match_matrix_exponential() -> None:
    for angle in [1e-9, 1e-5, 9.9e-4, 1.01e-3]:
        xi = random_twists(np.random.default_rng(2), 10, angle)
        expected = np.array([expm(twist_matrix(x)) for x in xi])
        np.testing.assert_allclose(se3_exp(xi), expected, atol=1e-14)


def test_se3_log_at_exactly_pi_round_trips_the_transform() -> None:
    xi = random_twists(np.random.default_rng(3), 100, np.pi)
    transforms = se3_exp(xi)
    logs = se3_log(transforms)
    np.testing.assert_allclose(np.linalg.norm(logs[:, 3:], axis=1), np.pi, atol=1e-12)
    np.testing.assert_allclose(se3_exp(logs), transforms, atol=1e-12)


def test_se3_log_of_random_transforms_round_trips() -> None:
    rng = np.random.default_rng(4)
    transforms = make_transform(random_rotation(rng, 2000), rng.standard_normal((2000, 3)))
    np.testing.assert_allclose(se3_exp(se3_log(transforms)), transforms, atol=1e-11)


def test_se3_batching_equals_loop() -> None:
    xi = random_twists(np.random.default_rng(5), 24).reshape(4, 6, 6)
    batched = se3_exp(xi)
    looped = np.array([[se3_exp(x) for x in row] for row in xi])
    np.testing.assert_array_equal(batched, looped)
    np.testing.assert_array_equal(
        se3_log(batched), np.array([[se3_log(t) for t in row] for row in batched])
    )


def test_perturbation_covariance_matches_sigmas() -> None:
    rng = np.random.default_rng(6)
    nominal = make_transform(random_rotation(rng), [0.3, -0.1, 0.5])
    sigma_t, sigma_r = 0.005, 0.1
    samples = perturb_transform(nominal, rng, sigma_t, sigma_r, size=20000)
    assert samples.shape == (20000, 4, 4)
    assert np.all(is_rigid_transform(samples))
    xi = se3_log(compose(invert_transform(nominal), samples))
    covariance = np.cov(xi, rowvar=False)
    expected = np.diag([sigma_t**2] * 3 + [sigma_r**2] * 3)
    np.testing.assert_allclose(np.diag(covariance), np.diag(expected), rtol=0.05)
    scale = np.sqrt(np.outer(np.diag(expected), np.diag(expected)))
    off_diagonal = (covariance - np.diag(np.diag(covariance))) / scale
    assert np.max(np.abs(off_diagonal)) < 0.05
    np.testing.assert_allclose(xi.mean(axis=0) / np.sqrt(np.diag(expected)), 0.0, atol=0.05)


def test_perturbation_is_on_the_right() -> None:
    rng = np.random.default_rng(7)
    nominal = make_transform(random_rotation(rng), [1.0, 2.0, 3.0])
    # Translation-only noise moves the origin along the *local* axes of the nominal frame.
    samples = perturb_transform(nominal, np.random.default_rng(8), 0.01, 0.0, size=5)
    local = np.random.default_rng(8).standard_normal((5, 6))[:, :3] * 0.01
    expected = nominal[:3, 3] + local @ nominal[:3, :3].T
    np.testing.assert_allclose(samples[:, :3, 3], expected, atol=1e-15)
    np.testing.assert_allclose(samples[:, :3, :3], np.broadcast_to(nominal[:3, :3], (5, 3, 3)))


def test_perturbation_shapes_and_zero_noise() -> None:
    rng = np.random.default_rng(9)
    batch = make_transform(random_rotation(rng, 3), rng.standard_normal((3, 3)))
    assert perturb_transform(batch, rng, 0.01, 0.01).shape == (3, 4, 4)
    assert perturb_transform(batch[:, None], rng, 0.01, 0.01, size=(3, 25)).shape == (3, 25, 4, 4)
    assert perturb_transform(batch[0], rng, 0.01, 0.01).shape == (4, 4)
    np.testing.assert_allclose(perturb_transform(batch, rng, 0.0, 0.0), batch, atol=1e-15)
    with pytest.raises(ValueError, match=r"batch shape \(3,\) does not broadcast to size \(25,\)"):
        perturb_transform(batch, rng, 0.01, 0.01, size=25)
    with pytest.raises(ValueError, match="sigma_rotation must be a finite number >= 0"):
        perturb_transform(batch, rng, 0.01, -1.0)


def test_perturbation_is_reproducible() -> None:
    nominal = np.eye(4)
    first = perturb_transform(nominal, np.random.default_rng(10), 0.01, 0.1, size=4)
    second = perturb_transform(nominal, np.random.default_rng(10), 0.01, 0.1, size=4)
    np.testing.assert_array_equal(first, second)


def test_wrong_shapes_raise() -> None:
    with pytest.raises(ValueError, match=r"xi must have shape \(\.\.\., 6\), got shape \(5,\)"):
        se3_exp(np.zeros(5))
    with pytest.raises(ValueError, match=r"got shape \(3, 3\)"):
        se3_log(np.eye(3))
    with pytest.raises(ValueError, match="non-finite"):
        se3_exp([0, 0, 0, np.nan, 0, 0])

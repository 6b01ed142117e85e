from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy import stats
from scipy.spatial.transform import Rotation

from dexnet.geometry import (
    hat,
    quaternion_to_rotation,
    random_rotation,
    rotation_about_z,
    rotation_from_axis_angle,
    rotation_to_quaternion,
    so3_exp,
    so3_log,
    vee,
)


def random_axes(rng: np.random.Generator, n: int) -> np.ndarray:
    axes = rng.standard_normal((n, 3))
    return axes / np.linalg.norm(axes, axis=1, keepdims=True)


def assert_rotations(matrices: np.ndarray, atol: float = 1e-12) -> None:
    identity = np.broadcast_to(np.eye(3), matrices.shape)
    np.testing.assert_allclose(np.swapaxes(matrices, -1, -2) @ matrices, identity, atol=atol)
    np.testing.assert_allclose(np.linalg.det(matrices), 1.0, atol=atol)


def test_hat_is_cross_product_and_vee_inverts_it() -> None:
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((2, 50, 3))
    np.testing.assert_allclose((hat(a) @ b[..., None])[..., 0], np.cross(a, b), atol=1e-14)
    np.testing.assert_allclose(vee(hat(a)), a, atol=0)
    np.testing.assert_allclose(hat(a), -np.swapaxes(hat(a), -1, -2), atol=0)


def test_so3_exp_matches_scipy() -> None:
    rng = np.random.default_rng(1)
    omega = rng.standard_normal((500, 3)) * 2.0
    np.testing.assert_allclose(so3_exp(omega), Rotation.from_rotvec(omega).as_matrix(), atol=1e-14)


@pytest.mark.parametrize("angle", [0.0, 1e-12, 1e-8, 1e-5, 9.99e-4, 1.001e-3, 0.1])
def test_so3_exp_small_angles_match_scipy(angle: float) -> None:
    omega = random_axes(np.random.default_rng(2), 20) * angle
    np.testing.assert_allclose(so3_exp(omega), Rotation.from_rotvec(omega).as_matrix(), atol=1e-15)


def test_so3_exp_of_zero_is_identity() -> None:
    np.testing.assert_array_equal(so3_exp(np.zeros(3)), np.eye(3))


@pytest.mark.parametrize("angle", [1e-12, 1e-7, 5e-4, 2e-3, 0.5, np.pi / 2, 2.5, np.pi - 1e-9])
def test_so3_log_inverts_exp(angle: float) -> None:
    omega = random_axes(np.random.default_rng(3), 200) * angle
    np.testing.assert_allclose(so3_log(so3_exp(omega)), omega, rtol=1e-12, atol=1e-15)


def test_so3_log_round_trip_on_random_batch() -> None:
    rng = np.random.default_rng(4)
    omega = random_axes(rng, 5000) * rng.uniform(0.0, np.pi, (5000, 1))
    np.testing.assert_allclose(so3_log(so3_exp(omega)), omega, atol=1e-12)


def test_so3_log_at_exactly_pi_recovers_axis_up_to_sign() -> None:
    axes = random_axes(np.random.default_rng(5), 200)
    rotations = so3_exp(axes * np.pi)
    omega = so3_log(rotations)
    np.testing.assert_allclose(np.linalg.norm(omega, axis=1), np.pi, atol=1e-12)
    np.testing.assert_allclose(np.abs(np.sum(omega * axes, axis=1)), np.pi, atol=1e-12)
    np.testing.assert_allclose(so3_exp(omega), rotations, atol=1e-14)


@pytest.mark.parametrize(
    "matrix",
    [np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0])],
)
def test_so3_log_of_half_turns_about_coordinate_axes(matrix: np.ndarray) -> None:
    omega = so3_log(matrix)
    expected_axis = np.flatnonzero(np.diag(matrix) > 0)[0]
    assert np.isclose(abs(omega[expected_axis]), np.pi)
    np.testing.assert_allclose(so3_exp(omega), matrix, atol=1e-15)


def test_so3_log_matches_scipy() -> None:
    rotations = Rotation.random(500, random_state=6)
    np.testing.assert_allclose(so3_log(rotations.as_matrix()), rotations.as_rotvec(), atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(arrays(np.float64, 3, elements=st.floats(-3.0, 3.0)))
def test_so3_round_trip_property(omega: np.ndarray) -> None:
    rotation = so3_exp(omega)
    assert_rotations(rotation)
    np.testing.assert_allclose(so3_exp(so3_log(rotation)), rotation, atol=1e-13)
    if np.linalg.norm(omega) < np.pi - 1e-6:
        np.testing.assert_allclose(so3_log(rotation), omega, atol=1e-9)


def test_batched_exp_and_log_equal_loops() -> None:
    rng = np.random.default_rng(7)
    omega = rng.standard_normal((4, 5, 3))
    batched = so3_exp(omega)
    looped = np.array([[so3_exp(w) for w in row] for row in omega])
    np.testing.assert_array_equal(batched, looped)
    logs = so3_log(batched)
    np.testing.assert_array_equal(logs, np.array([[so3_log(r) for r in row] for row in batched]))


def test_axis_angle_and_rotation_about_z() -> None:
    theta = np.linspace(-4.0, 4.0, 17)
    expected = Rotation.from_euler("z", theta[:, None]).as_matrix()
    np.testing.assert_allclose(rotation_about_z(theta), expected, atol=1e-15)
    np.testing.assert_allclose(rotation_from_axis_angle([0, 0, 2.0], theta), expected, atol=1e-14)
    quarter = rotation_about_z(np.pi / 2)
    np.testing.assert_allclose(quarter @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)


def test_quaternions_match_scipy_and_round_trip() -> None:
    rotations = Rotation.random(1000, random_state=8)
    scipy_wxyz = rotations.as_quat()[:, [3, 0, 1, 2]]
    scipy_wxyz *= np.where(scipy_wxyz[:, :1] < 0, -1.0, 1.0)
    ours = rotation_to_quaternion(rotations.as_matrix())
    np.testing.assert_allclose(ours, scipy_wxyz, atol=1e-14)
    assert np.all(ours[:, 0] >= 0)
    np.testing.assert_allclose(quaternion_to_rotation(ours), rotations.as_matrix(), atol=1e-14)
    # q and -q, scaled or not, are the same rotation
    np.testing.assert_allclose(
        quaternion_to_rotation(-3.0 * ours), rotations.as_matrix(), atol=1e-14
    )


def test_quaternion_of_half_turn_is_accurate() -> None:
    half_turns = so3_exp(random_axes(np.random.default_rng(9), 100) * np.pi)
    q = rotation_to_quaternion(half_turns)
    np.testing.assert_allclose(np.abs(q[:, 0]), 0.0, atol=1e-15)
    np.testing.assert_allclose(quaternion_to_rotation(q), half_turns, atol=1e-14)


def test_random_rotation_shapes_and_orthonormality() -> None:
    rng = np.random.default_rng(10)
    assert random_rotation(rng).shape == (3, 3)
    assert random_rotation(rng, 7).shape == (7, 3, 3)
    assert random_rotation(rng, (2, 3)).shape == (2, 3, 3, 3)
    assert_rotations(random_rotation(rng, 1000), atol=1e-13)


def test_random_rotation_is_uniform() -> None:
    rotations = random_rotation(np.random.default_rng(11), 20000)
    # Haar measure: E[R] = 0 (entry std over 20k samples ≈ 0.004).
    assert np.max(np.abs(rotations.mean(axis=0))) < 0.02
    # Angle density (1 - cos θ)/π, CDF (θ - sin θ)/π.
    angles = np.linalg.norm(so3_log(rotations), axis=1)
    result = stats.kstest(angles, lambda t: (t - np.sin(t)) / np.pi)
    assert result.pvalue > 0.01
    # Axis uniform on the sphere: mean of axis ≈ 0, mean of a_z² ≈ 1/3.
    axes = so3_log(rotations) / angles[:, None]
    assert np.max(np.abs(axes.mean(axis=0))) < 0.03
    assert abs(np.mean(axes[:, 2] ** 2) - 1 / 3) < 0.01


def test_random_rotation_is_reproducible() -> None:
    first = random_rotation(np.random.default_rng(12), 5)
    second = random_rotation(np.random.default_rng(12), 5)
    np.testing.assert_array_equal(first, second)


@pytest.mark.parametrize(
    ("function", "argument", "shape_text"),
    [
        (so3_exp, np.zeros((5, 4)), "(5, 4)"),
        (so3_log, np.zeros((3, 4)), "(3, 4)"),
        (hat, np.zeros(2), "(2,)"),
        (vee, np.zeros((2, 3)), "(2, 3)"),
        (quaternion_to_rotation, np.zeros(3), "(3,)"),
        (rotation_to_quaternion, np.zeros(9), "(9,)"),
    ],
)
def test_wrong_shapes_raise_with_shape(function, argument, shape_text) -> None:
    with pytest.raises(ValueError, match="got shape " + re.escape(shape_text)):
        function(argument)


def test_non_finite_and_degenerate_inputs_raise() -> None:
    with pytest.raises(ValueError, match="non-finite"):
        so3_exp([np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="non-finite"):
        so3_log(np.full((3, 3), np.inf))
    with pytest.raises(ValueError, match="zero-norm"):
        quaternion_to_rotation([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="zero-length"):
        rotation_from_axis_angle([0.0, 0.0, 0.0], 1.0)
    with pytest.raises(ValueError, match="numeric"):
        so3_exp(["a", "b", "c"])

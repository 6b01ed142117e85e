import numpy as np
import pytest
import trimesh
from reference import cvxopt_bounded_nnls

from dexnet.config import ObjectConfig
from dexnet.grasps import ParallelJawGrasp
from dexnet.grippers import ParallelJawGripper
from dexnet.objects import make_object
from dexnet.quality import gravity_wrench, wrench_resistance
from dexnet.quality.qp import bounded_nonnegative_least_squares

G = 9.81


def _objective(A, b, x, lam=1e-10):
    return np.sum((A @ x - b) ** 2) + lam * np.sum(x**2)


@pytest.mark.parametrize("limit", [np.inf, 2.0, 0.3])
def test_qp_matches_cvxopt_on_random_problems(rng, limit):
    compared = 0
    for _ in range(15):
        A = rng.normal(size=(6, 20))
        b = rng.normal(size=6) * 3
        groups = np.repeat([0, 1], 10)
        limits = np.array([limit, limit])
        ours, _ = bounded_nonnegative_least_squares(A, b, groups, limits)
        ref = cvxopt_bounded_nnls(A, b, groups, np.minimum(limits, 1e6))
        ours_obj, ref_obj = _objective(A, b, ours), _objective(A, b, ref)
        if ref_obj > 1e-6:  # residual-dominated: both solvers resolve it
            assert ours_obj == pytest.approx(ref_obj, rel=1e-6)
        else:  # ~λ‖x‖² ≈ 1e-9: below cvxopt's resolution; ours must not be worse
            assert ours_obj <= ref_obj * (1 + 1e-6) + 1e-13
        compared += ref_obj > 1e-6
        assert np.all(ours >= 0)
        if np.isinf(limit):  # solver-independent optimality: KKT of the regularized problem
            gradient = 2 * A.T @ (A @ ours - b) + 2e-10 * ours
            active = ours > 1e-9
            np.testing.assert_allclose(gradient[active], 0, atol=1e-9)
            assert np.all(gradient[~active] > -1e-9)
        assert np.all(np.bincount(groups, weights=ours) <= limit * (1 + 1e-9))
    assert compared >= 3 or np.isinf(limit)


@pytest.fixture(scope="module")
def side_grasp():
    """A box held at the centers of its ±x faces, gravity along -z: friction carries it."""
    box = make_object(trimesh.creation.box([0.03, 0.06, 0.1]), "box", ObjectConfig(frame="none"))
    gripper = ParallelJawGripper.yumi()
    c = gripper.contacts(box, ParallelJawGrasp(center=[0, 0, 0], axis=[1, 0, 0], width=0.05))
    return box, gripper, c


def _resist(side_grasp, mass, mu=0.5):
    box, gripper, c = side_grasp
    return wrench_resistance(
        c.points,
        c.normals,
        box.center_of_mass,
        gravity_wrench(mass),
        mu,
        c.directions,
        force_limit=gripper.force_limit,
    )


def test_holds_exactly_up_to_the_friction_limit(side_grasp):
    # each finger pushes at most F along its cone edge pointing up: weight ≤ 2 μ F
    mu, F = 0.5, 20.0
    heaviest = 2 * mu * F / G
    assert _resist(side_grasp, 0.99 * heaviest, mu).resisted
    assert not _resist(side_grasp, 1.01 * heaviest, mu).resisted


@pytest.mark.parametrize("mass", [0.1, 0.5, 1.0, 1.5])
def test_resistance_value_matches_the_min_norm_solution(side_grasp, mass):
    # min ‖α‖ spreads the load over the three upward edges with α_j ∝ sin θ_j, which gives
    # ‖α‖ = m g / (2 μ) while the force limit is slack (m < 80 μ / (g (1 + √2)) = 1.69 kg)
    mu, F = 0.5, 20.0
    result = _resist(side_grasp, mass, mu)
    assert result.resisted
    assert np.linalg.norm(result.coefficients) == pytest.approx(mass * G / (2 * mu), rel=1e-6)
    assert result.quality == pytest.approx(2 * mu / (mass * G) - 1 / (2 * F), rel=1e-6)


def test_force_limit_binds_between_the_two_regimes(side_grasp):
    # above 1.69 kg the spread solution would exceed 20 N on a finger; it must concentrate
    result = _resist(side_grasp, 1.9)
    assert result.resisted
    per_finger = result.coefficients.reshape(2, -1).sum(axis=1)
    np.testing.assert_allclose(per_finger, 20.0, rtol=1e-6)
    assert np.linalg.norm(result.coefficients) > 1.9 * G / (2 * 0.5)


def test_torque_about_com_needs_more_force(side_grasp):
    box, _, c = side_grasp
    near = wrench_resistance(
        c.points, c.normals, box.center_of_mass, gravity_wrench(0.5), 0.5, c.directions
    )
    offset = wrench_resistance(
        c.points,
        c.normals,
        box.center_of_mass + [0, 0.02, 0],
        gravity_wrench(0.5),
        0.5,
        c.directions,
    )
    assert near.resisted and offset.quality < near.quality


def test_slipping_contact_resists_nothing(side_grasp):
    box, _, c = side_grasp
    tilted = np.array([[np.cos(0.6), np.sin(0.6), 0], [-np.cos(0.6), -np.sin(0.6), 0]])
    result = wrench_resistance(
        c.points, c.normals, box.center_of_mass, gravity_wrench(0.1), 0.5, tilted
    )
    assert not result.resisted and result.quality == 0

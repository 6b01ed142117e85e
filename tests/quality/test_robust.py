import numpy as np
import pytest
import trimesh

from dexnet.config import ObjectConfig, RobustQualityConfig
from dexnet.grasps import ParallelJawGrasp
from dexnet.grippers import ParallelJawGripper
from dexnet.objects import make_object
from dexnet.quality import evaluate, robust
from dexnet.quality.robust import perturbed_grasp_frames

ZERO_NOISE = RobustQualityConfig(
    num_samples=5,
    friction_sigma=0,
    grasp_sigma_translation=0,
    grasp_sigma_rotation=0,
    object_sigma_translation=0,
    object_sigma_rotation=0,
)


@pytest.fixture(scope="module")
def setup():
    box = make_object(trimesh.creation.box([0.03, 0.06, 0.1]), "box", ObjectConfig(frame="none"))
    grasps = [
        ParallelJawGrasp(center=[0, y, z], axis=[1, 0, 0], width=0.05)
        for y, z in ((0, 0), (0.01, 0.02), (0.025, -0.04))
    ]
    return box, grasps, ParallelJawGripper.yumi()


@pytest.mark.parametrize("metric", ["ferrari_canny", "force_closure", "wrench_resistance"])
def test_without_noise_robust_equals_nominal(setup, metric):
    box, grasps, gripper = setup
    result = robust(metric, box, grasps, gripper, ZERO_NOISE, np.random.default_rng(0))
    nominal = evaluate(metric, box, grasps, gripper)
    np.testing.assert_allclose(result.mean, nominal, rtol=1e-12)
    np.testing.assert_allclose(result.std_error, 0, atol=1e-15)


def test_seeded_and_reproducible(setup):
    box, grasps, gripper = setup
    a = robust(None, box, grasps, gripper, rng=np.random.default_rng(7))
    b = robust(None, box, grasps, gripper, rng=np.random.default_rng(7))
    c = robust(None, box, grasps, gripper, rng=np.random.default_rng(8))
    np.testing.assert_array_equal(a.samples, b.samples)
    assert not np.array_equal(a.samples, c.samples)


def test_standard_error_shrinks_as_one_over_sqrt_n(setup):
    box, grasps, gripper = setup
    grasp = grasps[1]
    errors = {}
    for n in (50, 800):
        config = RobustQualityConfig(num_samples=n, grasp_sigma_translation=0.004)
        errors[n] = robust(None, box, [grasp], gripper, config, np.random.default_rng(3)).std_error[
            0
        ]
    ratio = errors[50] / errors[800]
    assert ratio == pytest.approx(4.0, rel=0.25)  # √(800/50) = 4
    # and the estimates agree within their errors
    means = [
        robust(
            None,
            box,
            [grasp],
            gripper,
            RobustQualityConfig(num_samples=n),
            np.random.default_rng(n),
        ).mean[0]
        for n in (400, 800)
    ]
    assert abs(means[0] - means[1]) < 5 * errors[50]


def test_noise_lowers_quality_of_a_marginal_grasp(setup):
    box, _, gripper = setup
    edge = ParallelJawGrasp(center=[0, 0.028, 0], axis=[1, 0, 0], width=0.05)  # 2 mm from edge
    nominal = evaluate("force_closure", box, [edge], gripper)[0]
    noisy = robust(
        "force_closure",
        box,
        [edge],
        gripper,
        RobustQualityConfig(num_samples=200, grasp_sigma_translation=0.005),
        np.random.default_rng(0),
    ).mean[0]
    assert nominal == 1.0 and 0.2 < noisy < 0.95


def test_perturbation_statistics(rng):
    config = RobustQualityConfig(
        num_samples=4000,
        grasp_sigma_translation=0.004,
        object_sigma_translation=0.0,
        object_sigma_rotation=0.0,
    )
    frames = perturbed_grasp_frames(np.eye(4)[None], config, rng)[0]
    np.testing.assert_allclose(frames[:, :3, 3].std(axis=0), 0.004, rtol=0.05)
    config = RobustQualityConfig(
        num_samples=4000,
        grasp_sigma_translation=0.0,
        grasp_sigma_rotation=0.0,
        object_sigma_translation=0.003,
    )
    frames = perturbed_grasp_frames(np.eye(4)[None], config, rng)[0]
    np.testing.assert_allclose(frames[:, :3, 3].std(axis=0), 0.003, rtol=0.05)

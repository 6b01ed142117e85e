"""Force-closure arms and the similarity kernel."""

import numpy as np
import pytest
import trimesh

from dexnet.config import ObjectConfig
from dexnet.grasps import ParallelJawGrasp
from dexnet.grippers import ParallelJawGripper
from dexnet.mab import (
    ForceClosureArms,
    KernelBandwidths,
    grasp_features,
    grasp_kernel,
    uncertainty_config,
)
from dexnet.objects import make_object


@pytest.fixture(scope="module")
def box_grasps():
    box = make_object(trimesh.creation.box([0.03, 0.04, 0.07]), "box", ObjectConfig(frame="none"))
    gripper = ParallelJawGripper.yumi()
    grasps = [
        ParallelJawGrasp(center=[0, 0, 0], axis=[1, 0, 0], width=0.05),  # across the faces
        ParallelJawGrasp(center=[0, 0, 0.03], axis=[1, 0, 0], width=0.05),  # near an end
        ParallelJawGrasp(center=[0, 0, 0], axis=[1, 1.2, 0], width=0.05),  # outside the cone
    ]
    return box, grasps, gripper


def test_without_uncertainty_rewards_are_nominal_force_closure(box_grasps):
    box, grasps, gripper = box_grasps
    still = uncertainty_config(0.0, 0.0, 0.0)
    arms = ForceClosureArms(box, grasps, gripper, np.random.default_rng(0), still, block=4)
    assert [arms.pull(0) for _ in range(9)] == [1] * 9
    assert [arms.pull(2) for _ in range(5)] == [0] * 5
    assert arms.pulls.tolist() == [9, 0, 5]
    np.testing.assert_array_equal(arms.true_probability(10, np.random.default_rng(1)), [1, 1, 0])


def test_pulls_are_reproducible_and_uncertainty_lowers_p_f(box_grasps):
    box, grasps, gripper = box_grasps
    a = ForceClosureArms(box, grasps, gripper, np.random.default_rng(5))
    b = ForceClosureArms(box, grasps, gripper, np.random.default_rng(5))
    assert [a.pull(1) for _ in range(40)] == [b.pull(1) for _ in range(40)]
    p = a.true_probability(400, np.random.default_rng(2))
    assert 0.5 < p[0] < 1.0  # σ_r = 0.1 rad tips the axis out of the cone sometimes
    assert p[1] < p[0]  # nearer the end, translations slide a finger off


def test_kernel_is_one_on_itself_symmetric_and_shape_scales_it(box_grasps):
    box, grasps, gripper = box_grasps
    f = grasp_features(box, grasps, gripper)
    bw = KernelBandwidths(center=100.0, moment_arm=1e3, shape=2.0)
    k = grasp_kernel(f, f, bw)
    np.testing.assert_allclose(np.diag(k), 1.0)
    np.testing.assert_allclose(k, k.T)
    assert (k < 1).sum() == 6 and (k > 0).all()
    psi_a, psi_b = np.array([0.0, 1.0]), np.array([0.5, 0.0])
    shaped = grasp_kernel(f, f, bw, psi_a, psi_b)
    np.testing.assert_allclose(shaped, k * np.exp(-0.5 * 2.0 * 1.25))
    with pytest.raises(ValueError, match="both"):
        grasp_kernel(f, f, bw, psi_a)

"""The policies on a real dexnet.learn GQCNN (fresh, untrained weights): the contract holds.

Skipped when dexnet.learn (torch) is not importable. Scores are meaningless; the tests check
that thumbnails, pose inputs, the FC grid and the outputs fit together.
"""

from __future__ import annotations

import numpy as np
import pytest

import dexnet.policy as P

learn = pytest.importorskip("dexnet.learn")


def _model(name: str):
    arch = learn.get_architecture(name)
    k = len(arch.pose_inputs)
    norm = learn.Normalization(
        image_mean=0.7,
        image_std=0.03,
        pose_mean=[0.7] * k,
        pose_std=[0.03] * k,
        pose_inputs=arch.pose_inputs,
        num_rows=1,
    )
    return learn.GQCNN(learn.ModelConfig(architecture=arch, normalization=norm))


@pytest.mark.parametrize("architecture", ["gqcnn-4.0-pj-32", "gqcnn-4.0-suction-32"])
def test_ranking_and_cem_run_on_a_real_model(box_scene, architecture):
    model = _model(architecture)
    observation = box_scene.observation()
    small = {"num_grasps": 60}
    for policy in (
        P.load("ranking", model, sampler=small),
        P.load("cem", model, cem={"num_initial": 30, "num_resampled": 15}),
    ):
        action = policy.plan(observation)
        assert 0.0 <= action.q <= 1.0 and action.kind == model.config.gripper
        u, v = np.floor(action.center_px + 0.5).astype(int)
        assert box_scene.mask[v, u]


@pytest.mark.slow
def test_fully_convolutional_policy_uses_the_model_grid(box_scene):
    model = _model("fc-gqcnn-4.0-pj-32")
    action = P.load("fc", model, fc={"num_depth_bins": 3}).plan(box_scene.observation())
    u, v = np.floor(action.center_px + 0.5).astype(int)
    assert box_scene.mask[v, u] and 0.0 <= action.q <= 1.0


def test_dense_scores_on_the_mask_region_equal_the_network_on_full_image_thumbnails(box_scene):
    from dexnet.policy.fully_conv import GQCNNDenseQuality
    from dexnet.render.thumbnails import extract_thumbnails

    model = _model("fc-gqcnn-4.0-pj-32")
    observation = box_scene.observation()
    quality = GQCNNDenseQuality(model)
    (v0, v1), (u0, u1) = quality._region(observation)
    assert (v1 - v0) * (u1 - u0) < 0.5 * observation.depth.size  # the crop saves work
    depths = np.array([0.68], np.float32)
    dense = quality.score_map(observation, depths)
    centers = dense.centers.reshape(-1, 2)
    inside = np.flatnonzero(observation.in_mask(centers))
    assert len(inside) > 20
    rows, cols = dense.q.shape[2:]
    angle_index = inside // (rows * cols)
    thumbs = extract_thumbnails(
        observation.depth,
        centers[inside],
        dense.angles[angle_index],
        model.config.thumbnail_config(),
    )
    expected = model.predict(thumbs, np.full(len(inside), depths[0]))
    np.testing.assert_allclose(dense.q[:, 0].reshape(-1)[inside], expected, atol=1e-4)

"""Quality functions: the GQ-CNN wrapper (model contract) and the heuristics."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from dexnet.errors import ConfigError
from dexnet.policy import (
    AntipodalSamplerConfig,
    GQCNNQuality,
    IGQQuality,
    ImageForceClosureQuality,
    JawClearanceQuality,
    ModelContractError,
    PlanarityCentroidQuality,
    SuctionSamplerConfig,
)
from dexnet.policy.image_samplers import antipodal_candidates, suction_candidates


class RecordingModel:
    """TEST DOUBLE: records what predict receives, returns a fixed ramp."""

    def __init__(self, gripper="parallel_jaw", crop=96, size=32, output=None):
        self.config = SimpleNamespace(gripper=gripper, input_size=size, crop_size=crop)
        self.output = output
        self.seen = None

    def predict(self, images, depths, angles):
        self.seen = (images, depths, angles)
        if self.output is not None:
            return self.output
        return np.linspace(0, 1, len(images))


@pytest.fixture
def pj(box_scene):
    obs = box_scene.observation()
    return obs, antipodal_candidates(obs, 0.05, AntipodalSamplerConfig(), np.random.default_rng(0))


@pytest.fixture
def suction(box_scene):
    obs = box_scene.observation()
    return obs, suction_candidates(
        obs, SuctionSamplerConfig(num_grasps=100), np.random.default_rng(0)
    )


def test_gqcnn_quality_passes_thumbnails_depths_and_angles(pj, suction):
    obs, cands = pj
    model = RecordingModel(crop=48, size=16)
    q = GQCNNQuality(model).score(obs, cands)
    images, depths, angles = model.seen
    assert images.shape == (len(cands), 16, 16, 1) and images.dtype == np.float32
    assert depths.dtype == np.float32 and angles is None
    np.testing.assert_allclose(depths, cands.grasps.depths, rtol=1e-6)
    np.testing.assert_allclose(q, np.linspace(0, 1, len(cands)))
    obs, cands = suction
    model = RecordingModel("suction")
    GQCNNQuality(model).score(obs, cands)
    np.testing.assert_allclose(model.seen[2], cands.grasps.approach_angles, rtol=1e-6)


class PixelModel:
    """TEST DOUBLE: q = half the thumbnail's depth (m) at one off-center pixel (row, col)."""

    def __init__(self, gripper, pixel, symmetries=None, size=16):
        self.config = SimpleNamespace(gripper=gripper, input_size=size, crop_size=48)
        self.metadata = {"training": {"symmetries": symmetries}} if symmetries else {}
        self.pixel = pixel
        self.calls = 0

    def predict(self, images, depths, angles):
        self.calls += 1
        return 0.5 * images[:, self.pixel[0], self.pixel[1], 0]


def test_flip_average_is_the_mean_over_the_mirrored_pixels(pj, suction):
    obs, cands = pj
    m, d = 8, 3  # 16 px thumbnails: center pixel 8; the model reads 3 px right, 2 px down
    model = PixelModel("parallel_jaw", (m + 2, m + d))
    images = GQCNNQuality(model).thumbnails(obs, cands)[..., 0]
    q = GQCNNQuality(model, flip_average=True).score(obs, cands)
    assert model.calls == 4  # one pass per element of the jaws' set
    mirrored = [images[:, m + dv, m + du] for dv in (2, -2) for du in (d, -d)]
    expected = np.mean([0.5 * x for x in mirrored], axis=0)
    np.testing.assert_allclose(q, expected, atol=1e-12)
    assert np.ptp(expected) > 0.005  # the pixels differ between grasps (> 1 cm of depth)
    # the plain score reads one pixel only, and differs from the average somewhere
    plain = GQCNNQuality(model).score(obs, cands)
    assert np.abs(plain - q).max() > 0.005
    # the model's own training set wins over the gripper default: 'none' scores plainly
    model = PixelModel("parallel_jaw", (m + 2, m + d), symmetries="none")
    np.testing.assert_allclose(GQCNNQuality(model, flip_average=True).score(obs, cands), plain)
    # suction: the mirror only (an up-down flip would reverse the approach direction)
    obs, cands = suction
    model = PixelModel("suction", (m + 2, m + d))
    images = GQCNNQuality(model).thumbnails(obs, cands)[..., 0]
    q = GQCNNQuality(model, flip_average=True).score(obs, cands)
    assert model.calls == 2
    expected = np.mean([0.5 * images[:, m + 2, m + du] for du in (d, -d)], axis=0)
    np.testing.assert_allclose(q, expected, atol=1e-12)


def test_gqcnn_quality_rejects_bad_models_and_outputs(pj):
    obs, cands = pj
    with pytest.raises(ModelContractError, match="contract"):
        GQCNNQuality(object())
    with pytest.raises(ModelContractError, match="gripper"):
        GQCNNQuality(RecordingModel(gripper="hand"))
    with pytest.raises(ModelContractError, match="expected"):
        GQCNNQuality(RecordingModel(output=np.zeros(3))).score(obs, cands)
    with pytest.raises(ModelContractError, match="expected"):
        GQCNNQuality(RecordingModel(output=np.full(len(cands), np.nan))).score(obs, cands)
    with pytest.raises(ConfigError, match="scores suction"):
        GQCNNQuality(RecordingModel("suction")).score(obs, cands)


def test_igq_decays_with_distance_to_the_centroid(pj):
    obs, cands = pj
    q = IGQQuality().score(obs, cands)
    distance = np.linalg.norm(cands.grasps.centers - obs.mask_centroid, axis=1)
    assert np.all((q > 0) & (q <= 1))
    assert np.corrcoef(q, distance)[0, 1] < -0.9


def test_force_closure_is_binary_and_needs_contacts(pj):
    obs, cands = pj
    q = ImageForceClosureQuality().score(obs, cands)
    assert set(np.unique(q)) <= {0.0, 1.0} and q.mean() > 0.3
    bare = type(cands)(cands.grasps, cands.opening)
    with pytest.raises(ConfigError, match="contacts"):
        ImageForceClosureQuality().score(obs, bare)


def test_planarity_prefers_the_flat_top_over_the_edges(suction):
    obs, cands = suction
    q = PlanarityCentroidQuality().score(obs, cands)
    on_top = np.abs(cands.grasps.depths - 0.66) < 1e-6
    centers = cands.grasps.centers.astype(int)
    # near the rim the 1 cm sphere reaches over the edge: not planar
    rim = np.zeros(len(cands), bool)
    for i, (u, v) in enumerate(centers):
        patch = obs.depth[v - 6 : v + 7, u - 6 : u + 7]
        rim[i] = patch.max() > 0.69
    assert q[on_top & ~rim].mean() > 0.3
    assert np.all(q[rim & ~on_top] == 0) or q[rim].mean() < q[on_top & ~rim].mean()


def test_jaw_clearance_favours_grasps_that_fit(pj):
    obs, cands = pj
    q = JawClearanceQuality().score(obs, cands)
    assert q.shape == (len(cands),) and np.all((q >= 0) & (q <= 1)) and q.max() > 0.9

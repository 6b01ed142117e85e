"""The fully-convolutional policy on images where few cells put both jaws on measured depth.

Issue 23: on PhoXi clutter a third of the pixels are missing (shadows along object edges),
and the dense map's cells (every 12 px, 16 angles for the shipped model) rarely place both
jaw contacts on measured depth. The policy then samples around its best entries and scores
those grasps one at a time with the same network.
"""

from __future__ import annotations

import numpy as np
import pytest
from policy_helpers import GeometricTestModel

import dexnet.policy as P
from dexnet.geometry import CameraIntrinsics
from dexnet.policy.candidates import ParallelJawCandidates
from dexnet.policy.collisions import contacts_supported
from dexnet.policy.config import AntipodalSamplerConfig
from dexnet.policy.fully_conv import GQCNNDenseQuality, _cell_size
from dexnet.render.image_grasps import ImageGraspBatch

INTRINSICS = CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
TABLE, TOP = 0.70, 0.65  # m
ROWS, COLS = slice(220, 260), slice(308, 332)  # a 24 x 40 px box (3 cm across at 0.65 m)


def _observation(measured_row: int | None):
    """The box with its side edges unmeasured except rows ``measured_row - 1 .. + 1``."""
    depth = np.full((480, 640), TABLE, np.float32)
    depth[ROWS, COLS] = TOP
    mask = np.zeros(depth.shape, bool)
    mask[ROWS, COLS] = True
    raw = depth.copy()
    for edge in (slice(304, 311), slice(329, 336)):  # each side edge and the table beside it
        raw[214:266, edge] = 0.0
    raw[214:223, 304:336] = raw[257:266, 304:336] = 0.0  # the ends too: no grasp along
    if measured_row is not None:
        raw[measured_row - 2 : measured_row + 3, 300:340] = depth[
            measured_row - 2 : measured_row + 3, 300:340
        ]
    return P.Observation.create(raw, INTRINSICS, mask)


def _grid_rows(policy, observation) -> np.ndarray:
    dense = policy.quality.score_map(observation, policy.grasp_depths(observation))
    return np.unique(np.round(dense.centers[..., 1], 6))


def _policy(**fc):
    return P.load("fully-convolutional", GeometricTestModel(), fc=fc)


def test_a_grasp_between_the_grid_cells_is_found_by_refinement():
    policy = _policy()
    assert isinstance(policy.quality, GQCNNDenseQuality)
    probe = _grid_rows(policy, _observation(None))
    # a measured stretch whose middle row no cell center lies on (cells every 4 px here)
    row = int(next(r for r in probe if 224 <= r <= 250)) + 2
    observation = _observation(row)
    assert not np.any(np.abs(_grid_rows(policy, observation) - row) < 1.0)
    with pytest.raises(P.NoGraspFoundError):
        _policy(refine_seeds=0).plan(observation)
    rng = np.random.default_rng(0)
    action = policy.plan(observation, rng=rng)
    g = action.grasp_dict()
    grasp = ImageGraspBatch(
        np.array([g["center_px"]]), np.array([g["angle"]]), np.array([g["depth"]]),
        np.array([g["width"]]),
    )  # fmt: skip
    candidate = ParallelJawCandidates(grasp, 0.05)
    assert contacts_supported(observation, candidate, AntipodalSamplerConfig()).all()
    assert abs(g["center_px"][1] - row) <= 1.5  # the jaws close on the measured stretch
    # the refined q is the network's own value for that grasp
    assert action.q == pytest.approx(float(policy.quality.score(observation, candidate)[0]))


def test_refinement_is_seeded_and_leaves_plenty_alone():
    policy = _policy()
    probe = _grid_rows(policy, _observation(None))
    observation = _observation(int(next(r for r in probe if 224 <= r <= 250)) + 2)
    first = policy.plan(observation, rng=np.random.default_rng(5)).grasp_dict()
    again = policy.plan(observation, rng=np.random.default_rng(5)).grasp_dict()
    assert first == again
    # a fully measured image: the grid has enough entries and no refinement runs
    depth = np.full((480, 640), TABLE, np.float32)
    depth[ROWS, COLS] = TOP
    mask = np.zeros(depth.shape, bool)
    mask[ROWS, COLS] = True
    timing = {}
    policy.evaluate(P.Observation.create(depth, INTRINSICS, mask), np.random.default_rng(0), timing)
    assert "refine" not in timing


def test_cell_size_of_the_shipped_models_grid():
    learn = pytest.importorskip("dexnet.learn")
    from dexnet.shipped_models import default_model_path

    model = learn.load_model(default_model_path("dense"))
    grid = model.image_grid((200, 200), 16)
    arch = model.config.architecture
    dense = P.DenseScores(np.zeros((16, 1, *grid.centers.shape[1:3])), grid.angles, grid.centers)
    assert _cell_size(dense) == pytest.approx(arch.stride * arch.crop_size / arch.input_size)

"""Candidates on measured object surface only (issue 23): cup footprints and jaw contacts."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

import dexnet.policy as P
from dexnet.geometry import CameraIntrinsics
from dexnet.policy.candidates import ParallelJawCandidates
from dexnet.policy.collisions import contacts_supported
from dexnet.policy.config import AntipodalSamplerConfig, SuctionSamplerConfig
from dexnet.policy.image_samplers import antipodal_candidates, suction_candidates
from dexnet.render.image_grasps import ImageGraspBatch

INTRINSICS = CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
TABLE, TOP = 0.70, 0.65  # m: a fronto-parallel table and the top of a 60 x 40 px box
BOX = (slice(200, 240), slice(290, 350))  # rows, columns


def _scene(hole: bool = False, ridge: bool = False, edge_missing: bool = False):
    depth = np.full((480, 640), TABLE, np.float32)
    depth[BOX] = TOP
    truth = np.zeros(depth.shape, bool)
    truth[BOX] = True
    if ridge:  # two parts meeting: the right half of the top 20 mm higher
        depth[200:240, 320:350] = TOP - 0.020
    raw = depth.copy()
    if hole:
        raw[215:225, 300:310] = 0.0  # unmeasured pixels on the top face
    if edge_missing:
        raw[200:240, 346:354] = 0.0  # the box's right edge and the table beside it
    mask = cv2.dilate(truth.astype(np.uint8), np.ones((11, 11), np.uint8)) > 0  # 5 px too big
    return P.Observation.create(raw, INTRINSICS, mask), truth


def _footprints(observation, candidates, radius=0.0075):
    """Boolean (N, H, W) footprint discs of suction candidates."""
    centers = candidates.grasps.centers
    depths = candidates.grasps.depths
    rows, cols = np.mgrid[0:480, 0:640]
    r = INTRINSICS.fx * radius / depths
    return [
        (cols - u) ** 2 + (rows - v) ** 2 <= rr**2 for (u, v), rr in zip(centers, r, strict=True)
    ]


def test_cup_footprints_stay_on_the_true_top_and_off_missing_pixels():
    observation, truth = _scene(hole=True)
    found = suction_candidates(
        observation, SuctionSamplerConfig(num_grasps=400), np.random.default_rng(0)
    )
    assert len(found) > 20
    for disc in _footprints(observation, found):
        assert truth[disc].all()  # never on the mask's 5 px of table
        assert not observation.missing[disc].any()
    loose = SuctionSamplerConfig(
        num_grasps=400, footprint_radius=None, mask_erosion_px=0, min_height=0
    )
    old = suction_candidates(observation, loose, np.random.default_rng(0))
    assert any(not truth[d].all() for d in _footprints(observation, old))  # the test can fail


def test_cups_on_the_table_are_rejected_by_height():
    observation, _ = _scene()
    config = SuctionSamplerConfig(num_grasps=400, footprint_radius=None, mask_erosion_px=0)
    found = suction_candidates(observation, config, np.random.default_rng(1))
    heights = TABLE - found.grasps.depths
    assert (heights >= 0.003 - 1e-6).all()


def test_cups_across_a_step_fit_no_plane():
    """Where two parts meet (a 20 mm step), a cup straddling the step fits no plane."""
    observation, _ = _scene(ridge=True)
    config = SuctionSamplerConfig(num_grasps=600, footprint_radius=None, mask_erosion_px=0)
    found = suction_candidates(observation, config, np.random.default_rng(2))
    near_step = np.abs(found.grasps.centers[:, 0] - 319.5) < 2.5
    assert len(found) > 10 and not near_step.any()
    lenient = config.model_copy(update={"max_plane_residual": None})
    loose = suction_candidates(observation, lenient, np.random.default_rng(2))
    assert (np.abs(loose.grasps.centers[:, 0] - 319.5) < 2.5).any()


@pytest.mark.parametrize("check", [1, None])
def test_jaw_contacts_on_unmeasured_depth_are_not_used(check):
    observation, _ = _scene(edge_missing=True)
    config = AntipodalSamplerConfig(
        num_grasps=300, measured_contact_px=check, collision_clearance=None
    )
    found = antipodal_candidates(observation, 0.05, config, np.random.default_rng(3))
    assert len(found) > 10
    only_measured = AntipodalSamplerConfig(contact_mask_px=None)
    measured = contacts_supported(observation, found, only_measured)
    if check is None:
        assert not measured.all()  # the original sampler uses the invented edge
    else:
        assert measured.all()


def test_a_jaw_pinching_a_plate_lip_against_the_bin_wall_is_rejected():
    """Issue 23's plate: one jaw on a 7 mm lip, the other meets the bin wall first."""
    depth = np.full((480, 640), TABLE, np.float32)
    depth[200:280, 200:400] = 0.69  # the plate, 1 cm high
    depth[200:280, 390:400] = 0.683  # its lip
    depth[150:330, 420:440] = 0.60  # a bin wall, not in the mask
    mask = np.zeros(depth.shape, bool)
    mask[200:280, 200:400] = True
    observation = P.Observation.create(depth, INTRINSICS, mask)
    grasps = ImageGraspBatch(
        np.array([[415.0, 240.0], [395.0, 240.0]]),  # lip + wall; the lip alone
        np.zeros(2),
        np.full(2, 0.686),  # fingertips between the lip's top and the plate
        np.array([60.0, 20.0]),
    )
    ok = contacts_supported(
        observation, ParallelJawCandidates(grasps, 0.05), AntipodalSamplerConfig()
    )
    assert ok.tolist() == [False, True]
    candidates = ParallelJawCandidates(grasps, 0.05)
    gap_only = AntipodalSamplerConfig(contact_mask_px=None)  # the hollow between lip and wall
    assert contacts_supported(observation, candidates, gap_only).tolist() == [False, True]
    off = AntipodalSamplerConfig(contact_mask_px=None, jaw_gap=None)
    assert contacts_supported(observation, candidates, off).all()


@pytest.mark.parametrize(
    ("gap_px", "gap_depth", "expected"),
    [(0, 0.0, True), (6, 0.02, False), (2, 0.02, False), (6, 0.003, True), (1, 0.02, True)],
)
def test_jaws_closing_over_a_hollow_between_two_objects_are_rejected(gap_px, gap_depth, expected):
    """Two boxes in one mask component: a gap of ``gap_px`` px, ``gap_depth`` below their top.

    Gaps deeper than jaw_gap (5 mm) and at least jaw_gap_px (2 px) wide are two objects; a
    shallow crease or a one-pixel seam is one surface.
    """
    depth = np.full((480, 640), TABLE, np.float32)
    depth[220:260, 300:340] = 0.69
    mask = np.zeros(depth.shape, bool)
    mask[220:260, 300:340] = True
    depth[220:260, 320 : 320 + gap_px] = 0.69 + gap_depth
    observation = P.Observation.create(depth, INTRINSICS, mask)
    config = AntipodalSamplerConfig(measured_contact_px=None, contact_mask_px=None)
    for width in (60.0, 47.3, 52.9):  # sample spacing 0.5 px and below
        grasps = ImageGraspBatch(np.array([[320.0, 240.0]]), np.zeros(1), [0.695], [width])
        ok = contacts_supported(observation, ParallelJawCandidates(grasps, 0.05), config)
        assert ok.tolist() == [expected], width


@pytest.mark.parametrize("kind", ["parallel_jaw", "suction"])
def test_the_plan_json_states_its_support(kind):
    observation, _ = _scene(hole=True, edge_missing=True)
    action = P.load(
        "ranking",
        quality="jaw-clearance" if kind == "parallel_jaw" else "planarity-centroid",
        kind=kind,
    ).plan(observation)
    support = action.to_dict()["support"]
    assert support["measured"] is True
    assert support["image_missing"] == pytest.approx(float(observation.missing.mean()))
    if kind == "suction":
        assert support["footprint_missing"] == 0.0


def test_no_pixels_give_no_suction_candidates():
    """CEM refits may leave no pixel: an empty batch, not an error."""
    from dexnet.policy.image_samplers import suction_at

    observation, _ = _scene()
    found = suction_at(observation, SuctionSamplerConfig(), np.zeros((0, 2), int))
    assert len(found) == 0

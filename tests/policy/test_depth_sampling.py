"""Antipodal and suction candidates on depth images [Alg. 1]."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dexnet.policy import AntipodalSamplerConfig, SuctionSamplerConfig
from dexnet.policy.image_samplers import antipodal_candidates, depth_edges, suction_candidates


def test_edges_lie_on_the_object_boundary_with_outward_normals(box_scene):
    obs = box_scene.observation(masked=False)
    pixels, normals = depth_edges(obs, AntipodalSamplerConfig())
    assert len(pixels) > 50
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
    # the normal points towards larger depth: one step along it leaves the object
    step = np.rint(pixels + 3 * normals).astype(int)
    back = np.rint(pixels - 3 * normals).astype(int)
    outside = box_scene.depth[step[:, 1], step[:, 0]]
    inside = box_scene.depth[back[:, 1], back[:, 0]]
    assert np.all(outside >= inside) and np.mean(outside > inside) > 0.75


def test_candidates_are_antipodal_within_reach_and_on_the_mask(box_scene):
    obs = box_scene.observation()
    config = AntipodalSamplerConfig()
    c = antipodal_candidates(obs, 0.05, config, np.random.default_rng(0))
    assert 100 < len(c) <= config.num_grasps
    assert np.all(c.contact_widths(obs.intrinsics) <= 0.05 + 1e-9)
    assert np.all(obs.in_mask(c.grasps.centers))
    line = c.contacts[:, 0] - c.contacts[:, 1]
    line /= np.linalg.norm(line, axis=1, keepdims=True)
    cos_beta = np.minimum(np.sum(c.normals[:, 0] * line, 1), np.sum(c.normals[:, 1] * -line, 1))
    assert np.all(cos_beta > math.cos(math.atan(config.max_friction_coef)))
    top = box_scene.depth[box_scene.mask].min()
    assert np.all(c.grasps.depths >= top + config.min_depth_offset - 1e-6)
    assert np.all(c.grasps.depths < 0.7)
    assert np.all(np.abs(c.grasps.angles) <= np.pi / 2)


def test_depths_follow_the_offset_ladder(box_scene):
    obs = box_scene.observation()
    config = AntipodalSamplerConfig()
    assert config.depth_offsets == pytest.approx([0.005, 0.015, 0.025, 0.035, 0.045])
    c = antipodal_candidates(obs, 0.05, config, np.random.default_rng(1))
    top = float(box_scene.depth[box_scene.mask].min())  # flat top: z0 = top everywhere inside
    offsets = np.round((c.grasps.depths - top - 0.005) / 0.01, 6)
    assert np.all(np.abs(offsets - np.round(offsets)) < 1e-3)
    # the 4 cm box: the pads (1 cm past the closing line) stay above the table at 0.7 m
    assert c.grasps.depths.max() <= 0.7 - config.tip_extension + 1e-9
    assert c.grasps.depths.max() == pytest.approx(top + 0.025, abs=1e-6)


def test_an_object_barely_taller_than_the_pads_gets_grasps_at_the_deepest_safe_depth():
    from policy_helpers import render_scene

    scene = render_scene("flat-box")
    obs = scene.observation()
    config = AntipodalSamplerConfig()
    c = antipodal_candidates(obs, 0.05, config, np.random.default_rng(0))
    top = float(scene.depth[scene.mask].min())
    assert len(c) > 20 and top + config.min_depth_offset > 0.7 - config.tip_extension
    # no rung fits (top + 5 mm is below table - 1 cm): one grasp per pair at the limit
    np.testing.assert_allclose(c.grasps.depths, 0.7 - config.tip_extension, atol=1e-6)
    assert np.all(c.grasps.depths > top)


def test_friction_ramp_widens_only_when_needed(box_scene):
    obs = box_scene.observation()
    strict = antipodal_candidates(
        obs, 0.05, AntipodalSamplerConfig(), np.random.default_rng(0), friction_coef=0.05
    )
    loose = antipodal_candidates(obs, 0.05, AntipodalSamplerConfig(), np.random.default_rng(0))
    assert len(strict) < len(loose)


def test_sampling_is_seeded(box_scene):
    obs = box_scene.observation()
    config = AntipodalSamplerConfig()
    a = antipodal_candidates(obs, 0.05, config, np.random.default_rng(5))
    b = antipodal_candidates(obs, 0.05, config, np.random.default_rng(5))
    np.testing.assert_array_equal(a.grasps.centers, b.grasps.centers)


def test_a_narrow_gripper_finds_nothing_on_a_wide_object(box_scene):
    c = antipodal_candidates(
        box_scene.observation(), 0.01, AntipodalSamplerConfig(), np.random.default_rng(0)
    )
    assert len(c) == 0


def test_suction_points_on_the_top_face_approach_along_the_optical_axis(box_scene):
    obs = box_scene.observation()
    s = suction_candidates(obs, SuctionSamplerConfig(num_grasps=200), np.random.default_rng(0))
    assert len(s) == 200 and np.all(obs.in_mask(s.grasps.centers))
    interior = np.abs(s.grasps.depths - 0.66) < 1e-6
    assert interior.mean() > 0.5
    assert np.median(s.grasps.approach_angles[interior]) < 0.05
    assert np.all(s.grasps.approach_angles <= SuctionSamplerConfig().max_approach_angle)


def test_suction_normals_on_a_cylinder_tilt_with_the_surface(cylinder_scene):
    obs = cylinder_scene.observation()
    s = suction_candidates(obs, SuctionSamplerConfig(), np.random.default_rng(0))
    # the can lies along world y = image u: the approach leans across it (along v)
    leaning = s.grasps.approach_angles > 0.2
    assert leaning.any()
    direction = np.abs(np.sin(s.grasps.angles[leaning]))
    assert np.median(direction) > 0.9


def _plane_scene(tilt_deg: float, noise_sigma: float, seed: int = 0):
    """Depth of a plane through (0, 0, 0.65 m) tilted about the camera x axis, bench noise."""
    from dexnet.bench.settings import bench_noise
    from dexnet.geometry import CameraIntrinsics
    from dexnet.policy import Observation
    from dexnet.render.noise import add_noise

    intr = CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
    t = math.radians(tilt_deg)
    normal = np.array([0.0, math.sin(t), -math.cos(t)])  # outward, towards the camera
    u, v = np.meshgrid(np.arange(640.0), np.arange(480.0))
    rays = np.stack([(u - 319.5) / 525.0, (v - 239.5) / 525.0, np.ones_like(u)], -1)
    depth = (normal @ [0.0, 0.0, 0.65]) / (rays @ normal)
    if noise_sigma > 0:
        depth = add_noise(depth, np.random.default_rng(seed), bench_noise(noise_sigma))
    mask = np.zeros((480, 640), bool)
    mask[140:340, 220:420] = True
    return Observation.create(depth.astype(np.float32), intr, mask), normal


def _angle_errors(normals, truth):
    return np.degrees(np.arccos(np.clip(normals @ truth, -1.0, 1.0)))


@pytest.mark.parametrize("tilt", [0.0, 20.0, 40.0])
def test_plane_fit_normals_are_exact_on_a_noise_free_plane(tilt):
    from dexnet.policy.image_samplers import plane_fit_normals

    obs, truth = _plane_scene(tilt, 0.0)
    pixels = np.array([[320, 240], [250, 160], [400, 330]])
    normals = plane_fit_normals(obs, pixels, 0.0075, obs.object_mask)
    assert np.all(_angle_errors(normals, truth) < 0.05)


def test_plane_fit_beats_the_cross_product_under_bench_noise():
    """1 mm correlated noise (the benchmark sensor) tilts 4-pixel differences by ~12°."""
    from dexnet.policy.image_samplers import _smooth, plane_fit_normals, surface_normals

    errors = {"plane": [], "cross": []}
    rng = np.random.default_rng(0)
    for seed in range(3):
        obs, truth = _plane_scene(20.0, 0.001, seed)
        pixels = np.stack([rng.integers(240, 400, 200), rng.integers(160, 320, 200)], -1)
        plane = plane_fit_normals(obs, pixels, 0.0075, obs.object_mask)
        cross = surface_normals(obs, pixels, _smooth(obs.depth, 1.0), 2)
        errors["plane"] += list(_angle_errors(plane, truth))
        errors["cross"] += list(_angle_errors(cross, truth))
    plane, cross = np.median(errors["plane"]), np.median(errors["cross"])
    assert plane < 6.5 and cross > 2 * plane  # measured: 4.9° and 12.6°


def test_plane_fit_ignores_a_neighbour_across_a_depth_step():
    """A box top 5 cm above the table: normals at its edge stay vertical even when the mask
    (as in a heap) also covers the table beside it."""
    from dexnet.geometry import CameraIntrinsics
    from dexnet.policy import Observation
    from dexnet.policy.image_samplers import plane_fit_normals

    intr = CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
    depth = np.full((480, 640), 0.65, np.float32)
    depth[:, :320] = 0.60
    obs = Observation.create(depth, intr, np.ones((480, 640), bool))
    pixels = np.array([[318, 240], [316, 100], [321, 240]])  # both sides of the step
    normals = plane_fit_normals(obs, pixels, 0.0075, obs.object_mask)
    # the fronto-parallel planes z = const have normal -z in camera coordinates
    assert np.all(_angle_errors(normals, np.array([0.0, 0.0, -1.0])) < 0.5)


def test_suction_candidates_without_enough_neighbours_are_dropped():
    from dexnet.geometry import CameraIntrinsics
    from dexnet.policy import Observation
    from dexnet.policy.image_samplers import suction_at

    intr = CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
    depth = np.full((480, 640), 0.65, np.float32)
    mask = np.zeros((480, 640), bool)
    mask[240, 320] = True  # a one-pixel object: no plane to fit
    mask[100:140, 100:140] = True
    obs = Observation.create(depth, intr, mask)
    kept = suction_at(obs, SuctionSamplerConfig(), np.array([[320, 240], [120, 120]]))
    assert len(kept) == 1 and np.allclose(kept.grasps.centers, [[120, 120]])
    assert np.isclose(kept.grasps.approach_angles[0], 0.0, atol=1e-6)


def _kd_tree_pairs(points, radius):
    from scipy.spatial import cKDTree

    pairs = cKDTree(points).query_pairs(radius, output_type="ndarray").reshape(-1, 2)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


@pytest.mark.parametrize("seed", range(6))
def test_pairs_within_equals_the_kd_tree_pairs(seed):
    from dexnet.policy.image_samplers import pairs_within

    rng = np.random.default_rng(seed)
    for trial in range(40):
        n = int(rng.integers(0, 700))
        points = rng.uniform(-50, rng.uniform(5, 640), (n, 2))
        if trial % 2:  # pixel centers of a downsampled grid, as the sampler's edges are
            points = np.floor(points / 2) * 2 + 0.5
        if trial % 5 == 0 and n > 3:  # repeated points are pairs at distance 0
            points[: n // 3] = points[n // 3 : 2 * (n // 3)]
        radius = float(rng.uniform(0.5, 90))
        got = pairs_within(points, radius)
        assert got.dtype == np.intp and got.shape[1] == 2
        np.testing.assert_array_equal(got, _kd_tree_pairs(points, radius) if n else got[:0])


def test_pairs_within_on_depth_edges(box_scene):
    from dexnet.policy.image_samplers import pairs_within

    observation = box_scene.observation()
    pixels, _ = depth_edges(observation, AntipodalSamplerConfig())
    for radius in (3.0, 39.0, 120.0):
        np.testing.assert_array_equal(pairs_within(pixels, radius), _kd_tree_pairs(pixels, radius))
    assert pairs_within(pixels[:1], 10.0).shape == (0, 2)


def test_median_is_numpys_median():
    from dexnet.policy.image_samplers import _median

    rng = np.random.default_rng(0)
    for n in [*range(1, 40), 999, 1000]:
        values = np.round(rng.uniform(0.3, 1.2, n), 3 if n % 2 else 6)
        assert _median(values) == float(np.median(values))
    assert math.isnan(_median(np.array([0.5, np.nan, 0.7])))

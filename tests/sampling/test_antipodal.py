"""Antipodal grasp sampling on meshes: geometry of every grasp, coverage, seeding, bounds."""

from __future__ import annotations

import logging
import time

import numpy as np
import pytest
import trimesh
from pydantic import ValidationError

import dexnet.quality
from dexnet.config import ObjectConfig
from dexnet.errors import ConfigError
from dexnet.grippers import ParallelJawGripper
from dexnet.grippers.collision import GripperCollisionChecker
from dexnet.objects import make_object
from dexnet.sampling import (
    AntipodalSamplerConfig,
    antipodal_candidates,
    antipodal_grasps,
    grasp_distances,
    sample_friction_cone,
)

MU = 0.5


def as_object(mesh: trimesh.Trimesh, key: str):
    return make_object(mesh, key, ObjectConfig(frame="none"))


@pytest.fixture
def gripper() -> ParallelJawGripper:
    return ParallelJawGripper.yumi()  # 5 cm opening


@pytest.fixture(scope="module")
def box():
    return as_object(trimesh.creation.box((0.03, 0.04, 0.10)), "box")  # z too long to grasp


def arrays(grasps):
    return np.array([g.center for g in grasps]), np.array([g.axis for g in grasps])


def test_friction_cone_samples(rng):
    normals = rng.normal(size=(20_000, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    v = sample_friction_cone(normals, MU, rng)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0)
    cos = np.einsum("ij,ij->i", v, normals)
    assert cos.min() >= 1 / np.sqrt(1 + MU**2) - 1e-12
    # uniform over the disc of radius μ at unit depth: P(r < μ/2) = 1/4
    r = np.sqrt(1 - cos**2) / cos
    assert abs(np.mean(r < MU / 2) - 0.25) < 0.015


def test_box_grasps_contact_opposite_faces_within_the_cone(box, gripper, rng):
    grasps = antipodal_grasps(box, gripper, 60, rng=rng)
    assert len(grasps) == 60
    half = 0.5 * np.array([0.03, 0.04, 0.10])
    cos_cone = 1 / np.sqrt(1 + MU**2)
    for g in grasps:
        assert g.width == gripper.max_width and g.approach_angle == 0.0
        c = gripper.contacts(box, g)
        assert c is not None and c.width <= gripper.max_width
        # each contact on a face: one coordinate at ± the half extent
        on_face = np.isclose(np.abs(c.points), half, atol=1e-9)  # (2, 3)
        assert on_face.any(axis=1).all()
        k = int(np.argmax(np.abs(c.normals[0])))
        assert k in (0, 1)  # the 10 cm direction is wider than the gripper
        np.testing.assert_allclose(c.normals[1], -c.normals[0], atol=1e-12)
        assert np.sign(c.points[0, k]) == -np.sign(c.points[1, k])
        # the axis within atan(μ) of both inward normals (jaw 1 pushes +axis, jaw 2 -axis)
        assert g.axis @ -c.normals[0] >= cos_cone - 1e-12
        assert -g.axis @ -c.normals[1] >= cos_cone - 1e-12
        np.testing.assert_allclose(g.center, c.points.mean(axis=0), atol=1e-12)


def test_candidates_agree_with_the_gripper(box, gripper, rng):
    cands = antipodal_candidates(box, gripper, 500, rng)
    assert 0.2 < len(cands.centers) / 500 < 1.0
    from dexnet.grasps import ParallelJawGrasp

    for i in range(0, len(cands.centers), 7):
        c = gripper.contacts(box, ParallelJawGrasp(cands.centers[i], cands.axes[i], 0.05))
        np.testing.assert_allclose(c.points, cands.contacts[i], atol=1e-12)
        np.testing.assert_allclose(c.normals, cands.normals[i], atol=1e-12)


@pytest.mark.parametrize("mu", [0.1, MU])
def test_sphere_axes_pass_near_the_center(gripper, rng, mu):
    radius = 0.02
    sphere = as_object(trimesh.creation.icosphere(subdivisions=4, radius=radius), "sphere")
    grasps = antipodal_grasps(sphere, gripper, 50, rng=rng, friction_coef=mu)
    assert len(grasps) == 50
    centers, axes = arrays(grasps)
    # distance from the sphere center to each grasp line: r sin(angle to the normal) ≤ r μ/√(1+μ²)
    offset = np.linalg.norm(np.cross(-centers, axes), axis=1)
    facet_slack = radius * 0.04  # face normals deviate from radial by < 0.04 rad (4 subdivisions)
    assert offset.max() <= radius * mu / np.sqrt(1 + mu**2) + facet_slack


def test_random_order_selection_is_not_pulled_to_the_cone_edge(gripper):
    # chord midpoints lie |offset| from a sphere's center; farthest-point selection prefers
    # the largest offsets (least antipodal), the original's random-order pruning does not
    radius = 0.02
    sphere = as_object(trimesh.creation.icosphere(subdivisions=4, radius=radius), "sphere")
    bound = radius * MU / np.sqrt(1 + MU**2)

    def median_offset(selection):
        config = AntipodalSamplerConfig(selection=selection)
        centers, axes = arrays(antipodal_grasps(sphere, gripper, 50, rng=np.random.default_rng(0),
                                                config=config))  # fmt: skip
        return np.median(np.linalg.norm(np.cross(-centers, axes), axis=1))

    # uniform over the cone's disc: median radius μ/√2 of the cone, so offset ≈ 0.71 bound
    assert median_offset("random_order") < 0.8 * bound
    assert median_offset("farthest_point") > 0.85 * bound


def test_object_wider_than_the_gripper_yields_nothing_promptly(gripper, rng, caplog):
    cube = as_object(trimesh.creation.box((0.08, 0.08, 0.08)), "big-cube")
    start = time.perf_counter()
    with caplog.at_level(logging.WARNING, logger="dexnet.sampling.antipodal"):
        grasps = antipodal_grasps(cube, gripper, 100, rng=rng)
    assert grasps == []
    assert time.perf_counter() - start < 5.0  # bounded rounds (measured: ~0.03 s)
    assert any("found 0 of 100" in r.getMessage() for r in caplog.records)


def test_same_seed_same_grasps_other_seed_different(box, gripper):
    def run(seed):
        return arrays(antipodal_grasps(box, gripper, 30, rng=np.random.default_rng(seed)))

    a, b, c = run(7), run(7), run(8)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert not np.allclose(a[0], c[0])


@pytest.mark.parametrize("threshold", [0.0025, 0.01])
def test_no_two_grasps_closer_than_the_threshold(box, gripper, rng, threshold):
    config = AntipodalSamplerConfig(dedupe_distance=threshold)
    grasps = antipodal_grasps(box, gripper, 100, rng=rng, config=config)
    centers, axes = arrays(grasps)
    d = np.stack([grasp_distances(centers, axes, c, a, config.axis_weight)
                  for c, a in zip(centers, axes, strict=True)])  # fmt: skip
    assert d[~np.eye(len(grasps), dtype=bool)].min() >= threshold


def test_grasps_cover_a_long_bar(gripper, rng):
    length = 0.2
    bar = as_object(trimesh.creation.box((length, 0.03, 0.03)), "bar")
    centers, _ = arrays(antipodal_grasps(bar, gripper, 40, rng=rng))
    assert np.ptp(centers[:, 0]) > 0.9 * length
    counts, _ = np.histogram(centers[:, 0], bins=8, range=(-length / 2, length / 2))
    assert (counts > 0).all()


def test_fewer_than_n_on_a_small_object_with_a_warning(gripper, rng, caplog):
    # a 1 cm cube cannot hold 100 grasps 1 cm apart
    tiny = as_object(trimesh.creation.box((0.01, 0.01, 0.01)), "tiny")
    config = AntipodalSamplerConfig(dedupe_distance=0.01, max_rounds=2)
    with caplog.at_level(logging.WARNING, logger="dexnet.sampling.antipodal"):
        grasps = antipodal_grasps(tiny, gripper, 100, rng=rng, config=config)
    assert 0 < len(grasps) < 100
    assert any("tiny: found" in r.getMessage() for r in caplog.records)


def test_box_grasps_are_in_force_closure(box, gripper, rng):
    grasps = antipodal_grasps(box, gripper, 40, rng=rng)
    closure = dexnet.quality.evaluate("force_closure", box, grasps, gripper)
    # the metric's 8-facet cone is inscribed in the sampler's circular cone (radius
    # cos(π/8) μ at its narrowest), so axes near the cone's edge may fail; ~10% of the disc
    assert closure.mean() >= 0.75
    robust = dexnet.quality.robust(None, box, grasps, gripper, rng=rng)
    assert robust.mean.shape == (40,) and np.isfinite(robust.mean).all()
    assert np.mean(robust.mean > 0) >= 0.8


def test_approach_angles_are_collision_free(box, gripper, rng):
    config = AntipodalSamplerConfig(num_approach_angles=8)
    T_table_obj = np.eye(4)
    T_table_obj[2, 3] = 0.05  # resting on its 3 x 4 cm end
    grasps = antipodal_grasps(box, gripper, 30, rng=rng, config=config, T_table_obj=T_table_obj)
    centers, _ = arrays(grasps)
    assert len({tuple(c) for c in centers}) == 30 and len(grasps) >= 30
    allowed = 2 * np.pi * np.arange(8) / 8
    assert all(np.isclose(allowed, g.approach_angle).any() for g in grasps)
    checker = GripperCollisionChecker(gripper, box.mesh)
    T = np.stack([g.T_obj_grasp for g in grasps])
    assert not checker.collides(T).any()
    assert not checker.table_collides(T, T_table_obj).any()
    # the unchecked sampler at angle 0 would collide for some of the same kind of grasps
    plain = antipodal_grasps(box, gripper, 30, rng=np.random.default_rng(0))
    assert checker.collides(np.stack([g.T_obj_grasp for g in plain])).any()


def test_errors(box, gripper, rng):
    with pytest.raises(ConfigError, match="n=-1"):
        antipodal_grasps(box, gripper, -1, rng=rng)
    with pytest.raises(ConfigError, match="num_approach_angles"):
        antipodal_grasps(box, gripper, 5, rng=rng, T_table_obj=np.eye(4))
    with pytest.raises(ValidationError):
        AntipodalSamplerConfig(friction_coefficient=0.5)
    with pytest.raises(ValidationError):
        antipodal_grasps(box, gripper, 5, rng=rng, friction_coef=-0.1)
    with pytest.raises(ConfigError, match="contact_margin"):
        antipodal_grasps(
            box, gripper, 5, rng=rng, config=AntipodalSamplerConfig(contact_margin=0.05)
        )
    assert antipodal_grasps(box, gripper, 0, rng=rng) == []

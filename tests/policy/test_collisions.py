"""Point-cloud collision pruning of parallel-jaw grasps (dexnet.policy.collisions).

The scene is the 3 x 8 x 4 cm box of ``box_scene`` (rotated 0.3 rad about z, on the table
z = 0), rendered noise-free from 0.7 m straight above. Its top face is at 4 cm and its side
faces are not seen from above, so the observed cloud holds all there is to hit from above.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from policy_helpers import RenderedScene, make_camera, render_scene

from dexnet.grippers import ParallelJawGripper
from dexnet.grippers.collision import GripperCollisionChecker
from dexnet.policy import AntipodalSamplerConfig, Observation
from dexnet.policy.collisions import collision_free, gripper_collisions
from dexnet.policy.image_samplers import antipodal_candidates
from dexnet.render import render

GRIPPER = ParallelJawGripper.yumi()
BOX_ANGLE = 0.3  # rad, the box's x axis in the table plane
BOX_TOP = 0.04  # m


def _world_grasp(x: float, y: float, height: float, angle: float) -> np.ndarray:
    """Grasp frame in the world: jaw center at (x, y, height), axis at ``angle``, approach -z."""
    axis = np.array([np.cos(angle), np.sin(angle), 0.0])
    approach = np.array([0.0, 0.0, -1.0])
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = axis, np.cross(approach, axis), approach
    T[:3, 3] = (x, y, height)
    return T


def _camera_grasps(scene, world_grasps) -> np.ndarray:
    T_camera_world = np.linalg.inv(scene.camera.T_world_camera)
    return np.einsum("ij,njk->nik", T_camera_world, np.asarray(world_grasps))


def _hits(scene, world_grasps, clearance=0.0, with_pose=True, stride=1):
    obs = scene.observation(with_pose=with_pose, masked=False)
    return gripper_collisions(
        obs, _camera_grasps(scene, world_grasps), GRIPPER, clearance, 0.005, stride
    )


@pytest.mark.parametrize(
    ("height", "clearance", "expected"),
    [
        (0.025, 0.002, False),  # palm 5 mm above the top
        (0.023, 0.002, False),  # 3 mm: more than the clearance
        (0.0215, 0.002, True),  # 1.5 mm: within the clearance
        (0.0205, 0.0, False),  # 0.5 mm above, no clearance asked
        (0.0195, 0.0, True),  # the palm 0.5 mm into the box
    ],
)
def test_palm_over_the_top_face_collides_at_the_analytic_height(
    box_scene, height, clearance, expected
):
    # across the 3 cm side the fingers pass beside the box; the palm's front face is
    # finger_length - finger_radius = 2 cm behind the closing line
    gap = height + GRIPPER.finger_length - GRIPPER.finger_radius - BOX_TOP
    assert (gap < clearance) == expected  # the analytic answer the cases encode
    T = _world_grasp(0.0, 0.0, height, BOX_ANGLE)
    assert bool(_hits(box_scene, [T], clearance)[0]) == expected


def test_fingers_landing_on_the_long_side_collide(box_scene):
    # along the 8 cm side the fingers come down on the top face; the pads reach
    # finger_radius past the closing line
    along = BOX_ANGLE + np.pi / 2
    above = _world_grasp(0.0, 0.0, BOX_TOP + GRIPPER.finger_radius + 0.003, along)
    into = _world_grasp(0.0, 0.0, BOX_TOP + GRIPPER.finger_radius - 0.003, along)
    assert _hits(box_scene, [above, into]).tolist() == [False, True]


def test_table_points_are_not_obstacles_with_a_known_or_fitted_plane():
    # the 1.2 cm flat box, grasped across, closing 5 mm above the table: the palm clears the
    # top by 1.3 cm, the pads are 5 mm into the table
    flat = render_scene("flat-box")
    T = _camera_grasps(flat, [_world_grasp(0.0, 0.0, 0.005, BOX_ANGLE)])
    posed = flat.observation(with_pose=True, masked=False)
    fitted = flat.observation(with_pose=False, masked=False)  # plane fit to the background
    for obs in (posed, fitted):
        assert not gripper_collisions(obs, T, GRIPPER, 0.002, table_band=0.005)[0]
        assert gripper_collisions(obs, T, GRIPPER, 0.002, table_band=0.0)[0]
    # pads 5 mm above the table: the table counts only within the clearance
    high = _camera_grasps(flat, [_world_grasp(0.0, 0.0, 0.015, BOX_ANGLE)])
    assert not gripper_collisions(posed, high, GRIPPER, 0.002, table_band=0.0)[0]
    assert gripper_collisions(posed, high, GRIPPER, 0.006, table_band=0.0)[0]


@pytest.mark.parametrize("polar", [0.0, 0.35])
def test_support_plane_fit_matches_the_table(polar):
    scene = render_scene("box", polar=polar)
    truth = scene.observation(with_pose=True).support_plane
    rng = np.random.default_rng(0)
    noisy = scene.depth + rng.normal(0.0, 0.001, scene.depth.shape)  # 1 mm sensor noise
    fit = Observation.create(noisy, scene.camera.intrinsics, scene.mask).support_plane
    assert fit is not None
    np.testing.assert_allclose(fit[:3], truth[:3], atol=2e-3)  # normal within ~0.1 degree
    assert abs(fit[3] - truth[3]) < 1e-3  # camera height above the table, m


def _tall_box_scene():
    """A 3 x 3 x 20 cm box at (0.12, 0.2) m on the table, 0.23 m off the optical axis."""
    mesh = trimesh.creation.box([0.03, 0.03, 0.2])
    T = trimesh.transformations.rotation_matrix(BOX_ANGLE, [0, 0, 1])
    T[:3, 3] = (0.12, 0.2, 0.1)
    camera = make_camera()
    depth, labels = render([(mesh, T)], camera, backend="raycast")
    scene = RenderedScene(depth, labels >= 3, camera, 0.2, "tall-box")
    return scene, mesh, T


@pytest.mark.parametrize("where", ["center", "off-axis"])
def test_agrees_with_the_exact_mesh_checker_away_from_the_boundary(box_scene, where):
    """Against python-fcl on the true box (GripperCollisionChecker, swept boxes).

    A pose is decided when the exact answer is the same after shifting it by 2 mm along
    each grasp axis (a pixel is 1.2-1.3 mm here): the point cloud must agree on all of those.
    Off the axis, the near part of a tall box projects well outside the window around the
    grasp center's own pixel.
    """
    if where == "center":
        scene, mesh = box_scene, trimesh.creation.box([0.03, 0.08, 0.04])
        T_world_obj = trimesh.transformations.rotation_matrix(BOX_ANGLE, [0, 0, 1])
        T_world_obj[2, 3] = 0.02
        x0, y0, heights, spread = 0.0, 0.0, (0.01, 0.07), (0.05, 0.06)
    else:
        scene, mesh, T_world_obj = _tall_box_scene()
        x0, y0, heights, spread = 0.12, 0.2, (0.03, 0.23), (0.04, 0.04)  # all in view
    checker = GripperCollisionChecker(GRIPPER, mesh)
    rng = np.random.default_rng(3)
    n = 400
    poses = np.stack(
        [
            _world_grasp(x, y, h, a)
            for x, y, h, a in zip(
                x0 + rng.uniform(-spread[0], spread[0], n),
                y0 + rng.uniform(-spread[1], spread[1], n),
                rng.uniform(*heights, n),
                rng.uniform(-np.pi / 2, np.pi / 2, n),
                strict=True,
            )
        ]
    )

    def exact(world_poses):
        T_obj = np.einsum("ij,njk->nik", np.linalg.inv(T_world_obj), world_poses)
        return checker.box_collisions(T_obj, swept=True).any(axis=1)

    truth = exact(poses)

    def decided(shift):
        same = np.ones(n, dtype=bool)
        for axis in range(3):
            for sign in (-1.0, 1.0):
                shifted = poses.copy()
                shifted[:, :3, 3] += sign * shift * poses[:, :3, axis]
                same &= exact(shifted) == truth
        return same

    sure = decided(0.002)
    assert sure.sum() > 250 and 50 < truth[sure].sum() < sure.sum() - 50
    cloud = _hits(scene, poses)
    np.testing.assert_array_equal(cloud[sure], truth[sure])
    # the stride-2 grid (2.6 mm apart) with a clearance only adds collisions, on poses that
    # stay decided over more than a grid step
    coarse = _hits(scene, poses, clearance=0.002, stride=2)
    wide = decided(0.003)
    assert wide.sum() > 200 and np.all(coarse[wide] >= truth[wide])


def test_sampler_drops_exactly_the_colliding_candidates(box_scene):
    obs = box_scene.observation(with_pose=True)
    config = AntipodalSamplerConfig()
    rng = np.random.default_rng(0)
    free = antipodal_candidates(obs, GRIPPER.max_width, config, rng, gripper=GRIPPER)
    unchecked = antipodal_candidates(
        obs, GRIPPER.max_width, config.model_copy(update={"collision_clearance": None}),
        np.random.default_rng(0), gripper=GRIPPER,
    )  # fmt: skip
    assert len(free) > 50
    poses = free.grasps.poses(obs.intrinsics)[0]
    assert not gripper_collisions(obs, poses, GRIPPER, config.collision_clearance).any()
    # the unchecked set holds colliding grasps (deep ones hit the palm), which the check removes
    hit = gripper_collisions(
        obs, unchecked.grasps.poses(obs.intrinsics)[0], GRIPPER, config.collision_clearance
    )
    assert hit.any()
    assert len(collision_free(obs, unchecked, GRIPPER, config)) == int((~hit).sum())


def test_sampler_refuses_a_gripper_of_another_opening(box_scene):
    from dexnet.errors import ConfigError

    obs = box_scene.observation(with_pose=True)
    with pytest.raises(ConfigError, match="max_width"):
        antipodal_candidates(
            obs, 0.08, AntipodalSamplerConfig(), np.random.default_rng(0), gripper=GRIPPER
        )


def test_no_candidates_and_missing_pixels(box_scene):
    obs = box_scene.observation(with_pose=True)
    assert gripper_collisions(obs, np.zeros((0, 4, 4)), GRIPPER).shape == (0,)
    T = _camera_grasps(box_scene, [_world_grasp(0.0, 0.0, 0.0195, BOX_ANGLE)])
    assert gripper_collisions(obs, T, GRIPPER)[0]
    # missing pixels are inpainted from their neighbours (Observation.create): with the box
    # top missing, the hole is filled with table depth and nothing is hit
    holes = Observation.create(
        np.where(box_scene.mask, 0.0, box_scene.depth), obs.intrinsics, None,
        box_scene.camera.T_world_camera,
    )  # fmt: skip
    assert not gripper_collisions(holes, T, GRIPPER)[0]


@pytest.mark.parametrize("min_block", [1, 7, 32, 5000])
def test_first_clear_candidates_do_not_depend_on_the_blocks(box_scene, monkeypatch, min_block):
    import dexnet.policy.collisions as C

    obs = box_scene.observation(with_pose=True)
    config = AntipodalSamplerConfig()
    unchecked = antipodal_candidates(
        obs, GRIPPER.max_width, config, np.random.default_rng(4), gripper=None
    )
    everyone = np.flatnonzero(~C.colliding(obs, unchecked, GRIPPER, config))
    assert 20 < len(everyone) < len(unchecked)  # some collide, some do not
    monkeypatch.setattr(C, "_MIN_BLOCK", min_block)
    for count in (1, 10, len(everyone), len(unchecked) + 5):
        got = C.clear_indices(obs, unchecked, GRIPPER, config, count)
        np.testing.assert_array_equal(got, everyone[:count])

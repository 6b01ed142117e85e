"""GPIS regression, shape samples, planar force closure and the depth construction."""

import numpy as np
import pytest

from dexnet.errors import DepthImageError
from dexnet.geometry.intrinsics import CameraIntrinsics
from dexnet.gpis import (
    GPIS,
    GPISGraspArms,
    PlanarGrasps,
    SdfGrid,
    antipodal_planar_grasps,
    force_closure_2d,
    gpis_from_depth,
    grasp_probability,
)

R = 0.02  # circle radius, m
GRID = SdfGrid(origin=[-0.039, -0.039], cell=0.002, size=40)


def circle_sdf(xy, radius=R):
    return np.linalg.norm(xy, axis=-1) - radius


def square_sdf(xy, half=0.02):
    q = np.abs(xy) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    return outside + np.minimum(np.max(q, axis=-1), 0.0)


def test_noise_free_data_is_interpolated_and_variance_returns_to_the_prior():
    rng = np.random.default_rng(0)
    points = rng.uniform(-0.03, 0.03, size=(60, 2))
    gp = GPIS(points, circle_sdf(points), noise=0.0)
    np.testing.assert_allclose(gp.mean(points), circle_sdf(points), atol=1e-6)
    assert gp.variance(points).max() < 1e-6 * gp.scale
    steps = np.array([0.0, 0.2, 0.5, 1.0, 3.0]) * gp.bandwidth
    var = gp.variance(np.stack([0.03 + steps, np.zeros(5)], axis=1))
    assert (np.diff(var) > -1e-15).all() and (np.diff(var[:4]) > 0).all()  # grows away
    far = gp.variance(np.array([[10.0, 10.0]]))[0]
    assert far == pytest.approx(gp.scale, rel=1e-9)  # the prior variance C far away
    assert gp.mean(np.array([[10.0, 10.0]]))[0] == pytest.approx(gp.prior_mean)


def test_mean_gradient_is_the_derivative_of_the_mean():
    rng = np.random.default_rng(1)
    points = rng.uniform(-0.03, 0.03, size=(80, 2))
    gp = GPIS(points, circle_sdf(points), noise=1e-8)
    q = rng.uniform(-0.025, 0.025, size=(10, 2))
    h = 1e-6
    fd = np.stack(
        [
            (gp.mean(q + [h, 0]) - gp.mean(q - [h, 0])) / (2 * h),
            (gp.mean(q + [0, h]) - gp.mean(q - [0, h])) / (2 * h),
        ],
        axis=1,
    )
    np.testing.assert_allclose(gp.gradient(q), fd, atol=1e-5)
    ring = R * np.stack([np.cos(np.linspace(0, 6, 12)), np.sin(np.linspace(0, 6, 12))], 1)
    normals = gp.gradient(ring)
    cos = np.sum(normals * ring, axis=1) / np.linalg.norm(normals, axis=1) / R
    assert cos.min() > 0.99  # outward normals of the circle


@pytest.mark.parametrize("sdf", [circle_sdf, square_sdf])
def test_noisy_shapes_zero_level_set_is_within_one_cell(sdf):
    rng = np.random.default_rng(2)
    points = GRID.points()
    sigma = 0.001
    gp = GPIS(points, sdf(points) + rng.normal(0, sigma, len(points)), noise=sigma**2)
    angles = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    if sdf is circle_sdf:
        boundary = R * np.stack([np.cos(angles), np.sin(angles)], 1)
        normal = boundary / R
    else:  # points along the square's sides, away from the corners
        s = np.linspace(-0.016, 0.016, 16)
        boundary = np.concatenate(
            [
                np.stack([np.full(16, 0.02), s], 1),
                np.stack([np.full(16, -0.02), s], 1),
                np.stack([s, np.full(16, 0.02)], 1),
                np.stack([s, np.full(16, -0.02)], 1),
            ]
        )
        normal = np.concatenate([[[1, 0]] * 16, [[-1, 0]] * 16, [[0, 1]] * 16, [[0, -1]] * 16])
    cell = GRID.cell
    assert (gp.mean(boundary + cell * normal) > 0).all()
    assert (gp.mean(boundary - cell * normal) < 0).all()


def test_force_closure_on_exact_circle_matches_the_friction_cone_angle():
    """A chord at offset d meets the circle's normals at asin(d/R) from the chord: force
    closure iff asin(d/R) ≤ atan μ (d ≤ 0.447 R at μ = 0.5)."""
    exact = circle_sdf(GRID.points())[None]
    offsets = np.array([0.0, 0.2, 0.35, 0.55, 0.7]) * R
    grasps = PlanarGrasps(np.stack([np.zeros(5), offsets], 1), np.zeros(5), 0.06)
    fc = force_closure_2d(exact, GRID, grasps, friction=0.5)[0]
    np.testing.assert_array_equal(fc, np.arcsin(offsets / R) <= np.arctan(0.5))
    tilted = PlanarGrasps(np.zeros((2, 2)), np.deg2rad([10.0, 35.0]), 0.06)
    on_square = force_closure_2d(square_sdf(GRID.points())[None], GRID, tilted, 0.5)[0]
    np.testing.assert_array_equal(on_square, [True, False])  # 10° and 35° off the face normal
    too_narrow = PlanarGrasps(np.zeros((1, 2)), [0.0], 0.03)  # jaws start inside the disc
    assert not force_closure_2d(exact, GRID, too_narrow)[0, 0]
    miss = PlanarGrasps([[0.0, 0.03]], [0.0], 0.06)  # the line passes above the disc
    assert not force_closure_2d(exact, GRID, miss)[0, 0]


def test_probability_without_noise_is_the_deterministic_answer():
    points = GRID.points()
    gp = GPIS(points, circle_sdf(points), noise=1e-12, bandwidth=0.004, scale=1e-4)
    shapes = gp.sample(points, 200, np.random.default_rng(3))
    offsets = np.array([0.1, 0.3, 0.6, 0.8]) * R
    grasps = PlanarGrasps(np.stack([np.zeros(4), offsets], 1), np.zeros(4), 0.06)
    p, se = grasp_probability(shapes, GRID, grasps, friction=0.5)
    np.testing.assert_array_equal(p, [1.0, 1.0, 0.0, 0.0])
    np.testing.assert_array_equal(se, 0.0)


def test_samples_are_seeded_and_follow_the_posterior():
    rng = np.random.default_rng(4)
    points = rng.uniform(-0.03, 0.03, size=(40, 2))
    gp = GPIS(points, circle_sdf(points) + rng.normal(0, 0.002, 40), noise=0.002**2)
    q = GRID.points()[::37]
    a = gp.sample(q, 4000, np.random.default_rng(5))
    np.testing.assert_array_equal(a, gp.sample(q, 4000, np.random.default_rng(5)))
    se = np.sqrt(gp.variance(q) / 4000)
    assert (np.abs(a.mean(0) - gp.mean(q)) < 4.5 * se + 1e-12).all()
    np.testing.assert_allclose(a.var(0), gp.variance(q), rtol=0.12, atol=1e-12)


def test_bandit_arms_draw_the_grasps_force_closure_on_fresh_shapes():
    rng = np.random.default_rng(6)
    points = GRID.points()
    points = points[::7]  # sparse, noisy data: shapes vary
    gp = GPIS(points, circle_sdf(points) + rng.normal(0, 0.003, len(points)), noise=0.003**2)
    grasps = PlanarGrasps(np.array([[0.0, 0.0], [0.0, 0.44 * R]]), np.zeros(2), 0.06)
    arms = GPISGraspArms(gp, GRID, grasps, np.random.default_rng(7), block=50)
    draws = np.array([[arms.pull(j) for _ in range(300)] for j in range(2)])
    again = GPISGraspArms(gp, GRID, grasps, np.random.default_rng(7), block=50)
    np.testing.assert_array_equal(draws[0, :10], [again.pull(0) for _ in range(10)])
    shapes = gp.sample(GRID.points(), 600, np.random.default_rng(8))
    p, _ = grasp_probability(shapes, GRID, grasps)
    for j in range(2):
        se = np.sqrt(max(p[j] * (1 - p[j]), 1e-3) / 300)
        assert abs(draws[j].mean() - p[j]) < 4 * se + 2 * np.sqrt(p[j] * (1 - p[j]) / 600)
    assert draws[0].mean() > draws[1].mean()  # through the center beats near the cone's edge


def _disc_scene(radius=0.03, table=0.7, height=0.02):
    intr = CameraIntrinsics(fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480)
    v, u = np.mgrid[0:480, 0:640]
    x, y = (u - intr.cx) * table / intr.fx, (v - intr.cy) * table / intr.fy
    inside = x**2 + y**2 < radius**2
    depth = np.where(inside, table - height, table)
    return depth, inside, intr


def test_depth_construction_recovers_a_disc_and_treats_holes_as_object():
    depth, inside, intr = _disc_scene()
    holes = depth.copy()
    holes[236:244, 316:324] = np.nan  # a missing patch in the middle of the disc
    built = gpis_from_depth(holes, inside, intr, grid_size=40)
    g = built.grid
    top, left, side = built.window
    center_px = np.array([319.5 - left, 239.5 - top])  # (col, row) in the window
    pixel = g.cell * 40 / side
    center = center_px * pixel
    angles = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    normal = np.stack([np.cos(angles), np.sin(angles)], 1)
    ring = center + 0.03 * normal
    assert (built.gpis.mean(ring + g.cell * normal) > 0).all()
    assert (built.gpis.mean(ring - g.cell * normal) < 0).all()
    assert built.gpis.mean(center[None])[0] < 0  # the hole leans to "object"
    assert built.table_depth == pytest.approx(0.7)
    assert not built.observed.all()
    with pytest.raises(DepthImageError, match="empty"):
        gpis_from_depth(depth, np.zeros_like(inside), intr)
    with pytest.raises(DepthImageError, match="shape"):
        gpis_from_depth(depth, inside[:-1], intr)


def test_bad_observations_are_refused():
    with pytest.raises(ValueError, match="finite"):
        GPIS(np.array([[0.0, 0.0], [1.0, np.nan]]), np.zeros(2))
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        GPIS(np.zeros((3, 3)), np.zeros(3))
    with pytest.raises(ValueError, match="variances"):
        GPIS(np.zeros((2, 2)) + [[0, 0], [1, 1]], np.zeros(2), noise=-1.0)


def test_antipodal_sampler_returns_grasps_in_force_closure_on_the_mean():
    points = GRID.points()
    gp = GPIS(points, circle_sdf(points), noise=1e-8)
    grasps = antipodal_planar_grasps(gp, GRID, 25, 0.06, np.random.default_rng(9), friction=0.3)
    assert len(grasps) == 25
    mean = gp.mean(points)[None]
    assert force_closure_2d(mean, GRID, grasps, friction=0.3).all()
    # on a disc an antipodal chord passes within R sin(atan μ) of the center
    start, stop = grasps.endpoints()
    d = (stop - start) / np.linalg.norm(stop - start, axis=1, keepdims=True)
    offset = np.abs(start[:, 0] * d[:, 1] - start[:, 1] * d[:, 0])
    assert (offset <= R * np.sin(np.arctan(0.3)) + GRID.cell).all()


def test_gpis_command_writes_the_figure(tmp_path):
    from typer.testing import CliRunner

    from dexnet.cli import app

    depth, inside, _ = _disc_scene()
    np.save(tmp_path / "depth.npy", depth.astype(np.float32))
    np.save(tmp_path / "mask.npy", inside.astype(np.uint8) * 255)
    (tmp_path / "cam.intr").write_text(
        '{"_fx": 525.0, "_fy": 525.0, "_cx": 319.5, "_cy": 239.5, "_width": 640, "_height": 480}'
    )
    result = CliRunner().invoke(
        app,
        [
            "gpis",
            "--depth",
            str(tmp_path / "depth.npy"),
            "--segmask",
            str(tmp_path / "mask.npy"),
            "--intrinsics",
            str(tmp_path / "cam.intr"),
            "--out",
            str(tmp_path / "g.png"),
            "--grasps",
            "8",
            "--samples",
            "200",
            "--width",
            "0.09",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "antipodal grasps" in result.output and (tmp_path / "g.png").stat().st_size > 20000
    empty = np.zeros_like(inside, dtype=np.uint8)
    np.save(tmp_path / "empty.npy", empty)
    bad = CliRunner().invoke(
        app,
        [
            "gpis",
            "--depth",
            str(tmp_path / "depth.npy"),
            "--segmask",
            str(tmp_path / "empty.npy"),
            "--intrinsics",
            str(tmp_path / "cam.intr"),
        ],
    )
    assert bad.exit_code != 0 and "empty" in bad.output

import numpy as np
import pytest
import trimesh
from pydantic import ValidationError

from dexnet.config import ObjectConfig, SuctionQualityConfig
from dexnet.contacts.suction_ring import grasp_map, ring_constraints
from dexnet.grasps import InvalidGraspError, SuctionGrasp
from dexnet.grippers.suction import SuctionGripper
from dexnet.objects import make_object
from dexnet.quality.suction import (
    planarity_centroid,
    robust_suction,
    suction_qp_residual,
    suction_seal,
    suction_wrench_resistance,
)

G = 9.81
CUP = SuctionGripper()
DOWN = [0.0, 0.0, -1.0]
#: Every perturbation of the robust suction metric off: samples equal the nominal grasp.
NO_NOISE = dict(
    friction_sigma=0,
    wrench_sigma=0,
    point_sigma=0,
    approach_sigma=0,
    object_sigma_translation=0,
    object_sigma_rotation=0,
    com_sigma=0,
)


def _obj(mesh, name="m"):
    return make_object(mesh, name, ObjectConfig(frame="none", center_of_mass="centroid"))


@pytest.fixture(scope="module")
def box():
    return _obj(trimesh.creation.box([0.1, 0.06, 0.04]), "box")


def _top(x=0.0, y=0.0, z=0.02, approach=DOWN):
    return SuctionGrasp(point=[x, y, z], approach=approach)


def test_flat_face_center_seals_with_no_stretch(box):
    seal = suction_seal(box, CUP, _top())
    assert seal and seal.reason == "seal formed"
    np.testing.assert_allclose(seal.center, [0, 0, 0.02], atol=1e-12)
    np.testing.assert_allclose(seal.stretch, 0, atol=1e-12)
    np.testing.assert_allclose(seal.apex, [0, 0, 0.02 + CUP.height], atol=1e-12)


@pytest.mark.parametrize("mass", [0.1, 1.0, 10.0, 25.0])
def test_flat_face_center_slack_matches_the_constraint_algebra(box, mass):
    mu, V, r, kappa = 0.5, CUP.vacuum_force, CUP.radius, CUP.material_limit
    seal, res = suction_wrench_resistance(box, CUP, _top(), np.r_[0, 0, -mass * G, 0, 0, 0], mu)
    assert seal
    # the cup pulls up with f_z = -m g along the approach (down); no moment about the COM line
    np.testing.assert_allclose(res.alpha[0], [0, 0, -mass * G, 0, 0, 0], atol=1e-9)
    pull = V - mass * G
    expected = [mu * pull] * 4 + [r * mu * pull] * 2 + [np.pi * r * kappa] * 4 + [pull]
    np.testing.assert_allclose(res.slack[0], expected, rtol=1e-9, atol=1e-12)
    assert bool(res.resisted[0]) is (mass * G <= V)


def test_too_heavy_for_the_vacuum(box):
    _, res = suction_wrench_resistance(box, CUP, _top(), np.r_[0, 0, -30 * G, 0, 0, 0])
    assert not res.resisted[0] and "vacuum" in res.violated()


def test_near_an_edge_no_seal(box):
    seal = suction_seal(box, CUP, _top(x=0.05 - 0.002))
    assert not seal and "leaves the object surface" in seal.reason


def test_small_sphere_no_seal_large_sphere_seal():
    small = _obj(trimesh.creation.icosphere(4, radius=0.003))
    assert not suction_seal(small, CUP, _top(z=0.003))
    large = _obj(trimesh.creation.icosphere(5, radius=0.1))
    seal = suction_seal(large, CUP, _top(z=0.1))
    assert seal
    # the ring sits r²/2R lower than the pole: cone springs barely change
    assert seal.stretch.max() < 0.01


@pytest.mark.parametrize("kappa", [0.005, 200.0])
def test_off_center_on_a_long_bar_fails_the_torque_limit_when_heavy(kappa):
    bar = _obj(trimesh.creation.box([0.3, 0.03, 0.03]), "bar")
    # V of the thesis (250 N) so that the vacuum never binds and only κ does
    cup = SuctionGripper(vacuum_force=250.0, material_limit=kappa)
    offset = 0.05
    # moment m g d about the tangent axis y must stay below π r κ / √2
    heaviest = np.pi * cup.radius * kappa / np.sqrt(2) / (G * offset)
    for mass, ok in ((0.5 * heaviest, True), (2.0 * heaviest, False)):
        _, res = suction_wrench_resistance(
            bar, cup, _top(x=offset, z=0.015), np.r_[0, 0, -mass * G, 0, 0, 0]
        )
        assert bool(res.resisted[0]) is ok
        if not ok:
            assert res.violated() == ["+ty material"] or res.violated() == ["-ty material"]


@pytest.mark.parametrize(
    ("degrees", "sealed"), [(0, True), (5, True), (10, True), (15, False), (35, False)]
)
def test_approach_far_from_the_normal_stretches_the_springs(box, degrees, sealed):
    a = np.radians(degrees)
    seal = suction_seal(box, CUP, _top(approach=[np.sin(a), 0, -np.cos(a)]))
    assert bool(seal) is sealed
    assert seal.stretch[0] <= 1 / np.cos(a) - 1 + 1e-9  # projected chords stretch ≤ 1/cos
    # the ring tilts by r tan θ on each side of the apex line, so the cone springs strain most
    r, h = CUP.radius, CUP.height
    longest = np.hypot(r, h + r * np.tan(a))
    assert seal.stretch[1] == pytest.approx(longest / np.hypot(r, h) - 1, rel=1e-6)
    if not sealed:
        assert "stretches beyond the limit" in seal.reason


def test_hole_inside_the_ring():
    from shapely.geometry import Point

    plate = Point(0, 0).buffer(0.03, 64).difference(Point(0, 0).buffer(0.003, 32))
    mesh = trimesh.creation.extrude_polygon(plate, 0.01)
    seal = suction_seal(_obj(mesh), CUP, _top(x=0.0, y=0.0, z=0.01))
    assert not seal
    assert "misses" in seal.reason or "hole" in seal.reason
    seal_off = suction_seal(_obj(mesh), CUP, _top(x=0.018, y=0.0, z=0.01))
    assert seal_off


def test_bump_inside_the_ring_collides_with_the_cone():
    base = trimesh.creation.box([0.06, 0.06, 0.02])
    bump = trimesh.creation.cylinder(0.0015, 0.024, sections=32)
    bump.apply_translation([0.0045, 0, 0.01])  # top at z = 0.022, 12 mm above the face
    mesh = trimesh.boolean.union([base, bump], engine="manifold")
    seal = suction_seal(_obj(mesh), CUP, _top(x=0, y=0, z=0.01))
    assert not seal and "collide" in seal.reason


def test_open_mesh_hole_test_is_undecidable():
    box = trimesh.creation.box([0.06, 0.06, 0.02])
    top = np.flatnonzero(box.face_normals[:, 2] > 0.5)
    open_box = trimesh.Trimesh(box.vertices, np.delete(box.faces, top[:1], axis=0), process=False)
    obj = make_object(open_box, "open", ObjectConfig(frame="none", repair=False))
    assert not obj.watertight
    seal = suction_seal(obj, CUP, _top(x=0.0, y=0.0, z=0.01))
    assert not seal and "undecidable" in seal.reason
    assert suction_seal(obj, CUP, _top(x=0.015, y=-0.015, z=0.01))  # away from the gap: fine


def test_qp_residual_matches_cvxopt(rng):
    import cvxopt

    cvxopt.solvers.options["show_progress"] = False
    for key in ("abstol", "reltol", "feastol"):
        cvxopt.solvers.options[key] = 1e-12
    for _ in range(10):
        frame = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        frame *= np.sign(np.linalg.det(frame))
        Gm = grasp_map(frame, rng.normal(scale=0.05, size=3), np.zeros(3))
        w = np.r_[rng.normal(scale=300, size=3), rng.normal(scale=2, size=3)]
        A, b = ring_constraints(0.5, CUP.radius, CUP.vacuum_force, CUP.material_limit)
        ours, alpha = suction_qp_residual(Gm, w, A, b)
        sol = cvxopt.solvers.qp(
            cvxopt.matrix(2 * Gm.T @ Gm),
            cvxopt.matrix(2 * Gm.T @ w),
            cvxopt.matrix(A),
            cvxopt.matrix(b),
        )
        x = np.array(sol["x"]).ravel()
        ref = float(np.sum((Gm @ x + w) ** 2))
        assert ours == pytest.approx(ref, rel=1e-6, abs=1e-8)
        assert np.all(A @ alpha <= b + 1e-7)


def _ring_wrench_by_hand(offset, height, wrench, mu, cup):
    """Contact wrench and thesis 7.2.2 slacks of a cup pulling straight down on a flat top face.

    Written out from the thesis, independently of ``dexnet.contacts.suction_ring``: the
    contact sits at c = (dx, dy, h) from the COM with axes t1 = x, t2 = n × t1 = -y and
    approach n = -z (``tangent_frames``: t1 is the tangent closest to the object x axis).
    Balance G α + w = 0 means the cup applies force -F and torque -T about the COM, so in
    the contact frame f = (-Fx, Fy, Fz) and, with τ' = -T + c × F about the contact,
    τ = (τ'x, -τ'y, -τ'z). Returns α (6,) and the slack of each inequality in the order of
    ``CONSTRAINT_NAMES`` (11,): μ f_N ∓ √3 f_x, μ f_N ∓ √3 f_y, r μ f_N ∓ √3 τ_z,
    π r κ ∓ √2 τ_x, π r κ ∓ √2 τ_y and f_z + V, with f_N = f_z + V.
    """
    F, T = np.asarray(wrench[:3], float), np.asarray(wrench[3:], float)
    c = np.array([offset[0], offset[1], height])
    moment = -T + np.cross(c, F)
    f = np.array([-F[0], F[1], F[2]])
    tau = np.array([moment[0], -moment[1], -moment[2]])
    V, r, kappa = cup.vacuum_force, cup.radius, cup.material_limit
    normal = f[2] + V
    s3, s2 = np.sqrt(3), np.sqrt(2)
    slack = [
        mu * normal - s3 * f[0],
        mu * normal + s3 * f[0],
        mu * normal - s3 * f[1],
        mu * normal + s3 * f[1],
        r * mu * normal - s3 * tau[2],
        r * mu * normal + s3 * tau[2],
        np.pi * r * kappa - s2 * tau[0],
        np.pi * r * kappa + s2 * tau[0],
        np.pi * r * kappa - s2 * tau[1],
        np.pi * r * kappa + s2 * tau[1],
        normal,
    ]
    return np.r_[f, tau], np.array(slack)


def test_contact_frame_on_a_top_face_is_x_minus_y_minus_z(box):
    seal = suction_seal(box, CUP, _top(x=0.01, y=-0.005))
    np.testing.assert_allclose(seal.frame, np.diag([1.0, -1.0, -1.0]), atol=1e-12)
    np.testing.assert_allclose(seal.center, [0.01, -0.005, 0.02], atol=1e-12)


def test_off_center_wrenches_match_the_ring_model_by_hand(box, rng):
    """Forces and torques in every direction, off-center: α and the 11 slacks by hand."""
    cup = SuctionGripper(vacuum_force=20.0, material_limit=5.0)
    mu = 0.6
    outcomes = set()
    for _ in range(40):
        offset = rng.uniform(-0.02, 0.02, 2)
        wrench = np.r_[rng.normal(scale=3.0, size=3), rng.normal(scale=0.02, size=3)]
        seal, res = suction_wrench_resistance(box, cup, _top(*offset), wrench, mu)
        assert seal
        alpha, slack = _ring_wrench_by_hand(offset, 0.02, wrench, mu, cup)
        np.testing.assert_allclose(res.alpha[0], alpha, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(res.slack[0], slack, rtol=1e-9, atol=1e-12)
        assert bool(res.resisted[0]) is bool(np.all(slack >= 0))
        outcomes.add(bool(res.resisted[0]))
    assert outcomes == {True, False}  # the draws exercise both answers


def test_robust_zero_noise_is_the_closed_form_decision_and_seeded(box):
    """Without noise RWR is 1 exactly where the seal forms and the moment m g d fits κ.

    On the 10 × 6 cm top face the 7.5 mm ring seals while it stays on the face
    (|x| + r ≤ 5 cm, |y| + r ≤ 3 cm). Pulling a 1 kg box straight up, f_N = V − m g > 0 and
    the tangential forces vanish, so only the material limit binds: √2 m g d ≤ π r κ, i.e.
    the grasp holds up to d* = π r κ / (√2 m g) off the COM, here set to 15 mm.
    """
    assert box.mass == pytest.approx(1.0)  # ObjectConfig's default mass
    d_star = 0.015
    kappa = np.sqrt(2) * box.mass * G * d_star / (np.pi * CUP.radius)
    cup = SuctionGripper(vacuum_force=250.0, material_limit=kappa)
    cases = [  # (x, y, RWR)
        (0.0, 0.0, 1.0),
        (0.01, 0.0, 1.0),
        (0.02, 0.0, 0.0),
        (-0.03, 0.0, 0.0),
        (0.0, -0.01, 1.0),
        (0.0, 0.02, 0.0),
        (0.049, 0.0, 0.0),  # the ring leaves the face: no seal
    ]
    grasps = [_top(x=x, y=y) for x, y, _ in cases]
    quiet = SuctionQualityConfig(num_samples=4, mass=None, **NO_NOISE)  # the box's own mass
    result = robust_suction(box, cup, grasps, quiet, np.random.default_rng(0))
    np.testing.assert_array_equal(result.mean, [q for _, _, q in cases])
    weak = SuctionGripper(vacuum_force=0.99 * box.mass * G, material_limit=kappa)
    assert not robust_suction(box, weak, grasps[:1], quiet, np.random.default_rng(0)).mean[0]
    a = robust_suction(box, cup, grasps, rng=np.random.default_rng(5))
    b = robust_suction(box, cup, grasps, rng=np.random.default_rng(5))
    np.testing.assert_array_equal(a.samples, b.samples)
    assert a.mean[0] > a.mean[-1]  # center beats the edge


def test_mass_override_sets_the_weight_the_seal_resists():
    """``SuctionQualityConfig.mass`` replaces the object's mass in the gravity wrench only."""
    bar = _obj(trimesh.creation.box([0.3, 0.03, 0.03]), "bar")
    offset = 0.05
    # the torque limit of test_off_center_on_a_long_bar...: heaviest mass held at the offset
    heaviest = np.pi * CUP.radius * CUP.material_limit / np.sqrt(2) / (G * offset)
    assert bar.mass > 2 * heaviest  # the bar's own mass fails the limit
    quiet = dict(num_samples=2, **NO_NOISE)
    grasp = [_top(x=offset, z=0.015)]
    own = robust_suction(bar, CUP, grasp, SuctionQualityConfig(**quiet), np.random.default_rng(0))
    light = SuctionQualityConfig(**quiet, mass=0.5 * heaviest)
    heavy = SuctionQualityConfig(**quiet, mass=2.0 * heaviest)
    assert own.mean[0] == 0.0
    assert robust_suction(bar, CUP, grasp, light, np.random.default_rng(0)).mean[0] == 1.0
    assert robust_suction(bar, CUP, grasp, heavy, np.random.default_rng(0)).mean[0] == 0.0
    with pytest.raises(ValidationError):
        SuctionQualityConfig(mass=0.0)


def test_default_ring_limits_are_the_cups_hold_and_peel():
    """V is ΔP·π r² at the cup's 50 kPa; κ puts the peel torque (V − m g) r / 2 of a 0.25 kg
    payload on the ring's torque limit π r κ / √2, so the default cup holds that payload 5 mm
    off its COM and drops it 15 mm off (the simulated lip peels at ~8 mm)."""
    from dexnet.grippers.suction import HOLDING_PRESSURE, PAYLOAD_MASS, ring_limits

    assert CUP.vacuum_force == pytest.approx(HOLDING_PRESSURE * np.pi * CUP.radius**2, abs=1e-3)
    peel = (CUP.vacuum_force - PAYLOAD_MASS * G) * CUP.radius / 2
    assert np.pi * CUP.radius * CUP.material_limit / np.sqrt(2) == pytest.approx(peel, rel=1e-3)
    assert ring_limits(0.01, 60e3, 0.1)[0] == pytest.approx(60e3 * np.pi * 1e-4)
    bar = _obj(trimesh.creation.box([0.3, 0.03, 0.03]), "bar")
    quiet = dict(num_samples=1, mass=PAYLOAD_MASS, **NO_NOISE)
    config = SuctionQualityConfig(**quiet)
    near, far = [_top(x=0.005, z=0.015)], [_top(x=0.015, z=0.015)]
    assert robust_suction(bar, CUP, near, config, np.random.default_rng(0)).mean[0] == 1.0
    assert robust_suction(bar, CUP, far, config, np.random.default_rng(0)).mean[0] == 0.0


def test_planarity_centroid_prefers_flat_patches_near_the_centroid(box):
    sphere = _obj(trimesh.creation.icosphere(3, radius=0.02))
    scores = planarity_centroid(box, CUP, [_top(), _top(x=0.03)])
    assert scores[0] > scores[1] > 0
    assert planarity_centroid(sphere, CUP, [_top(z=0.02)])[0] == 0  # curved: not planar


def _open_carton():
    """A 7 × 7 × 20 cm carton without a lid: 40 faces, an 8-edge hole repair cannot fill."""
    box = trimesh.creation.box([0.07, 0.07, 0.2]).subdivide()
    walls = box.faces[box.triangles_center[:, 2] < 0.099]
    mesh = trimesh.Trimesh(box.vertices, walls, process=False)
    assert not mesh.is_watertight
    config = ObjectConfig(frame="none", center_of_mass="centroid", allow_open=True)
    return make_object(mesh, "carton", config)


def test_planarity_centroid_counts_every_flat_wall_patch_of_an_open_carton_as_planar():
    # Rounding put the fitted plane's variance at -1e-32 m² on some wall patches; the sqrt
    # then warned (an error under our pytest config) and the NaN scored the patch 0.
    carton = _open_carton()
    assert not carton.watertight
    margin = CUP.radius + 0.002  # keep the cup's disc off the wall's edges
    u, w = np.meshgrid(
        np.linspace(-0.035 + margin, 0.035 - margin, 5), np.linspace(-0.1 + margin, 0.05, 6)
    )
    u, w = u.ravel(), w.ravel()
    grasps, expected = [], []
    for axis in (0, 1):
        for side in (-1.0, 1.0):
            point = np.zeros((len(u), 3))
            point[:, axis], point[:, 1 - axis], point[:, 2] = side * 0.035, u, w
            approach = np.zeros(3)
            approach[axis] = -side
            grasps += [SuctionGrasp(point=p, approach=approach) for p in point]
            expected.append(1 / np.linalg.norm(point - carton.center_of_mass, axis=1))
    bottom = SuctionGrasp(point=[0.01, -0.005, -0.1], approach=[0, 0, 1])
    scores = planarity_centroid(carton, CUP, [*grasps, bottom])
    # the 64 disc samples' mean is within 0.1 mm of the grasp point, hence rtol 2e-3
    np.testing.assert_allclose(scores[:-1], np.concatenate(expected), rtol=2e-3)
    assert scores[-1] == pytest.approx(
        1 / np.linalg.norm(bottom.point - carton.center_of_mass), rel=2e-3
    )


def test_bad_suction_inputs():
    with pytest.raises(ValidationError, match="radius"):
        SuctionGripper(radius=0.0)
    with pytest.raises(InvalidGraspError, match="zero length"):
        SuctionGrasp(point=[0, 0, 0], approach=[0, 0, 0])

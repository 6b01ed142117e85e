"""Policies on rendered scenes with known geometry: the acceptance criteria of issue 8."""

from __future__ import annotations

import numpy as np
import pytest
from policy_helpers import GeometricTestModel, extent_along_axis

import dexnet.policy as P
from dexnet.errors import ConfigError, UnknownNameError

F = 525.0
OPENING = 0.05


def _policies(pj_model, suction_model):
    return {
        "random": P.load("random"),
        "random-suction": P.load("random", kind="suction"),
        "ranking": P.load("ranking", pj_model),
        "ranking-suction": P.load("ranking", suction_model),
        "cem": P.load("cem", pj_model),
        "cem-suction": P.load("cem", suction_model),
        "fully-convolutional": P.load("fc", pj_model),
        "fc-heuristic": P.load("fc", quality="jaw-clearance"),
        "composite": P.load("composite", {"pj": pj_model, "suction": suction_model}),
        "composite-heuristic": P.load("composite"),
        "igq": P.load("igq"),
        "planarity-centroid": P.load("planarity-centroid"),
        "image-force-closure": P.load("image-force-closure"),
        "ranking-jaw-clearance": P.load("ranking", quality="jaw-clearance"),
    }


def _check_action(action, scene, observation):
    """On the object, in the mask, depth between top and table, jaws span the object."""
    mask = scene.mask
    top = float(scene.depth[mask].min())
    for item in action.top_k:
        u, v = np.floor(item.center_px + 0.5).astype(int)
        assert mask[v, u], f"{action.policy}: center {item.center_px} off the mask"
        table = observation.table_depths(item.center_px[None])
        table = 0.7 if table is None else float(table[0])  # top-down camera: table at 0.7 m
        if item.kind == "parallel_jaw":
            assert top <= item.depth < table, (action.policy, item.depth, top, table)
            assert item.width_m == pytest.approx(OPENING)
            span = extent_along_axis(mask, item.center_px, item.angle, item.depth, F)
            assert span <= OPENING + 0.004, f"{action.policy}: object {span:.3f} m across jaws"
        else:
            surface = float(scene.depth[v, u])
            assert item.depth == pytest.approx(surface, abs=1e-6)
        _check_pose(item, observation)


def _check_pose(item, observation):
    """The 4×4 pose and the image grasp agree through the intrinsics."""
    T = item.pose
    assert T.shape == (4, 4) and T.dtype == np.float64
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)
    intr = observation.intrinsics
    np.testing.assert_allclose(intr.project(T[:3, 3]), item.center_px, atol=1e-6)
    assert T[2, 3] == pytest.approx(item.depth)
    if item.kind == "parallel_jaw":
        np.testing.assert_allclose(T[:3, 2], [0, 0, 1], atol=1e-12)  # approach: optical axis
        tip = intr.project(T[:3, 3] + 0.01 * T[:3, 0])  # a point along the grasp axis
        d = (tip - item.center_px) / np.linalg.norm(tip - item.center_px)
        assert d[0] * np.sin(item.angle) - d[1] * np.cos(item.angle) == pytest.approx(0, abs=1e-9)
        ends = intr.project(T[:3, 3] + 0.5 * item.width_m * np.array([[-1], [1]]) * T[:3, 0])
        assert np.linalg.norm(ends[1] - ends[0]) == pytest.approx(item.grasp.widths[0])
    else:
        approach = T[:3, 2]
        assert np.arccos(approach[2]) == pytest.approx(item.grasp.approach_angles[0], abs=1e-9)


@pytest.mark.parametrize("scene_name", ["box_scene", "cylinder_scene", "clutter_scene"])
def test_every_policy_grasps_the_object(scene_name, request, pj_model, suction_model):
    scene = request.getfixturevalue(scene_name)
    observation = scene.observation()
    for name, policy in _policies(pj_model, suction_model).items():
        action = policy.plan(observation)
        assert action.top_k and action.top_k[0] is not None, name
        _check_action(action, scene, observation)


def test_tilted_camera_with_pose_respects_the_table(tilted_box_scene, pj_model):
    observation = tilted_box_scene.observation(with_pose=True)
    for policy in (P.load("ranking", pj_model), P.load("cem", pj_model), P.load("igq")):
        action = policy.plan(observation)
        assert not action.declined
        _check_action(action, tilted_box_scene, observation)


def test_box_is_grasped_across_its_narrow_side(box_scene, pj_model):
    # the box is 3 cm x 8 cm, rotated 0.3 rad about z: only the 3 cm side fits the jaws
    action = P.load("ranking", pj_model).plan(box_scene.observation())
    span = extent_along_axis(box_scene.mask, action.center_px, action.angle, action.depth, F)
    assert span == pytest.approx(0.03, abs=0.006)


def test_top_k_is_sorted_distinct_and_best_first(box_scene, pj_model):
    action = P.load("ranking", pj_model, top_k=5).plan(box_scene.observation())
    q = [a.q for a in action.top_k]
    assert len(q) == 5 and q == sorted(q, reverse=True) and action.q == q[0]
    assert action.top_k[0].pose is action.pose or np.array_equal(action.top_k[0].pose, action.pose)


def test_confidence_threshold_declines(box_scene, pj_model):
    observation = box_scene.observation()
    assert not P.load("ranking", pj_model, confidence_threshold=0.5).plan(observation).declined
    declined = P.load("ranking", pj_model, confidence_threshold=0.999999).plan(observation)
    assert declined.declined and declined.to_dict()["declined"] is True


def test_plans_are_deterministic(box_scene, pj_model):
    observation = box_scene.observation()
    for name in ("ranking", "cem", "random"):
        policy = P.load(name, pj_model if name != "random" else None)
        a, b = policy.plan(observation), policy.plan(observation)
        np.testing.assert_array_equal(a.pose, b.pose)
        c = policy.plan(observation, rng=np.random.default_rng(123))
        d = policy.plan(observation, rng=np.random.default_rng(123))
        np.testing.assert_array_equal(c.pose, d.pose)


def test_cem_never_gets_worse_with_more_iterations(box_scene, pj_model):
    observation = box_scene.observation()
    q = [P.load("cem", pj_model, cem={"num_iterations": m}).plan(observation).q for m in (1, 3, 5)]
    assert q[0] <= q[1] <= q[2]


def test_cem_calls_the_model_once_per_round(box_scene):
    model = GeometricTestModel()
    P.load("cem", model).plan(box_scene.observation())
    assert model.calls == 1 + 3  # initial set + m = 3 rounds [Alg. 2]


def test_composite_takes_the_better_gripper(box_scene, pj_model, suction_model):
    observation = box_scene.observation()
    both = P.load("composite", [pj_model, suction_model]).plan(observation)
    alone = [P.load("cem", m).plan(observation).q for m in (pj_model, suction_model)]
    assert both.q == pytest.approx(max(alone))
    assert {a.gripper for a in both.top_k} <= {"yumi", "suction"}


def test_igq_prefers_the_mask_centroid(box_scene):
    observation = box_scene.observation()
    action = P.load("igq").plan(observation)
    centroid = observation.mask_centroid
    others = P.load("random").plan(observation)
    assert np.linalg.norm(action.center_px - centroid) <= np.linalg.norm(
        others.center_px - centroid
    )


def test_registry_errors_list_the_known_names(pj_model, tmp_path, monkeypatch):
    monkeypatch.setenv("DEXNET_MODELS", str(tmp_path))  # no shipped models installed
    with pytest.raises(UnknownNameError, match="known: random, ranking, cem"):
        P.load("/etc/passwd")
    with pytest.raises(UnknownNameError, match="unknown quality"):
        P.load("ranking", quality="nope")
    with pytest.raises(ConfigError, match="pass a model"):
        P.load("cem")
    with pytest.raises(ConfigError, match="unknown option"):
        P.load("igq", colour="red")
    with pytest.raises(ConfigError, match="invalid cem config"):
        P.load("cem", pj_model, cem={"num_iterations": 0})
    with pytest.raises(ConfigError, match="invalid policy options"):
        P.load("igq", top_k=0)
    assert P.canonical_name("cem-gqcnn") == "cem" and "composite" in P.policy_names()


def test_no_candidates_is_a_clear_error(box_scene):
    depth = np.full((480, 640), 0.7, np.float32)  # a flat table: no edges, no object
    mask = np.zeros((480, 640), bool)
    mask[200:220, 300:320] = True
    observation = P.Observation.create(depth, box_scene.camera.intrinsics, mask)
    with pytest.raises(P.NoGraspFoundError, match="no grasp candidate"):
        P.load("igq").plan(observation)


def test_plan_needs_an_observation(box_scene):
    with pytest.raises(TypeError, match=r"Observation\.create"):
        P.load("igq").plan(np.zeros((480, 640)))
    # the DESIGN.md shorthand: plan(depth, intrinsics, segmask)
    short = P.load("igq").plan(box_scene.depth, box_scene.camera.intrinsics, box_scene.mask)
    full = P.load("igq").plan(box_scene.observation())
    np.testing.assert_array_equal(short.pose, full.pose)


def test_json_form_has_the_documented_fields(box_scene, pj_model):
    out = P.load("cem", pj_model).plan(box_scene.observation()).to_dict()
    assert set(out) >= {"policy", "gripper", "q", "grasp", "pose", "timing", "top_k", "declined"}
    assert set(out["grasp"]) >= {"center_px", "angle", "depth", "width", "type"}
    assert len(out["pose"]) == 4 and out["timing"]["total"] > 0
    import json

    json.dumps(out)


def test_shipped_model_is_used_when_none_is_given(tmp_path, monkeypatch):
    from dexnet.shipped_models import DEFAULT_MODELS, default_model_path

    monkeypatch.setenv("DEXNET_MODELS", str(tmp_path))
    assert default_model_path("parallel_jaw") is None
    (tmp_path / DEFAULT_MODELS["parallel_jaw"]).mkdir()
    (tmp_path / DEFAULT_MODELS["parallel_jaw"] / "config.json").write_text("{}")
    assert default_model_path("parallel_jaw") == tmp_path / DEFAULT_MODELS["parallel_jaw"]
    assert default_model_path("suction") is None
    # the fully-convolutional policy falls back to the parallel-jaw model
    assert default_model_path("dense") == tmp_path / DEFAULT_MODELS["parallel_jaw"]
    (tmp_path / DEFAULT_MODELS["dense"]).mkdir()
    (tmp_path / DEFAULT_MODELS["dense"] / "config.json").write_text("{}")
    assert default_model_path("dense") == tmp_path / DEFAULT_MODELS["dense"]

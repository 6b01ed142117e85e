"""Calibrated composite: the gripper is chosen by P(success), never by raw q across scales."""

from __future__ import annotations

import json

import numpy as np
import pytest
from policy_helpers import GeometricTestModel

import dexnet.policy as P
from dexnet.errors import ConfigError
from dexnet.policy.calibration import (
    CALIBRATION_FILE,
    Calibration,
    fit_calibration,
    model_calibration,
)
from dexnet.policy.composite import CompositePolicy


def _flat(gripper: str, p: float) -> Calibration:
    """Every q of ``gripper`` maps to ``p``."""
    return Calibration({gripper: (np.array([0.0]), np.array([p]))}, {gripper: 10}, "test")


def _members(pj_model, suction_model):
    return [P.load("cem", pj_model), P.load("cem", suction_model)]


def test_calibration_decides_the_gripper_and_keeps_each_members_order(
    box_scene, pj_model, suction_model
):
    observation = box_scene.observation()
    raw = CompositePolicy(_members(pj_model, suction_model)).plan(observation)
    raw_kinds = {a.kind for a in raw.top_k}
    # whichever gripper wins on raw q, a calibration that trusts the other one flips it
    loser = "suction" if raw.kind == "parallel_jaw" else "parallel_jaw"
    trusted = {raw.kind: 0.2, loser: 0.9}
    calibrations = [
        _flat("parallel_jaw", trusted["parallel_jaw"]),
        _flat("suction", trusted["suction"]),
    ]
    calibrated = CompositePolicy(_members(pj_model, suction_model), calibrations=calibrations).plan(
        observation
    )
    assert calibrated.kind == loser
    assert calibrated.q == pytest.approx(trusted[loser])
    assert calibrated.q_raw is not None and calibrated.q_raw != calibrated.q
    qs = [a.q for a in calibrated.top_k]
    assert qs == sorted(qs, reverse=True)
    for action in calibrated.top_k:
        assert action.q == pytest.approx(trusted[action.kind])
    # within one gripper the member's own ranking survives the (flat) calibration
    raw_of_loser = [a.q_raw for a in calibrated.top_k if a.kind == loser]
    assert raw_of_loser == sorted(raw_of_loser, reverse=True)
    assert "q_raw" in calibrated.to_dict() and "q_raw" not in raw.to_dict()
    assert raw_kinds  # the uncalibrated plan had candidates of some gripper


def test_composite_rejects_calibrations_that_do_not_match_its_members(pj_model, suction_model):
    members = _members(pj_model, suction_model)
    with pytest.raises(ConfigError, match="one Calibration per member"):
        CompositePolicy(members, calibrations=[_flat("parallel_jaw", 0.5)])
    with pytest.raises(ConfigError, match="no curve for suction"):
        CompositePolicy(members, calibrations=[_flat("parallel_jaw", 0.5)] * 2)


def _model_dir(tmp_path, name, gripper, p=None):
    root = tmp_path / name
    root.mkdir()
    model = GeometricTestModel(gripper)
    model.path = root
    if p is not None:
        (root / CALIBRATION_FILE).write_text(json.dumps(_flat(gripper, p).to_json()))
    return model


def test_registry_finds_calibrations_beside_the_models(tmp_path, box_scene):
    pj = _model_dir(tmp_path, "pj", "parallel_jaw", 0.1)
    suction = _model_dir(tmp_path, "suction", "suction", 0.7)
    policy = P.load("composite", [pj, suction])
    assert policy.calibrations is not None
    action = policy.plan(box_scene.observation())
    assert action.kind == "suction" and action.q == pytest.approx(0.7)
    assert P.load("composite", [pj, suction], calibrated=False).calibrations is None

    bare = _model_dir(tmp_path, "bare", "suction")
    assert P.load("composite", [pj, bare]).calibrations is None  # half calibrated: none
    with pytest.raises(ConfigError, match=r"no calibration\.json beside the model of cem-suction"):
        P.load("composite", [pj, bare], calibrated=True)
    with pytest.raises(ConfigError, match="calibrated must be"):
        P.load("composite", [pj, suction], calibrated="yes")


def test_a_corrupt_calibration_file_is_an_error_not_ignored(tmp_path):
    model = _model_dir(tmp_path, "pj", "parallel_jaw")
    (model.path / CALIBRATION_FILE).write_text("{not json")
    with pytest.raises(ConfigError, match="cannot read the calibration"):
        model_calibration(model)
    assert model_calibration(object()) is None
    assert model_calibration(tmp_path / "missing") is None


def test_fit_recovers_a_known_success_rate_per_bin():
    rng = np.random.default_rng(0)
    q = rng.uniform(0.0, 1.0, 4000)
    success = rng.uniform(size=q.size) < 0.2 + 0.6 * (q >= 0.5)  # step at 0.5
    cal = fit_calibration(zip(["suction"] * q.size, q, success, strict=True), bin_width=0.25)
    assert cal.probability("suction", 0.1) == pytest.approx(0.2, abs=0.04)
    assert cal.probability("suction", 0.9) == pytest.approx(0.8, abs=0.04)
    assert cal.probability("parallel_jaw", 0.3) == 0.3  # no curve: q unchanged


def test_the_shipped_composite_is_calibrated_and_picks_the_likelier_gripper(box_scene):
    """The default composite (single-object models) compares calibrated probabilities."""
    from dexnet.shipped_models import default_model_path

    paths = [default_model_path(g) for g in ("parallel_jaw", "suction")]
    if any(p is None or not (p / "calibration.json").is_file() for p in paths):
        pytest.skip("the shipped single-object models carry no calibration.json")
    policy = P.load("composite")
    assert policy.calibrations is not None
    observation = box_scene.observation()
    action = policy.plan(observation)
    scored = policy.evaluate(observation, np.random.default_rng(policy.config.seed), {})
    by_kind = {}
    for entry in scored:  # the same candidates the plan saw: same seed
        kind = entry.candidates.kind
        index = next(i for i, m in enumerate(policy.policies) if kind in m.gripper_names)
        best = max(policy.calibrations[index].probability(kind, q) for q in entry.q)
        by_kind[kind] = best
        assert best <= action.q + 1e-9
    assert len(by_kind) == 2 and action.q_raw is not None

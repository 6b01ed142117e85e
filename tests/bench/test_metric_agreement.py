"""Metric-vs-physics agreement (dexnet.bench.metric_agreement): statistics, physics, records."""

from __future__ import annotations

import csv

import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

from dexnet.bench.metric_agreement import (
    METRIC_SPECS,
    MetricAgreementConfig,
    agreement_table,
    best_threshold_accuracy,
    collect_records,
    spearman,
    suction_metric_values,
)
from dexnet.commands.bench import bench_app

#: Fields that are wall-clock times, not results.
TIMING = {"trial_seconds", "metric_seconds"}


def test_spearman_matches_the_hand_computed_tie_averaged_value():
    # ranks of the scores with the tie averaged: 1, 2.5, 2.5, 4, 5 (mean 3);
    # ranks of the labels: 1.5, 1.5, 4, 4, 4 (mean 3).
    # Σ dx·dy = 3 + 0.75 - 0.5 + 1 + 2 = 6.25; Σ dx² = 9.5; Σ dy² = 7.5.
    labels = np.array([0, 0, 1, 1, 1])
    scores = np.array([0.1, 0.4, 0.4, 0.8, 0.9])
    assert spearman(labels, scores) == pytest.approx(6.25 / np.sqrt(9.5 * 7.5), abs=1e-12)
    assert np.isnan(spearman(labels, np.ones(5)))  # a constant metric ranks nothing


def test_best_threshold_accuracy_and_the_table_on_a_tiny_case():
    labels = np.array([0, 0, 1, 1, 1])
    scores = np.array([0.1, 0.4, 0.4, 0.8, 0.9])
    # t = 0.4 predicts 0 1 1 1 1 (4/5); t = 0.8 predicts 0 0 0 1 1 (4/5): the first is kept
    assert best_threshold_accuracy(labels, scores) == (pytest.approx(0.8), 0.4)
    records = [
        {"physics_success": bool(y), "robust_wrench_resistance": s, "pc3d": -s,
         "spring_stretch": 0.5, "wrench_resistance": float(y)}
        for y, s in zip(labels, scores, strict=True)
    ]  # fmt: skip
    rows = {r["metric"]: r for r in agreement_table(records, METRIC_SPECS["suction"], 200)}
    rwr = rows["robust_wrench_resistance"]
    # threshold 0.5: predicts 0 0 0 1 1, one positive missed
    assert rwr["accuracy_natural"] == pytest.approx(0.8)
    # AP: the top two are positives (P = 1), then the tie {0.4, 0.4} brings P = 3/4
    assert rwr["ap"] == pytest.approx((2 * 1.0 + 0.75) / 3)
    assert rows["wrench_resistance"]["ap"] == 1.0
    assert rows["wrench_resistance"]["spearman"] == pytest.approx(1.0)
    assert rows["wrench_resistance"]["ap_low"] == 1.0  # every resample separates perfectly
    assert rows["pc3d"]["spearman"] == pytest.approx(-spearman(labels, scores))
    assert rwr["spearman_low"] <= rwr["spearman"] <= rwr["spearman_high"]


def _box_world():
    """A 6 × 6 × 4 cm box of 0.25 kg (the benchmark payload) settled on a 6 × 6 cm face."""
    from dexnet.config import ObjectConfig
    from dexnet.objects import make_object, stable_poses
    from dexnet.sim import PhysicsWorld

    mesh = trimesh.creation.box([0.06, 0.06, 0.04])
    box = make_object(mesh, key="box", config=ObjectConfig(mass=0.25))
    world = PhysicsWorld()
    flat = [
        p
        for p in stable_poses(box)
        if np.ptp((p.T_table_obj[:3, :3] @ box.mesh.vertices.T)[2]) < 0.041
    ]
    world.place_object(box, flat[0].T_table_obj)
    world.settle()
    return world, box


def test_suction_metrics_separate_a_centred_seal_from_an_edge_in_physics():
    """Centred top-face grasps hold in physics, edge-straddling ones do not; metrics agree."""
    from dexnet.grasps import SuctionGrasp
    from dexnet.sim import execute_grasp

    world, box = _box_world()
    T_world_obj = world.pose("box")
    down = T_world_obj[:3, :3].T @ np.array([0.0, 0.0, -1.0])
    R = T_world_obj[:3, :3]
    height = float(np.max(box.mesh.vertices @ -down))
    top = box.center_of_mass - down * (height - float(box.center_of_mass @ -down))
    x = R.T @ np.array([1.0, 0.0, 0.0])  # a horizontal face normal, object frame
    x = box.mesh.face_normals[np.argmax(np.abs(box.mesh.face_normals @ x))]
    edge = top + x * float(np.max(box.mesh.vertices @ x) - top @ x)  # on the edge
    # "centred": on the COM line and 1.8 mm off it (at 3.6 mm the robust metric of the cup,
    # which peels 8 mm off under its perturbations, is 0.48: below the natural 0.5)
    grasps = [SuctionGrasp(top + d, down) for d in ([0, 0, 0], [0.0015, -0.001, 0])] + [
        SuctionGrasp(edge, down), SuctionGrasp(edge + 0.01 * np.cross(x, down), down)
    ]  # fmt: skip
    snapshot = world.snapshot()
    outcomes = []
    for grasp in grasps:
        world.restore(snapshot)
        outcomes.append(bool(execute_grasp(world, grasp, "box").success))
    assert outcomes == [True, True, False, False]
    values = suction_metric_values(box, world.suction, grasps, down, np.random.default_rng(0))
    records = [
        {"physics_success": ok, **{k: float(v[i]) for k, v in values.items()}}
        for i, ok in enumerate(outcomes)
    ]
    rows = {r["metric"]: r for r in agreement_table(records, METRIC_SPECS["suction"], 0)}
    for name in ("pc3d", "robust_wrench_resistance"):
        assert rows[name]["ap"] == 1.0, (name, values[name])
        assert rows[name]["accuracy_natural"] == 1.0, (name, values[name])


@pytest.fixture(scope="module")
def small_config(tmp_path_factory):
    root = tmp_path_factory.mktemp("agreement-objects")
    path = root / "bar.obj"
    trimesh.creation.box([0.03, 0.08, 0.04]).export(path)
    return MetricAgreementConfig(
        gripper="suction", grasps=4, objects=(str(path),), grasps_per_pose=2, candidates=20
    )


def _results(records):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in records]


def test_same_seed_same_records_and_a_rerun_resumes(tmp_path, small_config):
    first, reused = collect_records(tmp_path / "a", small_config)
    assert reused == 0 and len(first) == 4
    second, _ = collect_records(tmp_path / "b", small_config)
    assert _results(first) == _results(second)
    assert {r["scene"] for r in first} == {0, 1}
    assert all(0 <= r["com_offset"] < 0.05 for r in first)  # meters, inside the 8 cm bar
    again, reused = collect_records(tmp_path / "a", small_config)
    assert reused == 4 and again == first
    other, _ = collect_records(tmp_path / "c", small_config.model_copy(update={"seed": 1}))
    assert _results(other) != _results(first)


def test_metrics_command_writes_the_table_report_and_figure(tmp_path, small_config):
    out = tmp_path / "run"
    args = ["metrics", "--gripper", "suction", "--grasps", "2", "--grasps-per-pose", "2",
            "--out", str(out), "--objects", small_config.objects[0]]  # fmt: skip
    result = CliRunner().invoke(bench_app, args)
    assert result.exit_code == 0, result.output
    with (out / "metrics.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["metric"] for r in rows] == [s.name for s in METRIC_SPECS["suction"]]
    assert all(r["n"] == "2" for r in rows)
    report = (out / "report.md").read_text()
    assert "robust wrench resistance (RWR)" in report and "80 / 75 / 0.62" in report
    assert "| COM offset (mm) | n | physics |" in report
    assert (out / "metric-vs-physics.png").stat().st_size > 0


def test_metrics_command_names_the_grippers_for_an_unknown_one(tmp_path):
    result = CliRunner().invoke(bench_app, ["metrics", "--gripper", "pr2", "--out", str(tmp_path)])
    assert result.exit_code != 0
    assert "suction, yumi" in result.output and "'pr2'" in result.output

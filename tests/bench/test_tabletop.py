"""Tabletop benchmark: report structure, determinism, resume."""

from __future__ import annotations

import csv
import json

import pytest

from dexnet.bench import SUMMARY_COLUMNS, TabletopConfig, load_records, run_tabletop
from dexnet.errors import UnknownNameError

POLICIES = ["random", "igq", "oracle"]


def _config(objects, trials=3):
    return TabletopConfig(seed=7, trials=trials, objects=objects, backend="raycast")


@pytest.fixture(scope="module")
def first_run(tmp_path_factory, bench_objects):
    out = tmp_path_factory.mktemp("tabletop")
    return out, run_tabletop(out, _config(bench_objects), POLICIES)


def _stable(records):
    return [{k: v for k, v in r.items() if k != "planning_time"} for r in records]


def test_report_structure(first_run, bench_objects):
    out, result = first_run
    for name in ("results.csv", "trials.jsonl", "report.md", "success_rates.png",
                 "success_curve.png"):  # fmt: skip
        assert (out / name).is_file(), name
    with (out / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == SUMMARY_COLUMNS
    assert [r["policy"] for r in rows] == POLICIES
    assert all(int(r["trials"]) == 3 for r in rows)
    records = load_records(out / "trials.jsonl")
    assert len(records) == 9
    for r in records:
        assert {"policy", "object", "q", "analytic_success", "physics_success",
                "planning_time", "reason"} <= set(r)  # fmt: skip
        assert r["declined"] == (r["reason"] == "declined")
    # CI compares this header exactly; the gripper is in report.md only
    header = "policy,trials,success_rate,physics_success_rate,precision,robust_grasp_rate,ap,"
    header += "planning_time_s,ci_low,ci_high,agreement"
    assert (out / "results.csv").read_text().splitlines()[0] == header
    report = (out / "report.md").read_text()
    assert "| Policy | Gripper | Trials | Success (physics) |" in report
    for name in POLICIES:
        assert f"| {name} | parallel jaw | 3 |" in report
    config = _config(bench_objects)
    # the report shows the mass rule objects are judged at: volume × density, capped
    loaded = config.objects_config()
    assert loaded.density is not None and config.sim.physics.object_mass is None
    assert f"'density': {loaded.density}" in report and f"'mass': {loaded.mass}" in report
    for row in result.summary:
        assert 0.0 <= row["physics_success_rate"] <= 1.0
        assert row["ci_low"] <= row["physics_success_rate"] <= row["ci_high"]


def test_oracle_grasps_small_objects(first_run):
    _, result = first_run
    oracle = next(r for r in result.summary if r["policy"] == "oracle")
    assert oracle["success_rate"] >= 2 / 3  # analytic: it picks a robust, collision-free grasp


def test_deterministic(first_run, tmp_path, bench_objects):
    _, result = first_run
    again = run_tabletop(tmp_path, _config(bench_objects), POLICIES, report=False)
    assert _stable(again.records) == _stable(result.records)


def test_resume_skips_recorded_trials(first_run, tmp_path, bench_objects):
    out, result = first_run
    lines = (out / "trials.jsonl").read_text()
    (tmp_path / "trials.jsonl").write_text(lines)
    rerun = run_tabletop(tmp_path, _config(bench_objects), POLICIES, report=False)
    assert rerun.reused == 9
    assert (tmp_path / "trials.jsonl").read_text() == lines  # nothing new recorded
    assert _stable(rerun.records) == _stable(result.records)
    # another seed is another fingerprint: nothing is reused
    other = TabletopConfig(seed=8, trials=1, objects=bench_objects, backend="raycast")
    fresh = run_tabletop(tmp_path, other, ["random"], report=False)
    assert fresh.reused == 0
    assert len(load_records(tmp_path / "trials.jsonl")) == 10


def test_extending_a_run_reuses_its_trials(first_run, tmp_path, bench_objects):
    out, _ = first_run
    records = load_records(out / "trials.jsonl")
    kept = [r for r in records if r["policy"] == "random"]
    (tmp_path / "trials.jsonl").write_text("".join(json.dumps(r) + "\n" for r in kept))
    result = run_tabletop(tmp_path, _config(bench_objects, trials=4), ["random"], report=False)
    assert result.reused == 3
    assert [r["trial"] for r in result.records] == [0, 1, 2, 3]


def test_models_missing_are_noted_and_unknown_names_refused(tmp_path, bench_objects, monkeypatch):
    monkeypatch.setenv("DEXNET_MODELS", str(tmp_path / "no-models"))  # no shipped models
    config = _config(bench_objects, trials=0)
    result = run_tabletop(tmp_path, config, ["random", "gqcnn-pj"], report=False)
    assert result.policies == ["random"]
    assert any("gqcnn-pj" in note and "--model-pj" in note for note in result.notes)
    with pytest.raises(UnknownNameError, match="known"):
        run_tabletop(tmp_path, config, ["nope"], report=False)


class ConstantModel:
    """TEST DOUBLE of a GQ-CNN (the dexnet.learn contract): q = 0.7 for every grasp."""

    def __init__(self, gripper):
        from types import SimpleNamespace

        self.config = SimpleNamespace(gripper=gripper, input_size=32, crop_size=96)

    def predict(self, depth_images, grasp_depths, approach_angles=None):
        import numpy as np

        return np.full(len(depth_images), 0.7)


def test_gqcnn_policies_run_with_models(tmp_path, bench_objects):
    config = _config(bench_objects, trials=1)
    result = run_tabletop(
        tmp_path, config, None, ConstantModel("parallel_jaw"), ConstantModel("suction"),
        report=False,
    )  # fmt: skip
    assert {"gqcnn-pj", "gqcnn-pj-ranking", "gqcnn-suction", "gqcnn-suction-ranking",
            "composite-gqcnn"} <= set(result.policies)  # fmt: skip
    # the test double has no predict_image: the fully-convolutional policy is noted, not run
    assert [n for n in result.notes if "gqcnn-pj-fc" in n] == result.notes
    assert len(result.notes) == 1
    by_name = {r["policy"]: r for r in result.records}
    assert by_name["gqcnn-pj"]["gripper"] == "parallel_jaw"
    assert by_name["gqcnn-suction"]["gripper"] == "suction"
    assert by_name["gqcnn-pj"]["q"] == pytest.approx(0.7)


def test_gqcnn_policies_default_to_the_shipped_models(tmp_path, bench_objects):
    from dexnet.shipped_models import DEFAULT_MODELS, default_model_path

    if default_model_path("parallel_jaw") is None or default_model_path("suction") is None:
        pytest.skip("the shipped models are not installed")
    from dexnet.bench import resolve_policies

    names = ["gqcnn-pj", "gqcnn-pj-ranking", "gqcnn-pj-fc", "gqcnn-suction",
             "gqcnn-suction-ranking", "composite-gqcnn", "composite"]  # fmt: skip
    policies, notes = resolve_policies(names)
    assert [p.name for p in policies] == names and not notes
    by_name = {p.name: p for p in policies}
    assert f"|pj={DEFAULT_MODELS['parallel_jaw']}@" in by_name["gqcnn-pj"].identity
    assert f"|pj_dense={DEFAULT_MODELS['dense']}@" in by_name["gqcnn-pj-fc"].identity
    assert by_name["gqcnn-suction"].kind == "suction"
    # the heuristic composite stays heuristic although shipped models are installed
    members = [m.name for m in by_name["composite"].policy.policies]
    assert members == ["igq", "planarity-centroid"]
    result = run_tabletop(tmp_path, _config(bench_objects, trials=1), ["gqcnn-pj"], report=False)
    (record,) = result.records
    assert record["policy"] == "gqcnn-pj" and record["gripper"] == "parallel_jaw"
    assert record["declined"] or 0.0 <= record["q"] <= 1.0


def test_physics_settings_enter_the_fingerprint_and_set_the_judged_mass():
    from dexnet.bench.bin import BinBenchConfig
    from dexnet.bench.settings import BENCH_DENSITY
    from dexnet.bench.tabletop import TabletopConfig
    from dexnet.grippers.suction import PAYLOAD_MASS
    from dexnet.sim.config import SimConfig

    heavy = SimConfig(physics={"object_mass": 1.0})
    for cls in (TabletopConfig, BinBenchConfig):
        base = cls()
        assert base.sim.physics.object_mass is None  # objects keep their own mass
        loaded = base.objects_config()
        assert (loaded.density, loaded.mass) == (BENCH_DENSITY, PAYLOAD_MASS)
        forced = cls(sim=heavy).objects_config()
        assert (forced.density, forced.mass) == (None, 1.0)
        assert cls(sim=heavy).fingerprint("p") != base.fingerprint("p")
        count = {cls.count_field: 7}
        assert cls(**count).fingerprint("p") == base.fingerprint("p")  # more trials extend

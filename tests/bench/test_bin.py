"""Bin-picking benchmark: episode records, summary, determinism, resume."""

from __future__ import annotations

import csv
import itertools

import pytest

from dexnet.bench.bin import (
    BIN_COLUMNS,
    REASON_COLUMNS,
    BinBenchConfig,
    _failed_on_one_object,
    attempt_object,
    run_bin,
)
from dexnet.bench.records import load_records
from dexnet.sim.outcome import OUTCOMES


def _config(objects):
    return BinBenchConfig(
        seed=1, episodes=1, num_objects=2, max_attempts=3, objects=objects, backend="raycast"
    )


def _stable(records):
    return [
        {**r, "attempts": [{k: v for k, v in a.items() if k not in ("planning_time", "wall_time")}
                           for a in r["attempts"]]}
        for r in records
    ]  # fmt: skip


def test_bin_episode_and_resume(tmp_path, bench_objects):
    result = run_bin(tmp_path, _config(bench_objects), ["igq"])
    assert result.policies == ["igq"]
    (episode,) = result.records
    assert 1 <= len(episode["attempts"]) <= 3
    assert episode["stop"] in ("cleared", "failures", "same_object", "attempt_limit")
    picks = sum(a["success"] for a in episode["attempts"])
    assert episode["remaining"] == 2 - picks
    (row,) = result.summary
    assert set(row) == set(BIN_COLUMNS)
    assert row["picks"] == picks and row["cleared"] == picks / 2
    motion = _config(bench_objects).motion_time_s
    assert motion == 7.2  # the thesis's 8.14 s per attempt less the GQ-CNN's planning
    assert row["picks_per_hour"] <= 3600 / motion * row["success_rate"] + 1e-9
    for name in ("results.csv", "reasons.csv", "report.md", "picks_vs_attempts.png",
                 "episodes.jsonl"):  # fmt: skip
        assert (tmp_path / name).is_file()
    header = (tmp_path / "results.csv").read_text().splitlines()[0]
    assert header == ("policy,episodes,attempts,picks,success_rate,ci_low,ci_high,cleared,"
                      "picks_per_hour,planning_time_s,wall_time_s,ap,declined,"
                      "executed_success_rate")  # fmt: skip
    for a in episode["attempts"]:
        assert a["wall_time"] >= a["planning_time"] > 0
        assert a["outcome"] in OUTCOMES
        assert (a["outcome"] == "held") == a["success"]
    rows = list(csv.DictReader((tmp_path / "reasons.csv").open()))
    assert tuple(rows[0]) == REASON_COLUMNS
    assert sum(int(r["count"]) for r in rows) == len(episode["attempts"])
    assert "| Outcome | igq | Meaning |" in (tmp_path / "report.md").read_text()
    again = run_bin(tmp_path, _config(bench_objects), ["igq"])
    assert again.reused == 1
    assert len(load_records(tmp_path / "episodes.jsonl")) == 1
    fresh = run_bin(tmp_path / "fresh", _config(bench_objects), ["igq"])
    assert _stable(fresh.records) == _stable(result.records)


def test_the_bin_ap_ranks_executed_attempts_by_q_and_needs_a_ranking_q():
    from dexnet.bench.bin import summarize_bin

    def episode(policy, attempts):
        rows = [{"q": q, "success": s, "declined": d, "planning_time": 0.1}
                for q, s, d in attempts]  # fmt: skip
        return {"policy": policy, "objects": 4, "remaining": 0, "attempts": rows}

    # q ranks the two picks above the failure: AP 1; a declined attempt's q is not counted
    perfect = episode("a", [(0.9, True, False), (0.2, False, False), (0.8, True, False),
                            (0.99, False, True)])  # fmt: skip
    # the failure ranks first: precision 0 at rank 1, 1/2 at rank 2, 2/3 at rank 3
    worst = episode("b", [(0.9, False, False), (0.5, True, False), (0.3, True, False)])
    constant = episode("c", [(1.0, True, False), (1.0, False, False)])
    no_q = episode("d", [(None, True, False), (None, False, False)])
    rows = {r["policy"]: r for r in summarize_bin([perfect, worst, constant, no_q], "abcd", 7.2)}
    assert rows["a"]["ap"] == pytest.approx(1.0)
    assert rows["a"]["declined"] == 1 and rows["a"]["success_rate"] == pytest.approx(2 / 4)
    assert rows["a"]["executed_success_rate"] == pytest.approx(2 / 3)
    assert rows["b"]["ap"] == pytest.approx((1 / 2 + 2 / 3) / 2)
    assert rows["c"]["ap"] != rows["c"]["ap"]  # NaN: one q for all ranks nothing
    assert rows["d"]["ap"] != rows["d"]["ap"]


def test_the_thesis_stop_rule_counts_failures_in_a_row_on_one_object():
    def attempt(success, target=None, touched=None):
        return {"success": success, "target": target, "touched": touched}

    assert BinBenchConfig().max_failures_same_object == 5  # thesis 5.3
    five = [attempt(False, "a")] * 5
    assert _failed_on_one_object(five, 5)
    assert not _failed_on_one_object(five[:4], 5)  # too few
    assert not _failed_on_one_object([*five[:4], attempt(False, "b")], 5)  # another object
    assert not _failed_on_one_object([*five[:4], attempt(True, "a")], 5)  # a pick
    # image policies have no target: the first object the gripper touched counts
    touched = [attempt(False, touched="a")] * 5
    assert attempt_object(touched[0]) == "a" and _failed_on_one_object(touched, 5)
    declined = [attempt(False)] * 5  # touched nothing: not one object
    assert not _failed_on_one_object(declined, 5)


def test_the_bin_scale_sees_a_pick_and_nothing_else(world_with):
    import numpy as np

    from dexnet.sim import bin_scale, picked_by_scale

    world, keys = world_with([([0.03, 0.08, 0.04], [0.0, 0.0, 0.03]),
                              ([0.03, 0.03, 0.03], [0.08, 0.0, 0.03])])  # fmt: skip
    masses = [world.object_mass(k) for k in keys]
    assert bin_scale(world) == pytest.approx(sum(masses))
    assert masses[1] == pytest.approx(0.03**3 * 1000.0)  # the bench density
    rng = np.random.default_rng(0)
    readings = [bin_scale(world, rng) for _ in range(200)]
    assert not any(picked_by_scale(a, b) for a, b in itertools.pairwise(readings))
    full = bin_scale(world, rng)
    world.remove_object(keys[1])  # the lighter box, 27 g
    assert picked_by_scale(full, bin_scale(world, rng))


def test_a_memory_policy_learns_each_outcome_from_the_scale(bench_objects):
    from dexnet import policy as P
    from dexnet.bench.bin import build_heap, run_attempt, start_episode
    from dexnet.bench.policies import BenchPolicy

    config = _config(bench_objects)
    bp = BenchPolicy("igq-memory", P.MemoryPolicy(P.load("igq")), None, "igq-memory")
    world, camera, snapshot = build_heap(config, 0)
    world.restore(snapshot)
    bp.policy.memory.failures.append("stale")  # a previous heap's
    start_episode(bp)
    assert bp.policy.memory.failures == []
    outcomes = []
    for attempt in range(3):
        if not world.keys:
            break
        record = run_attempt(world, camera, bp, config, 0, attempt)
        if record["declined"]:
            assert "memory" not in record
            continue
        memory = record["memory"]
        if record["outcome"] != "left_bin":  # (re-dropped, or taken out of the world)
            assert memory["observed_success"] == record["success"]
        assert memory["stored"] == (not memory["observed_success"])
        outcomes.append(memory["observed_success"])
    assert bp.policy.memory.attempts == len(outcomes) > 0
    assert len(bp.policy.memory.failures) <= outcomes.count(False)


def test_repeated_failures_count_runs_on_one_object_and_gripper():
    from dexnet.bench.bin import repeated_failures

    def a(success, touched, gripper="parallel_jaw", declined=False):
        return {"success": success, "touched": touched, "gripper": gripper, "declined": declined}

    run = [a(False, "x"), a(False, "x"), a(False, "x"), a(False, "x", "suction"),
           a(False, "y", "suction"), a(True, "y"), a(False, "y"), a(False, None),
           a(False, None), a(False, "z"), a(False, None, declined=True), a(False, "z")]  # fmt: skip
    assert repeated_failures(run) == 2  # x, x after x; a gripper, object or decline breaks it


def test_a_memory_policy_pushes_before_grasping_after_a_run_of_failures(bench_objects):
    import numpy as np

    from dexnet import policy as P
    from dexnet.bench.bin import build_heap, plan_attempt, run_attempt, start_episode
    from dexnet.bench.policies import BenchPolicy

    config = _config(bench_objects)
    memory = P.MemoryPolicy(P.load("igq"), P.MemoryConfig(push_after=3))
    bp = BenchPolicy("igq-memory", memory, None, "igq-memory")
    world, camera, snapshot = build_heap(config, 0)
    world.restore(snapshot)
    start_episode(bp)
    planned = plan_attempt(world, camera, bp, np.random.default_rng(0), config)
    for _ in range(4):  # four failures observed on the planned object
        bp.policy.record(planned.observation, planned.action, success=False)
    assert bp.policy.wants_push()
    pushes: list = []
    record = run_attempt(world, camera, bp, config, 0, 0, pushes)
    (push,) = pushes
    assert push["attempt"] == 0 and push["push"] is not None and push["planning_time"] > 0
    assert push["touched"], "the push met nothing"
    assert push["max_moved"] > 0.01 and push["moved"]
    assert not bp.policy.wants_push()
    assert (record["outcome"] in OUTCOMES and "memory" in record) or record["declined"]

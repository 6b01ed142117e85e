"""Bin-picking benchmark: episode records, summary, determinism, resume."""

from __future__ import annotations

import csv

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
                      "picks_per_hour,planning_time_s,wall_time_s")  # fmt: skip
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
